// sgd: the scene graph of one cell as a service. The cycle thread runs the
// engine (cycle_loop.hpp); the I/O thread (io_loop.hpp) owns every DDS call.
// This file starts them.

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <variant>
#include <vector>

#include "cycle_loop.hpp"
#include "io_loop.hpp"
#include "sg/dds/dds_edge.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"
#include "sg/io/cell_input.hpp"
#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/io/graph_format.hpp"
#include "sg/number_text.hpp"

namespace {

constexpr const char* kDescription = R"(Runs the scene graph of one cell as a service, on the cell's keyless DDS
topics in ROS 2 naming (a ROS 2 node on rmw_cyclonedds sees /sg/<cell>/...):
poses in on rt/sg/<cell>/poses from any number of sources (every sample read),
the graph out on rt/sg/<cell>/scene_graph (the whole graph, transient-local),
its changes on rt/sg/<cell>/scene_graph_events (numbered without gaps), and
rt/sg/<cell>/status and rt/diagnostics once a second. Conditions of the
language (docs/CONDITIONS.md) are answered by the check service
/sg/<cell>/check; watches, added and removed by the watch service
/sg/<cell>/watch, are re-evaluated when a relation they use changes and
their truths published on rt/sg/<cell>/conditions. Bad input is refused and
counted, never passed on. A second sgd for a cell that has one refuses to
start. SIGINT or SIGTERM ends it within a second.
Exit status: 0 on a clean stop; 2 on bad arguments or config (a Cyclone DDS
config Cyclone refuses too); 1 when DDS cannot start or another sgd serves
the cell.)";

using Clock = std::chrono::steady_clock;
using sg::service::Endpoints;
using sg::service::Identity;
using sg::service::IoLoop;
using sg::service::Service;

struct Options {
  std::filesystem::path config = sg::cli::default_cell_config();
  std::string cell;  // empty: [cell].name of the config
  std::optional<std::filesystem::path> dds_config;
  std::optional<std::filesystem::path> actions;
  sg::service::ConditionLimits limits;
};

// Options from argv; an exit code instead when the tool must stop here.
std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  sg::cli::CommandLine line("sgd", kDescription);
  CLI::App& app = line.app();
  app.add_option("--config", o.config, "the cell; default: the thesis cell, config/thesis_cell.toml")
      ->option_text("CELL.toml");
  sg::tools::add_cell_option(app, o.cell)->description("the cell's name on DDS; default: [cell].name of the config");
  sg::tools::add_dds_config_option(app, o.dds_config)
      ->description("a Cyclone DDS config (config/dds/loopback.xml for a machine with no\n"
                    "network); default: CYCLONEDDS_URI or Cyclone's own");
  app.add_option("--actions", o.actions,
                 "the cell's actions and watches (TOML [[action]], [[watch]], docs/CONDITIONS.md);\n"
                 "default: the file the cell's [cell] actions names")
      ->option_text("ACTIONS.toml");
  app.add_option("--watch-capacity", o.limits.watch_capacity, "at most N watches (default 256); more are refused")
      ->option_text("N")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1024}));
  app.add_option("--request-queue", o.limits.queue_capacity,
                 "at most N service requests wait (default 64); more are refused and counted")
      ->option_text("N")
      ->check(CLI::Range(std::size_t{1}, std::size_t{65536}));
  app.add_option("--history", o.limits.history_events,
                 "a check can be answered at any of the last N events (default 1024)")
      ->option_text("N")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 20));
  if (const auto exit = line.parse(argc, argv)) return *exit;
  return o;
}

// Starts the cycle thread with the cell's [realtime] request; what it
// obtained as Status_ says it, or nullopt when `require` refused to start.
std::optional<std::string> start_cycle_thread(const sg::CellModel& model, sg::service::CycleLoop& loop) {
  const sg::RealtimeConfig& rt_config = model.config().realtime;
  const sg::rt::RealtimeRequest rt_request{*sg::rt::parse_policy(rt_config.policy), rt_config.priority, rt_config.cpu,
                                           rt_config.lock_memory};
  const sg::Expected<sg::rt::RealtimeReport> rt_report = loop.start(rt_request);
  if (!rt_report) {
    std::cerr << "sgd: " << rt_report.error().message << " ([realtime] policy = \"require\" refuses to start)\n";
    return std::nullopt;
  }
  std::string realtime = rt_config.policy == "off" ? "off" : rt_report->summary();
  if (!rt_report->failures.empty()) std::cerr << "sgd: warning: real-time set-up: " << realtime << '\n';
  return realtime;
}

void announce(const Service& s) {
  const sg::CellConfig& c = s.model.config();
  std::cerr << "sgd: cell '" << s.cell << "', " << sg::number_text(c.period_s * 1000) << " ms cycle, "
            << s.model.plugins().size() << " plugins, capacity " << c.max_objects << " objects / " << c.max_triplets
            << " triplets; cycle thread: " << s.realtime << "; listening on "
            << sg::dds::topic_name(sg::dds::Topic::kPoses, s.cell) << " (ROS 2: "
            << sg::dds::ros_topic_name(sg::dds::Topic::kPoses, s.cell) << "), pid " << s.identity.pid << '\n';
}

// sgd's readers and writers, or the reason they cannot be made.
sg::Expected<Endpoints> open_endpoints(const sg::dds::Participant& participant, dds_entity_t status_reader) {
  using sg::dds::Topic;
  // Every source of the cell writes into the one history of this reader
  // (the topic has no key): deep, and drained whenever a sample comes.
  auto poses = participant.reader(Topic::kPoses, sg::dds::kPosesDepth);
  auto graph = participant.writer(Topic::kSceneGraph);
  auto events = participant.writer(Topic::kEvents);
  auto status = participant.writer(Topic::kStatus);
  auto diagnostics = participant.writer(Topic::kDiagnostics);
  // The services' requests: deep enough for a flood to reach the request
  // queue, which refuses and counts what does not fit.
  auto check_requests = participant.reader(Topic::kCheckRequest, 1024);
  auto check_replies = participant.writer(Topic::kCheckReply);
  auto watch_requests = participant.reader(Topic::kWatchRequest, 1024);
  auto watch_replies = participant.writer(Topic::kWatchReply);
  auto conditions = participant.writer(Topic::kConditions);
  for (const auto* e : {&poses, &graph, &events, &status, &diagnostics, &check_requests, &check_replies,
                        &watch_requests, &watch_replies, &conditions}) {
    if (!*e) return e->error();
  }
  return Endpoints{*poses,
                   *graph,
                   *events,
                   *status,
                   *diagnostics,
                   status_reader,
                   {*check_requests, *check_replies, *watch_requests, *watch_replies, *conditions}};
}

// The service on a loaded cell: DDS, the cycle thread, then the I/O loop
// until a signal.
int serve(const sg::CellModel& model, const std::string& cell, const Options& o, sg::cond::CellConditions conditions) {
  bool bad_config = false;
  sg::Expected<sg::dds::Participant> participant = sg::dds::Participant::create(o.dds_config, cell, &bad_config);
  if (!participant) {
    std::cerr << "sgd: " << participant.error().message << '\n';
    return bad_config ? sg::cli::kExitBadInput : sg::cli::kExitFailure;
  }
  // Another sgd of this cell? Its status (transient-local) says so. The
  // reader stays: an sgd started at the same moment is found while running.
  // It keeps more than one sample: this sgd's own statuses come to it too.
  const sg::Expected<dds_entity_t> status_reader = participant->reader(sg::dds::Topic::kStatus, 16);
  if (!status_reader) {
    std::cerr << "sgd: " << status_reader.error().message << '\n';
    return sg::cli::kExitFailure;
  }
  const Identity identity = sg::service::new_identity();
  if (const auto other = sg::service::find_other_sgd(*status_reader, identity.run_id, std::chrono::milliseconds(500))) {
    std::cerr << "sgd: cell '" << cell << "' is already served by " << sg::service::describe(*other)
              << "; stop that one first, or give this one another --cell\n";
    return sg::cli::kExitFailure;
  }
  const sg::Expected<Endpoints> endpoints = open_endpoints(*participant, *status_reader);
  if (!endpoints) {
    std::cerr << "sgd: " << endpoints.error().message << '\n';
    return sg::cli::kExitFailure;
  }

  // Everything the cycle thread touches is allocated here, before it starts.
  sg::SceneState state(model);
  const std::size_t change_capacity = std::size_t{model.config().max_triplets} * 2 + 1024;
  sg::service::CycleLoop loop(state, model.config().period_s, change_capacity);
  sg::tools::install_stop_handlers();
  const auto started = Clock::now();
  std::optional<std::string> realtime = start_cycle_thread(model, loop);
  if (!realtime) return sg::cli::kExitFailure;

  const Service service{cell,    model,    loop,     *participant, *endpoints, std::move(*realtime),
                        started, identity, o.limits, std::move(conditions)};
  announce(service);
  IoLoop io(service);
  if (const sg::Expected<sg::Ok> configured = io.configure(); !configured) {
    std::cerr << "sgd: " << configured.error().message << '\n';
    loop.stop();
    return sg::cli::kExitBadInput;
  }
  const int exit = io.run();
  loop.stop();
  io.report_stop();
  return exit;
}

int run(const Options& o) {
  sg::Expected<sg::CellModel> model = sg::load_cell_model(o.config);
  if (!model) {
    std::cerr << "sgd: " << model.error().message << '\n';
    return sg::cli::kExitBadInput;
  }
  for (const std::string& w : model->warnings()) std::cerr << "sgd: warning: " << w << '\n';
  const std::string cell = o.cell.empty() ? model->config().name : o.cell;
  if (const std::string why = sg::tools::check_cell_name(cell); !why.empty()) {
    // Only [cell].name can be wrong here: --cell was checked by parse_options().
    std::cerr << "sgd: " << why << " (the name is " << o.config.string()
              << "'s [cell].name; give another with --cell)\n";
    return sg::cli::kExitBadInput;
  }
  if (model->config().max_triplets > sg::dds::kMaxGraphTriplets) {
    std::cerr << "sgd: " << o.config.string() << ": capacity.triplets " << model->config().max_triplets
              << " is more than one scene_graph message holds (" << sg::dds::kMaxGraphTriplets
              << ", the bound ROS 2 bindings take); sgd cannot publish such a graph whole\n";
    return sg::cli::kExitBadInput;
  }
  // The cell's actions and watches ([cell] actions), or --actions' file:
  // read and checked before anything starts, as the rest of the config.
  sg::Expected<sg::cond::CellConditions> conditions =
      o.actions ? sg::cond::load_conditions(*o.actions, *model) : sg::cond::load_cell_conditions(*model);
  if (!conditions) {
    std::cerr << "sgd: " << conditions.error().message << '\n';
    return sg::cli::kExitBadInput;
  }
  return serve(*model, cell, o, std::move(*conditions));
}

int run_tool(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&options)) return *exit;
  return run(std::get<Options>(options));
}

}  // namespace

int main(int argc, char** argv) { return sg::cli::guarded_main("sgd", run_tool, argc, argv); }
