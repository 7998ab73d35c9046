// sg-latency: the latency from a pose sample written to the matching scene-
// graph event received, through a running sgd (a benchmark, not a test).
// It turns one cube between upright and 45° each round, which changes one
// triplet, and times write -> event. Prints p50, p99, max (and JSON with
// --format json). Run it with perf/run-latency, which starts sgd.

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "sg/dds/dds_edge.hpp"
#include "sg/dds/options.hpp"
#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/number_text.hpp"

namespace {

constexpr const char* kDescription = R"(Against a running sgd of cell NAME: writes a pose that changes one triplet,
waits for the event that reports it, and repeats N times (default 1000).
Prints the latency from write to event received: p50, p99, max in us.
text: 'sg-latency: N rounds, L lost; pose written -> event received: p50 ... us,
p99 ... us, max ... us'; json: one object {"rounds", "lost", "p50_us",
"p99_us", "max_us"}.
Exit status 1: DDS failed, no sgd reads rt/sg/<cell>/poses, or an event was lost.)";

constexpr int kWarmupRounds = 20;  // discovery may still be settling
constexpr const char* kSource = "sg_latency";  // the source_ of its samples

struct Options {
  std::string cell;
  int rounds = 1000;
  sg::io::Format format = sg::io::Format::kText;
  std::optional<std::filesystem::path> dds_config;
};

// Options from argv; an exit code instead when the tool must stop here.
std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  sg::cli::CommandLine line("sg-latency", kDescription);
  CLI::App& app = line.app();
  sg::tools::add_cell_option(app, o.cell)->required()->description("the cell of the running sgd; required");
  app.add_option("--rounds", o.rounds, "measured rounds, after 20 of warm-up (default: 1000)")
      ->option_text("N")
      ->check(CLI::PositiveNumber);
  sg::cli::add_format_option(app, o.format);
  sg::tools::add_dds_config_option(app, o.dds_config);
  if (const auto exit = line.parse(argc, argv)) return *exit;
  return o;
}

// What the rounds measured.
struct Latencies {
  std::vector<double> us;  // one per round whose event came
  int lost = 0;            // rounds whose event did not come within 2 s
};

// The DDS side, on the cell's topics: a pose writer that sgd reads, a
// reader of its events.
struct Link {
  sg::dds::Participant participant;
  dds_entity_t writer;
  dds_entity_t events;
};

std::optional<Link> connect(const Options& o) {
  sg::Expected<sg::dds::Participant> p = sg::dds::Participant::create(o.dds_config, o.cell);
  if (!p) {
    std::cerr << "sg-latency: " << p.error().message << '\n';
    return std::nullopt;
  }
  const auto writer = p->writer(sg::dds::Topic::kPoses);
  const auto events = p->reader(sg::dds::Topic::kEvents);
  for (const auto* e : {&writer, &events}) {
    if (!*e) {
      std::cerr << "sg-latency: " << e->error().message << '\n';
      return std::nullopt;
    }
  }
  if (!sg::dds::wait_for_reader(*writer, std::chrono::seconds(15))) {
    std::cerr << "sg-latency: no sgd reads " << sg::dds::topic_name(sg::dds::Topic::kPoses, o.cell) << '\n';
    return std::nullopt;
  }
  return Link{std::move(p.value()), *writer, *events};
}

// Writes `frame` and waits up to 2 s for sgd's event stamped with its time;
// the time waited in us, or nullopt when it did not come.
std::optional<double> one_round(const Link& link, const sg::dds::Waiter& waiter, const sg::io::LogFrame& frame,
                                sg::dds::PoseArrayMessage& msg) {
  const auto written = std::chrono::steady_clock::now();
  dds_write(link.writer, &msg.sample());
  bool got = false;
  while (!got && std::chrono::steady_clock::now() - written < std::chrono::seconds(2)) {
    waiter.wait(std::chrono::milliseconds(100));
    sg::dds::take_each<sg_msgs_msg_dds__SceneGraphEvent_>(link.events, [&](const sg_msgs_msg_dds__SceneGraphEvent_& e) {
      if (sg::dds::from_stamp(e.header_.stamp_) == frame.t_ns) got = true;
    });
  }
  if (!got) return std::nullopt;
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - written).count();
}

// The rounds, the first kWarmupRounds not counted; nullopt when a sample
// could not be filled.
std::optional<Latencies> measure(const Link& link, const Options& o) {
  const sg::dds::Waiter waiter(link.participant, {link.events});
  sg::io::LogFrame upright{0, {{"cube_1", "cube", {0, 0, 0.025}, {0, 0, 0, 1}, -1}}, 0};
  sg::io::LogFrame tilted{0, {{"cube_1", "cube", {0, 0, 0.025}, {0.3826834, 0, 0, 0.9238795}, -1}}, 0};
  sg::dds::PoseArrayMessage msg;
  Latencies l;
  for (int k = 0; k < o.rounds + kWarmupRounds; ++k) {
    sg::io::LogFrame& f = k % 2 == 0 ? tilted : upright;
    f.t_ns = std::int64_t{k} * sg::io::kNsPerSecond;
    if (const sg::Expected<sg::Ok> filled = msg.fill(kSource, static_cast<std::uint64_t>(k) + 1, f); !filled) {
      std::cerr << "sg-latency: " << filled.error().message << '\n';
      return std::nullopt;
    }
    const std::optional<double> us = one_round(link, waiter, f, msg);
    if (k >= kWarmupRounds) {
      if (us) {
        l.us.push_back(*us);
      } else {
        ++l.lost;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return l;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

void print(const Latencies& l, sg::io::Format format) {
  const std::string p50 = sg::fixed_text(percentile(l.us, 0.5), 1);
  const std::string p99 = sg::fixed_text(percentile(l.us, 0.99), 1);
  const std::string max = sg::fixed_text(l.us.empty() ? 0 : *std::max_element(l.us.begin(), l.us.end()), 1);
  const std::string rounds = std::to_string(l.us.size()), lost = std::to_string(l.lost);
  if (format == sg::io::Format::kJson) {
    std::cout << "{\"rounds\": " << rounds << ", \"lost\": " << lost << ", \"p50_us\": " << p50
              << ", \"p99_us\": " << p99 << ", \"max_us\": " << max << "}\n";
  } else {
    std::cout << "sg-latency: " << rounds << " rounds, " << lost << " lost; pose written -> event received: p50 "
              << p50 << " us, p99 " << p99 << " us, max " << max << " us\n";
  }
}

int run(const Options& o) {
  const std::optional<Link> link = connect(o);
  if (!link) return sg::cli::kExitFailure;
  const std::optional<Latencies> l = measure(*link, o);
  if (!l) return sg::cli::kExitFailure;
  print(*l, o.format);
  return l->lost > 0 ? sg::cli::kExitFailure : sg::cli::kExitOk;
}

int run_tool(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&options)) return *exit;
  return run(std::get<Options>(options));
}

}  // namespace

int main(int argc, char** argv) { return sg::cli::guarded_main("sg-latency", run_tool, argc, argv); }
