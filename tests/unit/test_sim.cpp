// Unit tests of the scenario player (sources/sim/): parsing, planning,
// grasping, settling, noise, timing. Each drives the code sg-sim runs.

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "sg/io/pose_log.hpp"
#include "sg/io/time_text.hpp"
#include "sg/suggest.hpp"
#include "sg/sim/player.hpp"
#include "sg/sim/scenario.hpp"

namespace {

using sg::io::LogFrame;
using sg::io::LogObject;
using sg::sim::Player;
using sg::ObjectShape;

// The thesis cell's types (config/thesis_cell.toml).
std::vector<ObjectShape> thesis_types() {
  return {{"cube", SG_SHAPE_BOX, {0.05, 0.05, 0.05}, false},
          {"cone", SG_SHAPE_CONE, {0.025, 0.05, 0}, false},
          {"gripper", SG_SHAPE_POINT, {0, 0, 0}, true}};
}

sg::Expected<Player> make_player(std::string_view toml) {
  sg::Expected<sg::sim::Scenario> scenario = sg::sim::parse_scenario(toml, "test.toml");
  if (!scenario) return scenario.error();
  return Player::create(std::move(scenario.value()), thesis_types());
}

std::vector<LogFrame> play(Player& sut) {
  std::vector<LogFrame> frames;
  while (!sut.done()) {
    frames.emplace_back();
    sut.next_frame(frames.back());
  }
  return frames;
}

std::vector<LogFrame> play(std::string_view toml) {
  sg::Expected<Player> sut = make_player(toml);
  EXPECT_TRUE(sut.has_value()) << (sut ? "" : sut.error().message);
  if (!sut) return {};
  return play(sut.value());
}

// A frame's time in seconds, for messages.
std::string seconds(const LogFrame& f) { return sg::io::exact_seconds_text(f.t_ns); }

const LogObject* find(const LogFrame& f, std::string_view id) {
  for (const LogObject& o : f.objects) {
    if (o.id == id) return &o;
  }
  return nullptr;
}

const LogObject& get(const LogFrame& f, std::string_view id) {
  const LogObject* o = find(f, id);
  if (o == nullptr) {
    ADD_FAILURE() << "no " << id << " at t=" << seconds(f);
    static const LogObject none;
    return none;
  }
  return *o;
}

// The frame at time t (frames are at k / rate, to the nanosecond).
const LogFrame& at(const std::vector<LogFrame>& frames, double t) {
  for (const LogFrame& f : frames) {
    if (f.t_ns == std::llround(t * 1e9)) return f;
  }
  ADD_FAILURE() << "no frame at t=" << t;
  return frames.front();
}

Eigen::Vector3d p_of(const LogObject& o) { return {o.p[0], o.p[1], o.p[2]}; }
Eigen::Quaterniond q_of(const LogObject& o) { return {o.q[3], o.q[0], o.q[1], o.q[2]}; }

double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b);
}

// Error message's first line, and whether it is "test.toml:LINE: ...".
std::string error_of(std::string_view toml) {
  sg::Expected<Player> sut = make_player(toml);
  if (sut) return "(no error)";
  return sut.error().message;
}

constexpr std::string_view kOneCubeHeader = R"([scenario]
rate_hz = 100

[[object]]
id = "gripper_1"
type = "gripper"
p = [0.0, 0.0, 0.3]

[[object]]
id = "cube_1"
type = "cube"
p = [0.0, 0.0, 0.025]
)";

// --- Grasping and carrying --------------------------------------------------

TEST(SimPlayer, GraspedObjectFollowsGripperRigidlyIncludingRotation) {
  // The cube sits 1 cm off the tool point and is yawed 10 degrees; the
  // gripper is yawed 90 degrees when it closes, so the relative transform is
  // neither the identity nor the cube's world pose. The gripper then
  // translates and turns about all three axes.
  const std::vector<LogFrame> frames = play(R"(
[[object]]
id = "gripper_1"
type = "gripper"
p = [0.0, 0.0, 0.3]
rpy_deg = [0, 0, 90]

[[object]]
id = "cube_1"
type = "cube"
p = [0.01, 0.0, 0.025]
rpy_deg = [0, 0, 10]

[[step]]
action = "move"
p = [0.0, 0.0, 0.025]
duration = 1.0

[[step]]
action = "close"

[[step]]
action = "move"
p = [0.2, 0.1, 0.2]
rpy_deg = [30, 20, 150]
duration = 2.0
)");
  ASSERT_EQ(frames.size(), 301u);

  // The gripper-relative pose at the moment of closing, from the scenario.
  const Eigen::Quaterniond q_grasp = sg::sim::quaternion_from_rpy_deg(0, 0, 90);
  const Eigen::Vector3d rel_p = q_grasp.conjugate() * Eigen::Vector3d(0.01, 0, 0);
  const Eigen::Quaterniond rel_q = q_grasp.conjugate() * sg::sim::quaternion_from_rpy_deg(0, 0, 10);
  int carried_frames = 0;
  for (const LogFrame& f : frames) {
    if (f.t_ns < 1'000'000'000) continue;
    const LogObject& g = get(f, "gripper_1");
    const LogObject& c = get(f, "cube_1");
    EXPECT_EQ(g.closed, 1) << "t=" << seconds(f);
    const Eigen::Quaterniond qg = q_of(g);
    EXPECT_LT((p_of(c) - (p_of(g) + qg * rel_p)).norm(), 1e-8) << "t=" << seconds(f);
    EXPECT_LT(angle_between(q_of(c), qg * rel_q), 1e-8) << "t=" << seconds(f);
    ++carried_frames;
  }
  EXPECT_EQ(carried_frames, 201);

  // At the end, independently of the gripper's logged pose.
  const Eigen::Quaterniond q_end = sg::sim::quaternion_from_rpy_deg(30, 20, 150);
  const LogObject& c = get(frames.back(), "cube_1");
  EXPECT_LT((p_of(c) - (Eigen::Vector3d(0.2, 0.1, 0.2) + q_end * rel_p)).norm(), 1e-8);
  EXPECT_LT(angle_between(q_of(c), q_end * rel_q), 1e-8);
}

TEST(SimPlayer, MoveInterpolatesLinearlyAndBySlerp) {
  const std::vector<LogFrame> frames = play(R"(
[[object]]
id = "gripper_1"
type = "gripper"
p = [0.0, 0.0, 0.3]

[[step]]
action = "move"
p = [0.2, 0.0, 0.1]
rpy_deg = [0, 90, 0]
duration = 2.0
)");
  const LogObject& half = get(at(frames, 1.0), "gripper_1");
  EXPECT_LT((p_of(half) - Eigen::Vector3d(0.1, 0.0, 0.2)).norm(), 1e-9);
  EXPECT_LT(angle_between(q_of(half), sg::sim::quaternion_from_rpy_deg(0, 45, 0)), 1e-9);
  const LogObject& quarter = get(at(frames, 0.5), "gripper_1");
  EXPECT_LT(angle_between(q_of(quarter), sg::sim::quaternion_from_rpy_deg(0, 22.5, 0)), 1e-9);
}

TEST(SimPlayer, ClosingFarFromEverythingGraspsNothing) {
  sg::Expected<Player> sut = make_player(std::string(kOneCubeHeader) + R"(
[[step]]
action = "move"
p = [0.1, 0.0, 0.025]
duration = 1.0

[[step]]
action = "close"

[[step]]
action = "move"
p = [0.1, 0.0, 0.3]
duration = 1.0

[[step]]
action = "open"
)");
  ASSERT_TRUE(sut.has_value()) << sut.error().message;
  const std::vector<LogFrame> frames = play(sut.value());
  const LogFrame& lifted = frames.back();
  EXPECT_EQ(get(at(frames, 1.5), "gripper_1").closed, 1);
  EXPECT_LT((p_of(get(lifted, "cube_1")) - Eigen::Vector3d(0, 0, 0.025)).norm(), 1e-12);
  EXPECT_NEAR(get(lifted, "gripper_1").p[2], 0.3, 1e-12);
  ASSERT_EQ(sut->notes().size(), 1u);
  EXPECT_NE(sut->notes()[0].find("closes on nothing"), std::string::npos) << sut->notes()[0];
}

TEST(SimPlayer, GraspRadiusIsAScenarioField) {
  // 3 cm from the centre: out of the default 2 cm, within a 4 cm radius.
  const std::string steps = R"(
[[step]]
action = "move"
p = [0.03, 0.0, 0.025]
duration = 1.0

[[step]]
action = "close"

[[step]]
action = "move"
dp = [0.0, 0.0, 0.1]
duration = 1.0
)";
  std::string wide(kOneCubeHeader);
  wide.replace(wide.find("rate_hz"), 0, "grasp_radius = 0.04\n");
  EXPECT_NEAR(get(play(wide + steps).back(), "cube_1").p[2], 0.125, 1e-9);
  EXPECT_NEAR(get(play(std::string(kOneCubeHeader) + steps).back(), "cube_1").p[2], 0.025, 1e-12);
}

TEST(SimPlayer, GraspingTheBottomOfAStackCarriesTheStack) {
  const std::vector<LogFrame> frames = play(R"(
[[object]]
id = "gripper_1"
type = "gripper"
p = [0.0, 0.0, 0.025]

[[object]]
id = "cube_1"
type = "cube"
p = [0.0, 0.0, 0.025]

[[object]]
id = "cube_2"
type = "cube"
p = [0.0, 0.0, 0.075]

[[step]]
action = "close"

[[step]]
action = "move"
p = [0.2, 0.0, 0.125]
duration = 1.0

[[step]]
action = "open"
)");
  EXPECT_LT((p_of(get(frames.back(), "cube_1")) - Eigen::Vector3d(0.2, 0, 0.025)).norm(), 1e-9);
  EXPECT_LT((p_of(get(frames.back(), "cube_2")) - Eigen::Vector3d(0.2, 0, 0.075)).norm(), 1e-9);
}

// --- Settling on release ----------------------------------------------------

TEST(SimPlayer, ReleasedObjectSettlesOntoTheObjectBelowAndOntoTheTable) {
  const std::vector<LogFrame> frames = play(R"(
[[object]]
id = "gripper_1"
type = "gripper"
p = [0.0, 0.0, 0.3]

[[object]]
id = "cube_1"
type = "cube"
p = [0.0, 0.0, 0.025]

[[object]]
id = "cube_2"
type = "cube"
p = [0.2, 0.0, 0.025]

[[object]]
id = "cone_1"
type = "cone"
p = [0.4, 0.0, 0.025]

# cube_1 released 3 cm above cube_2, 1 cm off its axis, yawed 30 degrees.
[[step]]
action = "move"
p = [0.0, 0.0, 0.025]
duration = 1.0
[[step]]
action = "close"
[[step]]
action = "move"
p = [0.2, 0.01, 0.105]
rpy_deg = [0, 0, 30]
duration = 1.0
[[step]]
action = "open"
[[step]]
action = "wait"
duration = 0.5

# cone_1 released 5 cm above cube_1 (now on cube_2).
[[step]]
action = "move"
p = [0.4, 0.0, 0.025]
rpy_deg = [0, 0, 0]
duration = 1.0
[[step]]
action = "close"
[[step]]
action = "move"
p = [0.2, 0.01, 0.175]
duration = 1.0
[[step]]
action = "open"
[[step]]
action = "wait"
duration = 0.5

# Pick the cone again and drop it from 10 cm onto a free spot.
[[step]]
action = "move"
p = [0.2, 0.01, 0.125]
duration = 0.5
[[step]]
action = "close"
[[step]]
action = "move"
p = [0.0, 0.3, 0.125]
duration = 1.0
[[step]]
action = "open"
[[step]]
action = "move"
dp = [0.0, 0.0, 0.1]
duration = 0.5
)");
  const LogFrame& on_cube_2 = at(frames, 2.5);
  const LogObject& c1 = get(on_cube_2, "cube_1");
  EXPECT_NEAR(c1.p[2], 0.05 + 0.025, 1e-12);  // cube_2's top + half an edge
  EXPECT_NEAR(c1.p[0], 0.2, 1e-12);
  EXPECT_NEAR(c1.p[1], 0.01, 1e-12);
  EXPECT_LT(angle_between(q_of(c1), sg::sim::quaternion_from_rpy_deg(0, 0, 30)), 1e-9);

  const LogFrame& on_cube_1 = at(frames, 5.0);
  EXPECT_NEAR(get(on_cube_1, "cone_1").p[2], 0.10 + 0.025, 1e-12);  // cube_1's top + half the height
  EXPECT_NEAR(get(on_cube_1, "cube_1").p[2], 0.075, 1e-12);         // untouched below

  const LogFrame& on_table = frames.back();
  EXPECT_NEAR(get(on_table, "cone_1").p[2], 0.025, 1e-12);
  EXPECT_NEAR(get(on_table, "cone_1").p[1], 0.3, 1e-12);
}

TEST(SimPlayer, ObjectReleasedOnItsSideSettlesOnItsSide) {
  const std::vector<LogFrame> frames = play(std::string(kOneCubeHeader) + R"(
[[step]]
action = "move"
p = [0.0, 0.0, 0.025]
duration = 1.0
[[step]]
action = "close"
[[step]]
action = "move"
p = [0.3, 0.0, 0.2]
rpy_deg = [0, 90, 45]
duration = 1.0
[[step]]
action = "open"
)");
  const LogObject& c = get(frames.back(), "cube_1");
  EXPECT_NEAR(c.p[2], 0.025, 1e-9);
  EXPECT_LT(angle_between(q_of(c), sg::sim::quaternion_from_rpy_deg(0, 90, 45)), 1e-9);
}

TEST(SimPlayer, VerticalExtentOfATiltedCone) {
  // A cone tipped 90 degrees lies with its axis horizontal: it spans +-r.
  const ObjectShape cone{"cone", SG_SHAPE_CONE, {0.025, 0.05, 0}, false};
  const auto e =
      sg::sim::vertical_extent(cone, Eigen::Vector3d(0, 0, 1), sg::sim::quaternion_from_rpy_deg(90, 0, 0));
  EXPECT_NEAR(e.z_min, 1 - 0.025, 1e-12);
  EXPECT_NEAR(e.z_max, 1 + 0.025, 1e-12);
  const auto upright =
      sg::sim::vertical_extent(cone, Eigen::Vector3d(0, 0, 1), Eigen::Quaterniond::Identity());
  EXPECT_NEAR(upright.z_min, 1 - 0.025, 1e-12);
  EXPECT_NEAR(upright.z_max, 1 + 0.025, 1e-12);
  const ObjectShape cube{"cube", SG_SHAPE_BOX, {0.05, 0.05, 0.05}, false};
  const auto tilted =
      sg::sim::vertical_extent(cube, Eigen::Vector3d::Zero(), sg::sim::quaternion_from_rpy_deg(45, 0, 0));
  EXPECT_NEAR(tilted.z_max, 0.025 * std::sqrt(2.0), 1e-12);
}

// --- Noise -----------------------------------------------------------------

constexpr std::string_view kStaticScene = R"([scenario]
rate_hz = 100

[[object]]
id = "gripper_1"
type = "gripper"
p = [0.2, 0.2, 0.3]

[[object]]
id = "cube_1"
type = "cube"
p = [0.0, 0.0, 0.025]

[[object]]
id = "cube_2"
type = "cube"
p = [0.0, 0.0, 0.075]
rpy_deg = [0, 0, 20]

[[step]]
action = "wait"
duration = 50
)";

std::vector<LogFrame> play_noisy(double sigma_p, double sigma_r, std::uint64_t seed) {
  sg::Expected<sg::sim::Scenario> scenario = sg::sim::parse_scenario(kStaticScene, "test.toml");
  EXPECT_TRUE(scenario.has_value());
  scenario->noise_pos = sigma_p;
  scenario->noise_rot = sigma_r;
  scenario->seed = seed;
  sg::Expected<Player> sut = Player::create(std::move(scenario.value()), thesis_types());
  EXPECT_TRUE(sut.has_value());
  return play(sut.value());
}

bool same_frames(const std::vector<LogFrame>& a, const std::vector<LogFrame>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t k = 0; k < a[i].objects.size(); ++k) {
      if (a[i].objects[k].p != b[i].objects[k].p || a[i].objects[k].q != b[i].objects[k].q) return false;
    }
  }
  return true;
}

TEST(SimNoise, SameSeedReproducesAnotherSeedDiffers) {
  const auto a = play_noisy(0.002, 0.01, 7);
  const auto b = play_noisy(0.002, 0.01, 7);
  const auto c = play_noisy(0.002, 0.01, 8);
  EXPECT_TRUE(same_frames(a, b));
  EXPECT_FALSE(same_frames(a, c));
  EXPECT_FALSE(same_frames(a, play_noisy(0, 0, 7)));
}

TEST(SimNoise, SampleStandardDeviationMatchesSigma) {
  constexpr double kSigmaP = 0.003;
  constexpr double kSigmaR = 0.02;
  const auto clean = play_noisy(0, 0, 1);
  const auto noisy = play_noisy(kSigmaP, kSigmaR, 42);
  ASSERT_EQ(clean.size(), noisy.size());
  ASSERT_EQ(noisy.size(), 5001u);
  // Per axis, over every object of every frame: 15003 samples per axis;
  // the standard error of a sample sigma is sigma / sqrt(2n), under 0.6 %.
  std::array<double, 3> sum_p{}, sum2_p{}, sum_r{}, sum2_r{};
  double n = 0;
  for (std::size_t i = 0; i < noisy.size(); ++i) {
    ASSERT_EQ(noisy[i].objects.size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) {
      const LogObject& o = noisy[i].objects[k];
      const LogObject& truth = clean[i].objects[k];
      const Eigen::Vector3d dp = p_of(o) - p_of(truth);
      const Eigen::AngleAxisd aa(q_of(o) * q_of(truth).conjugate());
      const Eigen::Vector3d rv = aa.angle() * aa.axis();
      for (int a = 0; a < 3; ++a) {
        sum_p[a] += dp[a];
        sum2_p[a] += dp[a] * dp[a];
        sum_r[a] += rv[a];
        sum2_r[a] += rv[a] * rv[a];
      }
      n += 1;
    }
  }
  for (int a = 0; a < 3; ++a) {
    const double sd_p = std::sqrt((sum2_p[a] - sum_p[a] * sum_p[a] / n) / (n - 1));
    const double sd_r = std::sqrt((sum2_r[a] - sum_r[a] * sum_r[a] / n) / (n - 1));
    EXPECT_NEAR(sd_p, kSigmaP, 0.03 * kSigmaP) << "axis " << a;
    EXPECT_NEAR(sd_r, kSigmaR, 0.03 * kSigmaR) << "axis " << a;
    EXPECT_NEAR(sum_p[a] / n, 0.0, 0.03 * kSigmaP) << "axis " << a;
  }
}

TEST(SimNoise, DoesNotChangeWhatIsGrasped) {
  // 1.5 cm from the centre with the default 2 cm radius: noise of 1 cm per
  // axis in the output must not make the grasp succeed or fail by chance.
  sg::Expected<sg::sim::Scenario> scenario = sg::sim::parse_scenario(std::string(kOneCubeHeader) + R"(
[[step]]
action = "move"
p = [0.015, 0.0, 0.025]
duration = 1.0
[[step]]
action = "close"
[[step]]
action = "move"
dp = [0.0, 0.0, 0.2]
duration = 1.0
)",
                                                                     "test.toml");
  ASSERT_TRUE(scenario.has_value());
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    sg::sim::Scenario s = scenario.value();
    s.noise_pos = 0.01;
    s.seed = seed;
    sg::Expected<Player> sut = Player::create(std::move(s), thesis_types());
    ASSERT_TRUE(sut.has_value());
    EXPECT_NEAR(get(play(sut.value()).back(), "cube_1").p[2], 0.225, 0.1) << "seed " << seed;
  }
}

// --- Time --------------------------------------------------------------------

TEST(SimTime, FrameCountCoversTheDurationInclusive) {
  const std::vector<LogFrame> frames = play(R"([scenario]
rate_hz = 40
[[object]]
id = "gripper_1"
type = "gripper"
p = [0.0, 0.0, 0.3]
[[step]]
action = "wait"
duration = 1.2
[[step]]
action = "wait"
duration = 1.3
)");
  ASSERT_EQ(frames.size(), 101u);  // 2.5 s at 40 Hz: t = 0, 0.025, ..., 2.5
  EXPECT_EQ(frames.front().t_ns, 0);
  EXPECT_EQ(frames[1].t_ns, 25'000'000);
  EXPECT_EQ(frames.back().t_ns, 2'500'000'000);
}

// Frame k is written at k / rate to the nanosecond, from k alone: no
// accumulation, no rounding to the microsecond (1/30 s was 0.033333).
TEST(SimTime, FrameTimesAreExactNanosecondsFromZero) {
  const std::vector<LogFrame> frames = play(R"([scenario]
rate_hz = 30
[[object]]
id = "gripper_1"
type = "gripper"
p = [0.0, 0.0, 0.3]
[[step]]
action = "wait"
duration = 100
)");
  ASSERT_EQ(frames.size(), 3001u);
  EXPECT_EQ(frames[1].t_ns, 33'333'333);
  EXPECT_EQ(frames[2].t_ns, 66'666'667);
  EXPECT_EQ(frames[3000].t_ns, 100'000'000'000);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    // The nearest nanosecond: |30 t - k 1e9| <= 15 ns.
    const std::int64_t error = frames[k].t_ns * 30 - static_cast<std::int64_t>(k) * 1'000'000'000;
    ASSERT_LE(std::abs(error), 15) << "frame " << k << " at " << seconds(frames[k]);
  }
  EXPECT_NE(sg::io::format_frame_line(frames[1]).find("{\"t\": 0.033333333, "), std::string::npos);
  // Rates that are no integer, as their double is: 0.3 Hz is
  // 0.299999999999999988898 Hz, so frame 1 is at 3.3333333334567... s.
  for (const auto& [rate, times] :
       {std::pair{"0.3", std::array<std::int64_t, 4>{3'333'333'333, 6'666'666'667, 10'000'000'000, 100'000'000'000}},
        std::pair{"12.5", std::array<std::int64_t, 4>{80'000'000, 160'000'000, 240'000'000, 2'400'000'000}},
        std::pair{"7.5", std::array<std::int64_t, 4>{133'333'333, 266'666'667, 400'000'000, 4'000'000'000}}}) {
    sg::Expected<Player> sut = make_player(std::string("[scenario]\nrate_hz = ") + rate + R"(
[[object]]
id = "gripper_1"
type = "gripper"
p = [0.0, 0.0, 0.3]
[[step]]
action = "wait"
duration = 100
)");
    ASSERT_TRUE(sut) << sut.error().message;
    const std::uint64_t ks[] = {1, 2, 3, 30};
    for (std::size_t i = 0; i < 4; ++i) {
      EXPECT_EQ(sut->plan().frame_time_ns(ks[i]), times[i]) << rate << " Hz, frame " << ks[i];
    }
  }
}

TEST(SimTime, DefaultRateIs100HzAndStaticSceneHasEveryObjectEveryFrame) {
  const std::vector<LogFrame> frames = play(R"(
[[object]]
id = "gripper_1"
type = "gripper"
p = [0.0, 0.0, 0.3]
[[object]]
id = "cube_1"
type = "cube"
p = [0.0, 0.0, 0.025]
[[step]]
action = "wait"
duration = 3
)");
  ASSERT_EQ(frames.size(), 301u);
  for (const LogFrame& f : frames) {
    ASSERT_EQ(f.objects.size(), 2u);
    EXPECT_EQ(f.objects[0].closed, 0);
    EXPECT_EQ(f.objects[1].closed, -1);
  }
}

TEST(SimTime, AppearAtHidesTheObjectBeforeItsTime) {
  const std::vector<LogFrame> frames = play(R"(
[[object]]
id = "gripper_1"
type = "gripper"
p = [0.2, 0.0, 0.3]
[[object]]
id = "cube_2"
type = "cube"
p = [0.2, 0.0, 0.025]
appear_at = 1.5
[[step]]
action = "move"
p = [0.2, 0.0, 0.025]
at = 1.5
duration = 0.5
[[step]]
action = "close"
[[step]]
action = "move"
dp = [0.0, 0.0, 0.1]
duration = 0.5
)");
  ASSERT_EQ(frames.size(), 251u);
  for (const LogFrame& f : frames) {
    EXPECT_EQ(find(f, "cube_2") != nullptr, f.t_ns >= 1'500'000'000) << "t=" << seconds(f);
  }
  EXPECT_NEAR(get(frames.back(), "cube_2").p[2], 0.125, 1e-9);  // it was grasped after appearing
}

TEST(SimTime, TwoGrippersOverlapInTime) {
  const std::vector<LogFrame> frames = play(R"(
[[object]]
id = "gripper_1"
type = "gripper"
p = [0.0, 0.0, 0.3]
[[object]]
id = "gripper_2"
type = "gripper"
p = [0.5, 0.0, 0.3]
[[step]]
action = "move"
gripper = "gripper_1"
dp = [0.0, 0.0, -0.2]
duration = 2.0
[[step]]
action = "move"
gripper = "gripper_2"
at = 1.0
dp = [0.0, 0.0, -0.2]
duration = 2.0
)");
  ASSERT_EQ(frames.size(), 301u);
  const LogFrame& mid = at(frames, 1.5);
  EXPECT_NEAR(get(mid, "gripper_1").p[2], 0.15, 1e-9);
  EXPECT_NEAR(get(mid, "gripper_2").p[2], 0.25, 1e-9);
}

// --- Errors: file:line and what was expected ----------------------------------

TEST(SimErrors, UnknownActionReportsItsLine) {
  const std::string e = error_of(std::string(kOneCubeHeader) + R"(
[[step]]
action = "grab"
)");
  EXPECT_EQ(e.rfind("test.toml:15: step[0].action: unknown action 'grab'", 0), 0u) << e;
  EXPECT_NE(e.find("move, close, open, wait"), std::string::npos) << e;
}

TEST(SimErrors, UnknownTypeReportsItsLineAndTheKnownTypes) {
  const std::string e = error_of(R"([[object]]
id = "gripper_1"
type = "gripper"
p = [0.0, 0.0, 0.3]

[[object]]
id = "cube_1"
type = "cub"
p = [0.0, 0.0, 0.025]
)");
  EXPECT_EQ(e.rfind("test.toml:8: unknown type 'cub'", 0), 0u) << e;
  EXPECT_NE(e.find("did you mean 'cube'?"), std::string::npos) << e;
  EXPECT_NE(e.find("cube, cone, gripper"), std::string::npos) << e;
}

TEST(SimErrors, MissingDurationReportsTheStepsLine) {
  const std::string e = error_of(std::string(kOneCubeHeader) + R"(
[[step]]
action = "wait"
duration = 1

[[step]]
action = "move"
p = [0.0, 0.0, 0.1]
)");
  EXPECT_EQ(e.rfind("test.toml:18: step[1].duration: missing: a 'move' step needs it", 0), 0u) << e;
}

TEST(SimErrors, NanReportsItsLine) {
  const std::string e = error_of(std::string(kOneCubeHeader) + R"(
[[step]]
action = "move"
p = [0.0, nan, 0.1]
duration = 1
)");
  EXPECT_EQ(e.rfind("test.toml:16: step[0].p[1]: expected a finite number, got nan", 0), 0u) << e;
  const std::string d =
      error_of(std::string(kOneCubeHeader) + "\n[[step]]\naction = \"wait\"\nduration = nan\n");
  EXPECT_EQ(d.rfind("test.toml:16: step[0].duration: expected a finite number, got nan", 0), 0u) << d;
}

TEST(SimErrors, UnknownKeySuggestsTheNearestKnownKey) {
  const std::string e = error_of(std::string(kOneCubeHeader) + R"(
[[step]]
action = "wait"
duraton = 1
)");
  // Both problems are reported, in line order: the missing duration at the
  // step's header, the typo at its own line.
  EXPECT_NE(e.find("\ntest.toml:16: step[0].duraton: unknown key (did you mean 'duration'?)"),
            std::string::npos)
      << e;
  const std::string o = error_of(R"([[object]]
id = "cube_1"
type = "cube"
position = [0, 0, 0.025]
)");
  EXPECT_NE(o.find("test.toml:4: object[0].position: unknown key"), std::string::npos) << o;
  const std::string top = error_of(std::string(kOneCubeHeader) + "\n[[steps]]\naction = \"wait\"\n");
  EXPECT_NE(top.find("test.toml:14: steps: unknown key"), std::string::npos) << top;
  EXPECT_NE(top.find("did you mean 'step'?"), std::string::npos) << top;
}

TEST(SimErrors, InvalidValuesAreRefusedWithTheirLine) {
  const std::string h(kOneCubeHeader);
  EXPECT_EQ(error_of(h + "\n[[step]]\naction = \"wait\"\nduration = -1\n")
                .rfind("test.toml:16: step[0].duration: expected a value >= 0 seconds, got -1", 0),
            0u);
  EXPECT_EQ(error_of("[scenario]\nrate_hz = 0\n" + h.substr(h.find("[[object]]")))
                .rfind("test.toml:2: scenario.rate_hz: expected a value > 0 Hz, got 0", 0),
            0u);
  const std::string q = error_of(h + "\n[[step]]\naction = \"move\"\nq = [0, 0, 0, 0]\nduration = 1\n");
  EXPECT_EQ(q.rfind("test.toml:16: 'q' has zero norm", 0), 0u) << q;
  const std::string g = error_of(h + "\n[[step]]\naction = \"close\"\ngripper = \"gripper_9\"\n");
  EXPECT_EQ(g.rfind("test.toml:16: unknown gripper 'gripper_9'", 0), 0u) << g;
  const std::string twice = error_of(h + "\n[[step]]\naction = \"open\"\n");
  EXPECT_EQ(twice.rfind("test.toml:14: open of gripper_1, which is already open", 0), 0u) << twice;
  const std::string syntax = error_of(h + "\n[[step]]\naction = \"wait\n");
  EXPECT_EQ(syntax.rfind("test.toml:15:", 0), 0u) << syntax;
  EXPECT_NE(syntax.find(": TOML syntax error: "), std::string::npos) << syntax;
  const std::string instant = error_of(h + "\n[[step]]\naction = \"close\"\nduration = 1\n");
  EXPECT_EQ(instant.rfind("test.toml:16: 'duration' does not apply to a 'close' step", 0), 0u) << instant;
}

TEST(SimErrors, SeveralGrippersNeedAStepToNameOne) {
  const std::string e = error_of(R"([[object]]
id = "gripper_1"
type = "gripper"
p = [0.0, 0.0, 0.3]
[[object]]
id = "gripper_2"
type = "gripper"
p = [0.5, 0.0, 0.3]
[[step]]
action = "close"
)");
  EXPECT_EQ(e.rfind("test.toml:9: 'close' step names no gripper", 0), 0u) << e;
}

TEST(SimErrors, AGrippersStepsMustNotOverlap) {
  const std::string e = error_of(std::string(kOneCubeHeader) + R"(
[[step]]
action = "move"
dp = [0.0, 0.0, -0.1]
duration = 2
[[step]]
action = "close"
at = 1
)");
  EXPECT_EQ(e.rfind("test.toml:18: this step starts at t = 1 s while gripper_1 is still busy", 0), 0u) << e;
}

TEST(SimScenario, SuggestionsAreForTyposOnly) {
  const std::vector<std::string_view> keys = {"duration", "rpy_deg", "gripper"};
  EXPECT_EQ(sg::nearest_name("duraton", keys), "duration");
  EXPECT_EQ(sg::nearest_name("rpy", keys), "rpy_deg");
  EXPECT_EQ(sg::nearest_name("colour", keys), "");
}

}  // namespace
