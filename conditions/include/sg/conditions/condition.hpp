// The condition language (docs/CONDITIONS.md): what a cobot program asks of
// the scene graph, in the cell's own words —
//   on_top_of(?x:cube, cube_2), not holding(gripper_1, _)
//   exists ?y:cube (on_top_of(?y, ?x))
// This file is the language: parsing a condition's text and checking it
// against a cell (its relations, their arity, its types, where variables are
// bound), with errors that point at the column. Evaluating one against a
// graph builds on it. An engine-side library: no DDS, no threads.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sg/cell_model.hpp"
#include "sg/expected.hpp"

namespace sg::cond {

// A place in a condition's text: 1-based column, and how many characters.
struct Span {
  std::uint32_t column = 1;
  std::uint32_t length = 1;
};

// An argument of an atom.
struct Term {
  enum class Kind { kObject, kVariable, kWildcard };
  Kind kind = Kind::kObject;
  std::string name;          // the object's id, or the variable's name without '?'
  std::uint32_t variable = 0;  // kVariable: index into Condition::variables
  Span span;
};

struct Node {
  enum class Kind { kAtom, kNot, kAnd, kOr, kExists, kForall };
  Kind kind = Kind::kAtom;
  // kAtom: the relation, as written and as the cell knows it.
  std::string relation;
  RelationId relation_id{};
  std::vector<Term> args;  // one for an attribute, two for a relation
  // kNot: one child; kAnd, kOr: two or more; kExists, kForall: the body.
  std::vector<std::uint32_t> children;  // indices into Condition::nodes
  std::vector<std::uint32_t> bound;     // kExists, kForall: the variables they bind
  Span span;
};

struct Variable {
  std::string name;              // without '?'
  std::optional<TypeId> type;    // ?x:cube; nullopt: any object
  std::string type_name;         // as written ("" if none)
  bool quantified = false;       // bound by exists/forall; else free: an answer of the query
  Span span;                     // where it is first declared
};

// A parsed, checked condition. nodes[root] is the whole.
struct Condition {
  std::string text;
  std::vector<Node> nodes;
  std::vector<Variable> variables;
  std::uint32_t root = 0;
  // The free variables, in order of first appearance: what a query's
  // bindings bind.
  [[nodiscard]] std::vector<std::uint32_t> free_variables() const;
  // The relations (and attributes) its atoms name, each once, in ascending
  // id: a graph change outside them cannot change its truth, unless objects
  // come or go (what its variables range over).
  [[nodiscard]] std::vector<RelationId> relations() const;
};

// A problem in a condition: where, and a sentence.
struct Problem {
  Span span;
  std::string message;
};

// "WHERE:COL: message" then the text and a caret line under the span, e.g.
//   stack.pre:1:1: unknown relation 'on_topof' (did you mean 'on_top_of'?)
//     on_topof(?x, ?y)
//     ^~~~~~~~
// `where` names the condition's place ("cell.toml:42: action.stack.pre",
// "the command line").
std::string describe(const Problem& p, std::string_view text, std::string_view where);

// Parses and checks `text` against the cell:
//   - syntax (names, parentheses, commas, `?x`, `?x:type`, `_`);
//   - every relation is the cell's, with its arity: one argument for an
//     attribute (graspable(cube_1)), two for a relation;
//   - every type is the cell's; a variable keeps one type (`?x:cube` in one
//     place and `?x:cone` in another is refused);
//   - negation only over bound variables: a variable under `not` must be
//     bound by exists/forall or appear in a positive atom of the same or an
//     enclosing conjunction (closed world: `not holding(?g, ?x)` alone
//     would ask for every pair of ids that is not in the graph);
//   - `_` only inside atoms, never bound.
// Object ids are not checked here (the cell learns them from its poses); an
// unknown id is the evaluation's to report.
// `given`: names of variables the caller binds (an action's parameters):
// bound for the negation rule.
Expected<Condition> parse_condition(std::string_view text, const CellModel& model, Problem* problem = nullptr,
                                    std::span<const std::string> given = {});

}  // namespace sg::cond
