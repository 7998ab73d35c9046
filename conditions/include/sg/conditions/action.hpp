// Named actions of a cell (docs/CONDITIONS.md "Actions"): parameters, what
// must hold before (pre) and what the action makes hold (post), in TOML
// beside the cell —
//   [[action]]
//   name = "stack"
//   params = ["?g:gripper", "?x", "?y:cube"]
//   pre = "holding(?g, ?x), not exists ?z (on_top_of(?z, ?y))"
//   post = "open(?g), on_top_of(?x, ?y), not holding(?g, ?x)"
// read and checked as every other part of the config is: a problem names the
// file, line and column, with the condition and a caret under the fault.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sg/conditions/condition.hpp"
#include "sg/conditions/evaluate.hpp"

namespace sg::cond {

struct Action {
  std::string name;
  struct Param {
    std::string name;  // without '?'
    std::optional<TypeId> type;
    std::string type_name;
  };
  std::vector<Param> params;
  Condition pre, post;
  std::uint32_t line = 0;  // of its [[action]] in the file
};

// A condition the service keeps an eye on (docs/CONDITIONS.md "Watches"):
//   [[watch]]
//   name = "tower_built"
//   condition = "on_top_of(cube_1, cube_2), on_top_of(cone_1, cube_1)"
struct Watch {
  std::string name;
  Condition condition;
  std::uint32_t line = 0;  // of its [[watch]] in the file
};

// What a cell's actions file holds.
struct CellConditions {
  std::filesystem::path file;  // "" when the cell names none
  std::vector<Action> actions;
  std::vector<Watch> watches;
  [[nodiscard]] const Action* find_action(std::string_view name) const;
};

// Every [[action]] and [[watch]] of `file`, checked against the cell:
// names unique (actions among actions, watches among watches) and plain;
// params "?name" or "?name:type" of the cell's types, each once; pre and
// post conditions of the language whose free variables are all parameters
// (of the parameter's type); a watch's condition of the language. Every
// problem of the file is said, each with FILE:LINE[:COL].
Expected<CellConditions> load_conditions(const std::filesystem::path& file, const CellModel& model);
// The same from text; `source` names it in messages.
Expected<CellConditions> parse_conditions(std::string_view text, const std::filesystem::path& source,
                                          const CellModel& model);
// The cell's own: the file its config names ([cell] actions); none named,
// none (an empty CellConditions).
Expected<CellConditions> load_cell_conditions(const CellModel& model);
// The actions alone of load_conditions.
Expected<std::vector<Action>> load_actions(const std::filesystem::path& file, const CellModel& model);

// Whether `args` can be the action's arguments, whatever the graph: at most
// one per parameter, each an object id (not a variable, not a condition).
Expected<Ok> check_arguments(const Action& action, std::span<const std::string> args);

// The action's pre (or post) with its parameters bound to `args` (ids, in
// the order of the parameters), against `graph`. Fewer arguments than
// parameters leave the last ones free: the answer's variables, bound to
// whatever makes the condition hold (`stack cube_1 cube_2` of
// stack(?x, ?y, ?g): whether some gripper ?g is about to, and which).
Expected<Answer> check_action(const Action& action, bool post, std::span<const std::string> args, const Graph& graph,
                              std::size_t max_bindings = 16);
// "stack(?x, ?y:cube, ?g:gripper)"
std::string signature(const Action& action);

}  // namespace sg::cond
