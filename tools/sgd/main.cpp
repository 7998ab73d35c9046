// sgd: the scene graph of one cell as a service. The cycle thread runs the
// engine (cycle_loop.hpp); this file is the I/O thread: it owns every DDS
// call — poses in, the graph, its events and the status out.

#include <chrono>
#include <cstring>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <tuple>
#include <string>
#include <unordered_map>
#include <vector>

#include "sg/io/cell_input.hpp"
#include "sg/io/cli.hpp"
#include "cycle_loop.hpp"
#include "sg/dds/dds_edge.hpp"
#include "sg/io/graph_format.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"
#include "sg/suggest.hpp"

namespace {

constexpr const char* kUsage = R"(usage: sgd [--config CELL.toml] [--cell NAME] [--dds-config FILE.xml]

Runs the scene graph of one cell as a service: poses in on rt/sg/poses, the
graph out on rt/sg/scene_graph (the whole graph, transient-local), its changes
on rt/sg/scene_graph_events (numbered without gaps) and rt/sg/status (once a
second). Samples carry the cell name as their key; other cells' are ignored.

  --config CELL.toml  the cell; default: the thesis cell, config/thesis_cell.toml
  --cell NAME         the cell's name on DDS; default: [cell].name of the config
  --dds-config XML    a Cyclone DDS config (config/dds/loopback.xml for a machine
                      with no network); default: CYCLONEDDS_URI or Cyclone's own

SIGINT or SIGTERM ends it within a second. Exit 0 on a clean stop, 2 on bad
arguments or config, 1 when DDS cannot start.
)";

using sg::io::NamedTriplet;
using sg::service::ChangeRecord;

struct Options {
  std::filesystem::path config = sg::cli::default_cell_config();
  std::string cell;
  std::optional<std::filesystem::path> dds_config;
};

int usage_error(const std::string& m) {
  std::cerr << "sgd: " << m << "\n(run 'sgd --help' for the options)\n";
  return sg::cli::kExitBadInput;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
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

}  // namespace

static int run_tool(int argc, char** argv) {
  Options opt;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return sg::cli::kExitOk;
    }
    if (i + 1 >= argc) return usage_error(std::string(a) + " needs a value");
    const std::string v = argv[++i];
    if (a == "--config") {
      opt.config = v;
    } else if (a == "--cell") {
      opt.cell = v;
    } else if (a == "--dds-config") {
      if (const std::string why = sg::tools::check_dds_config(v); !why.empty()) return usage_error(why);
      opt.dds_config = v;
    } else {
      return usage_error("unknown option '" + std::string(a) + "'" +
                         sg::did_you_mean(a, {"--config", "--cell", "--dds-config", "--help"}));
    }
  }

  sg::Expected<sg::CellModel> model = sg::load_cell_model(opt.config);
  if (!model) {
    std::cerr << "sgd: " << model.error().message << '\n';
    return sg::cli::kExitBadInput;
  }
  for (const std::string& w : model->warnings()) std::cerr << "sgd: warning: " << w << '\n';
  if (opt.cell.empty()) opt.cell = model->config().name;
  if (const std::string why = sg::tools::check_cell_name(opt.cell); !why.empty()) return usage_error(why);

  sg::Expected<sg::dds::Participant> participant = sg::dds::Participant::create(opt.dds_config);
  if (!participant) {
    std::cerr << "sgd: " << participant.error().message << '\n';
    return sg::cli::kExitFailure;
  }
  auto poses = participant->reader(sg::dds::Topic::kPoses);
  auto graph_writer = participant->writer(sg::dds::Topic::kSceneGraph);
  auto event_writer = participant->writer(sg::dds::Topic::kEvents);
  auto status_writer = participant->writer(sg::dds::Topic::kStatus);
  for (const auto* e : {&poses, &graph_writer, &event_writer, &status_writer}) {
    if (!*e) {
      std::cerr << "sgd: " << e->error().message << '\n';
      return sg::cli::kExitFailure;
    }
  }

  // Everything the cycle thread touches is allocated here, before it starts.
  sg::SceneState state(*model);
  const std::size_t change_capacity = std::size_t{model->config().max_triplets} * 4 + 1024;
  sg::service::CycleLoop loop(state, model->config().period_s, change_capacity);

  sg::tools::install_stop_handlers();

  const sg::RealtimeConfig& rt_config = model->config().realtime;
  const sg::rt::RealtimeRequest rt_request{*sg::rt::parse_policy(rt_config.policy), rt_config.priority, rt_config.cpu,
                                           rt_config.lock_memory};
  const auto started = std::chrono::steady_clock::now();
  const sg::Expected<sg::rt::RealtimeReport> rt_report = loop.start(rt_request);
  if (!rt_report) {
    std::cerr << "sgd: " << rt_report.error().message << " ([realtime] policy = \"require\" refuses to start)\n";
    return sg::cli::kExitFailure;
  }
  const std::string realtime = rt_config.policy == "off" ? "off" : rt_report->summary();
  if (!rt_report->failures.empty()) std::cerr << "sgd: warning: real-time set-up: " << realtime << '\n';
  std::cerr << "sgd: cell '" << opt.cell << "', " << model->config().period_s * 1000 << " ms cycle, "
            << model->plugins().size() << " plugins, capacity " << model->config().max_objects << " objects / "
            << model->config().max_triplets << " triplets; cycle thread: " << realtime << "; listening on "
            << sg::dds::kPosesTopic << '\n';

  const sg::dds::Waiter waiter(*participant, {*poses});
  RateLimitedLog bad_input;
  std::uint64_t frames_received = 0, frames_dropped = 0;
  sg::io::CellInputCheck cell_input(*model);
  std::map<std::string, std::chrono::steady_clock::time_point> last_seen;

  // The graph as the I/O thread mirrors it from the change queue.
  // Ordered by slot numbers, which never change for a triplet; sorted into
  // the stable order when published.
  auto by_slots = [](const sg::Triplet& a, const sg::Triplet& b) {
    return std::tuple(a.subject, a.relation, a.object) < std::tuple(b.subject, b.relation, b.object);
  };
  std::set<sg::Triplet, decltype(by_slots)> mirror(by_slots);
  std::vector<sg::Triplet> added, removed;
  std::uint64_t event_number = 0, last_cycle = 0;
  // This run's identity on the graph topics: a restarted sgd numbers its
  // events from 1 again, so a subscriber tells runs apart by this, not by
  // the numbers (which may coincide).
  const std::uint64_t run_id = [] {
    std::random_device device;
    const std::uint64_t r = (static_cast<std::uint64_t>(device()) << 32) ^ device() ^
                            static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
    return r == 0 ? 1 : r;
  }();
  std::int64_t last_stamp_ns = 0;  // the graph's pose time (the source's clock)
  bool snapshot_due = false;
  std::vector<sg_msgs_msg_dds__Triplet_> storage_a, storage_b;
  auto named = [&](const std::vector<sg::Triplet>& list) { return sg::io::named(*model, state, list); };

  auto publish_snapshot = [&] {
    std::vector<sg::Triplet> all(mirror.begin(), mirror.end());
    std::sort(all.begin(), all.end(), state.stable_order());
    sg_msgs_msg_dds__SceneGraph_ msg{};
    sg::dds::copy_string(msg.cell, opt.cell);
    msg.cycle = last_cycle;
    msg.event_number = event_number;
    msg.run_id = run_id;
    msg.stamp = sg::dds::graph_stamp(last_stamp_ns);
    sg::dds::fill_triplets(named(all), storage_a, msg.triplets);
    dds_write(*graph_writer, &msg);
  };

  auto publish_status = [&] {
    std::vector<std::uint32_t> ns;
    std::uint32_t v = 0;
    while (loop.compute_ns().pop(v)) ns.push_back(v);
    std::sort(ns.begin(), ns.end());
    auto pct = [&](double p) {
      return ns.empty() ? 0.0 : ns[std::min(ns.size() - 1, static_cast<std::size_t>(p * static_cast<double>(ns.size())))] / 1000.0;
    };
    const auto& c = loop.counters();
    sg_msgs_msg_dds__Status_ msg{};
    sg::dds::copy_string(msg.cell, opt.cell);
    msg.stamp = seconds_since(started);
    msg.cycles = c.cycles.load();
    msg.overruns = c.overruns.load();
    msg.period_us = model->config().period_s * 1e6;
    msg.compute_p50_us = pct(0.5);
    msg.compute_p99_us = pct(0.99);
    msg.compute_max_us = ns.empty() ? 0.0 : ns.back() / 1000.0;
    msg.input_errors = c.input_errors.load() + bad_input.count();
    msg.frames_received = frames_received;
    msg.frames_dropped = frames_dropped;
    msg.changes_dropped = c.changes_dropped.load();
    msg.objects = c.objects.load();
    msg.pool_used = c.pool_used.load();
    msg.pool_capacity = model->config().max_triplets;
    msg.pool_full = c.pool_full.load();
    std::vector<std::array<char, 64>> stale;
    const auto now = std::chrono::steady_clock::now();
    for (const auto& [id, seen] : last_seen) {
      if (std::chrono::duration<double>(now - seen).count() > model->config().stale_after_s && stale.size() < 1024) {
        std::array<char, 64> s{};
        std::memcpy(s.data(), id.data(), std::min<std::size_t>(id.size(), 63));
        stale.push_back(s);
      }
    }
    msg.stale_objects._length = msg.stale_objects._maximum = static_cast<uint32_t>(stale.size());
    msg.stale_objects._buffer = reinterpret_cast<char(*)[64]>(stale.data());
    msg.stale_objects._release = false;
    sg::dds::copy_string(msg.realtime, realtime);
    dds_write(*status_writer, &msg);
  };

  publish_snapshot();  // the empty graph, event 0: late joiners see sgd is up
  // The I/O thread wakes on poses, and at least twice a cycle to drain the
  // change queue: the cycle thread makes no system call to wake it.
  const auto drain_every = std::chrono::microseconds(std::clamp<long>(
      static_cast<long>(model->config().period_s * 1e6 / 2), 200, 5000));
  auto next_status = started;
  while (!sg::tools::stop_requested()) {
    waiter.wait(drain_every);

    sg::dds::take_each<sg_msgs_msg_dds__PoseArray_>(*poses, [&](const sg_msgs_msg_dds__PoseArray_& msg) {
      if (opt.cell != msg.cell) {  // another cell's
        ++frames_dropped;
        return;
      }
      ++frames_received;
      const sg::io::LogFrame frame = sg::dds::to_frame(msg);
      const auto now = std::chrono::steady_clock::now();
      for (std::size_t i = 0; i < frame.objects.size(); ++i) {
        const sg::io::LogObject& o = frame.objects[i];
        if (const std::string why = cell_input.refusal(o); !why.empty()) {
          bad_input.report("frame " + std::to_string(msg.sequence_number) + ", object " + std::to_string(i) + " ('" +
                           o.id + "'): " + why + "; sample skipped");
          continue;
        }
        last_seen[o.id] = now;
        if (!loop.mailbox().put(sg::PoseSample{o.id, o.type, o.p, o.q, o.closed}, frame.t_ns)) {
          bad_input.report("object '" + o.id + "': more objects in one cycle than capacity.objects; skipped");
        }
      }
    });
    loop.mailbox().publish();

    ChangeRecord rec;
    while (loop.changes().pop(rec)) {
      switch (rec.kind) {
        case ChangeRecord::kReset:
          mirror.clear();
          added.clear();
          removed.clear();
          ++event_number;  // a gap: subscribers heal from the snapshot
          snapshot_due = true;
          break;
        case ChangeRecord::kAdded:
          mirror.insert(rec.triplet);
          added.push_back(rec.triplet);
          break;
        case ChangeRecord::kRemoved:
          mirror.erase(rec.triplet);
          removed.push_back(rec.triplet);
          break;
        case ChangeRecord::kEndOfCycle: {
          last_cycle = rec.cycle;
          last_stamp_ns = rec.stamp_ns;
          if (snapshot_due) {  // a reset: the snapshot tells all
            added.clear();
            removed.clear();
            break;
          }
          std::sort(added.begin(), added.end(), state.stable_order());
          std::sort(removed.begin(), removed.end(), state.stable_order());
          sg_msgs_msg_dds__SceneGraphEvent_ ev{};
          sg::dds::copy_string(ev.cell, opt.cell);
          ev.event_number = ++event_number;
          ev.run_id = run_id;
          ev.cycle = rec.cycle;
          ev.stamp = sg::dds::graph_stamp(rec.stamp_ns);
          sg::dds::fill_triplets(named(added), storage_a, ev.added);
          sg::dds::fill_triplets(named(removed), storage_b, ev.removed);
          dds_write(*event_writer, &ev);
          added.clear();
          removed.clear();
          snapshot_due = true;
          break;
        }
      }
    }
    if (snapshot_due) {
      publish_snapshot();
      snapshot_due = false;
    }
    if (std::chrono::steady_clock::now() >= next_status) {
      publish_status();
      next_status += std::chrono::seconds(1);
    }
  }
  loop.stop();
  const auto& c = loop.counters();
  std::cerr << "sgd: stopped after " << c.cycles.load() << " cycles (" << c.overruns.load() << " overruns), "
            << frames_received << " frames, " << event_number << " events, " << bad_input.count() + c.input_errors.load()
            << " input errors\n";
  return sg::cli::kExitOk;
}

int main(int argc, char** argv) { return sg::cli::guarded_main("sgd", run_tool, argc, argv); }
