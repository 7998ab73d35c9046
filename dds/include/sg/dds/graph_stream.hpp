// The graph-stream protocol of a cell (docs/DDS.md "The graph stream"), written
// once: sgd publishes with GraphPublisher; sg echo, sg dot and every other
// follower follow with GraphFollower. Neither makes a DDS call: the tools
// move their messages (dds_edge.hpp turns them into samples and back),
// so tests drive both ends directly.
//
// The protocol:
//   - a snapshot is the whole graph, with the number of the last event folded
//     into it (0: none yet), the cycle and the pose time it stands at, and
//     the run (a number new at every start of sgd, never 0);
//   - an event is one cycle's changes, numbered 1, 2, 3, ... within a run;
//   - a gap in the numbers (events lost on the way, or skipped by sgd after
//     a reset: changes it could not publish) is healed from the snapshot;
//   - a new run (a restarted sgd: its numbers start again at 1 and may
//     coincide with the old run's) starts over from that run's snapshot,
//     once the old run's writer is gone; while the old one is alive, the
//     new one is another sgd for the same cell and is not followed.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "sg/io/graph_format.hpp"

namespace sg::dds {

struct GraphSnapshot {
  std::uint64_t run_id = 0;
  std::uint64_t cycle = 0;
  std::uint64_t event_number = 0;  // the last event folded in
  std::int64_t stamp_ns = 0;       // the pose time the graph stands at (the sources' clock)
  std::vector<io::NamedTriplet> triplets;
};

struct GraphEvent {
  std::uint64_t run_id = 0;
  std::uint64_t event_number = 0;
  std::uint64_t cycle = 0;
  std::int64_t stamp_ns = 0;
  std::vector<io::NamedTriplet> added, removed;
};

// sgd's side: the numbering. The caller folds each cycle's changes into its
// own copy of the graph and asks for the event and the snapshot to write.
class GraphPublisher {
 public:
  explicit GraphPublisher(std::uint64_t run_id) : run_id_(run_id) {}

  // The event of a cycle's changes (the next number), or nullopt for the
  // cycle that rebuilt the graph after a reset: that cycle's changes are the
  // whole graph, which the snapshot says. Either way a snapshot is due.
  std::optional<GraphEvent> end_cycle(std::uint64_t cycle, std::int64_t stamp_ns, std::vector<io::NamedTriplet> added,
                                      std::vector<io::NamedTriplet> removed);
  // The change stream broke (changes were dropped before they reached the
  // publisher; the whole graph follows in the next cycle): one number is
  // skipped, so every follower sees a gap and heals from the next snapshot.
  void reset();

  [[nodiscard]] bool snapshot_due() const noexcept { return snapshot_due_; }
  // The snapshot of `graph` (the caller's copy, in its stable order) at the
  // last cycle; clears snapshot_due().
  GraphSnapshot snapshot(std::vector<io::NamedTriplet> graph);

  [[nodiscard]] std::uint64_t run_id() const noexcept { return run_id_; }
  [[nodiscard]] std::uint64_t event_number() const noexcept { return event_number_; }

 private:
  std::uint64_t run_id_;
  std::uint64_t event_number_ = 0;
  std::uint64_t cycle_ = 0;
  std::int64_t stamp_ns_ = 0;
  bool rebuilding_ = false;
  bool snapshot_due_ = true;  // the empty graph at event 0: followers see sgd is up
};

// A follower's side. Feed it what arrives (in any order, with losses); poll()
// says what to show: the whole graph (first, after a gap, for a new run) or
// one event's changes, in order. `writer` is whatever tells the writer of a
// sample apart (DDS: the sample's publication handle).
class GraphFollower {
 public:
  using Clock = std::chrono::steady_clock;
  using WriterId = std::uint64_t;

  struct Record {
    enum class Kind { kGraph, kChanges };
    enum class Why { kFirst, kGap, kNewRun, kNone };
    Kind kind = Kind::kGraph;
    Why why = Why::kNone;  // kGraph only
    std::uint64_t run_id = 0, cycle = 0, event_number = 0;
    std::int64_t stamp_ns = 0;
    std::vector<io::NamedTriplet> triplets;  // kGraph: the whole graph
    // kChanges: the event's changes; kGraph: what the whole graph changes
    // against the graph the records before it left (none for the first).
    std::vector<io::NamedTriplet> added, removed;
  };

  // How long a gap may wait for the events that fill it before the snapshot
  // that covers it is taken instead (events and snapshots travel on two
  // topics and may arrive in either order), and how long one is waited for
  // at all.
  static constexpr std::chrono::milliseconds kCoveredGapWait{200};
  static constexpr std::chrono::milliseconds kGapWait{1000};

  void take(GraphSnapshot s, WriterId writer, Clock::time_point now);
  void take(GraphEvent e, WriterId writer, Clock::time_point now);
  // What follows from all taken so far. `alive(writer)`: whether that
  // snapshot writer is still there (a run whose writer is gone is over).
  std::vector<Record> poll(Clock::time_point now, const std::function<bool(WriterId)>& alive);

  [[nodiscard]] bool started() const noexcept { return started_; }
  [[nodiscard]] std::uint64_t run_id() const noexcept { return following_; }
  // Runs seen that were not followed because the followed one was alive:
  // another sgd for the same cell.
  [[nodiscard]] const std::set<std::uint64_t>& other_runs() const noexcept { return other_runs_; }
  // The graph as the records so far leave it (sorted by name).
  [[nodiscard]] std::vector<io::NamedTriplet> graph() const { return {graph_.begin(), graph_.end()}; }

 private:
  struct Run {
    std::optional<GraphSnapshot> latest;  // its newest snapshot
    WriterId writer = 0;
    std::uint64_t arrival = 0;                    // order of first sight
    std::map<std::uint64_t, GraphEvent> pending;  // by number, not yet shown
  };
  // At most this many events wait per run (a gap heals from the snapshot).
  static constexpr std::size_t kMaxPending = 4096;
  Run& run_of(std::uint64_t run_id);
  void show_snapshot(Run& run, std::uint64_t run_id, Record::Why why, std::vector<Record>& out, Clock::time_point now);
  void show_events(Run& run, std::vector<Record>& out, Clock::time_point now);
  void heal_gap(Run& run, std::uint64_t run_id, std::vector<Record>& out, Clock::time_point now);

  std::map<std::uint64_t, Run> runs_;
  std::uint64_t following_ = 0;
  bool started_ = false;
  std::uint64_t shown_up_to_ = 0;  // the last event number the records reflect
  std::optional<Clock::time_point> gap_since_;
  std::set<io::NamedTriplet> graph_;
  std::set<std::uint64_t> other_runs_;
  std::uint64_t arrivals_ = 0;
  std::vector<std::uint64_t> finished_;  // the last runs left behind: their late events are ignored
};

}  // namespace sg::dds
