// sg-latency: the latency from a pose sample written to the matching scene-
// graph event received, through a running sgd (a benchmark, not a test).
// It turns one cube between upright and 45° each round, which changes one
// triplet, and times write -> event. Prints p50, p99, max (and JSON with
// --format json). Run it with perf/run-latency, which starts sgd.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "sg/io/cli.hpp"
#include "sg/dds/dds_edge.hpp"

namespace {

constexpr const char* kUsage = R"(usage: sg-latency --cell NAME [--rounds N] [--dds-config XML] [--format text|json]

Against a running sgd of cell NAME: writes a pose that changes one triplet,
waits for the event that reports it, and repeats N times (default 1000).
Prints the latency from write to event received: p50, p99, max in us.
)";

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

}  // namespace

static int run_tool(int argc, char** argv) {
  std::string cell;
  int rounds = 1000;
  bool json = false;
  std::optional<std::filesystem::path> dds_config;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    }
    if (i + 1 >= argc) {
      std::cerr << "sg-latency: " << a << " needs a value\n";
      return 2;
    }
    const std::string v = argv[++i];
    if (a == "--cell") {
      cell = v;
    } else if (a == "--rounds") {
      rounds = std::stoi(v);
    } else if (a == "--dds-config") {
      dds_config = v;
    } else if (a == "--format") {
      json = v == "json";
    } else {
      std::cerr << "sg-latency: unknown option " << a << "\n" << kUsage;
      return 2;
    }
  }
  if (cell.empty() || rounds <= 0) {
    std::cerr << kUsage;
    return 2;
  }
  auto p = sg::dds::Participant::create(dds_config);
  if (!p) {
    std::cerr << "sg-latency: " << p.error().message << '\n';
    return 1;
  }
  const auto writer = p->writer(sg::dds::Topic::kPoses);
  const auto events = p->reader(sg::dds::Topic::kEvents);
  if (!writer || !events || !sg::dds::wait_for_reader(*writer, std::chrono::seconds(15))) {
    std::cerr << "sg-latency: no sgd reads rt/sg/poses\n";
    return 1;
  }
  const sg::dds::Waiter waiter(*p, {*events});
  sg::io::LogFrame upright{0, {{"cube_1", "cube", {0, 0, 0.025}, {0, 0, 0, 1}, -1}}, 0};
  sg::io::LogFrame tilted{0, {{"cube_1", "cube", {0, 0, 0.025}, {0.3826834, 0, 0, 0.9238795}, -1}}, 0};
  sg::dds::PoseArrayMessage msg;
  std::vector<double> latency_us;
  int lost = 0;
  for (int k = 0; k < rounds + 20; ++k) {  // the first 20 warm up
    sg::io::LogFrame& f = k % 2 == 0 ? tilted : upright;
    f.t_ns = std::int64_t{k} * sg::io::kNsPerSecond;
    if (const sg::Expected<sg::Ok> filled = msg.fill(cell, static_cast<std::uint64_t>(k) + 1, f); !filled) {
      std::cerr << "sg-latency: " << filled.error().message << '\n';
      return 1;
    }
    const auto written = std::chrono::steady_clock::now();
    dds_write(*writer, &msg.sample());
    bool got = false;
    while (!got && std::chrono::steady_clock::now() - written < std::chrono::seconds(2)) {
      waiter.wait(std::chrono::milliseconds(100));
      sg::dds::take_each<sg_msgs_msg_dds__SceneGraphEvent_>(*events, [&](const sg_msgs_msg_dds__SceneGraphEvent_& e) {
        if (cell == e.cell && sg::dds::graph_stamp_ns(e.stamp) == f.t_ns) got = true;
      });
    }
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - written).count();
    if (k < 20) continue;  // warm-up: discovery may still be settling
    if (got) {
      latency_us.push_back(us);
    } else {
      ++lost;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const double p50 = percentile(latency_us, 0.5), p99 = percentile(latency_us, 0.99),
               max = latency_us.empty() ? 0 : *std::max_element(latency_us.begin(), latency_us.end());
  if (json) {
    std::printf("{\"rounds\": %zu, \"lost\": %d, \"p50_us\": %.1f, \"p99_us\": %.1f, \"max_us\": %.1f}\n",
                latency_us.size(), lost, p50, p99, max);
  } else {
    std::printf("sg-latency: %zu rounds, %d lost; pose written -> event received: p50 %.1f us, p99 %.1f us, max %.1f us\n",
                latency_us.size(), lost, p50, p99, max);
  }
  return lost > 0 ? 1 : 0;
}

int main(int argc, char** argv) { return sg::cli::guarded_main("sg-latency", run_tool, argc, argv); }
