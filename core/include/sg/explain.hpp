// Why a relation holds or not, in the deciding plugin's own numbers: the
// host side of sg_plugin.explain (docs/PLUGINS.md "Explain"). For tools and
// answers to people (condition checks, sg eval, a UI), NOT real-time: the
// call to the plugin is (it is evaluate's twin), the words are not.
//
//   const auto e = sg::explain(state, *model.find_relation("on_top_of"), cube_1, cube_2);
//   if (e) std::cout << sg::to_sentence(state, *e) << "\n";
//   // on_top_of(cube_1, cube_2) does not hold: gap 12.4 mm > 5 mm (create); overlap 100 % ≥ 20 % (create); ...
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "sg/ids.hpp"
#include "sg/plugin.h"
#include "sg/scene_state.hpp"

namespace sg {

// What the plugin measured, without the words: REAL-TIME (measure() fills
// it without allocating), so a cycle thread can take it and another thread
// put it into words (sgd does, for its check replies).
struct Measured {
  RelationId relation;
  ObjectIndex subject;
  ObjectIndex object;  // == subject for attributes and derived attributes
  // The threshold explained: the one that decides the triplet's next change.
  // SG_MODE_DESTROY when the triplet is in the graph now, SG_MODE_CREATE when
  // it is not; derived attributes always SG_MODE_CREATE (the engine decides
  // them in that mode, without hysteresis).
  sg_mode mode = SG_MODE_CREATE;
  bool present = false;  // the triplet is in the graph now
  // The plugin's answer in `mode`, the same as evaluate's for this state.
  // It may differ from `present` while a dwell runs (docs/SEMANTICS.md
  // "Dwell"), or for a pair the broadphase does not put together.
  bool holds = false;
  // As the plugin filled it, checked: measure_count <= SG_EXPLAIN_MAX_MEASURES,
  // every name non-NULL, text NUL-terminated. Measure names point into the
  // plugin's library: valid while the CellModel lives.
  sg_explanation raw{};
};

struct Explanation : Measured {
  // to_text(raw, mode): "gap 12.4 mm > 5 mm (create); ...".
  std::string text;
};

// REAL-TIME: the plugin's explain of (subject, relation, object) in `state`
// into `out`, with the views and host services step() hands evaluate; no
// allocation, no lock. False (and `out` unspecified) in the cases explain()
// answers nullopt, below.
[[nodiscard]] bool measure(const SceneState& state, RelationId relation, ObjectIndex subject,
                           std::optional<ObjectIndex> object, Measured& out) noexcept;

// The explanation of (subject, relation, object) in `state` as it stands:
// the plugin's explain with the views and host services step() hands
// evaluate. `object` is a predicate's (required for one; for an attribute or
// derived attribute nullopt or == subject). The cell's tables are not
// consulted: a triplet no table admits is explained all the same.
// nullopt when the relation's plugin has no explain, an index is out of
// range or not a live object, the arity does not fit the relation, or the
// plugin answers a negative status or breaks the explanation's rules (a
// count past the bound, a NULL name, text without its NUL).
[[nodiscard]] std::optional<Explanation> explain(const SceneState& state, RelationId relation, ObjectIndex subject,
                                                 std::optional<ObjectIndex> object = std::nullopt);

// The same by names: the relation's and the objects' ids (nullopt also for a
// name the cell or the state does not know).
[[nodiscard]] std::optional<Explanation> explain(const SceneState& state, std::string_view relation,
                                                 std::string_view subject,
                                                 std::optional<std::string_view> object = std::nullopt);

// Whether the plugin deciding `relation` has an explain.
[[nodiscard]] bool explains(const CellModel& model, RelationId relation) noexcept;

// One measure in words, with the threshold of `mode`: "gap 12.4 mm > 5 mm
// (create)". Metres as mm, radians as degrees, fractions as percent, with
// one decimal (dropped when it is 0; more when one is not enough to tell the
// value from the threshold), counts whole; "≤"/">" for an upper threshold,
// "≥"/"<" for a lower one, "="/"≠" for a number, by `met`. The mode is named
// for every unit but counts (derived attributes have no hysteresis).
[[nodiscard]] std::string to_text(const sg_measure& measure, sg_mode mode);

// Every measure, "; " between them, then the plugin's text: "gap 12.4 mm >
// 5 mm (create); overlap 64 % ≥ 20 % (create)". "" for an explanation with
// neither. Always UTF-8: a name or text is cut where it stops being so.
[[nodiscard]] std::string to_text(const sg_explanation& explanation, sg_mode mode);

// The whole sentence: "on_top_of(cube_1, cube_2) does not hold: <text>" (an
// attribute: "upright(cube_1) holds: ...").
[[nodiscard]] std::string to_sentence(const SceneState& state, const Explanation& explanation);

}  // namespace sg
