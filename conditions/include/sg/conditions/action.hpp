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

// Every [[action]] of `file`, checked against the cell: names unique and
// plain; params "?name" or "?name:type" of the cell's types, each once; pre
// and post conditions of the language whose free variables are all
// parameters (of the parameter's type). Every problem of the file is said.
Expected<std::vector<Action>> load_actions(const std::filesystem::path& file, const CellModel& model);

// The action's pre (or post) with its parameters bound to `args` (ids, in
// the order of the parameters), against `graph`.
Expected<Answer> check_action(const Action& action, bool post, std::span<const std::string> args, const Graph& graph);

}  // namespace sg::cond
