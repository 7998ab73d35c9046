// docs/SEMANTICS.md "Acceptance": the states the thesis's two tests pass through, as sets of
// "x attr" / "x pred y" facts.
#pragma once

#include "scenario_run.hpp"

namespace sg::test {

inline const std::vector<Graph> kTest1 = {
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

inline const Graph kTest2State3 = state({"gripper_1 closed", "gripper_1 holding cube_3", "cube_3 upright", "cube_3 held",
                                  "cube_2 upright", "cube_2 graspable", "cube_2 stacked", "cube_2 on_top_of cube_1",
                                  "cube_1 upright", "cube_1 blocked"});

inline Graph test2_state(std::initializer_list<const char*> cube_3) {
  Graph g = kTest2State3;
  g.erase("cube_3 upright");
  g.erase("cube_3 held");
  for (const char* f : cube_3) g.insert(f);
  return g;
}

inline const std::vector<Graph> kTest2 = {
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

}  // namespace sg::test
