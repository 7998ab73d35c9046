// A checked condition (condition.hpp) against one graph: holds or not, the
// bindings that satisfy it, and, when it does not hold, why — each literal of
// it with its truth, the atoms missing and the atoms present that must not be,
// and, where variables are free, the nearest binding (the one that meets most
// literals) with what it lacks. Closed world over the one graph: what is not
// in it does not hold.
//
// This first evaluator enumerates: free and quantified variables range over
// the graph's objects of their type. Its cost grows with objects^variables;
// the fast path (lookups, joins) comes with the service's checks.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "sg/conditions/condition.hpp"
#include "sg/scene_state.hpp"

namespace sg::cond {

// The graph a condition is checked against: its objects (with their types)
// and its triplets.
class Graph {
 public:
  explicit Graph(const CellModel& model) : model_(&model) {}
  // The graph of a scene as it stands (its live objects and triplets).
  static Graph of(const SceneState& state);

  void add_object(std::string_view id, TypeId type);
  // A triplet; its objects must have been added (else it is ignored: false).
  bool add(std::string_view subject, RelationId relation, std::string_view object);

  [[nodiscard]] const CellModel& model() const noexcept { return *model_; }
  [[nodiscard]] std::size_t object_count() const noexcept { return ids_.size(); }
  [[nodiscard]] const std::string& id(std::uint32_t object) const { return ids_[object]; }
  [[nodiscard]] TypeId type(std::uint32_t object) const { return types_[object]; }
  [[nodiscard]] std::optional<std::uint32_t> find(std::string_view id) const;
  [[nodiscard]] bool holds(RelationId r, std::uint32_t subject, std::uint32_t object) const;
  // Whether any triplet of `r` matches, an unset side matching any object.
  [[nodiscard]] bool any(RelationId r, std::optional<std::uint32_t> subject, std::optional<std::uint32_t> object) const;

 private:
  const CellModel* model_;
  std::vector<std::string> ids_;
  std::vector<TypeId> types_;
  std::map<std::string, std::uint32_t, std::less<>> index_;
  std::set<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>> facts_;  // relation, subject, object
};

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
};

Answer evaluate(const Condition& condition, const Graph& graph, std::size_t max_bindings = 16);
// The same with some free variables given (by name, without '?'): they are
// not enumerated, and an id the graph does not hold is warned of.
Answer evaluate(const Condition& condition, const Graph& graph, const std::map<std::string, std::string>& given,
                std::size_t max_bindings = 16);

// The answer in words: "holds" with the bindings, or "does not hold" with
// what is missing and present, one line each.
std::string explain(const Answer& answer);

}  // namespace sg::cond
