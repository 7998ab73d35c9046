// sgd: the scene graph of one cell as a service. The cycle thread runs the
// engine (cycle_loop.hpp); this file is the I/O thread: it owns every DDS
// call — poses in, the graph, its events and the status out.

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
#include "sg/dds/dds_edge.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"
#include "sg/io/cell_input.hpp"
#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/io/graph_format.hpp"
#include "sg/number_text.hpp"

namespace {

constexpr const char* kDescription = R"(Runs the scene graph of one cell as a service: poses in on rt/sg/poses, the
graph out on rt/sg/scene_graph (the whole graph, transient-local), its changes
on rt/sg/scene_graph_events (numbered without gaps) and rt/sg/status (once a
second). Samples carry the cell name as their key; other cells' are ignored.
SIGINT or SIGTERM ends it within a second.
Exit status: 0 on a clean stop, 2 on bad arguments or config, 1 when DDS
cannot start.)";

using Clock = std::chrono::steady_clock;
using sg::service::ChangeRecord;

struct Options {
  std::filesystem::path config = sg::cli::default_cell_config();
  std::string cell;  // empty: [cell].name of the config
  std::optional<std::filesystem::path> dds_config;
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
  if (const auto exit = line.parse(argc, argv)) return *exit;
  return o;
}

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// This run's identity on the graph topics: a restarted sgd numbers its
// events from 1 again, so a subscriber tells runs apart by this, not by the
// numbers (which may coincide). Never 0.
std::uint64_t new_run_id() {
  std::random_device device;
  const std::uint64_t r = (static_cast<std::uint64_t>(device()) << 32) ^ device() ^
                          static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
  return r == 0 ? 1 : r;
}

// Says what is wrong with the first few bad samples, then every thousandth:
// the log must not drown the cell.
class RateLimitedLog {
 public:
  void report(const std::string& line) {
    ++count_;
    if (count_ <= 20 || count_ % 1000 == 0) {
      std::cerr << "sgd: " << line << (count_ == 20 ? " (further reports: every 1000th)" : "") << '\n';
    }
  }
  [[nodiscard]] std::uint64_t count() const { return count_; }

 private:
  std::uint64_t count_ = 0;
};

// sgd's readers and writers.
struct Endpoints {
  dds_entity_t poses = 0, graph = 0, events = 0, status = 0;
};

std::optional<Endpoints> open_endpoints(const sg::dds::Participant& participant) {
  auto poses = participant.reader(sg::dds::Topic::kPoses);
  auto graph = participant.writer(sg::dds::Topic::kSceneGraph);
  auto events = participant.writer(sg::dds::Topic::kEvents);
  auto status = participant.writer(sg::dds::Topic::kStatus);
  for (const auto* e : {&poses, &graph, &events, &status}) {
    if (!*e) {
      std::cerr << "sgd: " << e->error().message << '\n';
      return std::nullopt;
    }
  }
  return Endpoints{*poses, *graph, *events, *status};
}

// What the I/O thread works with, made by the set-up.
struct Service {
  std::string cell;
  const sg::CellModel& model;
  const sg::SceneState& state;
  sg::service::CycleLoop& loop;
  const sg::dds::Participant& participant;
  Endpoints endpoints;
  std::string realtime;  // what the real-time set-up obtained, as Status_ says it
  Clock::time_point started;
};

// The I/O thread: takes poses into the mailbox, mirrors the graph from the
// change queue, publishes its events, snapshots and the status.
class IoLoop {
 public:
  explicit IoLoop(const Service& s)
      : s_(s), waiter_(s.participant, {s.endpoints.poses}), cell_input_(s.model), next_status_(s.started) {}

  // Until SIGINT or SIGTERM.
  void run() {
    publish_snapshot();  // the empty graph, event 0: late joiners see sgd is up
    // The I/O thread wakes on poses, and at least twice a cycle to drain the
    // change queue: the cycle thread makes no system call to wake it.
    const auto drain_every = std::chrono::microseconds(
        std::clamp<long>(static_cast<long>(s_.model.config().period_s * 1e6 / 2), 200, 5000));
    while (!sg::tools::stop_requested()) {
      waiter_.wait(drain_every);
      sg::dds::take_each<sg_msgs_msg_dds__PoseArray_>(
          s_.endpoints.poses, [this](const sg_msgs_msg_dds__PoseArray_& msg) { take(msg); });
      s_.loop.mailbox().publish();
      drain_changes();
      if (snapshot_due_) {
        publish_snapshot();
        snapshot_due_ = false;
      }
      if (Clock::now() >= next_status_) {
        publish_status();
        next_status_ += std::chrono::seconds(1);
      }
    }
  }

  // After the cycle thread stopped: the run in one line.
  void report_stop() const {
    const auto& c = s_.loop.counters();
    std::cerr << "sgd: stopped after " << c.cycles.load() << " cycles (" << c.overruns.load() << " overruns), "
              << frames_received_ << " frames, " << event_number_ << " events, "
              << bad_input_.count() + c.input_errors.load() << " input errors\n";
  }

 private:
  // Ordered by slot numbers, which never change for a triplet; sorted into
  // the stable order when published.
  struct BySlots {
    bool operator()(const sg::Triplet& a, const sg::Triplet& b) const {
      return std::tuple(a.subject, a.relation, a.object) < std::tuple(b.subject, b.relation, b.object);
    }
  };

  // One pose sample: each object checked, then into the mailbox.
  void take(const sg_msgs_msg_dds__PoseArray_& msg) {
    if (s_.cell != msg.cell) {  // another cell's
      ++frames_dropped_;
      return;
    }
    ++frames_received_;
    const sg::io::LogFrame frame = sg::dds::to_frame(msg);
    const auto now = Clock::now();
    for (std::size_t i = 0; i < frame.objects.size(); ++i) {
      const sg::io::LogObject& o = frame.objects[i];
      if (const std::string why = cell_input_.refusal(o); !why.empty()) {
        bad_input_.report("frame " + std::to_string(msg.sequence_number) + ", object " + std::to_string(i) + " ('" +
                          o.id + "'): " + why + "; sample skipped");
        continue;
      }
      last_seen_[o.id] = now;
      if (!s_.loop.mailbox().put(sg::PoseSample{o.id, o.type, o.p, o.q, o.closed}, frame.t_ns)) {
        bad_input_.report("object '" + o.id + "': more objects in one cycle than capacity.objects; skipped");
      }
    }
  }

  // The change queue into the mirror; an event at each end of cycle.
  void drain_changes() {
    ChangeRecord rec;
    while (s_.loop.changes().pop(rec)) {
      switch (rec.kind) {
        case ChangeRecord::kReset:
          mirror_.clear();
          added_.clear();
          removed_.clear();
          ++event_number_;  // a gap: subscribers heal from the snapshot
          snapshot_due_ = true;
          break;
        case ChangeRecord::kAdded:
          mirror_.insert(rec.triplet);
          added_.push_back(rec.triplet);
          break;
        case ChangeRecord::kRemoved:
          mirror_.erase(rec.triplet);
          removed_.push_back(rec.triplet);
          break;
        case ChangeRecord::kEndOfCycle:
          end_cycle(rec);
          break;
      }
    }
  }

  void end_cycle(const ChangeRecord& rec) {
    last_cycle_ = rec.cycle;
    last_stamp_ns_ = rec.stamp_ns;
    if (!snapshot_due_) {  // after a reset, the snapshot tells all
      std::sort(added_.begin(), added_.end(), s_.state.stable_order());
      std::sort(removed_.begin(), removed_.end(), s_.state.stable_order());
      sg_msgs_msg_dds__SceneGraphEvent_ ev{};
      sg::dds::copy_string(ev.cell, s_.cell);
      ev.event_number = ++event_number_;
      ev.run_id = run_id_;
      ev.cycle = rec.cycle;
      ev.stamp = sg::dds::graph_stamp(rec.stamp_ns);
      sg::dds::fill_triplets(named(added_), storage_a_, ev.added);
      sg::dds::fill_triplets(named(removed_), storage_b_, ev.removed);
      dds_write(s_.endpoints.events, &ev);
      snapshot_due_ = true;
    }
    added_.clear();
    removed_.clear();
  }

  std::vector<sg::io::NamedTriplet> named(const std::vector<sg::Triplet>& list) const {
    return sg::io::named(s_.model, s_.state, list);
  }

  void publish_snapshot() {
    std::vector<sg::Triplet> all(mirror_.begin(), mirror_.end());
    std::sort(all.begin(), all.end(), s_.state.stable_order());
    sg_msgs_msg_dds__SceneGraph_ msg{};
    sg::dds::copy_string(msg.cell, s_.cell);
    msg.cycle = last_cycle_;
    msg.event_number = event_number_;
    msg.run_id = run_id_;
    msg.stamp = sg::dds::graph_stamp(last_stamp_ns_);
    sg::dds::fill_triplets(named(all), storage_a_, msg.triplets);
    dds_write(s_.endpoints.graph, &msg);
  }

  // The ids not seen for stale_after_s, at most 1024, as Status_ holds them.
  std::vector<std::array<char, 64>> stale_objects() const {
    std::vector<std::array<char, 64>> stale;
    const auto now = Clock::now();
    for (const auto& [id, seen] : last_seen_) {
      if (std::chrono::duration<double>(now - seen).count() > s_.model.config().stale_after_s && stale.size() < 1024) {
        std::array<char, 64> s{};
        std::memcpy(s.data(), id.data(), std::min<std::size_t>(id.size(), 63));
        stale.push_back(s);
      }
    }
    return stale;
  }

  // step()'s compute times since the last status: p50, p99, max in us.
  std::array<double, 3> compute_us() {
    std::vector<std::uint32_t> ns;
    std::uint32_t v = 0;
    while (s_.loop.compute_ns().pop(v)) ns.push_back(v);
    std::sort(ns.begin(), ns.end());
    auto pct = [&](double p) {
      return ns.empty() ? 0.0
                        : ns[std::min(ns.size() - 1, static_cast<std::size_t>(p * static_cast<double>(ns.size())))] /
                              1000.0;
    };
    return {pct(0.5), pct(0.99), ns.empty() ? 0.0 : ns.back() / 1000.0};
  }

  void publish_status() {
    const auto& c = s_.loop.counters();
    const auto [p50, p99, max] = compute_us();
    sg_msgs_msg_dds__Status_ msg{};
    sg::dds::copy_string(msg.cell, s_.cell);
    msg.stamp = seconds_since(s_.started);
    msg.cycles = c.cycles.load();
    msg.overruns = c.overruns.load();
    msg.period_us = s_.model.config().period_s * 1e6;
    msg.compute_p50_us = p50;
    msg.compute_p99_us = p99;
    msg.compute_max_us = max;
    msg.input_errors = c.input_errors.load() + bad_input_.count();
    msg.frames_received = frames_received_;
    msg.frames_dropped = frames_dropped_;
    msg.changes_dropped = c.changes_dropped.load();
    msg.objects = c.objects.load();
    msg.pool_used = c.pool_used.load();
    msg.pool_capacity = s_.model.config().max_triplets;
    msg.pool_full = c.pool_full.load();
    std::vector<std::array<char, 64>> stale = stale_objects();
    msg.stale_objects._length = msg.stale_objects._maximum = static_cast<uint32_t>(stale.size());
    msg.stale_objects._buffer = reinterpret_cast<char(*)[64]>(stale.data());
    msg.stale_objects._release = false;
    sg::dds::copy_string(msg.realtime, s_.realtime);
    dds_write(s_.endpoints.status, &msg);
  }

  const Service& s_;
  const sg::dds::Waiter waiter_;
  RateLimitedLog bad_input_;
  std::uint64_t frames_received_ = 0, frames_dropped_ = 0;
  sg::io::CellInputCheck cell_input_;
  std::map<std::string, Clock::time_point> last_seen_;
  std::set<sg::Triplet, BySlots> mirror_;  // the graph as mirrored from the change queue
  std::vector<sg::Triplet> added_, removed_;
  std::uint64_t event_number_ = 0, last_cycle_ = 0;
  const std::uint64_t run_id_ = new_run_id();
  std::int64_t last_stamp_ns_ = 0;  // the graph's pose time (the source's clock)
  bool snapshot_due_ = false;
  std::vector<sg_msgs_msg_dds__Triplet_> storage_a_, storage_b_;
  Clock::time_point next_status_;
};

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
            << " triplets; cycle thread: " << s.realtime << "; listening on " << sg::dds::kPosesTopic << '\n';
}

// The service on a loaded cell: DDS, the cycle thread, then the I/O loop
// until a signal.
int serve(const sg::CellModel& model, const std::string& cell, const Options& o) {
  sg::Expected<sg::dds::Participant> participant = sg::dds::Participant::create(o.dds_config);
  if (!participant) {
    std::cerr << "sgd: " << participant.error().message << '\n';
    return sg::cli::kExitFailure;
  }
  const std::optional<Endpoints> endpoints = open_endpoints(*participant);
  if (!endpoints) return sg::cli::kExitFailure;

  // Everything the cycle thread touches is allocated here, before it starts.
  sg::SceneState state(model);
  const std::size_t change_capacity = std::size_t{model.config().max_triplets} * 4 + 1024;
  sg::service::CycleLoop loop(state, model.config().period_s, change_capacity);
  sg::tools::install_stop_handlers();
  const auto started = Clock::now();
  std::optional<std::string> realtime = start_cycle_thread(model, loop);
  if (!realtime) return sg::cli::kExitFailure;

  const Service service{cell, model, state, loop, *participant, *endpoints, std::move(*realtime), started};
  announce(service);
  IoLoop io(service);
  io.run();
  loop.stop();
  io.report_stop();
  return sg::cli::kExitOk;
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
  return serve(*model, cell, o);
}

int run_tool(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&options)) return *exit;
  return run(std::get<Options>(options));
}

}  // namespace

int main(int argc, char** argv) { return sg::cli::guarded_main("sgd", run_tool, argc, argv); }
