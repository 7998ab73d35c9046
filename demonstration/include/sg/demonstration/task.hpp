// A taught task (docs/DEMONSTRATION.md "Following a taught task"): a
// demonstration kept as its sequence of ground steps — what held before
// each among its objects (its precondition) and what it changed (its
// effects), in the condition language — and the mapping of the demonstrated
// objects onto those of a new execution.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "sg/demonstration/segment.hpp"

namespace sg::demo {

struct Step {
  std::string gripper, held;
  std::vector<std::string> objects;  // as Action::objects
  std::string pre;   // "graspable(cube_1), open(gripper_1), ..., not on_top_of(cube_1, cube_2)"
  std::string post;  // "on_top_of(cube_1, cube_2), ..., not graspable(cube_2)"
};

struct Task {
  std::string demonstration;                 // where it was taught from
  std::map<std::string, std::string> types;  // the demonstrated objects' types
  std::vector<Step> steps;
};

// The demonstration's actions as steps: pre, the facts among the step's
// objects and its gripper just before it, and not its added effects; post,
// its added effects and not its deleted ones.
Task task_of(const Segmentation& demonstration, const std::map<std::string, std::string>& types,
             std::string demonstration_name);
std::string to_toml(const Task& task);

// Maps step `step`'s objects onto `action`'s: `given` first, then the held
// object onto the held one and the gripper onto the gripper, then each other
// object onto the one object of its type the action touched and no other
// demonstrated object maps to. `mapping` grows; a demonstrated object left
// without its one candidate is said in `problems`.
void map_step(const Step& step, const Action& action, const std::map<std::string, std::string>& task_types,
              const std::map<std::string, std::string>& execution_types, std::map<std::string, std::string>& mapping,
              std::vector<std::string>& problems);

// `condition` with every argument of its atoms renamed by `mapping` (ids not
// in it stay).
std::string renamed(const std::string& condition, const std::map<std::string, std::string>& mapping);

}  // namespace sg::demo
