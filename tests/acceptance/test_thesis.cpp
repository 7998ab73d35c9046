// Acceptance (SPEC §7): the thesis's two tests, end to end as a user runs
// them — sg-sim plays the scenario into a pose log, sg eval evaluates it, and
// the graph passes, in order, through each operation's state exactly.

#include "scenario_run.hpp"

namespace sg::test {
namespace {

const std::vector<Graph> kTest1 = {
    state({"gripper_1 open", "cube_1 upright", "cube_1 graspable", "cube_2 upright", "cube_2 graspable",
           "cone_1 upright", "cone_1 graspable"}),
    state({"gripper_1 closed", "gripper_1 holding cube_1", "cube_1 upright", "cube_1 held", "cube_2 upright",
           "cube_2 graspable", "cone_1 upright", "cone_1 graspable"}),
    state({"gripper_1 closed", "gripper_1 holding cube_1", "cube_1 upright", "cube_1 held", "cube_1 stacked",
           "cube_1 on_top_of cube_2", "cube_2 upright", "cube_2 blocked", "cone_1 upright", "cone_1 graspable"}),
    state({"gripper_1 open", "cube_1 upright", "cube_1 graspable", "cube_1 stacked", "cube_1 on_top_of cube_2",
           "cube_2 upright", "cube_2 blocked", "cone_1 upright", "cone_1 graspable"}),
    state({"gripper_1 closed", "gripper_1 holding cone_1", "cube_1 upright", "cube_1 graspable", "cube_1 stacked",
           "cube_1 on_top_of cube_2", "cube_2 upright", "cube_2 blocked", "cone_1 upright", "cone_1 held"}),
    state({"gripper_1 closed", "gripper_1 holding cone_1", "cone_1 upright", "cone_1 held", "cone_1 stacked",
           "cone_1 on_top_of cube_1", "cube_1 upright", "cube_1 blocked", "cube_1 on_top_of cube_2",
           "cube_2 upright", "cube_2 blocked"}),
    state({"gripper_1 open", "cone_1 upright", "cone_1 graspable", "cone_1 stacked", "cone_1 on_top_of cube_1",
           "cube_1 upright", "cube_1 blocked", "cube_1 on_top_of cube_2", "cube_2 upright", "cube_2 blocked"}),
};

const Graph kTest2State3 = state({"gripper_1 closed", "gripper_1 holding cube_3", "cube_3 upright", "cube_3 held",
                                  "cube_2 upright", "cube_2 graspable", "cube_2 stacked", "cube_2 on_top_of cube_1",
                                  "cube_1 upright", "cube_1 blocked"});

Graph test2_state(std::initializer_list<const char*> cube_3) {
  Graph g = kTest2State3;
  g.erase("cube_3 upright");
  g.erase("cube_3 held");
  for (const char* f : cube_3) g.insert(f);
  return g;
}

const std::vector<Graph> kTest2 = {
    state({"gripper_1 open", "cube_3 upright", "cube_3 graspable", "cube_3 stacked", "cube_3 on_top_of cube_2",
           "cube_2 upright", "cube_2 blocked", "cube_2 on_top_of cube_1", "cube_1 upright", "cube_1 blocked"}),
    state({"gripper_1 closed", "gripper_1 holding cube_3", "cube_3 upright", "cube_3 held", "cube_3 stacked",
           "cube_3 on_top_of cube_2", "cube_2 upright", "cube_2 blocked", "cube_2 on_top_of cube_1",
           "cube_1 upright", "cube_1 blocked"}),
    kTest2State3,
    test2_state({"cube_3 held"}),
    test2_state({"cube_3 held", "cube_3 on_a_side"}),
    state({"gripper_1 open", "cube_3 graspable", "cube_3 on_a_side", "cube_2 upright", "cube_2 graspable",
           "cube_2 stacked", "cube_2 on_top_of cube_1", "cube_1 upright", "cube_1 blocked"}),
};

TEST(Thesis, Test1Stacking) { expect_passes_through(play("thesis_test1_stacking.toml"), kTest1); }

TEST(Thesis, Test2UnstackAndTilt) { expect_passes_through(play("thesis_test2_unstack_tilt.toml"), kTest2); }

// The same scenes under pose noise (σ 1 mm, 0.5°): the states still come, in
// order, and no state flickers back.
TEST(Thesis, Test1StackingUnderNoise) {
  expect_passes_through(play("thesis_test1_stacking.toml", "--noise-pos 0.001 --noise-rot 0.0087 --seed 11"), kTest1);
}

TEST(Thesis, Test2UnstackAndTiltUnderNoise) {
  expect_passes_through(play("thesis_test2_unstack_tilt.toml", "--noise-pos 0.001 --noise-rot 0.0087 --seed 12"),
                        kTest2);
}

}  // namespace
}  // namespace sg::test
