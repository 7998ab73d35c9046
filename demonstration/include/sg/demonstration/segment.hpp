// A demonstration cut into actions (docs/DEMONSTRATION.md "Segmentation"):
// from the graph's events, what a person did, one action at a time, with the
// graph before and after it and its effects.
//
//   std::vector<demo::GraphEvent> events = ...;  // sg eval's changes, or sgd's events
//   const demo::Segmentation s = demo::segment(events, {.settle_ns = 500'000'000, .flicker_ns = 100'000'000});
//   for (const demo::Action& a : s.actions) ...   // a.start_ns, a.gripper, a.held, a.added ...
//
// Live (sg segment --cell), the same cut as the events come:
//   demo::Segmenter cut(options);
//   cut.start_from(current_graph);               // or let the first burst be the initial state
//   cut.add(event);                              // each event, in time order
//   for (demo::Action& a : cut.advance(now_ns)) publish(a);  // the actions over by now
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "sg/io/graph_format.hpp"

namespace sg::demo {

using io::NamedTriplet;
using Graph = std::set<NamedTriplet>;

// The graph's changes at one time (a cycle's, or one event of sgd's).
struct GraphEvent {
  std::int64_t t_ns = 0;
  std::vector<NamedTriplet> added, removed;
};

struct SegmentOptions {
  std::int64_t settle_ns = 500'000'000;  // an action ends once nothing changed this long
  std::int64_t flicker_ns = 100'000'000; // a change undone within this is flicker
  std::string holding = "holding";       // the relation a gripper holds an object by: holding(gripper, object)
  // The grippers known beforehand (the objects of a gripper type) besides
  // those seen holding: with one, the cut is by grasps from the start.
  std::set<std::string> grippers;
};

struct Action {
  std::int64_t start_ns = 0;  // its first change
  std::int64_t end_ns = 0;    // its last change
  // With a gripper: the one holding, and what it held (the first object
  // when it held several in turn); empty when the action is a burst of
  // changes without one.
  std::string gripper, held;
  // The objects it touched: the held one and those whose relations changed
  // (not the gripper), sorted.
  std::vector<std::string> objects;
  // The graph just before its first change and just after its last (both
  // settled: nothing changed for the settle time on either side, or the
  // demonstration began or ended there).
  Graph before, after;
  // Its effects: the triplets of `objects` in `after` and not in `before`,
  // and the other way round.
  std::vector<NamedTriplet> added, deleted;
};

struct Segmentation {
  Graph initial;                // the graph once the demonstration's first burst settled
  std::vector<Action> actions;  // in time order
  std::size_t flicker_dropped = 0;  // changes dropped as flicker (each add or remove counts)
};

// "on_top_of(cube_1, cube_2)", "upright(cube_1)": a triplet as an atom of
// the condition language.
std::string atom_text(const NamedTriplet& t);

// Events must be in time order. A gripper is an object of options.grippers
// or the subject of an `options.holding` triplet somewhere in the events:
// with one, an
// action begins when it starts holding an object and ends when the holding
// ended and the graph has settled; without one, each burst of changes
// between settled graphs is an action. The first burst (the graph coming
// up from nothing) is the initial state, not an action.
Segmentation segment(std::span<const GraphEvent> events, const SegmentOptions& options);

namespace detail {
// A Segmenter's event waiting for the flicker time to pass.
struct PendingEvent {
  GraphEvent event;
  std::set<std::pair<bool, NamedTriplet>> dropped;  // (added?, triplet) undone within the flicker time
};
// What an open action has gathered so far.
struct OpenAction {
  Action action;
  std::set<std::string> objects;
  std::int64_t last_change_ns = 0;
};
}  // namespace detail

// The same cut as segment(), one event at a time: what a live cell's
// follower uses. An action is over for certain once the graph has been
// settled (no change) for the settle time after its release, and the
// flicker time has passed too (a change may yet be undone within it);
// advance() hands out the actions that are. The grippers are those of the
// options, those added, and those seen holding so far (segment() knows
// them from the whole stream).
class Segmenter {
 public:
  explicit Segmenter(SegmentOptions options);

  // The graph the stream starts from (a live cell's graph when following
  // began): the initial state, at once. Without it, the stream's first
  // burst is.
  void start_from(Graph graph);
  // The next event, in time order (of its t_ns).
  void add(GraphEvent event);
  // An object known to be a gripper from now on (its type is).
  void add_gripper(const std::string& id) { options_.grippers.insert(id); }
  // The actions over by `now_ns` (the events' clock), in order. Each is
  // handed out once.
  std::vector<Action> advance(std::int64_t now_ns);
  // The stream has ended: every event counts, and an open action ends with
  // it (as the demonstration's last).
  std::vector<Action> finish();

  // The initial state (the graph as it stands while the first burst lasts).
  [[nodiscard]] const Graph& initial() const noexcept { return initial_done_ ? initial_ : graph_; }
  // The graph after the events taken so far (those within the flicker time
  // of the newest wait).
  [[nodiscard]] const Graph& graph() const noexcept { return graph_; }
  [[nodiscard]] std::size_t flicker_dropped() const noexcept { return flicker_dropped_; }
  // Whether an action is under way.
  [[nodiscard]] bool in_action() const noexcept { return open_.has_value(); }
  // The events taken into graph() so far (each a change of it).
  [[nodiscard]] std::size_t events_taken() const noexcept { return taken_; }

 private:
  using Pending = detail::PendingEvent;
  using Open = detail::OpenAction;
  void take_oldest();
  void take(const GraphEvent& e, std::vector<Action>& out);
  Action close();

  SegmentOptions options_;
  std::deque<Pending> pending_;
  Graph graph_, initial_;
  bool initial_done_ = false;
  std::size_t initial_events_ = 0;
  std::int64_t last_event_ns_ = 0;
  std::optional<Open> open_;
  bool holding_now_ = false;
  std::size_t flicker_dropped_ = 0;
  std::size_t taken_ = 0;
  std::vector<Action> ready_;
};

// Drops the changes undone within `flicker_ns` (a triplet added and removed,
// or removed and added again, that quickly), and the events left empty.
// `dropped` counts the changes dropped.
std::vector<GraphEvent> drop_flicker(std::span<const GraphEvent> events, std::int64_t flicker_ns, std::size_t& dropped);

}  // namespace sg::demo
