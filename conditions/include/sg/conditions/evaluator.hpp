// The fast path (docs/CONDITIONS.md "The fast path"): a condition compiled
// once, then asked against a graph as often as the service likes, without
// allocating. It answers whether the condition holds and how many bindings
// of its free variables satisfy it (counted up to a bound); what is missing,
// the nearest binding and the bindings' ids are evaluate()'s (evaluate.hpp),
// which agrees with it.
//
// How it evaluates: `forall V (B)` is compiled as `not exists V (not B)`
// with the negation pushed down to the atoms, so that every scope (the free
// variables, each exists) is a conjunction of literals over variables to
// bind. A scope binds its variables by joins: at each step it takes the
// positive atom of the conjunction with an unbound variable that has the
// fewest candidates in the graph as it stands (a relation's triplets from a
// bound subject, to a bound object, or all of them), walks that adjacency
// list, and checks every other literal as soon as its variables are bound.
// A variable no positive atom constrains ranges over the live objects of its
// type. Ids in the condition are resolved to object numbers when the graph's
// objects change (Graph::objects_version), never in the inner loop.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sg/conditions/condition.hpp"
#include "sg/conditions/graph.hpp"
#include "sg/expected.hpp"

namespace sg::cond {

class Evaluator {
 public:
  static constexpr std::uint32_t kMaxVariables = 64;
  // An object a given variable names that the graph does not hold: atoms
  // about it do not hold.
  static constexpr std::uint32_t kMissing = Graph::kNone - 1;

  // Compiles `condition` and sizes the scratch. Not real-time. An error: the
  // condition has more than kMaxVariables variables.
  static Expected<Evaluator> compile(const Condition& condition);

  // REAL-TIME: no allocation, no lock, no system call. Whether the
  // condition holds in `graph` (some binding of its free variables, those
  // given aside, satisfies it).
  [[nodiscard]] bool holds(const Graph& graph) noexcept { return count(graph, 1) != 0; }
  // REAL-TIME: the bindings of the free variables (given ones aside) that
  // satisfy it, counted up to `limit` (it stops there).
  [[nodiscard]] std::uint64_t count(const Graph& graph, std::uint64_t limit = UINT64_MAX) noexcept;

  // Binds a free variable (an index into Condition::variables) to an
  // object of the graph, or kMissing; it is then not enumerated. An action's
  // parameters are given so. forget() unbinds them all.
  void give(std::uint32_t variable, std::uint32_t object) noexcept;
  void forget() noexcept;

 private:
  enum class Kind : std::uint8_t { kAtom, kNot, kAnd, kOr, kExists };
  struct Arg {
    enum class Kind : std::uint8_t { kObject, kVariable, kAny };
    Kind kind = Kind::kAny;
    std::uint32_t index = 0;  // kObject: into constants_; kVariable: the variable
  };
  struct CNode {
    Kind kind = Kind::kAtom;
    RelationId relation;
    std::uint8_t arity = 0;
    Arg arg[2];
    std::uint32_t first = 0, count = 0;  // kNot, kAnd, kOr: children in kids_; kExists: its scope
    std::uint64_t mask = 0;              // the variables anywhere in it
  };
  struct Scope {
    std::uint64_t vars = 0;              // what it binds
    std::uint32_t first = 0, count = 0;  // its conjuncts in conj_
  };

  Evaluator() = default;
  std::uint32_t build(const Condition& c, std::uint32_t node, bool negated);
  std::uint32_t add_scope(std::uint64_t vars, std::uint32_t body);
  void flatten(std::uint32_t node, std::vector<std::uint32_t>& out) const;
  void resolve(const Graph& g) noexcept;
  bool eval(std::uint32_t node) noexcept;
  std::uint64_t solve_scope(const Scope& s, std::uint64_t vars, std::uint64_t limit) noexcept;
  std::uint64_t solve(const Scope& s, std::uint64_t vars, std::uint64_t todo, std::uint64_t limit) noexcept;
  bool check(const Scope& s, std::uint64_t vars, std::uint64_t before, std::uint64_t after, std::uint32_t skip) noexcept;
  // The object an argument names now (kNone: unbound, kMissing: not in the graph; kAny: the wildcard).
  [[nodiscard]] std::uint32_t value(const Arg& a) const noexcept;
  bool type_ok(std::uint32_t variable, std::uint32_t object) const noexcept;

  std::vector<CNode> nodes_;
  std::vector<std::uint32_t> kids_, conj_;
  std::vector<Scope> scopes_;  // scopes_[0]: the free variables
  std::vector<std::string> constants_;
  std::vector<std::uint32_t> resolved_;
  std::uint64_t resolved_version_ = 0;
  std::vector<std::uint32_t> value_;
  std::vector<std::optional<TypeId>> type_;
  std::uint64_t free_ = 0, given_ = 0;
  const Graph* g_ = nullptr;
};

}  // namespace sg::cond
