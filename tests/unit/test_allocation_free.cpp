// The proof that the cycle allocates nothing (issue: real time, proved): the
// allocation probe, shown to see a deliberate allocation, counts zero on the
// cycle thread over more than 10,000 steady-state cycles of scenes that use
// every built-in plugin — stacking, unstacking, holding, tilting, close_to
// enabled, pose noise — and, with memory locked, zero new minor page faults.

#include <gtest/gtest.h>
#include <sys/mman.h>

#include <thread>

#include "alloc_probe.hpp"
#include "cell_fixture.hpp"
#include "sg/io/pose_log.hpp"
#include "sg/sim/player.hpp"
#include "sg/sim/scenario.hpp"

namespace sg::test {
namespace {

// Every frame of a scenario, with noise, made before anything is measured.
std::vector<io::LogFrame> frames_of(const std::string& scenario, std::uint64_t seed) {
  Expected<sim::Scenario> sc = sim::load_scenario(source_config_dir() / "scenarios" / scenario);
  EXPECT_TRUE(sc) << sc.error().message;
  sc->noise_pos = 0.001;
  sc->noise_rot = 0.0087;
  sc->seed = seed;
  Expected<CellConfig> cell = load_cell_config(source_config_dir() / "thesis_cell.toml");
  Expected<sim::Player> player = sim::Player::create(std::move(sc).value(), sim::type_geometry_of(*cell));
  EXPECT_TRUE(player) << player.error().message;
  std::vector<io::LogFrame> frames;
  while (!player->done()) {
    frames.emplace_back();
    player->next_frame(frames.back());
  }
  return frames;
}

struct Measured {
  std::uint64_t cycles = 0;
  std::uint64_t allocations = 0;
  std::uint64_t minor_faults = 0;
  std::uint64_t changes = 0;
  bool pending_seen = false;
  std::set<std::string> relations_seen;
};

TEST(AllocationFree, TheProbeSeesADeliberateAllocation) { EXPECT_TRUE(probe::canary()); }

class SteadyState : public ::testing::TestWithParam<bool> {};

TEST_P(SteadyState, TenThousandCyclesAllocateNothing) {
  const bool lock_memory = GetParam();
  // close_to enabled (2 cm), so that every built-in plugin decides something.
  std::string text = shipped_thesis_text();
  text.replace(text.find("distance_m = 0.0 "), 17, "distance_m = 0.02");
  // Dwells on, so that the pending runs (made, ended, settled) are measured too.
  if (text.find("[dwell]") == std::string::npos) text += "\n[dwell]\ndefault_ms = 30\nopen = 0\nclosed = 0\n";
  Cell cell(text, true);
  std::vector<io::LogFrame> frames = frames_of("thesis_test1_stacking.toml", 1);
  for (auto& f : frames_of("thesis_test2_unstack_tilt.toml", 2)) frames.push_back(std::move(f));
  std::vector<std::vector<PoseSample>> samples(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) io::to_samples(frames[i], samples[i]);

  ASSERT_TRUE(probe::canary()) << "the probe must see allocations for its zero to mean anything";
  Measured run;
  std::string lock_error;
  std::thread cycle_thread([&] {
    auto cycle = [&](const std::vector<PoseSample>& s) {
      return step(cell.state(), PoseFrame{0, s});
    };
    for (const auto& s : samples) cycle(s);  // warm-up: every scene once
    if (lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      lock_error = std::strerror(errno);
      return;
    }
    const std::uint64_t faults = probe::minor_faults();
    const std::uint64_t before = probe::allocations();
    probe::arm();
    while (run.cycles < 10'000) {
      for (const auto& s : samples) {
        const StepResult r = cycle(s);
        ++run.cycles;
        run.changes += r.changed;
        run.pending_seen = run.pending_seen || r.stats.pending > 0;
      }
    }
    probe::disarm();
    run.allocations = probe::allocations() - before;
    run.minor_faults = probe::minor_faults() - faults;
    if (lock_memory) munlockall();
  });
  cycle_thread.join();
  if (!lock_error.empty()) GTEST_SKIP() << "mlockall refused here: " << lock_error;

  EXPECT_GE(run.cycles, 10'000u);
  EXPECT_EQ(run.allocations, 0u) << "allocations on the cycle thread in " << run.cycles << " cycles";
  if (lock_memory) {
    EXPECT_EQ(run.minor_faults, 0u) << "minor page faults with memory locked";
  }
  EXPECT_GT(run.changes, 20u) << "the scenes must change the graph, or the test proves little";
  EXPECT_TRUE(run.pending_seen) << "triplets waited out their dwell";
  // Every built-in plugin took part.
  std::set<std::string> relations;
  for (const auto& fact : cell.graph()) relations.insert(fact.substr(fact.find(' ') + 1, fact.find(' ', fact.find(' ') + 1) - fact.find(' ') - 1));
  EXPECT_TRUE(relations.count("on_top_of") && relations.count("close_to") && relations.count("upright") &&
              relations.count("open") && relations.count("blocked"))
      << "relations in the final graph";
}

// Objects leaving and coming (ids back as other types, slots reused) cost no
// allocation either: 10,000 cycles, each removing one part and bringing one.
TEST(AllocationFree, PartsLeavingAndComingAllocateNothing) {
  Cell cell;
  constexpr int kIds = 40;
  std::vector<std::string> ids;
  for (int i = 0; i < kIds; ++i) ids.push_back("part_" + std::to_string(i));
  // Frame k brings ids[k % kIds] (a cube on the table or a cone on a cube,
  // by turns) and removes the one that came 20 frames before.
  struct Frame {
    std::vector<PoseSample> samples;
    std::vector<std::string_view> removed;
  };
  std::vector<Frame> frames(2 * kIds);
  for (int k = 0; k < 2 * kIds; ++k) {
    const int place = k % kIds;
    const bool cone = (k / kIds) % 2 == 1;
    const std::string_view type = cone ? "cone" : "cube";
    frames[k].samples.push_back(
        PoseSample{ids[place], type, {0.1 * (place % 20), place < 20 ? 0.0 : 0.1, 0.025}, {0, 0, 0, 1}, -1});
    frames[k].removed.push_back(ids[(k + 2 * kIds - 20) % kIds]);
  }
  const std::vector<PoseSample> hand = {PoseSample{"gripper_1", "gripper", {0.5, 0.5, 0.5}, {0, 0, 0, 1}, 0}};
  ASSERT_TRUE(probe::canary());
  std::uint64_t allocations = 0, removed = 0, cycles = 0;
  std::thread cycle_thread([&] {
    step(cell.state(), PoseFrame{0, hand});
    for (int round = 0; round < 2; ++round) {  // warm-up: every frame once
      for (const Frame& f : frames) step(cell.state(), PoseFrame{0, f.samples, f.removed});
    }
    const std::uint64_t before = probe::allocations();
    probe::arm();
    while (cycles < 10'000) {
      for (const Frame& f : frames) {
        removed += step(cell.state(), PoseFrame{0, f.samples, f.removed}).stats.objects_removed;
        ++cycles;
      }
    }
    probe::disarm();
    allocations = probe::allocations() - before;
  });
  cycle_thread.join();
  EXPECT_EQ(allocations, 0u) << "allocations on the cycle thread in " << cycles << " cycles";
  EXPECT_EQ(removed, cycles) << "every cycle must remove a part, or the test proves little";
  EXPECT_EQ(cell.state().object_count(), 21u);
}

std::string lock_name(const ::testing::TestParamInfo<bool>& p) { return p.param ? "Locked" : "Unlocked"; }
INSTANTIATE_TEST_SUITE_P(MemoryLockedOrNot, SteadyState, ::testing::Values(false, true), lock_name);

}  // namespace
}  // namespace sg::test
