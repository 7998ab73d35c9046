// Time hysteresis (docs/SEMANTICS.md "Dwell"): a relation's triplet comes
// only once its create test has passed at every cycle over its dwell, and
// goes only once its destroy test has failed at every cycle over it; a
// cycle that breaks the run starts it again. Pending tests are evaluated
// every cycle whether or not their objects move. Through the real plugins
// and step().

#include <gtest/gtest.h>

#include <random>

#include "cell_fixture.hpp"

namespace sg::test {
namespace {

using Graph = std::set<std::string>;

constexpr double kEdge = 0.05;  // thesis cube
constexpr double kHalf = kEdge / 2;

// The thesis cell (10 ms period) with a 50 ms dwell on every relation but
// the gripper's flag: 5 cycles after the first that decides.
const std::string kDwell50 = "[dwell]\ndefault_ms = 50\nopen = 0\nclosed = 0\n";

Obj parked() { return gripper("gripper_1", 0.4, 0.4, 0.4, false); }
Obj base() { return cube("cube_2", 0, 0, kHalf); }
Obj resting() { return cube("cube_1", 0, 0, kHalf + kEdge); }
Obj lifted() { return cube("cube_1", 0, 0, kHalf + kEdge + 0.1); }

Obj apart() { return cube("cube_1", 0.3, 0, kHalf); }

// Objects enter the graph a dwell after they appear; the tests below start
// from a cell whose objects have entered.
void enter(Cell& sut, const std::vector<Obj>& objects) {
  for (std::uint32_t k = 0; k <= sut.state().entry_cycles(); ++k) sut.step(objects);
}

TEST(Dwell, ANewObjectEntersADwellAfterItAppearsWithEverythingAtOnce) {
  Cell sut(kDwell50);
  EXPECT_EQ(sut.state().entry_cycles(), 5u) << "the longest dwell";
  const std::vector<Obj> tower = {parked(), base(), resting(), cube("cube_3", 0, 0, kHalf + 2 * kEdge)};
  for (int k = 1; k <= 5; ++k) {
    const StepResult r = sut.step(tower);
    EXPECT_FALSE(r.changed) << "cycle " << k;
    EXPECT_TRUE(sut.graph().empty()) << "cycle " << k;
  }
  const StepResult r = sut.step(tower);
  EXPECT_TRUE(r.changed);
  Cell immediate;
  immediate.step(tower);
  EXPECT_EQ(sut.graph(), immediate.graph()) << "in one record: the graph the cell without dwells has at once";
  EXPECT_EQ(sut.names(r.added), immediate.graph());
  for (int k = 0; k < 20; ++k) EXPECT_FALSE(sut.step(tower).changed);
  // An object arriving later waits its own entry; the others go on.
  for (int k = 1; k <= 5; ++k) {
    sut.step({cube("cube_4", 0.3, 0, kHalf)});
    EXPECT_FALSE(sut.graph().count("cube_4 upright")) << "cycle " << k;
  }
  sut.step({});
  EXPECT_TRUE(sut.graph().count("cube_4 upright"));
}

TEST(Dwell, ATripletComesOnceItsTestHasHeldForTheDwellEvenWhenNothingMoves) {
  Cell sut(kDwell50);
  EXPECT_EQ(sut.state().dwell_cycles(*sut.model().find_relation("on_top_of")), 5u);
  EXPECT_EQ(sut.state().dwell_cycles(*sut.model().find_relation("open")), 0u);
  EXPECT_EQ(sut.state().dwell_cycles(*sut.model().find_relation("stacked")), 0u) << "derived: never";
  enter(sut, {parked(), base(), apart()});
  ASSERT_TRUE(sut.graph().count("gripper_1 open") && sut.graph().count("cube_1 upright"));
  StepResult r = sut.step({resting()});
  EXPECT_FALSE(sut.graph().count("cube_1 on_top_of cube_2"));
  EXPECT_EQ(r.stats.pending, 1u);
  // The same poses again: nothing moves, the pending test is still run.
  for (int k = 2; k <= 5; ++k) {
    r = sut.step({parked(), base(), resting()});
    EXPECT_FALSE(sut.graph().count("cube_1 on_top_of cube_2")) << "cycle " << k;
    EXPECT_EQ(r.stats.changed_objects, 0u);
  }
  r = sut.step({});  // no sample at all: the object keeps its pose, the run goes on
  EXPECT_TRUE(sut.graph().count("cube_1 on_top_of cube_2")) << "cycle 6: 50 ms after the first";
  EXPECT_TRUE(sut.graph().count("cube_1 stacked")) << "a derived attribute follows in the same cycle";
  EXPECT_EQ(sut.graph(), [] {
    Cell immediate;
    immediate.step({parked(), base(), resting()});
    return immediate.graph();
  }()) << "the graph the cell without a dwell has at once";
  EXPECT_EQ(r.stats.pending, 0u);
}

TEST(Dwell, ATripletGoesOnceItsDestroyTestHasFailedForTheDwell) {
  Cell sut(kDwell50);
  enter(sut, {parked(), base(), resting()});
  ASSERT_TRUE(sut.graph().count("cube_1 on_top_of cube_2"));
  sut.step({lifted()});
  for (int k = 2; k <= 5; ++k) {
    sut.step({});
    EXPECT_TRUE(sut.graph().count("cube_1 on_top_of cube_2")) << "cycle " << k << " of the lift";
    EXPECT_TRUE(sut.graph().count("cube_1 stacked"));
  }
  const StepResult r = sut.step({});
  EXPECT_FALSE(sut.graph().count("cube_1 on_top_of cube_2"));
  EXPECT_FALSE(sut.graph().count("cube_1 stacked")) << "the derived attribute goes with it";
  const Graph removed = sut.names(r.removed);
  EXPECT_TRUE(removed.count("cube_1 on_top_of cube_2") && removed.count("cube_1 stacked"));
}

// cube_1 rests on cube_2 or hangs 10 cm above it, at random, cycle by cycle
// (runs of every length around the dwell). The graph must follow the rule
// computed here from the sequence alone: present once resting has lasted
// dwell + 1 cycles in a row (the test held for the dwell), absent once
// lifted has.
TEST(Dwell, EveryRunShorterThanTheDwellIsIgnoredAndEveryLongerOneCounts) {
  for (const int dwell_ms : {20, 50, 100}) {
    Cell sut("[dwell]\ndefault_ms = " + std::to_string(dwell_ms) + "\nopen = 0\nclosed = 0\n");
    const int dwell = dwell_ms / 10;
    std::mt19937 rng(static_cast<unsigned>(dwell_ms));
    std::uniform_int_distribution<int> run_length(1, 2 * dwell + 2);
    enter(sut, {parked(), base(), lifted()});
    bool present = false, rest = true;
    int run = 0, changes = 0, cycle = 0;
    while (cycle < 3000) {
      rest = !rest;
      const int n = run_length(rng);
      run = 0;
      for (int k = 0; k < n && cycle < 3000; ++k, ++cycle) {
        const StepResult r = sut.step({parked(), base(), rest ? resting() : lifted()});
        ++run;
        if (present != rest && run >= dwell + 1) {
          present = rest;
          ++changes;
        }
        ASSERT_EQ(sut.graph().count("cube_1 on_top_of cube_2") == 1, present)
            << "dwell " << dwell_ms << " ms, cycle " << cycle << ", run of " << run << (rest ? " resting" : " lifted");
        ASSERT_EQ(sut.graph().count("cube_1 stacked") == 1, present);
        ASSERT_EQ(r.stats.pending_full, 0u);
      }
    }
    EXPECT_GT(changes, 50) << "the sequence must cross the rule both ways, often";
  }
}

TEST(Dwell, ARunEndsWhenItsObjectMovesOutOfReach) {
  Cell sut(kDwell50);
  enter(sut, {parked(), base(), apart()});
  for (int k = 0; k < 3; ++k) sut.step({parked(), base(), resting()});
  // Far away: no broadphase pair brings the pending test back, settle() must.
  for (int k = 0; k < 10; ++k) {
    sut.step({parked(), base(), cube("cube_1", 1.5, 0, kHalf)});
    EXPECT_FALSE(sut.graph().count("cube_1 on_top_of cube_2")) << "cycle " << k << " away";
  }
}

TEST(Dwell, TheDwellCountsCyclesOfThePeriodTheCellIsSteppedAt) {
  Cell sut(kDwell50);
  const RelationId on_top_of = *sut.model().find_relation("on_top_of");
  sut.state().set_period_ns(25'000'000);  // sg eval --period-ms 25
  EXPECT_EQ(sut.state().dwell_cycles(on_top_of), 2u) << "ceil(50 / 25)";
  sut.state().set_period_ns(15'000'000);
  EXPECT_EQ(sut.state().dwell_cycles(on_top_of), 4u) << "ceil(50 / 15)";
  sut.state().set_period_ns(1'000'000);
  EXPECT_EQ(sut.state().dwell_cycles(on_top_of), 50u);
  sut.state().set_period_ns(100'000'000);
  EXPECT_EQ(sut.state().dwell_cycles(on_top_of), 1u) << "a dwell shorter than a period still waits one";
  sut.state().set_period_ns(25'000'000);
  EXPECT_EQ(sut.state().entry_cycles(), 2u);
  enter(sut, {parked(), base(), apart()});
  for (int k = 0; k < 2; ++k) sut.step({parked(), base(), resting()});
  EXPECT_FALSE(sut.graph().count("cube_1 on_top_of cube_2"));
  sut.step({});
  EXPECT_TRUE(sut.graph().count("cube_1 on_top_of cube_2"));
}

TEST(Dwell, ExclusiveAttributesNeverCoexistWhileTheyWait) {
  Cell sut(kDwell50);
  const Obj upright = cube("cube_1", 0.2, 0, kHalf);
  const Obj on_side = cube("cube_1", 0.2, 0, kHalf, rpy_deg(90, 0, 0));
  enter(sut, {parked(), upright});
  ASSERT_TRUE(sut.graph().count("cube_1 upright"));
  bool seen_side = false;
  for (int k = 0; k < 10; ++k) {
    sut.step({parked(), on_side});
    const Graph g = sut.graph();
    EXPECT_FALSE(g.count("cube_1 upright") && g.count("cube_1 on_a_side")) << "cycle " << k;
    seen_side = seen_side || g.count("cube_1 on_a_side");
  }
  EXPECT_TRUE(seen_side);
  EXPECT_FALSE(sut.graph().count("cube_1 upright"));
}

TEST(Dwell, AnObjectThatLeavesTakesItsPendingTripletsWithIt) {
  Cell sut(kDwell50);
  enter(sut, {parked(), base(), apart()});
  sut.step({parked(), base(), resting()});
  ASSERT_GT(sut.state().pending_count(), 0u);
  sut.step({}, {"cube_1", "cube_2"});
  EXPECT_EQ(sut.state().pending_count(), 0u);
  // The ids come back elsewhere, apart: nothing of the old runs is made.
  for (int k = 0; k < 8; ++k) sut.step({cube("cube_1", 0.3, 0, kHalf), cube("cube_2", -0.3, 0, kHalf)});
  EXPECT_FALSE(sut.graph().count("cube_1 on_top_of cube_2"));
  EXPECT_TRUE(sut.graph().count("cube_1 upright"));
}

TEST(Dwell, WithNoRoomToWaitAChangeIsMadeAtOnceAndCounted) {
  // capacity.triplets = 10: room for 20 waiting. 24 cubes enter on their
  // sides (10 fit the pool), then all turn upright in one cycle: 10 runs to
  // remove and 24 to add ask for room.
  std::string toml = immediate_thesis_text();
  const std::string capacity = "objects = 64\ntriplets = 1024";
  ASSERT_NE(toml.find(capacity), std::string::npos);
  toml.replace(toml.find(capacity), capacity.size(), "objects = 32\ntriplets = 10");
  Cell sut(toml + "\n" + kDwell50, /*replace=*/true);
  std::vector<Obj> lying, standing;
  for (int i = 0; i < 24; ++i) {
    const double x = 0.1 * (i % 6), y = 0.1 * (i / 6) - 0.5;
    lying.push_back(cube("cube_" + std::to_string(i + 1), x, y, kHalf, rpy_deg(90, 0, 0)));
    standing.push_back(cube("cube_" + std::to_string(i + 1), x, y, kHalf));
  }
  enter(sut, lying);
  const StepResult r = sut.step(standing);
  EXPECT_GT(r.stats.pending_full, 0u);
  EXPECT_LE(r.stats.pending, 20u);
  std::uint32_t full = r.stats.pool_full;
  for (int k = 0; k < 6; ++k) full += sut.step({}).stats.pool_full;
  EXPECT_GT(full, 0u) << "the pool is as full as the set";
  for (const std::string& fact : sut.graph()) EXPECT_EQ(fact.find("on_a_side"), std::string::npos) << fact;
  EXPECT_EQ(sut.state().pending_count(), 0u);
}

TEST(Dwell, ConfigErrorsNameTheFieldAndLine) {
  const std::string thesis = immediate_thesis_text();
  struct Case {
    const char* patch;
    const char* says;
  };
  for (const Case c : {Case{"[dwell]\non_top_off = 50\n", "dwell.on_top_off: unknown relation 'on_top_off' (did you mean 'on_top_of'?)"},
                       Case{"[dwell]\nstacked = 50\n", "dwell.stacked: 'stacked' is a derived attribute"},
                       Case{"[dwell]\ndefault_ms = -5\n", "dwell.default_ms: expected a value in [0, "},
                       Case{"[dwell]\nupright = \"long\"\n", "dwell.upright: expected a number"}}) {
    const Expected<CellModel> m = build_model(thesis + "\n" + c.patch);
    ASSERT_FALSE(m) << c.patch;
    EXPECT_NE(m.error().message.find(c.says), std::string::npos) << m.error().message;
    EXPECT_NE(m.error().message.find("test_cell.toml:"), std::string::npos) << m.error().message;
  }
  const Expected<CellModel> zero = build_model(thesis + "\n[dwell]\nstacked = 0\n");
  EXPECT_TRUE(zero) << "0 on a derived attribute says what is true";
}

}  // namespace
}  // namespace sg::test
