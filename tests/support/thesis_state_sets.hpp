// docs/SEMANTICS.md "Acceptance": the states the thesis's two tests pass
// through, as sets of "x attr" / "x pred y" facts. Plain data, no test
// machinery: the unit tests check conditions against them as written, the
// acceptance tests check that the played scenes pass through them.
#pragma once

#include <initializer_list>
#include <set>
#include <string>
#include <vector>

namespace sg::test {

using Graph = std::set<std::string>;

// "x attr" and "x pred y" shorthand, as docs/SEMANTICS.md "Acceptance" writes the states.
inline Graph state(std::initializer_list<const char*> facts) {
  Graph g;
  for (const char* f : facts) g.insert(f);
  return g;
}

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

// The operations of the two tests as the thesis cell's actions
// (config/thesis_actions.toml) name them: an action, its arguments, and the
// states (0-based, of kTest1 / kTest2) it goes from and to; the states
// between are the operation under way.
struct Operation {
  std::string action;
  std::vector<std::string> args;
  std::size_t before, after;
};

// Test 1: pick cube_1, stack it on cube_2, pick the cone, stack it on
// cube_1 (a stack lets go: its effects include the open gripper).
inline const std::vector<Operation> kTest1Operations = {
    {"pick", {"cube_1", "gripper_1"}, 0, 1},
    {"stack", {"cube_1", "cube_2", "gripper_1"}, 1, 3},
    {"pick", {"cone_1", "gripper_1"}, 3, 4},
    {"stack", {"cone_1", "cube_1", "gripper_1"}, 4, 6},
};

// Test 2: take cube_3 off the tower, tilt it onto a side, put it down.
inline const std::vector<Operation> kTest2Operations = {
    {"unstack", {"cube_3", "cube_2", "gripper_1"}, 0, 2},
    {"tilt", {"cube_3", "gripper_1"}, 2, 4},
    {"place", {"cube_3", "gripper_1"}, 4, 5},
};

}  // namespace sg::test
