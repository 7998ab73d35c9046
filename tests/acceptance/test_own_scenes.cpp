// Acceptance on scenes of our own, beyond the thesis: a static tower under
// pose noise for 10,000 cycles, a tower of four unstacked, two grippers at
// once, an object that appears mid-stream. End to end: sg-sim, sg eval.

#include "scenario_run.hpp"

namespace sg::test {
namespace {

Graph with(Graph g, std::initializer_list<const char*> add, std::initializer_list<const char*> remove = {}) {
  for (const char* f : remove) EXPECT_EQ(g.erase(f), 1u) << f;
  for (const char* f : add) g.insert(f);
  return g;
}

TEST(OwnScenes, StaticTowerUnderNoiseChangesNothingAfterTheFirstRecord) {
  // σ 3 mm per axis and 1.5° per axis (the shipped cell's declared noise),
  // 10,001 frames at 100 Hz: one change record, when the objects enter.
  for (const char* seed : {"5", "6"}) {
    const Evaluation e = play("static_tower.toml", std::string("--noise-pos 0.003 --noise-rot 0.02618 --seed ") + seed);
    ASSERT_EQ(e.graphs.size(), 1u) << "triplets created or destroyed after the first record:\n" << e.log;
    EXPECT_NEAR(e.graphs[0].first, 0.05, 1e-9) << "the objects enter a dwell (50 ms) after they appear";
    EXPECT_EQ(e.graphs[0].second,
              state({"gripper_1 open", "cube_3 upright", "cube_3 graspable", "cube_3 stacked", "cube_3 on_top_of cube_2",
                     "cube_2 upright", "cube_2 blocked", "cube_2 on_top_of cube_1", "cube_1 upright", "cube_1 blocked"}));
  }
}

TEST(OwnScenes, StaticTowerUnderNoiseWithoutItsDwellAndFilterFlickers) {
  // The same scene on the thesis cell's thresholds alone: the test above can fail.
  const Evaluation e = play("static_tower.toml", "--noise-pos 0.003 --noise-rot 0.02618 --seed 5", immediate_thesis_file());
  EXPECT_GT(e.graphs.size(), 50u);
}

TEST(OwnScenes, StaticTowerUnderLowNoiseChangesNothingEvenWithoutDwell) {
  // σ 1 mm and 0.5°: inside the thresholds' bands, the first cycle holds.
  const Evaluation e = play("static_tower.toml", "--noise-pos 0.001 --noise-rot 0.0087 --seed 5", immediate_thesis_file());
  ASSERT_EQ(e.graphs.size(), 1u) << "triplets created or destroyed after the first cycle:\n" << e.log;
  EXPECT_EQ(e.graphs[0].first, 0.0);
  EXPECT_EQ(e.graphs[0].second,
            state({"gripper_1 open", "cube_3 upright", "cube_3 graspable", "cube_3 stacked", "cube_3 on_top_of cube_2",
                   "cube_2 upright", "cube_2 blocked", "cube_2 on_top_of cube_1", "cube_1 upright", "cube_1 blocked"}));
}

TEST(OwnScenes, ATowerOfFourUnstackedOneByOne) {
  const Graph s1 = state({"gripper_1 open", "cube_4 upright", "cube_4 graspable", "cube_4 stacked",
                          "cube_4 on_top_of cube_3", "cube_3 upright", "cube_3 blocked", "cube_3 on_top_of cube_2",
                          "cube_2 upright", "cube_2 blocked", "cube_2 on_top_of cube_1", "cube_1 upright",
                          "cube_1 blocked"});
  const Graph s2 = with(s1, {"gripper_1 closed", "gripper_1 holding cube_4", "cube_4 held"},
                        {"gripper_1 open", "cube_4 graspable"});
  const Graph s3 = with(s2, {"cube_3 graspable", "cube_3 stacked"},
                        {"cube_4 stacked", "cube_4 on_top_of cube_3", "cube_3 blocked"});
  const Graph s4 = with(s3, {"gripper_1 open", "cube_4 graspable"},
                        {"gripper_1 closed", "gripper_1 holding cube_4", "cube_4 held"});
  const Graph s5 = with(s4, {"gripper_1 closed", "gripper_1 holding cube_3", "cube_3 held"},
                        {"gripper_1 open", "cube_3 graspable"});
  const Graph s6 = with(s5, {"cube_2 graspable", "cube_2 stacked"},
                        {"cube_3 stacked", "cube_3 on_top_of cube_2", "cube_2 blocked"});
  const Graph s7 = with(s6, {"gripper_1 open", "cube_3 graspable"},
                        {"gripper_1 closed", "gripper_1 holding cube_3", "cube_3 held"});
  const Graph s8 = with(s7, {"gripper_1 closed", "gripper_1 holding cube_2", "cube_2 held"},
                        {"gripper_1 open", "cube_2 graspable"});
  const Graph s9 = with(s8, {"cube_1 graspable"}, {"cube_2 stacked", "cube_2 on_top_of cube_1", "cube_1 blocked"});
  const Graph s10 = with(s9, {"gripper_1 open", "cube_2 graspable"},
                         {"gripper_1 closed", "gripper_1 holding cube_2", "cube_2 held"});
  expect_passes_through(play("tower_of_four_unstack.toml"), {s1, s2, s3, s4, s5, s6, s7, s8, s9, s10});
}

TEST(OwnScenes, TwoGrippersAtOnce) {
  const Graph rest = state({"gripper_1 open", "gripper_2 open", "cube_1 upright", "cube_1 graspable", "cube_2 upright",
                            "cube_2 graspable", "cone_1 upright", "cone_1 graspable", "cube_3 upright",
                            "cube_3 graspable"});
  const Graph s2 = with(rest, {"gripper_2 closed"}, {"gripper_2 open"});  // closed on nothing
  const Graph s4 = with(rest, {"gripper_1 closed", "gripper_1 holding cube_1", "cube_1 held"},
                        {"gripper_1 open", "cube_1 graspable"});
  const Graph s5 = with(s4, {"gripper_2 closed", "gripper_2 holding cone_1", "cone_1 held"},
                        {"gripper_2 open", "cone_1 graspable"});
  const Graph s6 = with(s5, {"cube_1 stacked", "cube_1 on_top_of cube_2", "cube_2 blocked"}, {"cube_2 graspable"});
  const Graph s7 = with(s6, {"gripper_1 open", "cube_1 graspable"},
                        {"gripper_1 closed", "gripper_1 holding cube_1", "cube_1 held"});
  const Graph s8 = with(s7, {"cone_1 stacked", "cone_1 on_top_of cube_3", "cube_3 blocked"}, {"cube_3 graspable"});
  const Graph s9 = with(s8, {"gripper_2 open", "cone_1 graspable"},
                        {"gripper_2 closed", "gripper_2 holding cone_1", "cone_1 held"});
  expect_passes_through(play("two_grippers.toml"), {rest, s2, rest, s4, s5, s6, s7, s8, s9});
}

TEST(OwnScenes, AnObjectThatAppearsMidStream) {
  const Graph s1 = state({"gripper_1 open", "cube_1 upright", "cube_1 graspable"});
  const Graph s2 = with(s1, {"cube_2 upright", "cube_2 graspable"});
  const Graph s3 = with(s2, {"gripper_1 closed", "gripper_1 holding cube_2", "cube_2 held"},
                        {"gripper_1 open", "cube_2 graspable"});
  const Graph s4 = with(s3, {"cube_2 stacked", "cube_2 on_top_of cube_1", "cube_1 blocked"}, {"cube_1 graspable"});
  const Graph s5 = with(s4, {"gripper_1 open", "cube_2 graspable"},
                        {"gripper_1 closed", "gripper_1 holding cube_2", "cube_2 held"});
  const Evaluation e = play("late_arrival.toml");
  expect_passes_through(e, {s1, s2, s3, s4, s5});
  ASSERT_GE(e.graphs.size(), 2u);
  EXPECT_NEAR(e.graphs[1].first, 2.05, 1e-9) << "cube_2 joins the graph a dwell (50 ms) after it first appears";
}

}  // namespace
}  // namespace sg::test
