// demo::task_of, map_step and renamed (docs/DEMONSTRATION.md "Following a
// taught task"): the steps a demonstration becomes, and how its objects are
// mapped onto another execution's.

#include <gtest/gtest.h>

#include "sg/demonstration/task.hpp"

namespace sg::demo {
namespace {

NamedTriplet t(std::string s, std::string r, std::string o = "") {
  if (o.empty()) o = s;
  return {std::move(s), std::move(r), std::move(o)};
}

Action place(const std::string& x, const std::string& y) {
  Action a;
  a.gripper = "gripper_1";
  a.held = x;
  a.objects = x < y ? std::vector<std::string>{x, y} : std::vector<std::string>{y, x};
  a.before = {t("gripper_1", "open"), t(x, "upright"), t(y, "upright"), t("cube_9", "upright")};
  a.added = {t(x, "on_top_of", y)};
  return a;
}

TEST(TaskSteps, AreTheDemonstrationsActionsWithTheirObjectsFactsBeforeAndEffects) {
  Segmentation s;
  s.actions = {place("cube_1", "cube_2")};
  const Task task = task_of(s, {{"cube_1", "cube"}, {"cube_2", "cube"}, {"gripper_1", "gripper"}}, "demo.jsonl");
  ASSERT_EQ(task.steps.size(), 1u);
  // cube_9 is none of the step's objects: not in its precondition.
  EXPECT_EQ(task.steps[0].pre, "upright(cube_1), upright(cube_2), open(gripper_1), not on_top_of(cube_1, cube_2)");
  EXPECT_EQ(task.steps[0].post, "on_top_of(cube_1, cube_2)");
  EXPECT_NE(to_toml(task).find("types = { cube_1 = \"cube\", cube_2 = \"cube\", gripper_1 = \"gripper\" }"),
            std::string::npos);
}

TEST(TaskSteps, ObjectsMapByRoleAndByTypeWhenThatLeavesOneAndSayWhenNot) {
  Step step;
  step.gripper = "gripper_1";
  step.held = "cube_1";
  step.objects = {"cube_1", "cube_2"};
  const std::map<std::string, std::string> task_types = {{"cube_1", "cube"}, {"cube_2", "cube"}, {"gripper_1", "gripper"}};
  std::map<std::string, std::string> exec_types = {{"a", "cube"}, {"b", "cube"}, {"c", "cube"}, {"arm", "gripper"}};
  Action action = place("a", "b");
  action.gripper = "arm";
  std::map<std::string, std::string> mapping;
  std::vector<std::string> problems;
  map_step(step, action, task_types, exec_types, mapping, problems);
  EXPECT_TRUE(problems.empty());
  EXPECT_EQ(mapping, (std::map<std::string, std::string>{{"cube_1", "a"}, {"cube_2", "b"}, {"gripper_1", "arm"}}));
  // Two cubes besides the held one: which is cube_2 cannot be told.
  action.objects = {"a", "b", "c"};
  mapping.clear();
  map_step(step, action, task_types, exec_types, mapping, problems);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0], "cube_2 (a cube): 2 candidates (b, c); give it with --map cube_2=ID");
  // Given, it is not asked.
  problems.clear();
  mapping = {{"cube_2", "c"}};
  map_step(step, action, task_types, exec_types, mapping, problems);
  EXPECT_TRUE(problems.empty());
  EXPECT_EQ(mapping["cube_2"], "c");
  // A cone held where the step holds a cube: not this step.
  exec_types["a"] = "cone";
  mapping.clear();
  problems.clear();
  map_step(step, action, task_types, exec_types, mapping, problems);
  ASSERT_FALSE(problems.empty());
  EXPECT_EQ(problems[0], "cube_1 (a cube): the action moved a (a cone) instead");
}

TEST(TaskSteps, RenamingTouchesArgumentsOnly) {
  EXPECT_EQ(renamed("on_top_of(cube_1, cube_2), not held(cube_1), open(gripper_1)",
                    {{"cube_1", "part_7"}, {"cube_2", "part_8"}, {"held", "x"}}),
            "on_top_of(part_7, part_8), not held(part_7), open(gripper_1)");
}

}  // namespace
}  // namespace sg::demo
