// The pose filter (docs/SEMANTICS.md "Pose filter"): what it does to noise
// at rest, to a moving object's delay, to a single-frame outlier and to a
// real jump; and how a cell declares noise and switches the filter.

#include <gtest/gtest.h>

#include <random>

#include "cell_fixture.hpp"
#include "engine/pose_filter.hpp"

namespace sg::test {
namespace {

constexpr double kPeriod = 0.01;  // 100 Hz
constexpr double kSigmaP = 0.003;
constexpr double kSigmaR = 1.5 * std::numbers::pi / 180;

struct Filtered {
  Eigen::Vector3d p;
  Eigen::Quaterniond q;
  FilterResult result;
};

class Filter {
 public:
  explicit Filter(FilterConfig config = {}, double sigma_p = kSigmaP, double sigma_r = kSigmaR)
      : config_(config), sigma_p_(sigma_p), sigma_r_(sigma_r) {}
  Filtered operator()(const Eigen::Vector3d& p, const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity()) {
    Filtered out{p, q, FilterResult::kAccepted};
    out.result = filter_pose(state_, config_, sigma_p_, sigma_r_, ++cycle_, kPeriod, out.p, out.q);
    return out;
  }
  void skip(int cycles) { cycle_ += static_cast<std::uint64_t>(cycles); }

 private:
  FilterState state_;
  FilterConfig config_;
  double sigma_p_, sigma_r_;
  std::uint64_t cycle_ = 0;
};

Eigen::Quaterniond noisy_rotation(std::mt19937_64& rng, double sigma) {
  std::normal_distribution<double> n(0, sigma);
  const Eigen::Vector3d v(n(rng), n(rng), n(rng));
  return v.norm() == 0 ? Eigen::Quaterniond::Identity() : Eigen::Quaterniond(Eigen::AngleAxisd(v.norm(), v.normalized()));
}

TEST(PoseFilter, AtRestTheNoiseIsCutToAQuarter) {
  Filter filter;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0, kSigmaP);
  const Eigen::Vector3d truth(0.1, 0.2, 0.075);
  double sum_sq = 0, angle_sq = 0, worst = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
  for (int k = 0; k < 20'000; ++k) {
    const Filtered f = filter(truth + Eigen::Vector3d(n(rng), n(rng), n(rng)), noisy_rotation(rng, kSigmaR));
    ASSERT_EQ(f.result, FilterResult::kAccepted) << "3 sigma noise is no outlier";
    if (k < 500) continue;  // settled
    const Eigen::Vector3d e = f.p - truth;
    sum += e;
    sum_sq += e.squaredNorm();
    worst = std::max(worst, e.norm());
    const double a = f.q.angularDistance(Eigen::Quaterniond::Identity());
    angle_sq += a * a;
    ++count;
  }
  const double sigma_out = std::sqrt(sum_sq / (3.0 * count));
  const double angle_out = std::sqrt(angle_sq / (3.0 * count));
  EXPECT_LT(sigma_out, kSigmaP / 4) << "position sigma out " << sigma_out * 1000 << " mm";
  EXPECT_LT(angle_out, kSigmaR / 4) << "rotation sigma out " << angle_out * 180 / std::numbers::pi << " deg";
  EXPECT_LT((sum / count).norm(), kSigmaP / 20) << "no bias";
  EXPECT_LT(worst, 1.5 * kSigmaP) << "at rest the output stays within 1.5 input sigma (of 20,000 samples)";
  // The gain the config warnings use is a lower bound of what it does.
  EXPECT_LT(filter_noise_gain(FilterConfig{}, kPeriod), sigma_out / kSigmaP);
}

TEST(PoseFilter, AMovingObjectLagsByMillimetresAndSettlesWhenItStops) {
  for (const double speed : {0.05, 0.2, 0.5}) {
    Filter filter;
    double lag = 0;
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3d truth(speed * k * kPeriod, 0, 0.1);
      lag = (truth - filter(truth).p).norm();
    }
    EXPECT_LT(lag, speed <= 0.2 ? 0.005 : 0.007) << speed << " m/s: lag " << lag * 1000 << " mm";
    // Stopped: within 1 mm of the truth after 0.2 s.
    const Eigen::Vector3d stop(speed * 199 * kPeriod, 0, 0.1);
    double error = 0;
    for (int k = 0; k < 20; ++k) error = (stop - filter(stop).p).norm();
    EXPECT_LT(error, 0.001) << speed << " m/s: " << error * 1000 << " mm from where it stopped, 0.2 s later";
  }
}

TEST(PoseFilter, ASingleFrameOutlierIsHeldBackAndLeavesNoTrace) {
  Filter filter;
  const Eigen::Vector3d rest(0, 0, 0.075);
  for (int k = 0; k < 50; ++k) filter(rest);
  const Filtered outlier = filter(rest + Eigen::Vector3d(0.05, 0, 0));
  EXPECT_EQ(outlier.result, FilterResult::kHeldBack);
  const Filtered back = filter(rest);
  EXPECT_EQ(back.result, FilterResult::kAccepted);
  EXPECT_LT((back.p - rest).norm(), 1e-12) << "the outlier never entered the filter";
  // An orientation outlier too: a 40 degree flip for one frame.
  const Eigen::Quaterniond flip(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitX()));
  EXPECT_EQ(filter(rest, flip).result, FilterResult::kHeldBack);
  EXPECT_EQ(filter(rest).result, FilterResult::kAccepted);
}

TEST(PoseFilter, AJumpThatStaysIsFollowedOneSampleLate) {
  Filter filter;
  for (int k = 0; k < 50; ++k) filter(Eigen::Vector3d(0, 0, 0.075));
  const Eigen::Vector3d there(0.3, 0, 0.075);
  EXPECT_EQ(filter(there).result, FilterResult::kHeldBack);
  const Filtered second = filter(there + Eigen::Vector3d(0.002, 0, 0));
  EXPECT_EQ(second.result, FilterResult::kAccepted);
  EXPECT_LT((second.p - there).norm(), 0.003) << "restarted at the new pose, not smoothed towards it";
  // After a long absence the object may have moved anywhere: the same rule.
  filter.skip(500);
  EXPECT_EQ(filter(Eigen::Vector3d(-0.3, 0, 0.075)).result, FilterResult::kHeldBack);
  EXPECT_EQ(filter(Eigen::Vector3d(-0.3, 0, 0.075)).result, FilterResult::kAccepted);
}

TEST(PoseFilter, WithoutDeclaredNoiseAPartPassesUnfiltered) {
  Filter position_only(FilterConfig{}, kSigmaP, 0);
  std::mt19937_64 rng(3);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Quaterniond q = noisy_rotation(rng, kSigmaR);
    const Filtered f = position_only(Eigen::Vector3d(0, 0, 0.1), q);
    EXPECT_LT(f.q.angularDistance(q), 1e-12);
  }
}

// Through the engine: a cube resting on a cube, its pose noisy at 3 mm /
// 1.5 deg. The cell declares that noise; with the filter its contact gap
// stays inside the hysteresis band, without it the triplet flickers.
int on_top_of_changes(bool filter_on, std::uint64_t seed) {
  Cell sut("[noise]\nposition_m = 0.003\nrotation_deg = 1.5\n[filter]\nenabled = " +
           std::string(filter_on ? "true" : "false") + "\n");
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, kSigmaP);
  const RelationId on_top_of = *sut.model().find_relation("on_top_of");
  int changes = 0;
  for (int k = 0; k < 3000; ++k) {
    auto noisy = [&](Obj o) {
      for (double& v : o.p) v += n(rng);
      const Eigen::Quaterniond q = noisy_rotation(rng, kSigmaR);
      o.q = {q.x(), q.y(), q.z(), q.w()};
      return o;
    };
    const StepResult r = sut.step({gripper("gripper_1", 0.4, 0.4, 0.4, false), noisy(cube("cube_2", 0, 0, 0.025)),
                                   noisy(cube("cube_1", 0, 0, 0.075))});
    for (const Triplet& t : r.added) changes += t.relation == on_top_of;
    for (const Triplet& t : r.removed) changes += t.relation == on_top_of;
  }
  return changes;
}

TEST(PoseFilter, ARestingStackIsSteadyUnderNoiseWithTheFilterAndFlickersWithout) {
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    EXPECT_EQ(on_top_of_changes(true, seed), 1) << "seed " << seed << ": once, when it appears";
    EXPECT_GT(on_top_of_changes(false, seed), 10) << "seed " << seed << ": the test can fail";
  }
}

// Through the engine: a source that sends only what changed sends a jump
// once; it is taken the next cycle. An outlier that the next sample
// contradicts never moves the object.
TEST(PoseFilter, AJumpSentOnceIsTakenAndAnOutlierContradictedIsNot) {
  Cell sut("[noise]\nposition_m = 0.003\nrotation_deg = 1.5\n");
  const Obj here = cube("cube_1", 0, 0, 0.025), there = cube("cube_1", 0.3, 0, 0.025);
  for (int k = 0; k < 3; ++k) sut.step({here});
  StepResult r = sut.step({there});
  EXPECT_EQ(r.stats.outliers_held, 1u);
  EXPECT_NEAR(sut.state().object(*sut.state().find_object("cube_1")).view.position[0], 0.0, 1e-9) << "held back";
  r = sut.step({});  // without dwells: taken after one silent cycle
  EXPECT_NEAR(sut.state().object(*sut.state().find_object("cube_1")).view.position[0], 0.3, 1e-9)
      << "nothing came to contradict it: taken";
  EXPECT_EQ(r.stats.changed_objects, 1u) << "it counts as moved in that cycle";
  EXPECT_TRUE(sut.state().object(*sut.state().find_object("cube_1")).changed_cycle == sut.state().cycle());
  // An outlier, contradicted by the next sample.
  for (int k = 0; k < 3; ++k) sut.step({there});
  sut.step({cube("cube_1", 0.3, 0.05, 0.025)});
  sut.step({there});
  sut.step({});
  EXPECT_NEAR(sut.state().object(*sut.state().find_object("cube_1")).view.position[1], 0.0, 1e-9);

  // With a dwell, the silence must last it: an outlier then a dropout is no move.
  Cell dwelling("[noise]\nposition_m = 0.003\nrotation_deg = 1.5\n[dwell]\ndefault_ms = 50\n");
  for (int k = 0; k < 8; ++k) dwelling.step({here});
  dwelling.step({there});
  for (int k = 1; k < 5; ++k) {
    dwelling.step({});
    EXPECT_NEAR(dwelling.state().object(*dwelling.state().find_object("cube_1")).view.position[0], 0.0, 1e-9)
        << k << " silent cycles";
  }
  dwelling.step({});
  EXPECT_NEAR(dwelling.state().object(*dwelling.state().find_object("cube_1")).view.position[0], 0.3, 1e-9)
      << "5 silent cycles: taken";
}

TEST(PoseFilter, ABandTooNarrowForTheDeclaredNoiseIsWarnedWithItsLine) {
  const std::string thesis = immediate_thesis_text();
  // The shipped cell: 3 mm / 1.5 deg with the filter on: every band is wide enough.
  const Expected<CellModel> shipped = build_model(shipped_thesis_text());
  ASSERT_TRUE(shipped) << shipped.error().message;
  EXPECT_TRUE(shipped->warnings().empty()) << shipped->warnings().front();
  // Without the filter, the contact gap's 5 mm band is under 3 sigma
  // (3 x sqrt(2) x 3 mm = 12.7 mm), and so is the holding band (10 mm).
  const Expected<CellModel> raw =
      build_model(thesis + "\n[noise]\nposition_m = 0.003\nrotation_deg = 1.5\n[filter]\nenabled = false\n");
  ASSERT_TRUE(raw) << raw.error().message;
  std::string all;
  for (const std::string& w : raw->warnings()) all += w + "\n";
  EXPECT_NE(all.find("plugin 'on_top_of'.contact_gap_m: the hysteresis band 0.005 m (create 0.005, destroy 0.01) "
                     "is narrower than 3 sigma = 0.0127279 m"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("plugin 'holding'.surface_distance_m"), std::string::npos) << all;
  EXPECT_EQ(all.find("upright_deg"), std::string::npos) << "15 deg against 3 x sqrt(2) x 1.5 deg = 6.4: wide enough";
  EXPECT_NE(all.find("test_cell.toml:"), std::string::npos) << all;
  // 6 deg of rotation noise, unfiltered: the orientation bands too.
  const Expected<CellModel> wobbly = build_model(thesis + "\n[noise]\nrotation_deg = 6\n[filter]\nenabled = false\n");
  ASSERT_TRUE(wobbly);
  all.clear();
  for (const std::string& w : wobbly->warnings()) all += w + "\n";
  EXPECT_NE(all.find("plugin 'orientation'.upright_deg"), std::string::npos) << all;
  EXPECT_EQ(all.find("contact_gap_m"), std::string::npos) << "no position noise declared";
  // No noise declared: nothing to say.
  const Expected<CellModel> quiet = build_model(thesis);
  ASSERT_TRUE(quiet);
  EXPECT_TRUE(quiet->warnings().empty());
}

TEST(PoseFilter, NoiseAndFilterConfigAreReadAndCheckedWithTheirLine) {
  const std::string thesis = immediate_thesis_text();
  const std::string cube_type = "[types.cube]\nshape = \"cube\"\nedge_m = 0.05\n";
  ASSERT_NE(thesis.find(cube_type), std::string::npos);
  std::string typed = thesis;
  typed.replace(typed.find(cube_type), cube_type.size(),
                cube_type + "noise = { position_m = 0.002, rotation_deg = 1.0 }\n");
  const Expected<CellModel> m = build_model(typed + "\n[noise]\nposition_m = 0.004\n");
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_DOUBLE_EQ(m->type(*m->find_type("cube")).noise_position_m, 0.002) << "a type's own";
  EXPECT_NEAR(m->type(*m->find_type("cube")).noise_rotation_rad, std::numbers::pi / 180, 1e-12);
  EXPECT_DOUBLE_EQ(m->type(*m->find_type("cone")).noise_position_m, 0.004) << "the cell's";
  EXPECT_TRUE(m->filtered(*m->find_type("cone")));
  const Expected<CellModel> quiet = build_model(thesis);
  ASSERT_TRUE(quiet);
  EXPECT_FALSE(quiet->filtered(*quiet->find_type("cube"))) << "no noise declared: nothing to filter";
  const Expected<CellModel> off = build_model(thesis + "\n[noise]\nposition_m = 0.004\n[filter]\nenabled = false\n");
  ASSERT_TRUE(off);
  EXPECT_FALSE(off->filtered(*off->find_type("cube")));

  struct Case {
    std::string patch;
    const char* says;
  };
  for (const Case& c : {Case{"[noise]\nposition_m = -0.001\n", "noise.position_m: expected a value in [0, 1] m"},
                        Case{"[noise]\npositon_m = 0.001\n", "noise.positon_m: unknown key (did you mean 'position_m'?)"},
                        Case{"[noise]\nrotation_deg = nan\n", "noise.rotation_deg: expected a finite number"},
                        Case{"[filter]\nenabled = 1\n", "filter.enabled: expected true or false"},
                        Case{"[filter]\nmin_cutoff_hz = 0\n", "filter.min_cutoff_hz: expected a value > 0 Hz"},
                        Case{"[filter]\noutlier_gate_deg = 200\n", "filter.outlier_gate_deg: expected a value in [0, 180]"},
                        Case{"[filter]\nbeta = \"fast\"\n", "filter.beta: expected a number"}}) {
    const Expected<CellModel> bad = build_model(thesis + "\n" + c.patch);
    ASSERT_FALSE(bad) << c.patch;
    EXPECT_NE(bad.error().message.find(c.says), std::string::npos) << bad.error().message;
    EXPECT_NE(bad.error().message.find("test_cell.toml:"), std::string::npos) << bad.error().message;
  }
  std::string bad_type = thesis;
  bad_type.replace(bad_type.find(cube_type), cube_type.size(), cube_type + "noise = 0.003\n");
  const Expected<CellModel> scalar = build_model(bad_type);
  ASSERT_FALSE(scalar);
  EXPECT_NE(scalar.error().message.find("types.cube.noise"), std::string::npos) << scalar.error().message;
}

}  // namespace
}  // namespace sg::test
