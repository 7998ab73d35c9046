// Acceptance on the MuJoCo backend (sg-sim --backend mujoco): the thesis's
// two tests pass the states of docs/SEMANTICS.md "Acceptance" in order under physics, with the very
// thresholds of config/thesis_cell.toml; and scenes where physics matters —
// a cube dropped onto a stack, a tower pushed over. End to end: sg-sim,
// sg eval.

#include <algorithm>

#include "thesis_states.hpp"

namespace sg::test {
namespace {

constexpr const char* kMujoco = "--backend mujoco";

TEST(Mujoco, Test1Stacking) { expect_passes_through(play("thesis_test1_stacking.toml", kMujoco), kTest1); }

TEST(Mujoco, Test2UnstackAndTilt) { expect_passes_through(play("thesis_test2_unstack_tilt.toml", kMujoco), kTest2); }

// Physics plus measurement noise on top (σ 1 mm, 0.5°).
TEST(Mujoco, Test2UnstackAndTiltUnderNoise) {
  expect_passes_through(
      play("thesis_test2_unstack_tilt.toml", std::string(kMujoco) + " --noise-pos 0.001 --noise-rot 0.0087 --seed 12"),
      kTest2);
}

const Graph kStackOfTwo = state({"cube_2 upright", "cube_2 stacked", "cube_2 graspable", "cube_2 on_top_of cube_1",
                                 "cube_1 upright", "cube_1 blocked"});

Graph with(Graph g, std::initializer_list<const char*> add) {
  for (const char* f : add) g.insert(f);
  return g;
}

const Graph kHeldAbove =
    with(kStackOfTwo, {"gripper_1 closed", "gripper_1 holding cube_3", "cube_3 upright", "cube_3 held"});
// In flight: the same facts as at the start, when cube_3 stood on the table.
const Graph kFalling = with(kStackOfTwo, {"gripper_1 open", "cube_3 upright", "cube_3 graspable"});
const Graph kLanded =
    state({"gripper_1 open", "cube_3 upright", "cube_3 graspable", "cube_3 stacked", "cube_3 on_top_of cube_2",
           "cube_2 upright", "cube_2 blocked", "cube_2 on_top_of cube_1", "cube_1 upright", "cube_1 blocked"});

// The graph after the last time the cube was held above the stack.
std::vector<std::pair<double, Graph>> after_release(const Evaluation& e) {
  auto last_held = std::find_if(e.graphs.rbegin(), e.graphs.rend(), [](const auto& tg) { return tg.second == kHeldAbove; });
  EXPECT_NE(last_held, e.graphs.rend()) << e.log;
  if (last_held == e.graphs.rend()) return {};
  return {last_held.base(), e.graphs.end()};
}

TEST(Mujoco, ACubeDroppedOntoAStackIsSeenFallingThenLandsOnIt) {
  const Evaluation e = play("mujoco_drop_onto_stack.toml", kMujoco);
  expect_passes_through(e, {kHeldAbove, kFalling, kLanded});
  const auto after = after_release(e);
  ASSERT_EQ(after.size(), 2u) << "released, it falls, then lands, and nothing else changes:\n" << e.log;
  EXPECT_EQ(after[0].second, kFalling);
  EXPECT_NEAR(after[0].first, 12.0, 1e-9);
  EXPECT_EQ(after[1].second, kLanded);
  // On top within 5 mm of contact: after a 20 mm fall, 64 ms.
  EXPECT_GT(after[1].first, 12.03);
  EXPECT_LT(after[1].first, 12.2);
}

// The same scene on the kinematic player lands at once: the flight is
// physics'. The landing is seen the cell's dwell (50 ms) later.
TEST(Mujoco, TheKinematicPlayerLandsTheDroppedCubeAtOnce) {
  const Evaluation e = play("mujoco_drop_onto_stack.toml");
  const auto after = after_release(e);
  ASSERT_EQ(after.size(), 2u) << e.log;
  EXPECT_EQ(after[0].second, kFalling);
  EXPECT_NEAR(after[0].first, 12.0, 1e-9) << "let go at once: the flag and holding have no dwell";
  EXPECT_EQ(after[1].second, kLanded);
  EXPECT_NEAR(after[1].first, 12.05, 1e-9) << "on top a dwell after it landed";
}

TEST(Mujoco, ATowerPushedOverFallsApart) {
  const Graph tower =
      state({"gripper_1 closed", "cube_3 upright", "cube_3 graspable", "cube_3 stacked", "cube_3 on_top_of cube_2",
             "cube_2 upright", "cube_2 blocked", "cube_2 on_top_of cube_1", "cube_1 upright", "cube_1 blocked"});
  const Evaluation e = play("mujoco_tower_push.toml", kMujoco);
  ASSERT_FALSE(e.graphs.empty());
  EXPECT_EQ(e.graphs.front().second, tower);
  const Graph& debris = e.graphs.back().second;
  int on_a_side = 0;
  for (const std::string& fact : debris) {
    EXPECT_EQ(fact.find("on_top_of"), std::string::npos) << fact << "\n" << e.log;
    EXPECT_EQ(fact.find("stacked"), std::string::npos) << fact;
    EXPECT_EQ(fact.find("blocked"), std::string::npos) << fact;
    if (fact.find("on_a_side") != std::string::npos) ++on_a_side;
  }
  for (const char* cube : {"cube_1", "cube_2", "cube_3"}) {
    EXPECT_EQ(debris.count(std::string(cube) + " graspable"), 1u) << cube << "\n" << show(debris);
  }
  EXPECT_GE(on_a_side, 1) << show(debris);
  EXPECT_LT(e.graphs.back().first, 4.0) << "the debris should be at rest a while before the end (t = 6)";
}

TEST(Mujoco, APhysicsOnlySceneIsRefusedByTheKinematicBackend) {
  TempDir dir;
  const ProcessResult r = run(bin("sg-sim") + " --scenario " + shell_quoted(scenario_path("mujoco_tower_push.toml")) +
                              " --out " + shell_quoted(dir / "poses.jsonl"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("mujoco_tower_push.toml:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("physics-only"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--backend mujoco"), std::string::npos) << r.err;
}

TEST(Mujoco, AnUnknownBackendIsRefusedWithASuggestion) {
  const ProcessResult r = run(bin("sg-sim") + " --scenario " +
                              shell_quoted(scenario_path("thesis_test1_stacking.toml")) +
                              " --out /dev/null --backend mujocco");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--backend: must be one of kinematic, mujoco, not 'mujocco' (did you mean 'mujoco'?)"), std::string::npos) << r.err;
}

TEST(Mujoco, TheSameSeedGivesTheSameLog) {
  TempDir dir;
  const std::string base = bin("sg-sim") + " --scenario " + shell_quoted(scenario_path("mujoco_drop_onto_stack.toml")) +
                           " --backend mujoco --noise-pos 0.001 --seed 3 --out ";
  ASSERT_EQ(run(base + shell_quoted(dir / "a.jsonl")).exit_code, 0);
  ASSERT_EQ(run(base + shell_quoted(dir / "b.jsonl")).exit_code, 0);
  const ProcessResult diff = run("cmp " + shell_quoted(dir / "a.jsonl") + " " + shell_quoted(dir / "b.jsonl"));
  EXPECT_EQ(diff.exit_code, 0) << diff.out;
}

}  // namespace
}  // namespace sg::test
