// demo::segment() on event streams written by hand (docs/DEMONSTRATION.md
// "Segmentation"): where actions begin and end, flicker, settling, bursts
// without a gripper, and the effects restricted to the objects touched; and
// demo::Segmenter, the same cut as events come (sg segment --cell).

#include <gtest/gtest.h>

#include <random>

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

SegmentOptions options() { return {500 * kMs, 100 * kMs, "holding", {}}; }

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

bool same(const Action& a, const Action& b) {
  return a.start_ns == b.start_ns && a.end_ns == b.end_ns && a.gripper == b.gripper && a.held == b.held &&
         a.objects == b.objects && a.before == b.before && a.after == b.after && a.added == b.added &&
         a.deleted == b.deleted;
}

TEST(SegmentLive, AnActionIsHandedOutOnceSettledAndPastTheFlickerTime) {
  Segmenter cut(options());
  for (const GraphEvent& e : join(initial(), pick_and_place(1000))) cut.add(e);
  // Released at 3 s: while the graph may yet change (settle 500 ms) or a
  // change be undone (flicker 100 ms), the action is not over.
  EXPECT_TRUE(cut.advance(3000 * kMs).empty());
  EXPECT_TRUE(cut.advance(3550 * kMs).empty());
  EXPECT_TRUE(cut.in_action());
  const std::vector<Action> over = cut.advance(3600 * kMs);
  ASSERT_EQ(over.size(), 1u);
  EXPECT_EQ(over[0].held, "cube_1");
  EXPECT_EQ(over[0].end_ns, 3000 * kMs);
  EXPECT_TRUE(cut.advance(10'000 * kMs).empty());  // handed out once
  EXPECT_TRUE(cut.finish().empty());
}

TEST(SegmentLive, AHeldObjectKeepsTheActionOpenHoweverLong) {
  Segmenter cut(options());
  for (const GraphEvent& e : initial()) cut.add(e);
  cut.add(pick_and_place(1000)[0]);
  EXPECT_TRUE(cut.advance(60'000 * kMs).empty());
  EXPECT_TRUE(cut.in_action());
  ASSERT_EQ(cut.finish().size(), 1u);  // the stream ended: the action with it
}

TEST(SegmentLive, FollowingACellStartsFromItsGraph) {
  Segmenter cut(options());
  cut.start_from({t("gripper_1", "open"), t("cube_1", "upright"), t("cube_2", "upright"), t("cube_2", "graspable")});
  // The grasp comes 10 ms after following began: an action, not the first burst.
  std::vector<GraphEvent> events = pick_and_place(10);
  for (const GraphEvent& e : events) cut.add(e);
  const std::vector<Action> over = cut.advance(5000 * kMs);
  ASSERT_EQ(over.size(), 1u);
  EXPECT_EQ(over[0].start_ns, 10 * kMs);
  EXPECT_EQ(over[0].deleted, (std::vector<NamedTriplet>{t("cube_2", "graspable")}));
  EXPECT_EQ(cut.initial().size(), 4u);
}

TEST(SegmentLive, AGripperIsKnownByItsTypeBeforeItsFirstHolding) {
  // Something falls before any grasp: in a gripper cell that is no action.
  std::vector<GraphEvent> events = initial();
  events.push_back(at(2000, {t("cube_3", "on_a_side")}, {t("cube_3", "upright")}));
  SegmentOptions o = options();
  Segmenter bursts(o);
  o.grippers = {"gripper_1"};  // of a gripper type
  Segmenter grasps(o);
  for (const GraphEvent& e : events) {
    bursts.add(e);
    grasps.add(e);
  }
  EXPECT_EQ(bursts.finish().size(), 1u);
  EXPECT_TRUE(grasps.finish().empty());
}

// Random streams (grasps, releases, stacking, flicker of every length
// around the flicker time, pauses around the settle time) cut live, with
// advance() at random times between the events, give what segment() gives
// the whole stream.
TEST(SegmentLive, CutsRandomStreamsAsTheWholeStreamIsCut) {
  std::mt19937 rng(7);
  std::size_t actions = 0, flicker = 0;
  const std::vector<std::string> cubes = {"cube_1", "cube_2", "cube_3", "cube_4"};
  for (int round = 0; round < 300; ++round) {
    const bool with_gripper = round % 4 != 0;
    std::vector<GraphEvent> events = initial();
    std::set<NamedTriplet> g;
    for (const NamedTriplet& x : events[0].added) g.insert(x);
    std::int64_t now = 0;
    const int n = std::uniform_int_distribution<int>(0, 25)(rng);
    for (int i = 0; i < n; ++i) {
      now += std::uniform_int_distribution<std::int64_t>(0, 700)(rng) * kMs;
      GraphEvent e{now, {}, {}};
      const int what = std::uniform_int_distribution<int>(0, 3)(rng);
      const NamedTriplet hold = t("gripper_1", "holding", cubes[static_cast<std::size_t>(i) % cubes.size()]);
      NamedTriplet x = what == 0 && with_gripper ? hold
                       : t(cubes[std::uniform_int_distribution<std::size_t>(0, 1)(rng)], what == 1 ? "stacked" : "on_top_of",
                           cubes[std::uniform_int_distribution<std::size_t>(1, 2)(rng)]);
      if (x.relation == "stacked") x.object = x.subject;
      if (x.relation == "holding") {
        // One thing held at a time: let go of what is held first.
        for (auto it = g.begin(); it != g.end();) {
          if (it->relation == "holding") {
            e.removed.push_back(*it);
            it = g.erase(it);
          } else {
            ++it;
          }
        }
        if (std::find(e.removed.begin(), e.removed.end(), x) == e.removed.end()) {
          e.added.push_back(x);
          g.insert(x);
        }
      } else if (g.erase(x) != 0) {
        e.removed.push_back(x);
      } else {
        e.added.push_back(x);
        g.insert(x);
      }
      if (!e.added.empty() || !e.removed.empty()) events.push_back(std::move(e));
    }
    const Segmentation whole = segment(events, options());
    std::set<std::string> grippers;
    for (const GraphEvent& e : events) {
      for (const NamedTriplet& x : e.added) {
        if (x.relation == "holding") grippers.insert(x.subject);
      }
    }
    SegmentOptions o = options();
    o.grippers = grippers;
    Segmenter cut(o);
    std::vector<Action> live;
    std::int64_t clock = 0;
    for (const GraphEvent& e : events) {
      while (clock < e.t_ns) {
        for (Action& a : cut.advance(clock)) live.push_back(std::move(a));
        clock += std::uniform_int_distribution<std::int64_t>(1, 400)(rng) * kMs;
      }
      cut.add(e);
    }
    for (Action& a : cut.advance(clock)) live.push_back(std::move(a));
    for (Action& a : cut.finish()) live.push_back(std::move(a));
    ASSERT_EQ(live.size(), whole.actions.size()) << "round " << round;
    for (std::size_t i = 0; i < live.size(); ++i) EXPECT_TRUE(same(live[i], whole.actions[i])) << "round " << round << ", action " << i;
    EXPECT_EQ(cut.initial(), whole.initial) << "round " << round;
    EXPECT_EQ(cut.flicker_dropped(), whole.flicker_dropped) << "round " << round;
    actions += live.size();
    flicker += whole.flicker_dropped;
  }
  // The streams had both, plenty.
  EXPECT_GT(actions, 400u);
  EXPECT_GT(flicker, 80u);
}

}  // namespace
}  // namespace sg::demo
