// demo::learn() on actions written by hand (docs/DEMONSTRATION.md "Learning
// operators"): lifting, grouping whatever the objects' names, the
// intersection of preconditions with its support, types, names.

#include <gtest/gtest.h>

#include "sg/demonstration/learn.hpp"

namespace sg::demo {
namespace {

NamedTriplet t(std::string s, std::string r, std::string o = "") {
  if (o.empty()) o = s;
  return {std::move(s), std::move(r), std::move(o)};
}

// gripper_1 puts `x` onto `y`; `extra` held before as well.
Example place(const std::string& x, const std::string& y, const std::string& x_type, std::vector<NamedTriplet> extra = {}) {
  Example e;
  e.action.gripper = "gripper_1";
  e.action.held = x;
  e.action.objects = x < y ? std::vector<std::string>{x, y} : std::vector<std::string>{y, x};
  e.action.before = {t("gripper_1", "open"), t(x, "upright"), t(y, "upright"), t(y, "graspable")};
  for (const NamedTriplet& f : extra) e.action.before.insert(f);
  e.action.added = {t(x, "on_top_of", y)};
  e.action.deleted = {t(y, "graspable")};
  e.types = {{x, x_type}, {y, "cube"}, {"gripper_1", "gripper"}};
  e.source = x + " onto " + y;
  return e;
}

TEST(LearnOperators, ActionsWhoseLiftedEffectsUnifyAreOneOperatorWhateverTheNames) {
  // The same act on other objects, one whose name sorts the other way.
  const Example examples[] = {place("cube_1", "cube_2", "cube", {t("cube_1", "graspable")}),
                              place("b_top", "a_bottom", "cube")};
  const std::vector<Operator> ops = learn(examples, {});
  ASSERT_EQ(ops.size(), 1u);
  const Operator& op = ops[0];
  EXPECT_EQ(op.name, "place_on");
  EXPECT_EQ(op.sources.size(), 2u);
  ASSERT_EQ(op.params.size(), 3u);
  EXPECT_EQ(op.params[0].variable, "x");
  EXPECT_EQ(op.params[1].variable, "y");
  EXPECT_EQ(op.params[2].variable, "g");
  EXPECT_EQ(op.params[0].type, "cube");
  EXPECT_EQ(op.add, (std::vector<LiftedAtom>{{"on_top_of", "x", "y"}}));
  EXPECT_EQ(op.del, (std::vector<LiftedAtom>{{"graspable", "y", "y"}}));
  // graspable(?x) held before in one example only: not a precondition.
  std::vector<std::string> pre;
  for (const Operator::Literal& l : op.pre) pre.push_back((l.positive ? "" : "not ") + atom_text(l.atom));
  EXPECT_EQ(pre, (std::vector<std::string>{"graspable(?y)", "open(?g)", "upright(?x)", "upright(?y)",
                                          "not on_top_of(?x, ?y)"}));
  EXPECT_TRUE(op.gripper_free_before);
}

TEST(LearnOperators, TypesThatDifferLeaveTheParameterUntypedAndFewExamplesAreDropped) {
  const Example examples[] = {place("cube_1", "cube_2", "cube"), place("cone_1", "cube_2", "cone")};
  std::vector<Operator> ops = learn(examples, {});
  ASSERT_EQ(ops.size(), 1u);
  EXPECT_EQ(ops[0].params[0].type, "");  // a cube once, a cone once
  EXPECT_EQ(ops[0].params[1].type, "cube");
  EXPECT_TRUE(learn(examples, {3, "holding"}).empty());
}

TEST(LearnOperators, DifferentEffectsAreDifferentOperatorsNamedApart) {
  Example tilt;
  tilt.action.gripper = "gripper_1";
  tilt.action.held = "cube_1";
  tilt.action.objects = {"cube_1"};
  tilt.action.before = {t("gripper_1", "open"), t("cube_1", "upright")};
  tilt.action.added = {t("cube_1", "on_a_side")};
  tilt.action.deleted = {t("cube_1", "upright")};
  tilt.types = {{"cube_1", "cube"}, {"gripper_1", "gripper"}};
  Example odd = tilt;
  odd.action.added = {t("cube_1", "shiny")};
  odd.action.deleted = {};
  const Example examples[] = {place("cube_1", "cube_2", "cube"), tilt, odd,
                              place("cube_1", "cube_2", "cube", {t("cube_9", "upright")})};
  const std::vector<Operator> ops = learn(examples, {});
  ASSERT_EQ(ops.size(), 3u);
  EXPECT_EQ(ops[0].name, "place_on");
  EXPECT_EQ(ops[0].sources.size(), 2u);  // cube_9 is no object of the action: not lifted
  EXPECT_EQ(ops[1].name, "tilt");
  EXPECT_EQ(ops[2].name, "action_3");
  const std::string toml = to_actions_toml(ops);
  EXPECT_NE(toml.find("name = \"tilt\"\nparams = [\"?x:cube\", \"?g:gripper\"]"), std::string::npos) << toml;
  EXPECT_NE(toml.find("post = \"on_a_side(?x), not upright(?x)\""), std::string::npos) << toml;
}

}  // namespace
}  // namespace sg::demo
