// Objects that leave the cell (docs/SEMANTICS.md "Objects that leave"): a
// frame lists ids as removed; the object's triplets go, its neighbours'
// derived attributes follow in that cycle, its slot is free again and its id
// may come back as another type. Through the real plugins and step().

#include <gtest/gtest.h>

#include <map>
#include <random>

#include "cell_fixture.hpp"

namespace sg::test {
namespace {

using Graph = std::set<std::string>;

constexpr double kEdge = 0.05;  // thesis cube
constexpr double kHalf = kEdge / 2;

Obj parked_gripper(bool closed = false) { return gripper("gripper_1", 0.4, 0.4, 0.4, closed); }

// The graph a new engine computes from these poses alone.
Graph fresh_graph(const std::vector<Obj>& objects) {
  Cell fresh;
  fresh.step(objects);
  return fresh.graph();
}

TEST(ObjectsLeave, TheMiddleOfATowerLeavesAndItsNeighboursFollowInTheSameCycle) {
  Cell sut;
  const Obj g = parked_gripper();
  const Obj bottom = cube("cube_1", 0, 0, kHalf), middle = cube("cube_2", 0, 0, kHalf + kEdge),
            top = cube("cube_3", 0, 0, kHalf + 2 * kEdge);
  sut.step({g, bottom, middle, top});
  ASSERT_TRUE(sut.graph().count("cube_3 on_top_of cube_2") && sut.graph().count("cube_2 on_top_of cube_1"));

  const StepResult r = sut.step({}, {"cube_2"});
  EXPECT_EQ(r.stats.objects_removed, 1u);
  EXPECT_TRUE(r.changed);
  // Nothing of cube_2 is left; cube_3 (which did not move) is no longer
  // stacked and cube_1 no longer blocked, in this very cycle.
  const Graph after = sut.graph();
  for (const std::string& fact : after) EXPECT_EQ(fact.find("cube_2"), std::string::npos) << fact;
  EXPECT_EQ(after, fresh_graph({g, bottom, top}));
  EXPECT_TRUE(after.count("cube_1 graspable") && !after.count("cube_1 blocked"));
  EXPECT_TRUE(after.count("cube_3 graspable") && !after.count("cube_3 stacked"));
  // The removals name what left: every triplet of cube_2, and the derived
  // attributes that changed under the others.
  const Graph removed = sut.names(r.removed);
  for (const char* fact : {"cube_2 upright", "cube_2 blocked", "cube_2 on_top_of cube_1", "cube_3 on_top_of cube_2",
                           "cube_3 stacked", "cube_1 blocked"}) {
    EXPECT_TRUE(removed.count(fact)) << fact;
  }
  EXPECT_EQ(sut.state().object_count(), 3u);
}

TEST(ObjectsLeave, TheHeldObjectLeavesAndTheGripperHoldsNothing) {
  Cell sut;
  const Obj g = gripper("gripper_1", 0, 0, kHalf, true);
  sut.step({g, cube("cube_1", 0, 0, kHalf), cube("cube_2", 0.2, 0, kHalf)});
  ASSERT_TRUE(sut.graph().count("gripper_1 holding cube_1"));
  sut.step({}, {"cube_1"});
  EXPECT_EQ(sut.graph(), (Graph{"gripper_1 closed", "cube_2 upright", "cube_2 graspable"}));
}

TEST(ObjectsLeave, AnIdComesBackAsAnotherTypeInALaterFrameAndInTheSameFrame) {
  Cell sut;
  const Obj g = parked_gripper();
  sut.step({g, cube("cube_1", 0, 0, kHalf), cube("part_9", 0, 0, kHalf + kEdge)});
  sut.step({}, {"part_9"});
  EXPECT_FALSE(sut.state().find_object("part_9").has_value());
  // part_9 returns as a cone, upright on cube_1: a new object with no past.
  const StepResult back = sut.step({cone("part_9", 0, 0, kHalf + kEdge)});
  EXPECT_EQ(back.stats.rejected_total(), 0u) << "a returning id is not a type mismatch";
  EXPECT_EQ(sut.graph(), fresh_graph({g, cube("cube_1", 0, 0, kHalf), cone("part_9", 0, 0, kHalf + kEdge)}));
  EXPECT_TRUE(sut.graph().count("part_9 on_top_of cube_1"));

  // Removed and sampled in one frame: it leaves, then comes as a cube on
  // the table (removals are taken first).
  const StepResult swap = sut.step({cube("part_9", 0.2, 0, kHalf)}, {"part_9"});
  EXPECT_EQ(swap.stats.objects_removed, 1u);
  EXPECT_EQ(swap.stats.rejected_total(), 0u);
  EXPECT_EQ(sut.graph(), fresh_graph({g, cube("cube_1", 0, 0, kHalf), cube("part_9", 0.2, 0, kHalf)}));
  EXPECT_EQ(sut.state().object_count(), 3u);
}

TEST(ObjectsLeave, AnUnknownIdIsCountedAndChangesNothing) {
  Cell sut;
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf)});
  const Graph before = sut.graph();
  const StepResult r = sut.step({}, {"cube_7", "cube_1", "cube_1"});
  EXPECT_EQ(r.stats.removals_unknown, 2u) << "cube_7 was never there, cube_1 left already";
  EXPECT_EQ(r.stats.objects_removed, 1u);
  EXPECT_EQ(sut.graph(), (Graph{"gripper_1 open"}));
  EXPECT_NE(sut.graph(), before);
}

TEST(ObjectsLeave, AFreedSlotPrintsInOrderOfAppearanceNotOfSlot) {
  Cell sut;
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf), cube("cube_2", 0.2, 0, kHalf)});
  sut.step({}, {"cube_1"});
  sut.step({cube("cube_9", 0.4, 0, kHalf)});  // takes cube_1's old slot
  ASSERT_EQ(sut.state().find_object("cube_9")->value(), 1u) << "the test wants the slot reused";
  std::vector<Triplet> all;
  sut.state().snapshot(all);
  std::vector<std::string> subjects;
  for (const Triplet& t : all) {
    const std::string id(sut.state().object_id(t.subject));
    if (subjects.empty() || subjects.back() != id) subjects.push_back(id);
  }
  EXPECT_EQ(subjects, (std::vector<std::string>{"gripper_1", "cube_2", "cube_9"}));
}

TEST(ObjectsLeave, ASlotFreedInACycleIsTakenOnlyFromTheNextOne) {
  // At full capacity, one object leaves and another comes in the same frame:
  // the newcomer waits a cycle, so that this cycle's removals still name the
  // object that left.
  std::string text = immediate_thesis_text();
  text.replace(text.find("objects = 64"), 12, "objects = 2");
  Cell sut(text, true);
  sut.step({parked_gripper(), cube("cube_1", 0, 0, kHalf)});
  const StepResult r = sut.step({cube("cube_2", 0.2, 0, kHalf)}, {"cube_1"});
  EXPECT_EQ(r.stats.rejected[static_cast<std::size_t>(SampleError::kCapacityFull)], 1u);
  EXPECT_TRUE(sut.names(r.removed).count("cube_1 upright"));
  sut.step({cube("cube_2", 0.2, 0, kHalf)});
  EXPECT_TRUE(sut.graph().count("cube_2 upright"));
}

// A conveyor: 100,000 parts pass through a cell of capacity 64, a few at a
// time. Each arrives on the table or on the part before it (a short stack),
// may be picked by the gripper, and leaves some cycles later. Throughout,
// the graph equals what a new engine computes from the parts present, and
// the cell never runs out of slots or triplets.
TEST(ObjectsLeave, AHundredThousandPartsPassThroughACellOfSixtyFour) {
  constexpr std::uint32_t kParts = 100'000;
  Cell sut;  // the thesis cell: 64 objects, 1024 triplets
  ASSERT_EQ(sut.model().config().max_objects, 64u);
  std::mt19937 rng(11);  // 32-bit results
  struct Part {
    Obj pose;
    std::uint32_t leaves_at;
  };
  std::map<std::string, Part> present;  // by id
  std::uint32_t arrived = 0, serial = 0, cycle = 0, checks = 0, max_present = 0;
  Obj hand = parked_gripper();
  while (arrived < kParts || !present.empty()) {
    ++cycle;
    std::vector<Obj> frame;
    std::vector<std::string> leaving;
    for (auto it = present.begin(); it != present.end();) {
      if (it->second.leaves_at == cycle) {
        leaving.push_back(it->first);
        it = present.erase(it);
      } else {
        ++it;
      }
    }
    // Up to four arrivals on a 6 x 6 grid of places, some stacked on the
    // part that holds the place; the id of a part that left may come back.
    const std::uint32_t arrivals = arrived < kParts ? static_cast<std::uint32_t>(rng() % 5) : 0;
    for (std::uint32_t a = 0; a < arrivals && arrived < kParts && present.size() < 60; ++a) {
      const int place = static_cast<int>(rng() % 36);
      const double x = 0.1 * (place % 6), y = 0.1 * (place / 6);
      int level = 0;  // on top of the highest part at the place
      for (const auto& [id, p] : present) {
        if (std::abs(p.pose.p[0] - x) < 1e-9 && std::abs(p.pose.p[1] - y) < 1e-9) {
          level = std::max(level, static_cast<int>(std::lround((p.pose.p[2] - kHalf) / kEdge)) + 1);
        }
      }
      if (level > 2) continue;
      // Nothing stands on a cone (the cell's table), so a cone only on top.
      const bool as_cone = rng() % 4 == 0;
      const std::string id = "part_" + std::to_string(serial++ % 5000);  // ids come back
      if (present.count(id) != 0) continue;
      ++arrived;
      const double z = kHalf + kEdge * level;
      Obj pose = as_cone ? cone(id, x, y, z) : cube(id, x, y, z);
      present[id] = Part{pose, cycle + 5 + static_cast<std::uint32_t>(rng() % 40)};
      frame.push_back(pose);
    }
    // Parts leave bottom first too: a stack's upper parts then hover, which
    // the graph must also get right. Every few cycles the gripper closes on
    // a part or opens far away.
    if (cycle % 7 == 0) {
      if (!present.empty() && rng() % 2 == 0) {
        auto it = present.begin();
        std::advance(it, static_cast<long>(rng() % present.size()));
        hand = gripper("gripper_1", it->second.pose.p[0], it->second.pose.p[1], it->second.pose.p[2], true);
      } else {
        hand = parked_gripper(false);
      }
      frame.push_back(hand);
    }
    if (cycle == 1) frame.push_back(hand);
    const StepResult r = sut.step(frame, leaving);
    ASSERT_EQ(r.stats.rejected_total(), 0u) << "cycle " << cycle;
    ASSERT_EQ(r.stats.removals_unknown, 0u) << "cycle " << cycle;
    ASSERT_EQ(r.stats.pool_full, 0u) << "cycle " << cycle;
    ASSERT_EQ(r.stats.objects_removed, leaving.size());
    ASSERT_EQ(sut.state().object_count(), present.size() + 1);
    max_present = std::max<std::uint32_t>(max_present, static_cast<std::uint32_t>(present.size()));
    if (cycle % 25 == 0 || (arrived >= kParts && present.size() < 3)) {
      std::vector<Obj> all = {hand};
      for (const auto& [id, p] : present) all.push_back(p.pose);
      ASSERT_EQ(sut.graph(), fresh_graph(all)) << "cycle " << cycle;
      ++checks;
    }
  }
  EXPECT_EQ(sut.graph().size(), 1u) << "only the gripper's open or closed is left";
  EXPECT_EQ(sut.state().object_count(), 1u);
  EXPECT_LE(sut.state().slot_count(), 64u);
  EXPECT_GT(max_present, 20u) << "the cell must have been busy";
  EXPECT_GT(checks, 1000u);
}

}  // namespace
}  // namespace sg::test
