// sg echo: prints the live scene graph of a cell — first the current graph
// (from the transient-local snapshot, as an `--at` record with its cycle),
// then one change record per event, in the formats of `sg eval` (docs/SEMANTICS.md "Commands").
// Events are numbered without gaps; on a gap it heals from the snapshot and
// prints the whole graph again.

#include <algorithm>
#include <chrono>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <variant>
#include <vector>

#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/dds/dds_edge.hpp"
#include "sg/io/graph_format.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"

namespace sg::tools {
namespace {

constexpr const char* kDescription = R"(Prints the live scene graph of a cell as sgd publishes it: first the current
graph (text: a 't=...' line and one '(s, rel, o)' line per triplet; json:
{"t": ..., "cycle": ..., "triplets": [...]}), then one record per change
(text: 't=... + (s, rel, o)' / 't=... - (...)' lines; json: {"t": ...,
"cycle": ..., "added": [...], "removed": [...]}), as sg eval prints them.
Times are the pose source's, as the graph topics carry them (seconds as
doubles): to the microsecond.
Exit status 1: DDS failed.)";

struct Options {
  std::string cell = "thesis_cell";
  io::Format format = io::Format::kText;
  std::optional<double> timeout;
  std::optional<std::filesystem::path> dds_config;
  std::vector<std::int64_t> at;  // sorted
  bool has_at = false;
};

// Options from argv; an exit code instead when the tool must stop here.
std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  std::string at_text;
  cli::CommandLine line("sg echo", kDescription);
  CLI::App& app = line.app();
  add_cell_option(app, o.cell);
  cli::add_format_option(app, o.format);
  const CLI::Option* at = cli::add_time_list_option(
      app, "--at", at_text,
      "instead of the changes, print the whole graph as it stood\n"
      "at each of these times of the pose source (seconds, as\n"
      "sg eval --at takes them), each once the stream has\n"
      "passed it; exit when all are printed (or at the timeout,\n"
      "with the last graph for the times not reached)");
  app.add_option("--timeout", o.timeout,
                 "exit when nothing arrived for S seconds (default: run\n"
                 "until SIGINT or SIGTERM)")
      ->option_text("S")
      ->check(cli::positive_number());
  add_dds_config_option(app, o.dds_config);
  if (const auto exit = line.parse(argc, argv)) return *exit;
  if (at->count() > 0) {
    o.at = cli::parse_time_list(at_text).value();  // time_list() checked it
    std::sort(o.at.begin(), o.at.end());
    o.has_at = true;
  }
  return o;
}

struct Event {
  std::uint64_t run_id = 0;
  std::uint64_t cycle = 0;
  std::int64_t stamp_ns = 0;  // dds::graph_stamp_ns()
  std::vector<io::NamedTriplet> added, removed;
};

struct Snapshot {
  std::uint64_t run_id = 0;
  std::uint64_t cycle = 0;
  std::uint64_t event_number = 0;
  std::int64_t stamp_ns = 0;
  std::vector<io::NamedTriplet> triplets;
};

// The graph as echo follows it, printed in a stable order: subjects in the
// order they were first seen, their attributes before their relations.
class LiveGraph {
 public:
  void reset(const std::vector<io::NamedTriplet>& all) {
    facts_.clear();
    apply(all, {});
  }
  void apply(const std::vector<io::NamedTriplet>& added, const std::vector<io::NamedTriplet>& removed) {
    for (const auto& t : removed) facts_.erase(t);
    for (const auto& t : added) {
      rank_of(t.subject);
      rank_of(t.relation);
      rank_of(t.object);
      facts_.insert(t);
    }
  }
  [[nodiscard]] std::vector<io::NamedTriplet> sorted() {
    std::vector<io::NamedTriplet> out(facts_.begin(), facts_.end());
    std::sort(out.begin(), out.end(), [&](const io::NamedTriplet& a, const io::NamedTriplet& b) {
      const auto key = [&](const io::NamedTriplet& t) {
        return std::tuple(rank_of(t.subject), t.subject != t.object, rank_of(t.relation), rank_of(t.object));
      };
      return key(a) < key(b);
    });
    return out;
  }

 private:
  std::size_t rank_of(const std::string& name) { return ranks_.emplace(name, ranks_.size()).first->second; }
  std::set<io::NamedTriplet> facts_;
  std::map<std::string, std::size_t> ranks_;
};

// Follows the graph of one cell from its snapshots and events and prints
// it: the events in order, healed from a snapshot on a gap or a new run.
class Echo {
 public:
  explicit Echo(const Options& o) : o_(o) {}

  // Takes what the readers hold and prints what follows from it. false:
  // done (every --at time printed, or --timeout passed).
  bool update(dds_entity_t graph_reader, dds_entity_t event_reader) {
    dds::take_each<sg_msgs_msg_dds__SceneGraph_>(graph_reader,
                                                 [&](const sg_msgs_msg_dds__SceneGraph_& m) { take_snapshot(m); });
    dds::take_each<sg_msgs_msg_dds__SceneGraphEvent_>(
        event_reader, [&](const sg_msgs_msg_dds__SceneGraphEvent_& m) { take_event(m); });
    if (!started_) {
      if (latest_) print_snapshot(*latest_);
      return true;
    }
    print_events();
    heal_gap();
    if (o_.has_at && started_ && next_at_ == o_.at.size()) return false;  // every requested time printed
    return !(o_.timeout && std::chrono::duration<double>(std::chrono::steady_clock::now() - last_activity_).count() >
                               *o_.timeout);
  }

  // With --at: the times not reached, with the last graph.
  void finish() {
    if (o_.has_at) print_until(std::nullopt);
  }

 private:
  void take_snapshot(const sg_msgs_msg_dds__SceneGraph_& m) {
    if (o_.cell != m.cell) return;
    latest_ = Snapshot{m.run_id, m.cycle, m.event_number, dds::graph_stamp_ns(m.stamp), dds::to_triplets(m.triplets)};
    if (started_ && m.run_id != following_) {
      // A restarted sgd (a new run) numbers its events from 1 again, and
      // its numbers may coincide with the old run's: start over from its
      // snapshot, keeping only the new run's events.
      printed_up_to_ = 0;
      for (auto it = pending_.begin(); it != pending_.end();) {
        it = it->second.run_id == m.run_id ? std::next(it) : pending_.erase(it);
      }
      started_ = false;
    }
  }

  void take_event(const sg_msgs_msg_dds__SceneGraphEvent_& m) {
    if (o_.cell != m.cell) return;
    if (started_ && m.run_id != following_) {
      // Another run's event: the old run's late ones are dropped; the new
      // run's wait until its snapshot says a new run began.
      if (!latest_ || latest_->run_id != m.run_id) return;
    }
    pending_[m.event_number] =
        Event{m.run_id, m.cycle, dds::graph_stamp_ns(m.stamp), dds::to_triplets(m.added), dds::to_triplets(m.removed)};
  }

  // With --at: the graph at every requested time the stream has now passed
  // (nullopt: every time left).
  void print_until(std::optional<std::int64_t> stamp_ns) {
    for (; next_at_ < o_.at.size() && (!stamp_ns || o_.at[next_at_] < *stamp_ns); ++next_at_) {
      io::write_graph(std::cout, o_.format, o_.at[next_at_], graph_.sorted());
    }
    std::cout.flush();
  }

  void print_snapshot(const Snapshot& s) {
    if (o_.has_at) {
      if (started_) print_until(s.stamp_ns);
      graph_.reset(s.triplets);
    } else {
      io::write_graph(std::cout, o_.format, s.stamp_ns, s.triplets, s.cycle);
    }
    std::cout.flush();
    printed_up_to_ = s.event_number;
    following_ = s.run_id;
    started_ = true;
    pending_.erase(pending_.begin(), pending_.upper_bound(printed_up_to_));
    last_activity_ = std::chrono::steady_clock::now();
  }

  // The pending events that follow the last one printed, in order.
  void print_events() {
    while (!pending_.empty() && pending_.begin()->first <= printed_up_to_) pending_.erase(pending_.begin());
    while (!pending_.empty() && pending_.begin()->first == printed_up_to_ + 1) {
      const Event& e = pending_.begin()->second;
      if (o_.has_at) {
        print_until(e.stamp_ns);
        graph_.apply(e.added, e.removed);
      } else {
        io::write_changes(std::cout, o_.format, e.stamp_ns, e.cycle, e.added, e.removed);
        std::cout.flush();
      }
      ++printed_up_to_;
      pending_.erase(pending_.begin());
      last_activity_ = std::chrono::steady_clock::now();
      gap_since_.reset();
    }
  }

  // A gap (events lost, or a reset in sgd): heal from the snapshot once it
  // covers the missing events; if it never does, after a second anyway.
  void heal_gap() {
    const bool gap = (!pending_.empty()) || (latest_ && latest_->event_number > printed_up_to_);
    if (!gap) return;
    const auto now = std::chrono::steady_clock::now();
    if (!gap_since_) gap_since_ = now;
    const bool covered = latest_ && latest_->event_number > printed_up_to_ &&
                         (pending_.empty() || latest_->event_number + 1 >= pending_.begin()->first);
    if ((covered && std::chrono::steady_clock::now() - *gap_since_ > std::chrono::milliseconds(200)) ||
        std::chrono::steady_clock::now() - *gap_since_ > std::chrono::seconds(1)) {
      if (latest_) print_snapshot(*latest_);
      gap_since_.reset();
    }
  }

  const Options& o_;
  std::optional<Snapshot> latest_;   // newest snapshot received
  std::uint64_t printed_up_to_ = 0;  // the last event number the output reflects
  std::uint64_t following_ = 0;      // the run of sgd the output follows (SceneGraph_.run_id)
  bool started_ = false;
  std::map<std::uint64_t, Event> pending_;
  std::chrono::steady_clock::time_point last_activity_ = std::chrono::steady_clock::now();
  std::optional<std::chrono::steady_clock::time_point> gap_since_;
  LiveGraph graph_;
  std::size_t next_at_ = 0;
};

// Prints the cell's graph until stopped, --timeout or (with --at) every time printed.
int run(const Options& o) {
  Expected<dds::Participant> participant = dds::Participant::create(o.dds_config);
  if (!participant) {
    std::cerr << "sg echo: " << participant.error().message << '\n';
    return cli::kExitFailure;
  }
  auto graph_reader = participant->reader(dds::Topic::kSceneGraph);
  auto event_reader = participant->reader(dds::Topic::kEvents);
  if (!graph_reader || !event_reader) {
    std::cerr << "sg echo: " << (graph_reader ? event_reader.error() : graph_reader.error()).message << '\n';
    return cli::kExitFailure;
  }
  install_stop_handlers();
  const dds::Waiter waiter(*participant, {*graph_reader, *event_reader});
  Echo echo(o);
  while (!stop_requested()) {
    waiter.wait(std::chrono::milliseconds(50));
    if (!echo.update(*graph_reader, *event_reader)) break;
  }
  echo.finish();
  return cli::kExitOk;
}

}  // namespace

int echo_main(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&options)) return *exit;
  return run(std::get<Options>(options));
}

}  // namespace sg::tools
