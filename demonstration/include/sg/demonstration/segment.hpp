// A demonstration cut into actions (docs/DEMONSTRATION.md "Segmentation"):
// from the graph's events, what a person did, one action at a time, with the
// graph before and after it and its effects.
//
//   std::vector<demo::GraphEvent> events = ...;  // sg eval's changes, or sgd's events
//   const demo::Segmentation s = demo::segment(events, {.settle_ns = 500'000'000, .flicker_ns = 100'000'000});
//   for (const demo::Action& a : s.actions) ...   // a.start_ns, a.gripper, a.held, a.added ...
#pragma once

#include <cstdint>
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

// Events must be in time order. A gripper is an object that is the subject
// of an `options.holding` triplet somewhere in the events: with one, an
// action begins when it starts holding an object and ends when the holding
// ended and the graph has settled; without one, each burst of changes
// between settled graphs is an action. The first burst (the graph coming
// up from nothing) is the initial state, not an action.
Segmentation segment(std::span<const GraphEvent> events, const SegmentOptions& options);

// Drops the changes undone within `flicker_ns` (a triplet added and removed,
// or removed and added again, that quickly), and the events left empty.
// `dropped` counts the changes dropped.
std::vector<GraphEvent> drop_flicker(std::span<const GraphEvent> events, std::int64_t flicker_ns, std::size_t& dropped);

}  // namespace sg::demo
