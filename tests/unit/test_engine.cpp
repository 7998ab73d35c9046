// The engine on scenes of its own (beyond the thesis's two tests), through the
// real plugins and the real step().

#include <gtest/gtest.h>

#include <random>

#include "cell_fixture.hpp"

namespace sg::test {
namespace {

using Graph = std::set<std::string>;

constexpr double kEdge = 0.05;  // thesis cube
constexpr double kHalf = kEdge / 2;

Obj parked_gripper(bool closed = false) { return gripper("gripper_1", 0.4, 0.4, 0.4, closed); }

TEST(Engine, ThreeObjectsOnTheTableAreUprightAndGraspable) {
  Cell sut;
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf), cube("cube_2", 0.2, 0, kHalf), cone("cone_1", 0.4, 0, kHalf)});
  EXPECT_EQ(sut.graph(), (Graph{"gripper_1 open", "cube_1 upright", "cube_1 graspable", "cube_2 upright",
                                "cube_2 graspable", "cone_1 upright", "cone_1 graspable"}));
}

TEST(Engine, CubeOnCubeIsOnTopOfWithDerivedAttributes) {
  Cell sut;
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf + kEdge), cube("cube_2", 0, 0, kHalf)});
  EXPECT_EQ(sut.graph(), (Graph{"gripper_1 open", "cube_1 upright", "cube_1 graspable", "cube_1 stacked",
                                "cube_1 on_top_of cube_2", "cube_2 upright", "cube_2 blocked"}));
}

TEST(Engine, TwoCubesTouchingSideBySideAreNotOnTopOfEachOther) {
  Cell sut;
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf), cube("cube_2", kEdge, 0, kHalf)});
  const Graph g = sut.graph();
  EXPECT_EQ(g.count("cube_1 on_top_of cube_2"), 0u);
  EXPECT_EQ(g.count("cube_2 on_top_of cube_1"), 0u);
  EXPECT_TRUE(g.count("cube_1 graspable") && g.count("cube_2 graspable"));
}

TEST(Engine, ACubeTwoCentimetresAboveAnotherIsNotOnTopOfIt) {
  Cell sut;
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf + kEdge + 0.02), cube("cube_2", 0, 0, kHalf)});
  EXPECT_EQ(sut.graph().count("cube_1 on_top_of cube_2"), 0u);
  EXPECT_EQ(sut.graph().count("cube_2 blocked"), 0u);
}

TEST(Engine, ACubeUnderAnotherWithAGapIsNotOnTopOfIt) {
  // cube_2 hangs 3 mm above cube_1: cube_2 may be on top of cube_1, never the reverse.
  Cell sut;
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf), cube("cube_2", 0, 0, kHalf + kEdge + 0.003)});
  EXPECT_EQ(sut.graph().count("cube_1 on_top_of cube_2"), 0u);
  EXPECT_EQ(sut.graph().count("cube_2 on_top_of cube_1"), 1u);
}

TEST(Engine, ACubeTurnedOverIsUpsideDownAndHalfWayIsNoneOfTheThree) {
  Cell sut;
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf, rpy_deg(180, 0, 0)), cube("cube_2", 0.2, 0, kHalf, rpy_deg(45, 0, 0)),
            cube("cube_3", 0.4, 0, kHalf, rpy_deg(0, 90, 30))});
  const Graph g = sut.graph();
  EXPECT_TRUE(g.count("cube_1 upside_down"));
  EXPECT_FALSE(g.count("cube_1 upright"));
  for (const char* a : {"upright", "on_a_side", "upside_down"}) {
    EXPECT_FALSE(g.count(std::string("cube_2 ") + a)) << a;
  }
  EXPECT_TRUE(g.count("cube_3 on_a_side"));
}

TEST(Engine, AConeIsNeverUpsideDownAndNothingIsOnTopOfACone) {
  Cell sut;
  sut.step({parked_gripper(), cone("cone_1", 0, 0, kHalf, rpy_deg(180, 0, 0)), cube("cube_1", 0.2, 0, kHalf),
            cone("cone_2", 0.2, 0, kHalf + kEdge)});
  const Graph g = sut.graph();
  EXPECT_FALSE(g.count("cone_1 upside_down"));
  EXPECT_FALSE(g.count("cone_1 upright"));
  EXPECT_TRUE(g.count("cone_2 on_top_of cube_1")) << "a cone stands on a cube";
  // A cube on the cone's apex: the table does not admit it.
  Cell apex;
  apex.step({parked_gripper(), cone("cone_1", 0, 0, kHalf), cube("cube_1", 0, 0, kHalf + kEdge)});
  EXPECT_FALSE(apex.graph().count("cube_1 on_top_of cone_1"));
}

TEST(Engine, HysteresisKeepsAnUprightCubeBetweenTheThresholds) {
  Cell sut;
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf)});
  ASSERT_TRUE(sut.graph().count("cube_1 upright"));
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf, rpy_deg(15, 0, 0))});
  EXPECT_TRUE(sut.graph().count("cube_1 upright")) << "15 deg is within the destroy threshold (25)";
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf, rpy_deg(30, 0, 0))});
  EXPECT_FALSE(sut.graph().count("cube_1 upright")) << "30 deg is past the destroy threshold";
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf, rpy_deg(15, 0, 0))});
  EXPECT_FALSE(sut.graph().count("cube_1 upright")) << "15 deg is past the create threshold (10)";
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf, rpy_deg(5, 0, 0))});
  EXPECT_TRUE(sut.graph().count("cube_1 upright"));
}

TEST(Engine, LiftingTheTopCubeMakesTheOneBelowStackedAndGraspableInTheSameCycle) {
  Cell sut;
  const Obj c1 = cube("cube_1", 0, 0, kHalf), c2 = cube("cube_2", 0, 0, kHalf + kEdge);
  sut.step({gripper("gripper_1", 0, 0, kHalf + 2 * kEdge, true), c1, c2, cube("cube_3", 0, 0, kHalf + 2 * kEdge)});
  ASSERT_TRUE(sut.graph().count("cube_2 blocked"));
  ASSERT_TRUE(sut.graph().count("gripper_1 holding cube_3"));
  // Only the gripper and cube_3 move: cube_2's pose is the same.
  const StepResult r = sut.step({gripper("gripper_1", 0.2, 0, 0.2, true), c1, c2, cube("cube_3", 0.2, 0, 0.2)});
  EXPECT_EQ(r.stats.changed_objects, 2u);
  const Graph added = sut.names(r.added);
  EXPECT_TRUE(added.count("cube_2 stacked"));
  EXPECT_TRUE(added.count("cube_2 graspable"));
  EXPECT_TRUE(sut.names(r.removed).count("cube_2 blocked"));
  EXPECT_TRUE(sut.names(r.removed).count("cube_3 on_top_of cube_2"));
  EXPECT_TRUE(sut.graph().count("gripper_1 holding cube_3"));
}

TEST(Engine, UnchangedObjectsCostNothing) {
  Cell sut;
  const std::vector<Obj> scene = {parked_gripper(), cube("cube_1", 0, 0, kHalf), cube("cube_2", 0, 0, kHalf + kEdge)};
  sut.step(scene);
  const StepResult r = sut.step(scene);
  EXPECT_EQ(r.stats.changed_objects, 0u);
  EXPECT_EQ(r.stats.evaluations, 0u);
  EXPECT_FALSE(r.changed);
}

TEST(Engine, StaticTowerUnderPoseNoiseNeverFlickers) {
  Cell sut;
  std::mt19937_64 rng(42);
  std::normal_distribution<double> pos(0.0, 0.001), rot(0.0, 0.5);
  auto noisy = [&](Obj o) {
    for (double& v : o.p) v += pos(rng);
    const auto n = rpy_deg(rot(rng), rot(rng), rot(rng));
    const Eigen::Quaterniond q = Eigen::Quaterniond(n[3], n[0], n[1], n[2]) * Eigen::Quaterniond(o.q[3], o.q[0], o.q[1], o.q[2]);
    o.q = {q.x(), q.y(), q.z(), q.w()};
    return o;
  };
  const std::vector<Obj> tower = {parked_gripper(), cube("cube_1", 0, 0, kHalf), cube("cube_2", 0, 0, kHalf + kEdge),
                                  cube("cube_3", 0, 0, kHalf + 2 * kEdge)};
  auto frame = [&] {
    std::vector<Obj> f;
    for (const Obj& o : tower) f.push_back(noisy(o));
    return f;
  };
  sut.step(frame());
  const Graph expected = {"gripper_1 open", "cube_1 upright", "cube_1 blocked", "cube_2 upright", "cube_2 blocked",
                          "cube_2 on_top_of cube_1", "cube_3 upright", "cube_3 stacked", "cube_3 graspable",
                          "cube_3 on_top_of cube_2"};
  ASSERT_EQ(sut.graph(), expected);
  std::uint32_t changed_cycles = 0, evaluated = 0;
  for (int i = 0; i < 10000; ++i) {
    const StepResult r = sut.step(frame());
    changed_cycles += r.changed;
    evaluated += r.stats.changed_objects > 0;
  }
  EXPECT_EQ(changed_cycles, 0u);
  EXPECT_GT(evaluated, 5000u) << "the noise must be large enough to make objects count as changed";
  EXPECT_EQ(sut.graph(), expected);
}

TEST(Engine, ATowerOfFourUnstackedOneByOne) {
  Cell sut;
  std::vector<Obj> objs = {parked_gripper()};
  for (int i = 0; i < 4; ++i) objs.push_back(cube("cube_" + std::to_string(i + 1), 0, 0, kHalf + i * kEdge));
  sut.step(objs);
  EXPECT_TRUE(sut.graph().count("cube_4 stacked"));
  for (int top = 4; top >= 2; --top) {
    objs[top] = cube("cube_" + std::to_string(top), 0.15 * top, 0.2, kHalf);  // onto the table
    sut.step(objs);
    const Graph g = sut.graph();
    const std::string moved = "cube_" + std::to_string(top), below = "cube_" + std::to_string(top - 1);
    EXPECT_FALSE(g.count(moved + " on_top_of " + below));
    EXPECT_TRUE(g.count(moved + " graspable"));
    EXPECT_FALSE(g.count(moved + " stacked"));
    if (top - 1 >= 2) {
      EXPECT_TRUE(g.count(below + " stacked")) << below;
      EXPECT_TRUE(g.count(below + " graspable")) << below;
      EXPECT_FALSE(g.count(below + " blocked")) << below;
    } else {
      EXPECT_TRUE(g.count("cube_1 graspable"));
      EXPECT_FALSE(g.count("cube_1 stacked"));
    }
  }
  std::size_t relations = 0;
  for (const auto& s : sut.graph()) relations += std::count(s.begin(), s.end(), ' ') == 2;
  EXPECT_EQ(relations, 0u);
}

TEST(Engine, AnObjectThatAppearsMidStreamJoinsTheGraph) {
  Cell sut;
  const std::vector<Obj> first = {parked_gripper(), cube("cube_1", 0, 0, kHalf)};
  sut.step(first);
  sut.step(first);
  EXPECT_TRUE(sut.graph().count("cube_1 graspable"));
  // cube_2 arrives on top of cube_1; cube_1 is absent from this frame and keeps its pose.
  const StepResult r = sut.step({cube("cube_2", 0, 0, kHalf + kEdge)});
  EXPECT_EQ(r.stats.changed_objects, 1u);
  const Graph g = sut.graph();
  EXPECT_TRUE(g.count("cube_2 on_top_of cube_1"));
  EXPECT_TRUE(g.count("cube_1 blocked")) << "derived attributes of an object that did not move";
  EXPECT_FALSE(g.count("cube_1 graspable"));
  EXPECT_TRUE(g.count("gripper_1 open"));
}

TEST(Engine, TwoGrippersHoldTheirOwnObjects) {
  Cell sut;
  const Obj c1 = cube("cube_1", 0, 0, kHalf), c2 = cube("cube_2", 0.3, 0, kHalf);
  sut.step({gripper("gripper_1", 0, 0, kHalf, true), gripper("gripper_2", 0.3, 0, kHalf, false), c1, c2});
  Graph g = sut.graph();
  EXPECT_TRUE(g.count("gripper_1 holding cube_1"));
  EXPECT_TRUE(g.count("gripper_2 open"));
  EXPECT_FALSE(g.count("gripper_2 holding cube_2")) << "an open gripper holds nothing";
  EXPECT_TRUE(g.count("cube_1 held"));
  EXPECT_TRUE(g.count("cube_2 graspable"));
  sut.step({gripper("gripper_1", 0, 0, kHalf, true), gripper("gripper_2", 0.3, 0, kHalf, true), c1, c2});
  g = sut.graph();
  EXPECT_TRUE(g.count("gripper_2 holding cube_2"));
  EXPECT_FALSE(g.count("gripper_1 holding cube_2"));
  EXPECT_FALSE(g.count("gripper_2 holding cube_1"));
  EXPECT_TRUE(g.count("cube_2 held"));
  EXPECT_FALSE(g.count("cube_2 graspable"));
}

TEST(Engine, AGripperFlagFlipAloneIsAChange) {
  Cell sut;
  sut.step({gripper("gripper_1", 0, 0, kHalf, false), cube("cube_1", 0, 0, kHalf)});
  EXPECT_FALSE(sut.graph().count("gripper_1 holding cube_1"));
  const StepResult r = sut.step({gripper("gripper_1", 0, 0, kHalf, true), cube("cube_1", 0, 0, kHalf)});
  EXPECT_EQ(r.stats.changed_objects, 1u);
  EXPECT_EQ(sut.names(r.added), (Graph{"gripper_1 closed", "gripper_1 holding cube_1", "cube_1 held"}));
  EXPECT_EQ(sut.names(r.removed), (Graph{"gripper_1 open", "cube_1 graspable"}));
}

TEST(Engine, BadSamplesAreCountedAndTheRestGoesOn) {
  Cell sut;
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf), cube("cube_2", 0.2, 0, kHalf)});
  const Graph before = sut.graph();
  Obj nan = cube("cube_1", std::nan(""), 0, kHalf);
  Obj zero_q = cube("cube_2", 0.2, 0, kHalf, {0, 0, 0, 0});
  Obj big_q = cube("cube_2", 0.2, 0, kHalf, {0, 0, 0, 2});
  Obj unknown = Obj{"pyramid_1", "pyramid", {0, 0, 0}, {0, 0, 0, 1}, -1};
  Obj moved = cube("cube_3", 0.4, 0, kHalf);
  const StepResult r = sut.step({nan, zero_q, big_q, unknown, moved, moved});
  EXPECT_EQ(r.stats.rejected[static_cast<std::size_t>(SampleError::kNonFinite)], 1u);
  EXPECT_EQ(r.stats.rejected[static_cast<std::size_t>(SampleError::kZeroQuaternion)], 1u);
  EXPECT_EQ(r.stats.rejected[static_cast<std::size_t>(SampleError::kUnnormalisedQuaternion)], 1u);
  EXPECT_EQ(r.stats.rejected[static_cast<std::size_t>(SampleError::kUnknownType)], 1u);
  EXPECT_EQ(r.stats.rejected[static_cast<std::size_t>(SampleError::kDuplicateId)], 1u);
  Graph after = sut.graph();
  EXPECT_TRUE(after.count("cube_3 upright"));
  after.erase("cube_3 upright");
  after.erase("cube_3 graspable");
  EXPECT_EQ(after, before) << "refused samples leave their objects as they were";
  // A type that changes under the same id is refused too.
  const StepResult r2 = sut.step({Obj{"cube_1", "cone", {0, 0, kHalf}, {0, 0, 0, 1}, -1}});
  EXPECT_EQ(r2.stats.rejected[static_cast<std::size_t>(SampleError::kTypeMismatch)], 1u);
}

TEST(Engine, ASlightlyUnnormalisedQuaternionIsRenormalised) {
  Cell sut;
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf, {0, 0, 0, 1.005})});
  EXPECT_TRUE(sut.graph().count("cube_1 upright"));
}

TEST(Engine, MoreObjectsThanCapacityAreRefusedAndCounted) {
  std::string text = immediate_thesis_text();
  text.replace(text.find("objects = 64"), 12, "objects = 2");
  Cell sut2(text, true);
  const StepResult r = sut2.step({parked_gripper(), cube("cube_1", 0, 0, kHalf), cube("cube_2", 0.2, 0, kHalf)});
  EXPECT_EQ(r.stats.rejected[static_cast<std::size_t>(SampleError::kCapacityFull)], 1u);
  EXPECT_TRUE(sut2.graph().count("cube_1 upright")) << "the objects within capacity stay correct";
}

TEST(Engine, AFullTripletPoolIsCountedNotUndefined) {
  std::string text = immediate_thesis_text();
  text.replace(text.find("triplets = 1024"), 15, "triplets = 3");
  Cell sut(text, true);
  const StepResult r = sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf), cube("cube_2", 0.2, 0, kHalf)});
  EXPECT_GT(r.stats.pool_full, 0u);
  EXPECT_EQ(sut.state().triplets().size(), 3u);
}

// Exclusive attributes never co-exist, and the incremental graph equals the
// graph a fresh engine computes from the same poses, over random stacking.
TEST(Engine, RandomRestackingAgreesWithAFreshEvaluation) {
  constexpr int kCubes = 8;
  std::mt19937 rng(3);
  std::vector<std::vector<int>> stacks(5);  // cube numbers, bottom first
  for (int c = 0; c < kCubes; ++c) stacks[c % 5].push_back(c);
  auto frame = [&] {
    std::vector<Obj> f = {parked_gripper()};
    for (std::size_t s = 0; s < stacks.size(); ++s) {
      for (std::size_t level = 0; level < stacks[s].size(); ++level) {
        f.push_back(cube("cube_" + std::to_string(stacks[s][level]), 0.2 * static_cast<double>(s), 0,
                         kHalf + kEdge * static_cast<double>(level), rpy_deg(0, 0, 10.0 * stacks[s][level])));
      }
    }
    return f;
  };
  Cell sut;
  Cell naive;  // the thesis's algorithm taken literally: must agree
  naive.state().set_mode(EvaluationMode::kNaive);
  for (int move = 0; move < 200; ++move) {
    std::size_t from = rng() % stacks.size(), to = rng() % stacks.size();
    if (stacks[from].empty() || from == to) continue;
    stacks[to].push_back(stacks[from].back());
    stacks[from].pop_back();
    const StepResult incremental = sut.step(frame());
    const StepResult literal = naive.step(frame());
    EXPECT_GT(literal.stats.evaluations, incremental.stats.evaluations);
    Cell fresh;
    fresh.step(frame());
    ASSERT_EQ(sut.graph(), fresh.graph()) << "after move " << move;
    ASSERT_EQ(naive.graph(), fresh.graph()) << "naive, after move " << move;
    for (const auto& [a, b] : {std::pair{"stacked", "blocked"}, std::pair{"graspable", "blocked"}}) {
      for (int c = 0; c < kCubes; ++c) {
        const std::string id = "cube_" + std::to_string(c) + " ";
        EXPECT_FALSE(sut.graph().count(id + a) && sut.graph().count(id + b));
      }
    }
  }
}

// The engine's own rules, with a plugin that does what the built-in ones
// never do (tests/plugins/fake_bands.cpp), so that the rule alone decides.
class EngineRules : public ::testing::Test {
 protected:
  static Cell cell(const std::string& attributes) {
    return Cell(std::string("[types.cube]\nshape = \"cube\"\nedge_m = 0.05\n\n[plugins]\nsearch_path = [\"") +
                    SG_TEST_PLUGIN_DIR + "\"]\n\n[[plugin]]\nname = \"fake_bands\"\n\n[tables.attributes]\ncube = " +
                    attributes + "\n\n[tables]\nexclusive = [[\"high\", \"low\"]]\n",
                true);
  }
};

// high holds from z >= 0.2 (create) to z >= 0.1 (destroy); low from
// z <= 0.1 to z <= 0.3. At z = 0.25 low still passes its destroy test, so
// pruning keeps it; high passes its create test and must displace it.
TEST_F(EngineRules, AnExclusiveAttributeThatIsCreatedDisplacesTheOthers) {
  Cell sut = cell("[\"high\", \"low\"]");
  sut.step({cube("cube_1", 0, 0, 0.05)});
  ASSERT_EQ(sut.graph(), (Graph{"cube_1 low"}));
  const StepResult r = sut.step({cube("cube_1", 0, 0, 0.25)});
  EXPECT_EQ(sut.graph(), (Graph{"cube_1 high"}));
  EXPECT_EQ(sut.names(r.added), (Graph{"cube_1 high"}));
  EXPECT_EQ(sut.names(r.removed), (Graph{"cube_1 low"}));
  // And back: at z = 0.05 high fails its destroy test, low is created.
  sut.step({cube("cube_1", 0, 0, 0.05)});
  EXPECT_EQ(sut.graph(), (Graph{"cube_1 low"}));
}

// flip passes its create test and fails its destroy test: a moving object
// loses it in pruning and gains it back in creation, every cycle. The
// graph did not change, so the cycle reports no change (nothing for sgd to
// publish, nothing for sg eval to print).
TEST_F(EngineRules, ATripletRemovedAndAddedBackInOneCycleIsNoChange) {
  Cell sut = cell("[\"flip\"]");
  const StepResult first = sut.step({cube("cube_1", 0, 0, 0.05)});
  EXPECT_TRUE(first.changed);
  for (int k = 1; k <= 5; ++k) {
    const StepResult r = sut.step({cube("cube_1", 0.01 * k, 0, 0.05)});
    EXPECT_GT(r.stats.changed_objects, 0u) << "the cube moved";
    EXPECT_FALSE(r.changed) << "cycle " << k;
    EXPECT_TRUE(r.added.empty() && r.removed.empty()) << "cycle " << k;
    EXPECT_EQ(sut.graph(), (Graph{"cube_1 flip"}));
  }
}

}  // namespace
}  // namespace sg::test
