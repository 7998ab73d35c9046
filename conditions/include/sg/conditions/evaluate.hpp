// A checked condition (condition.hpp) against one graph: holds or not, the
// bindings that satisfy it, and, when it does not hold, why — each literal of
// it with its truth, the atoms missing and the atoms present that must not be,
// and, where variables are free, the nearest binding (the one that meets most
// literals) with what it lacks. Closed world over the one graph: what is not
// in it does not hold.
//
// evaluate() is the explaining path, for when a user asks: it enumerates
// (free and quantified variables range over the graph's objects of their
// type, its cost grows with objects^variables) and allocates. The fast path,
// which only answers whether a condition holds and how many bindings it has,
// is the compiled Evaluator (evaluator.hpp); the two agree (a property test
// checks it).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sg/conditions/condition.hpp"
#include "sg/conditions/graph.hpp"

namespace sg {
struct Measured;  // sg/explain.hpp
}

namespace sg::cond {

struct Answer {
  bool holds = false;
  // The free variables' names, and up to max_bindings assignments that
  // satisfy the condition (ids, in that order); binding_count counts all.
  std::vector<std::string> variables;
  std::vector<std::vector<std::string>> bindings;
  std::uint64_t binding_count = 0;
  // When it does not hold: the nearest binding (empty without free
  // variables), and the literals of the condition under it.
  std::vector<std::string> nearest;
  struct Literal {
    std::string text;   // "on_top_of(cube_1, cube_2)", "not holding(gripper_1, cube_1)"
    bool holds = false;
  };
  std::vector<Literal> literals;
  std::vector<std::string> missing;  // atoms that must hold and do not
  std::vector<std::string> present;  // atoms that hold and must not
  // Ids the condition names that the graph does not hold ("cube_9 is not
  // in the cell (did you mean 'cube_1'?)"): atoms about them do not hold.
  std::vector<std::string> warnings;
  // The ground atoms among `missing` (must_hold) and `present` (every
  // argument an object of the graph: no `_`, no unbound variable), and why
  // each is as it is, in the numbers of the plugin that decides it:
  // "gap 12.4 mm > 5 mm (create); overlap 64 % ≥ 20 % (create)". `why` is
  // filled by add_reasons(), from the scene the graph was taken from; it
  // stays empty when the plugin has no explain.
  struct Reason {
    std::string atom;  // as in missing / present
    bool must_hold = true;
    RelationId relation{};
    std::string subject, object;  // object == subject for an attribute
    std::string why;
  };
  std::vector<Reason> reasons;
};

Answer evaluate(const Condition& condition, const Graph& graph, std::size_t max_bindings = 16);
// The same with some free variables given (by name, without '?'): they are
// not enumerated, and an id the graph does not hold is warned of.
Answer evaluate(const Condition& condition, const Graph& graph, const std::map<std::string, std::string>& given,
                std::size_t max_bindings = 16);

// Fills each reason's `why` from `state`, the scene the answer's graph was
// taken from (Graph::of(state)), with the plugins' explain (sg/explain.hpp).
// Not real-time: words.
void add_reasons(Answer& answer, const SceneState& state);

// add_reasons() in its two parts, for a caller whose measures come from
// elsewhere (sgd measures on its cycle thread and words on its I/O thread).
// Why `reason` cannot hold whatever the geometry, when the cell's tables do
// not admit its relation for objects of these types; nullopt when they do.
std::optional<std::string> unadmitted(const CellModel& model, const Answer::Reason& reason, TypeId subject,
                                      TypeId object);
// The reason's `why` from the plugin's measurement of its atom.
std::string reason_text(const Answer::Reason& reason, const Measured& measured);

// The answer in words: "holds" with the bindings, or "does not hold" with
// what is missing and present, one line each, with its reason when there is
// one ("missing: on_top_of(cube_1, cube_2) — gap 12.4 mm > 5 mm (create)").
std::string explain(const Answer& answer);

}  // namespace sg::cond
