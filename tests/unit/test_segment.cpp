// demo::segment() on event streams written by hand (docs/DEMONSTRATION.md
// "Segmentation"): where actions begin and end, flicker, settling, bursts
// without a gripper, and the effects restricted to the objects touched.

#include <gtest/gtest.h>

#include "sg/demonstration/segment.hpp"

namespace sg::demo {
namespace {

constexpr std::int64_t kMs = 1'000'000;

NamedTriplet t(std::string s, std::string r, std::string o = "") {
  if (o.empty()) o = s;
  return {std::move(s), std::move(r), std::move(o)};
}

GraphEvent at(std::int64_t ms, std::vector<NamedTriplet> added, std::vector<NamedTriplet> removed = {}) {
  return {ms * kMs, std::move(added), std::move(removed)};
}

SegmentOptions options() { return {500 * kMs, 100 * kMs, "holding"}; }

// A pick and place: the gripper closes and holds cube_1 at 1 s, cube_1
// lands on cube_2 at 2 s, the gripper lets go at 3 s and opens; the graph
// then settles.
std::vector<GraphEvent> pick_and_place(std::int64_t start_ms) {
  return {
      at(start_ms, {t("gripper_1", "holding", "cube_1"), t("gripper_1", "closed")}, {t("gripper_1", "open")}),
      at(start_ms + 1000, {t("cube_1", "on_top_of", "cube_2")}, {t("cube_2", "graspable")}),
      at(start_ms + 2000, {t("gripper_1", "open")}, {t("gripper_1", "holding", "cube_1"), t("gripper_1", "closed")}),
  };
}

std::vector<GraphEvent> initial() {
  return {at(0, {t("gripper_1", "open"), t("cube_1", "upright"), t("cube_2", "upright"), t("cube_2", "graspable"),
                 t("cube_3", "upright")})};
}

std::vector<GraphEvent> join(std::vector<GraphEvent> a, const std::vector<GraphEvent>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

TEST(SegmentEvents, AnActionRunsFromTheGraspUntilTheGraphSettlesAfterTheRelease) {
  std::vector<GraphEvent> events = join(initial(), pick_and_place(1000));
  // After the release, cube_1 becomes stacked 300 ms later (within the
  // settle time): still this action. cube_3 tips over 2 s later, with no
  // gripper holding: no action.
  events.push_back(at(3300, {t("cube_1", "stacked")}));
  events.push_back(at(5300, {t("cube_3", "on_a_side")}, {t("cube_3", "upright")}));
  const Segmentation s = segment(events, options());
  EXPECT_EQ(s.initial.size(), 5u);
  ASSERT_EQ(s.actions.size(), 1u);
  const Action& a = s.actions[0];
  EXPECT_EQ(a.start_ns, 1000 * kMs);
  EXPECT_EQ(a.end_ns, 3300 * kMs);
  EXPECT_EQ(a.gripper, "gripper_1");
  EXPECT_EQ(a.held, "cube_1");
  EXPECT_EQ(a.objects, (std::vector<std::string>{"cube_1", "cube_2"}));
  EXPECT_EQ(a.before, s.initial);
  // Its effects are its objects' only: not the gripper's (it is open again).
  EXPECT_EQ(a.added, (std::vector<NamedTriplet>{t("cube_1", "on_top_of", "cube_2"), t("cube_1", "stacked")}));
  EXPECT_EQ(a.deleted, (std::vector<NamedTriplet>{t("cube_2", "graspable")}));
  EXPECT_EQ(a.after.count(t("cube_3", "upright")), 1u);  // the graph when it settled
}

TEST(SegmentEvents, TwoActionsAreTwoGraspsWithASettledGraphBetween) {
  std::vector<GraphEvent> second = {
      at(6000, {t("gripper_1", "holding", "cube_3"), t("gripper_1", "closed")}, {t("gripper_1", "open")}),
      at(7000, {t("cube_3", "on_top_of", "cube_1")}),
      at(8000, {t("gripper_1", "open")}, {t("gripper_1", "holding", "cube_3"), t("gripper_1", "closed")}),
  };
  const Segmentation s = segment(join(join(initial(), pick_and_place(1000)), second), options());
  ASSERT_EQ(s.actions.size(), 2u);
  EXPECT_EQ(s.actions[0].held, "cube_1");
  EXPECT_EQ(s.actions[1].held, "cube_3");
  EXPECT_EQ(s.actions[1].objects, (std::vector<std::string>{"cube_1", "cube_3"}));
  EXPECT_EQ(s.actions[1].before, s.actions[0].after);
  EXPECT_EQ(s.actions[1].added, (std::vector<NamedTriplet>{t("cube_3", "on_top_of", "cube_1")}));
}

TEST(SegmentEvents, ARegraspBeforeTheGraphSettlesIsTheSameAction) {
  std::vector<GraphEvent> events = join(initial(), pick_and_place(1000));
  // 200 ms after letting go, the gripper takes cube_1 again (it slipped).
  events.push_back(at(3200, {t("gripper_1", "holding", "cube_1"), t("gripper_1", "closed")}, {t("gripper_1", "open")}));
  events.push_back(at(4000, {t("gripper_1", "open")}, {t("gripper_1", "holding", "cube_1"), t("gripper_1", "closed")}));
  const Segmentation s = segment(events, options());
  ASSERT_EQ(s.actions.size(), 1u);
  EXPECT_EQ(s.actions[0].end_ns, 4000 * kMs);
}

TEST(SegmentEvents, FlickerIsDroppedAndCounted) {
  std::vector<GraphEvent> events = join(initial(), pick_and_place(1000));
  // cube_1 touches cube_3 for 40 ms on the way: flicker.
  events.insert(events.begin() + 2, at(1500, {t("cube_1", "on_top_of", "cube_3")}));
  events.insert(events.begin() + 3, at(1540, {}, {t("cube_1", "on_top_of", "cube_3")}));
  const Segmentation s = segment(events, options());
  EXPECT_EQ(s.flicker_dropped, 2u);
  ASSERT_EQ(s.actions.size(), 1u);
  EXPECT_EQ(s.actions[0].objects, (std::vector<std::string>{"cube_1", "cube_2"}));  // not cube_3
  // Held longer than the flicker time, it is a change like any other.
  std::size_t dropped = 0;
  EXPECT_EQ(drop_flicker(events, 30 * kMs, dropped).size(), events.size());
  EXPECT_EQ(dropped, 0u);
}

TEST(SegmentEvents, WithoutAGripperEachBurstBetweenSettledGraphsIsAnAction) {
  std::vector<GraphEvent> events = {
      at(0, {t("cube_1", "upright"), t("cube_2", "upright")}),
      at(100, {t("cube_3", "upright")}),  // still coming up: the initial state
      // A person puts cube_1 on cube_2 (two changes, 200 ms apart)...
      at(2000, {t("cube_1", "on_top_of", "cube_2")}),
      at(2200, {t("cube_1", "stacked")}),
      // ... and later knocks cube_3 over.
      at(5000, {t("cube_3", "on_a_side")}, {t("cube_3", "upright")}),
  };
  const Segmentation s = segment(events, options());
  EXPECT_EQ(s.initial.size(), 3u);
  ASSERT_EQ(s.actions.size(), 2u);
  EXPECT_TRUE(s.actions[0].gripper.empty());
  EXPECT_EQ(s.actions[0].start_ns, 2000 * kMs);
  EXPECT_EQ(s.actions[0].end_ns, 2200 * kMs);
  EXPECT_EQ(s.actions[0].objects, (std::vector<std::string>{"cube_1", "cube_2"}));
  EXPECT_EQ(s.actions[1].objects, (std::vector<std::string>{"cube_3"}));
  EXPECT_EQ(s.actions[1].deleted, (std::vector<NamedTriplet>{t("cube_3", "upright")}));
}

TEST(SegmentEvents, NoEventsNoActionAndAnOpenActionEndsWithTheDemonstration) {
  EXPECT_TRUE(segment({}, options()).actions.empty());
  std::vector<GraphEvent> events = initial();
  events.push_back(pick_and_place(1000)[0]);  // grasped, never let go
  const Segmentation s = segment(events, options());
  ASSERT_EQ(s.actions.size(), 1u);
  EXPECT_EQ(s.actions[0].end_ns, 1000 * kMs);
  EXPECT_TRUE(s.actions[0].after.count(t("gripper_1", "holding", "cube_1")) != 0);
}

}  // namespace
}  // namespace sg::demo
