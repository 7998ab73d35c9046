// sg-check-latency: the round trip of a check through a running sgd's check
// service (/sg/<cell>/check): request written -> reply taken, one request
// outstanding at a time (a benchmark, not a test). Prints p50, p99, max.
// Run it with perf/run-check-latency, which starts sgd and a scene and
// measures Cyclone's own round trip (ddsperf ping/pong) beside it.

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "sg/dds/dds_edge.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/service.hpp"
#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/number_text.hpp"

namespace {

constexpr const char* kDescription = R"(Against a running sgd of cell NAME: calls its check service with CONDITION
N times (default 2000, after 50 of warm-up), one call at a time, and prints
the round trip, request written -> reply taken: p50, p99, max, mean in us:
'sg-check-latency: N calls, L lost, holds=...; request -> reply: p50 ... us,
p99 ... us, max ... us, mean ... us'.
Exit status 1: DDS failed, no check service, or a reply did not come.)";

constexpr int kWarmup = 50;

struct Options {
  std::string cell;
  std::string condition = "on_top_of(?x, ?y), not holding(_, ?x)";
  int rounds = 2000;
  std::optional<std::filesystem::path> dds_config;
};

std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  sg::cli::CommandLine line("sg-check-latency", kDescription);
  CLI::App& app = line.app();
  sg::tools::add_cell_option(app, o.cell)->required()->description("the cell of the running sgd; required");
  app.add_option("--condition", o.condition, "the condition checked (default: on_top_of(?x, ?y), not holding(_, ?x))")
      ->option_text("CONDITION");
  app.add_option("--rounds", o.rounds, "measured calls (default: 2000)")->option_text("N")->check(CLI::Range(1, 1000000));
  sg::tools::add_dds_config_option(app, o.dds_config);
  if (const auto exit = line.parse(argc, argv)) return *exit;
  return o;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

int run(const Options& o) {
  auto participant = sg::dds::Participant::create(o.dds_config, o.cell);
  if (!participant) {
    std::cerr << "sg-check-latency: " << participant.error().message << '\n';
    return 1;
  }
  auto client = sg::dds::ServiceClient::create(*participant, sg::dds::Topic::kCheckRequest, sg::dds::Topic::kCheckReply);
  if (!client) {
    std::cerr << "sg-check-latency: " << client.error().message << '\n';
    return 1;
  }
  if (!client->wait_for_service(std::chrono::seconds(10))) {
    std::cerr << "sg-check-latency: no check service of cell " << o.cell << " within 10 s\n";
    return 1;
  }
  std::vector<double> us;
  int lost = 0;
  bool holds = false;
  std::vector<double> send_us;
  for (int i = 0; i < kWarmup + o.rounds; ++i) {
    sg_msgs_srv_dds__Check_Request_ req{};
    req.condition_ = const_cast<char*>(o.condition.c_str());
    const auto t0 = std::chrono::steady_clock::now();
    const auto seq = client->send(req);
    send_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    bool understood = false;
    const bool got = seq && client->take_reply<sg_msgs_srv_dds__Check_Response_>(
                                *seq, std::chrono::seconds(2), [&](const sg_msgs_srv_dds__Check_Response_& r) {
                                  understood = r.understood_;
                                  holds = r.holds_;
                                  if (!r.understood_) std::cerr << "sg-check-latency: " << sg::dds::text_of(r.error_) << '\n';
                                });
    const auto t1 = std::chrono::steady_clock::now();
    if (!got) {
      ++lost;
      continue;
    }
    if (!understood) return 1;
    if (i >= kWarmup) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  if (us.empty()) {
    std::cerr << "sg-check-latency: no reply came\n";
    return 1;
  }
  double mean = 0;
  for (const double v : us) mean += v;
  mean /= static_cast<double>(us.size());
  std::cout << "sg-check-latency: " << us.size() << " calls, " << lost << " lost, holds=" << (holds ? "true" : "false")
            << "; request -> reply: p50 " << sg::fixed_text(percentile(us, 0.5), 1) << " us, p99 "
            << sg::fixed_text(percentile(us, 0.99), 1) << " us, max " << sg::fixed_text(percentile(us, 1.0), 1)
            << " us, mean " << sg::fixed_text(mean, 1) << " us (of it, writing the request: p50 "
            << sg::fixed_text(percentile(send_us, 0.5), 1) << " us)\n";
  return lost == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  return sg::cli::guarded_main(
      "sg-check-latency",
      [](int c, char** v) {
        auto options = parse_options(c, v);
        if (const int* exit = std::get_if<int>(&options)) return *exit;
        return run(std::get<Options>(options));
      },
      argc, argv);
}
