// Acceptance under perception noise (docs/SEMANTICS.md "Dwell", "Noise and
// the pose filter"), on the thesis cell as shipped, end to end (sg-sim ->
// pose log -> sg eval), at fixed seeds: 3 mm / 1.5 deg of Gaussian noise per
// axis, one 5 cm outlier per object per second, 10 % of frames missing each
// object. Every triplet must change exactly as it does without noise, each
// change at most a little later, and nothing else may change.

#include <nlohmann/json.hpp>

#include <algorithm>
#include <map>
#include <sstream>

#include "scenario_run.hpp"

namespace sg::test {
namespace {

const std::string kNoise = "--noise-pos 0.003 --noise-rot 0.02618";
const std::string kFaults = " --outliers 1 --dropout 0.1";

// Each triplet's changes, in order: (time, added?).
using Changes = std::map<std::string, std::vector<std::pair<double, bool>>>;

Changes changes_of(const Evaluation& e) {
  Changes out;
  std::istringstream lines(e.log);
  std::string line;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    const double t = j["t"];
    for (const auto& tr : j["added"]) out[to_fact(tr)].emplace_back(t, true);
    for (const auto& tr : j["removed"]) out[to_fact(tr)].emplace_back(t, false);
  }
  return out;
}

// The delays of `noisy` behind `clean`, change by change; a failure for any
// change that is not in both, in the same order.
std::vector<double> delays(const Changes& clean, const Changes& noisy, const std::string& what) {
  std::vector<double> out;
  for (const auto& [fact, list] : noisy) {
    if (!clean.contains(fact)) ADD_FAILURE() << what << ": " << fact << " changed, and never does without noise";
  }
  for (const auto& [fact, list] : clean) {
    const auto it = noisy.find(fact);
    const std::size_t n = it == noisy.end() ? 0 : it->second.size();
    if (n != list.size()) {
      ADD_FAILURE() << what << ": " << fact << " changed " << n << " times, " << list.size() << " without noise";
      continue;
    }
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(it->second[i].second, list[i].second) << what << ": " << fact;
      out.push_back(it->second[i].first - list[i].first);
    }
  }
  return out;
}

TEST(Noise, TheStaticTowerHoldsOneStateForAHundredSecondsWithOutliersAndDropouts) {
  for (const char* seed : {"1", "2"}) {
    const Evaluation e = play("static_tower.toml", kNoise + kFaults + " --seed " + seed);
    ASSERT_FALSE(e.graphs.empty());
    // The objects enter as their first samples come (a dropout may delay one
    // by a frame or two); from then on, nothing changes.
    for (const auto& [t, g] : e.graphs) EXPECT_LT(t, 0.2) << "seed " << seed << ": a change at t = " << t << "\n" << e.log;
    EXPECT_EQ(e.graphs.back().second,
              state({"gripper_1 open", "cube_3 upright", "cube_3 graspable", "cube_3 stacked", "cube_3 on_top_of cube_2",
                     "cube_2 upright", "cube_2 blocked", "cube_2 on_top_of cube_1", "cube_1 upright", "cube_1 blocked"}));
  }
}

TEST(Noise, BothThesisScenesChangeOnlyAtTheirOperationsAndLittleLater) {
  for (const char* scene : {"thesis_test1_stacking.toml", "thesis_test2_unstack_tilt.toml"}) {
    const Changes clean = changes_of(play(scene));
    for (const std::string& faults : {std::string(), kFaults}) {
      for (const char* seed : {"1", "2", "3"}) {
        const std::string what = std::string(scene) + faults + " seed " + seed;
        const std::vector<double> d = delays(clean, changes_of(play(scene, kNoise + faults + " --seed " + seed)), what);
        ASSERT_FALSE(d.empty()) << what;
        // The price of the dwell and the filter: a change is seen at most a
        // quarter second after it is without noise (and a noisy pose may
        // cross a threshold a little earlier).
        for (const double x : d) {
          EXPECT_GT(x, -0.1) << what;
          EXPECT_LT(x, 0.25) << what;
        }
      }
    }
  }
}

}  // namespace
}  // namespace sg::test
