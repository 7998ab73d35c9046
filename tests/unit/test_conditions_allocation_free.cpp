// The proof that the condition fast path allocates nothing after warm-up
// (docs/CONDITIONS.md "The fast path"): the service's use — one reserved
// graph kept by each cycle's changes, 100 watches updated every cycle, a
// compiled query asked — over both thesis tests, counted by the allocation
// probe; and objects coming and going in a reserved graph.

#include <gtest/gtest.h>

#include <array>
#include <thread>

#include "alloc_probe.hpp"
#include "cell_fixture.hpp"
#include "sg/conditions/evaluator.hpp"
#include "sg/conditions/watch.hpp"
#include "sg/explain.hpp"
#include "sg/io/pose_log.hpp"
#include "sg/sim/player.hpp"
#include "sg/sim/scenario.hpp"

namespace sg::test {
namespace {

std::vector<std::vector<PoseSample>> thesis_samples() {
  Expected<CellConfig> cell = load_cell_config(source_config_dir() / "thesis_cell.toml");
  EXPECT_TRUE(cell) << cell.error().message;
  std::vector<io::LogFrame> frames;
  for (const char* name : {"thesis_test1_stacking.toml", "thesis_test2_unstack_tilt.toml"}) {
    Expected<sim::Scenario> sc = sim::load_scenario(source_config_dir() / "scenarios" / name);
    EXPECT_TRUE(sc) << sc.error().message;
    Expected<sim::Player> player = sim::Player::create(std::move(sc).value(), sim::type_geometry_of(*cell));
    EXPECT_TRUE(player) << player.error().message;
    while (!player->done()) {
      frames.emplace_back();
      player->next_frame(frames.back());
    }
  }
  std::vector<std::vector<PoseSample>> samples(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) io::to_samples(frames[i], samples[i]);
  return samples;
}

// 100 conditions over the thesis cell's objects: ground checks, the actions'
// conditions with their parameters bound, queries with variables.
std::vector<std::string> hundred_conditions() {
  const char* objects[] = {"cube_1", "cube_2", "cube_3", "cone_1"};
  std::vector<std::string> out;
  for (const char* a : objects) {
    for (const char* b : objects) {
      if (std::string(a) == b) continue;
      out.push_back(std::string("on_top_of(") + a + ", " + b + ")");
      out.push_back(std::string("holding(gripper_1, ") + a + "), not on_top_of(" + a + ", " + b +
                    "), not exists ?z (on_top_of(?z, " + b + "))");
      out.push_back(std::string("open(gripper_1), on_top_of(") + a + ", " + b + "), not holding(gripper_1, " + a + ")");
    }
    out.push_back(std::string("graspable(") + a + "), not holding(gripper_1, _)");
    out.push_back(std::string("holding(gripper_1, ") + a + "), not held(" + a + ")");
    out.push_back(std::string("upright(") + a + ") or on_a_side(" + a + ")");
  }
  const char* queries[] = {"on_top_of(?x:cube, ?y), on_top_of(?y, ?z), not holding(_, ?x)",
                           "forall ?c:cube (upright(?c))",
                           "exists ?y:cube (on_top_of(?y, ?x:cube))",
                           "holding(?g:gripper, ?x), not exists ?z (on_top_of(?x, ?z))",
                           "graspable(?x), not held(?x)",
                           "close_to(?a, ?b), not on_top_of(?a, ?b)"};
  for (std::size_t i = 0; out.size() < 100; ++i) out.emplace_back(queries[i % std::size(queries)]);
  return out;
}

TEST(AllocationFree, WatchesAndCompiledConditionsAllocateNothing) {
  Cell cell;
  const auto samples = thesis_samples();
  cond::Graph graph(cell.model());
  graph.reserve(64, 1024);
  cond::WatchSet watches(cell.model(), 128);
  const std::vector<std::string> texts = hundred_conditions();
  for (std::size_t i = 0; i < texts.size(); ++i) {
    auto c = cond::parse_condition(texts[i], cell.model());
    ASSERT_TRUE(c) << texts[i];
    ASSERT_TRUE(watches.add("w" + std::to_string(i), std::move(*c)));
  }
  ASSERT_EQ(watches.size(), 100u);
  cond::Evaluator query = *cond::Evaluator::compile(*cond::parse_condition(texts.back(), cell.model()));
  std::uint64_t evaluated = 0, flipped = 0, held = 0, allocations = 0, cycles = 0, object_changes = 0;
  ASSERT_TRUE(probe::canary());
  std::thread cycle_thread([&] {
    std::array<RelationId, 64> changed{};
    const auto cycle = [&](const std::vector<PoseSample>& s) {
      const StepResult r = step(cell.state(), PoseFrame{0, s});
      const bool objects = graph.sync_objects(cell.state());
      graph.apply(r.added, r.removed);
      std::size_t n = 0;
      for (const auto& list : {r.added, r.removed}) {
        for (const Triplet& t : list) {
          if (std::find(changed.begin(), changed.begin() + static_cast<std::ptrdiff_t>(n), t.relation) ==
                  changed.begin() + static_cast<std::ptrdiff_t>(n) &&
              n < changed.size()) {
            changed[n++] = t.relation;
          }
        }
      }
      evaluated += watches.update(graph, std::span(changed.data(), n), objects);
      flipped += watches.flips().size();
      held += query.holds(graph) ? 1 : 0;
      object_changes += objects ? 1 : 0;
    };
    for (const auto& s : samples) cycle(s);  // warm-up: both tests once
    const std::uint64_t before = probe::allocations();
    probe::arm();
    for (int round = 0; round < 3; ++round) {
      for (const auto& s : samples) {
        cycle(s);
        ++cycles;
      }
    }
    probe::disarm();
    allocations = probe::allocations() - before;
  });
  cycle_thread.join();
  EXPECT_EQ(allocations, 0u) << "allocations in " << cycles << " cycles of step, sync, apply, update, holds";
  EXPECT_GT(evaluated, 1000u) << "the watches must be evaluated, or the test proves little";
  EXPECT_GT(flipped, 20u) << "and flip";
  EXPECT_GT(held, 0u);
  EXPECT_EQ(graph.refused(), 0u);
}

// Objects coming and going in a reserved graph (ids taken again as other
// numbers, triplets about them made and dropped), the watches told every time.
TEST(AllocationFree, AReservedGraphsObjectsComingAndGoingAllocateNothing) {
  Cell cell;
  const CellModel& model = cell.model();
  cond::Graph graph(model);
  graph.reserve(32, 256);
  const TypeId cube = *model.find_type("cube");
  const RelationId on = *model.find_relation("on_top_of");
  const RelationId up = *model.find_relation("upright");
  std::vector<std::string> ids;
  for (int i = 0; i < 40; ++i) ids.push_back("cube_" + std::to_string(i));
  cond::WatchSet watches(model, 8);
  ASSERT_TRUE(watches.add("tower", *cond::parse_condition("on_top_of(?x, ?y), on_top_of(?y, ?z)", model)));
  ASSERT_TRUE(watches.add("all_up", *cond::parse_condition("forall ?c:cube (upright(?c))", model)));
  ASSERT_TRUE(watches.add("ground", *cond::parse_condition("on_top_of(cube_3, cube_2)", model)));
  std::uint64_t allocations = 0, flipped = 0;
  const auto round = [&](std::size_t k) {
    const std::string& leaving = ids[k % ids.size()];
    if (const auto o = graph.find(leaving)) graph.remove_object(*o);
    const auto came = graph.add_object(ids[(k + 20) % ids.size()], cube);
    if (came) {
      if (k % 3 != 0) graph.insert(*came, up, *came);
      if (const auto below = graph.find(ids[(k + 19) % ids.size()])) graph.insert(*came, on, *below);
    }
    watches.update(graph, {}, true);
    flipped += watches.flips().size();
  };
  for (std::size_t k = 0; k < 200; ++k) round(k);  // warm-up
  ASSERT_TRUE(probe::canary());
  const std::uint64_t before = probe::allocations();
  probe::arm();
  for (std::size_t k = 200; k < 10'200; ++k) round(k);
  probe::disarm();
  allocations = probe::allocations() - before;
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(flipped, 100u);
  EXPECT_EQ(graph.refused(), 0u);
}

// What sgd's cycle thread does for a failed check's reasons: sg::measure(),
// every relation of the cell on every pair (and attribute) of the thesis
// objects, after each cycle of both thesis tests.
TEST(AllocationFree, TheReasonsMeasuresAllocateNothing) {
  Cell cell;
  const CellModel& model = cell.model();
  const std::vector<std::vector<PoseSample>> samples = thesis_samples();
  ASSERT_FALSE(samples.empty());
  const char* ids[] = {"cube_1", "cube_2", "cube_3", "cone_1", "gripper_1"};
  std::uint64_t measured = 0, allocations = 0;
  const auto cycle = [&](std::size_t k) {
    const std::vector<PoseSample>& frame = samples[k % samples.size()];
    step(cell.state(), PoseFrame{static_cast<std::int64_t>(k), frame});
    for (std::size_t r = 0; r < model.relations().size(); ++r) {
      for (const char* a : ids) {
        for (const char* b : ids) {
          const auto s = cell.state().find_object(a), o = cell.state().find_object(b);
          Measured m;
          if (s && o && measure(cell.state(), RelationId(static_cast<std::uint16_t>(r)), *s, *o, m)) ++measured;
        }
      }
    }
  };
  for (std::size_t k = 0; k < 50; ++k) cycle(k);  // warm-up
  ASSERT_TRUE(probe::canary());
  const std::uint64_t before = probe::allocations();
  probe::arm();
  for (std::size_t k = 50; k < samples.size() + 50; ++k) cycle(k);
  probe::disarm();
  allocations = probe::allocations() - before;
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(measured, samples.size() * 10);  // pairs and attributes measured, not refused
}

}  // namespace
}  // namespace sg::test
