// Operators learned from demonstrated actions (docs/DEMONSTRATION.md
// "Learning operators"): each action lifted to typed variables, actions
// whose lifted effects unify grouped, and as preconditions the literals that
// held before in every example of the group, with their support.
//
//   std::vector<demo::Example> examples = ...;  // actions of sg segment, with the objects' types
//   for (const demo::Operator& op : demo::learn(examples, {.min_examples = 1})) ...
//   std::cout << demo::to_actions_toml(ops);    // the [[action]] format of docs/CONDITIONS.md
#pragma once

#include <cstddef>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "sg/demonstration/segment.hpp"

namespace sg::demo {

// One demonstrated action and the types of the objects it names ("cube").
struct Example {
  Action action;
  std::map<std::string, std::string> types;  // id -> type name
  std::string source;                        // where it came from, for comments: "demo.jsonl, action 1"
};

// An atom over variables: relation(subject, object), variables without '?'.
struct LiftedAtom {
  std::string relation, subject, object;  // object == subject for an attribute
  auto operator<=>(const LiftedAtom&) const = default;
};

struct Operator {
  std::string name;  // from its effects ("pick", "place_on", "tilt", "take_off_and_tilt"), else "action_N"
  struct Param {
    std::string variable;  // "x"
    std::string type;      // "cube"; "" when the examples' types differ
  };
  // The held object ?x first, the other objects, the gripper ?g last (the
  // thesis actions' order: trailing arguments may be left free).
  std::vector<Param> params;
  struct Literal {
    LiftedAtom atom;
    bool positive = true;
    std::size_t support = 0;  // examples in which it held (positive) or did not (negative) before
  };
  // Held before in every example (positive), or was absent before in every
  // example and is an effect; and "the gripper held nothing" as
  // not holding(?g, _).
  std::vector<Literal> pre;
  bool gripper_free_before = false;
  std::vector<LiftedAtom> add, del;
  std::vector<std::string> sources;  // its examples
};

struct LearnOptions {
  std::size_t min_examples = 1;  // groups with fewer examples are dropped
  std::string holding = "holding";
};

// Actions whose effects name objects the action did not touch cannot be
// lifted and are skipped (none such come from segment()).
std::vector<Operator> learn(std::span<const Example> examples, const LearnOptions& options);

// "on_top_of(?x, ?y)", "upright(?x)".
std::string atom_text(const LiftedAtom& a);
// The operators as an actions file ([[action]] tables, docs/CONDITIONS.md
// "Actions"), each with its examples and its literals' support as comments.
std::string to_actions_toml(std::span<const Operator> operators);

// The operators as a PDDL domain: STRIPS with :typing and
// :negative-preconditions (its requirements stated), the cell's types used
// as PDDL types under `object`, one predicate per relation (arity from its
// atoms). `not holding(?g, _)` is not STRIPS (a wildcard): it is left out,
// in a comment (`open(?g)`, learned beside it, says the same of a gripper).
// The types are those of the operators' parameters and of `types` (every
// object of the problem's); the predicates those of the operators and of
// the facts of `states` (the problem's), so that the problem is of it.
std::string to_pddl_domain(std::span<const Operator> operators, const std::string& domain,
                           const std::map<std::string, std::string>& types, std::span<const Graph> states);
// A problem of that domain: the objects of `initial` with their types, the
// initial state, and every fact of `goal` as the goal.
std::string to_pddl_problem(const std::string& domain, const std::string& problem, const Graph& initial,
                            const Graph& goal, const std::map<std::string, std::string>& types);

}  // namespace sg::demo
