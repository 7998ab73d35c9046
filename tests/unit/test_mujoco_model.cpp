// Unit tests of the MuJoCo backend (sources/sim/src/mujoco_backend.cpp): the
// MJCF it generates (half sizes, w-first quaternions, masses, the cone's
// frame), the conventions of the poses it reads back, its time stepping, its
// [mujoco] keys and its errors.

#include <mujoco/mujoco.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include "sg/io/pose_log.hpp"
#include "sg/io/time_text.hpp"
#include "sg/sim/mujoco_backend.hpp"
#include "sg/sim/plan.hpp"
#include "sg/sim/scenario.hpp"

namespace {

using sg::io::LogFrame;
using sg::io::LogObject;
using sg::sim::MujocoPlayer;
using sg::sim::Plan;
using sg::ObjectShape;

std::vector<ObjectShape> cell_types() {
  return {{"cube", SG_SHAPE_BOX, {0.05, 0.05, 0.05}, false},
          {"cone", SG_SHAPE_CONE, {0.025, 0.05, 0}, false},
          {"plate", SG_SHAPE_BOX, {0.1, 0.06, 0.02}, false},
          {"can", SG_SHAPE_CYLINDER, {0.03, 0.08, 0}, false},
          {"ball", SG_SHAPE_SPHERE, {0.02, 0, 0}, false},
          {"marker", SG_SHAPE_POINT, {0, 0, 0}, false},
          {"gripper", SG_SHAPE_POINT, {0, 0, 0}, true}};
}

sg::Expected<Plan> make_plan(std::string_view toml) {
  sg::Expected<sg::sim::Scenario> scenario = sg::sim::parse_scenario(toml, "test.toml");
  if (!scenario) return scenario.error();
  return Plan::create(std::move(scenario.value()), cell_types());
}

sg::Expected<MujocoPlayer> make_player(std::string_view toml) {
  sg::Expected<Plan> plan = make_plan(toml);
  if (!plan) return plan.error();
  return MujocoPlayer::create(std::move(plan.value()));
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

// Compiles MJCF text the way the backend does, for inspection.
ModelPtr compile(const std::string& mjcf) {
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  EXPECT_EQ(mj_makeEmptyFileVFS(vfs.get(), "m.xml", static_cast<int>(mjcf.size())), 0);
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), "m.xml")], mjcf.data(), mjcf.size());
  char error[1000] = "";
  ModelPtr m(mj_loadXML("m.xml", vfs.get(), error, sizeof error));
  mj_deleteVFS(vfs.get());
  EXPECT_TRUE(m) << error << "\n" << mjcf;
  return m;
}

ModelPtr model_of(std::string_view toml) {
  sg::Expected<Plan> plan = make_plan(toml);
  EXPECT_TRUE(plan.has_value()) << (plan ? "" : plan.error().message);
  if (!plan) return nullptr;
  sg::Expected<std::string> mjcf = sg::sim::mujoco_mjcf(*plan);
  EXPECT_TRUE(mjcf.has_value()) << (mjcf ? "" : mjcf.error().message);
  if (!mjcf) return nullptr;
  return compile(*mjcf);
}

int body(const mjModel* m, const char* name) {
  const int b = mj_name2id(m, mjOBJ_BODY, name);
  EXPECT_GE(b, 0) << name;
  return b;
}

// The first geom of a body.
int geom(const mjModel* m, int b) {
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] == b) return g;
  }
  ADD_FAILURE() << "body " << b << " has no geom";
  return 0;
}

std::vector<LogFrame> play(MujocoPlayer& sut) {
  std::vector<LogFrame> frames;
  while (!sut.done()) {
    frames.emplace_back();
    EXPECT_TRUE(sut.next_frame(frames.back())) << sut.error();
  }
  return frames;
}

const LogObject& get(const LogFrame& f, std::string_view id) {
  for (const LogObject& o : f.objects) {
    if (o.id == id) return o;
  }
  ADD_FAILURE() << "no " << id << " at t=" << sg::io::exact_seconds_text(f.t_ns);
  static const LogObject none{};
  return none;
}

constexpr std::string_view kOneOfEach = R"(
[[object]]
id = "gripper_1"
type = "gripper"
p = [0, -0.3, 0.3]
[[object]]
id = "cube_1"
type = "cube"
p = [0, 0, 0.025]
rpy_deg = [0, 0, 90]
[[object]]
id = "plate_1"
type = "plate"
p = [0.2, 0, 0.01]
mass = 0.3
friction = 0.9
[[object]]
id = "cone_1"
type = "cone"
p = [0.4, 0, 0.025]
[[object]]
id = "can_1"
type = "can"
p = [0.6, 0, 0.04]
[[object]]
id = "ball_1"
type = "ball"
p = [0.8, 0, 0.02]
[[step]]
action = "wait"
duration = 1.0
)";

TEST(MujocoModel, BoxSizesAreHalfTheCellsFullEdges) {
  const ModelPtr m = model_of(kOneOfEach);
  ASSERT_TRUE(m);
  const int plate = geom(m.get(), body(m.get(), "plate_1"));
  EXPECT_EQ(m->geom_type[plate], mjGEOM_BOX);
  EXPECT_DOUBLE_EQ(m->geom_size[3 * plate + 0], 0.05);
  EXPECT_DOUBLE_EQ(m->geom_size[3 * plate + 1], 0.03);
  EXPECT_DOUBLE_EQ(m->geom_size[3 * plate + 2], 0.01);
  const int can = geom(m.get(), body(m.get(), "can_1"));
  EXPECT_EQ(m->geom_type[can], mjGEOM_CYLINDER);
  EXPECT_DOUBLE_EQ(m->geom_size[3 * can + 0], 0.03);  // radius
  EXPECT_DOUBLE_EQ(m->geom_size[3 * can + 1], 0.04);  // half height
  const int ball = geom(m.get(), body(m.get(), "ball_1"));
  EXPECT_EQ(m->geom_type[ball], mjGEOM_SPHERE);
  EXPECT_DOUBLE_EQ(m->geom_size[3 * ball], 0.02);
  EXPECT_EQ(m->geom_type[geom(m.get(), body(m.get(), "cone_1"))], mjGEOM_MESH);
}

TEST(MujocoModel, QuaternionsAreWrittenWFirst) {
  const ModelPtr m = model_of(kOneOfEach);
  ASSERT_TRUE(m);
  const int cube = body(m.get(), "cube_1");
  const double h = std::sqrt(0.5);  // 90 deg about z: (w, x, y, z) = (cos 45, 0, 0, sin 45)
  EXPECT_NEAR(m->body_quat[4 * cube + 0], h, 1e-9);
  EXPECT_NEAR(m->body_quat[4 * cube + 1], 0, 1e-9);
  EXPECT_NEAR(m->body_quat[4 * cube + 2], 0, 1e-9);
  EXPECT_NEAR(m->body_quat[4 * cube + 3], h, 1e-9);
}

TEST(MujocoModel, MassesComeFromTheDensityOrTheObjectsOwnMass) {
  const ModelPtr m = model_of(kOneOfEach);
  ASSERT_TRUE(m);
  EXPECT_NEAR(m->body_mass[body(m.get(), "cube_1")], sg::sim::kDefaultDensityKgM3 * 0.05 * 0.05 * 0.05, 1e-12);
  EXPECT_NEAR(m->body_mass[body(m.get(), "plate_1")], 0.3, 1e-12);
  EXPECT_NEAR(m->geom_friction[3 * geom(m.get(), body(m.get(), "plate_1"))], 0.9, 1e-12);
  EXPECT_NEAR(m->geom_friction[3 * geom(m.get(), body(m.get(), "cube_1"))], sg::sim::kDefaultFriction, 1e-12);
  // A cone's volume is a third of its cylinder's.
  EXPECT_NEAR(m->body_mass[body(m.get(), "cone_1")],
              sg::sim::kDefaultDensityKgM3 * std::numbers::pi * 0.025 * 0.025 * 0.05 / 3, 1e-12);
}

TEST(MujocoModel, AConesCentreOfMassIsAQuarterHeightAboveItsBase) {
  const ObjectShape cone{"cone", SG_SHAPE_CONE, {0.025, 0.05, 0}, false};
  const sg::sim::MassProperties mp = sg::sim::mass_properties(cone, 0.1);
  EXPECT_DOUBLE_EQ(mp.com.z(), -0.0125);  // base at -h/2 about the bounding-box centre
  EXPECT_NEAR(mp.inertia.z(), 0.3 * 0.1 * 0.025 * 0.025, 1e-15);
  const ObjectShape box{"b", SG_SHAPE_BOX, {0.1, 0.06, 0.02}, false};
  const sg::sim::MassProperties bp = sg::sim::mass_properties(box, 1.2);
  EXPECT_NEAR(bp.inertia.x(), 1.2 * (0.06 * 0.06 + 0.02 * 0.02) / 12, 1e-15);
  EXPECT_NEAR(bp.inertia.z(), 1.2 * (0.1 * 0.1 + 0.06 * 0.06) / 12, 1e-15);
}

// Poses come back at the bounding-box centre, x,y,z,w: resting objects stay
// where the scenario put them (to the contacts' softness, a fraction of a mm).
TEST(MujocoModel, RestingObjectsReadBackAtTheirBoundingBoxCentresInXyzw) {
  sg::Expected<MujocoPlayer> sut = make_player(kOneOfEach);
  ASSERT_TRUE(sut.has_value()) << sut.error().message;
  const std::vector<LogFrame> frames = play(*sut);
  ASSERT_EQ(frames.size(), 101u);
  const LogFrame& last = frames.back();
  const double h = std::sqrt(0.5);
  const LogObject& cube = get(last, "cube_1");
  EXPECT_NEAR(cube.p[2], 0.025, 5e-4);
  EXPECT_NEAR(cube.q[0], 0, 1e-4);
  EXPECT_NEAR(cube.q[1], 0, 1e-4);
  EXPECT_NEAR(cube.q[2], h, 1e-4);  // z
  EXPECT_NEAR(cube.q[3], h, 1e-4);  // w
  const LogObject& cone = get(last, "cone_1");
  EXPECT_NEAR(cone.p[0], 0.4, 5e-4);
  EXPECT_NEAR(cone.p[2], 0.025, 5e-4);  // the centre of its height, not its centroid (0.0125)
  EXPECT_NEAR(cone.q[3], 1, 1e-5);
  EXPECT_NEAR(get(last, "can_1").p[2], 0.04, 5e-4);
  EXPECT_NEAR(get(last, "ball_1").p[2], 0.02, 5e-4);
  EXPECT_NEAR(get(last, "plate_1").p[2], 0.01, 5e-4);
  // The gripper: its tool point as planned, flag as written.
  const LogObject& g = get(last, "gripper_1");
  EXPECT_NEAR(g.p[1], -0.3, 1e-6);
  EXPECT_NEAR(g.p[2], 0.3, 1e-6);
  EXPECT_EQ(g.closed, 0);
  EXPECT_EQ(cube.closed, -1);
}

TEST(MujocoModel, ACubeDroppedFallsUnderGravity) {
  sg::Expected<MujocoPlayer> sut = make_player(R"(
[[object]]
id = "cube_1"
type = "cube"
p = [0, 0, 0.525]
[[step]]
action = "wait"
duration = 0.2
)");
  ASSERT_TRUE(sut.has_value()) << sut.error().message;
  const std::vector<LogFrame> frames = play(*sut);
  // z = 0.525 - g t^2 / 2 at t = 0.2: 0.329 (Euler: within a few mm).
  EXPECT_NEAR(get(frames.back(), "cube_1").p[2], 0.525 - 9.81 * 0.04 / 2, 3e-3);
}

TEST(MujocoModel, AFrameIsAWholeNumberOfSteps) {
  sg::Expected<MujocoPlayer> sut = make_player(R"(
[scenario]
rate_hz = 30
[mujoco]
timestep = 0.002
[[object]]
id = "cube_1"
type = "cube"
p = [0, 0, 0.025]
)");
  ASSERT_TRUE(sut.has_value()) << sut.error().message;
  EXPECT_EQ(sut->steps_per_frame(), 17);  // ceil((1/30) / 0.002)
  EXPECT_NEAR(sut->timestep() * 17, 1.0 / 30, 1e-15);
  EXPECT_LE(sut->timestep(), 0.002);
}

TEST(MujocoModel, AGripperClosesOnACubeAndLiftsItByFriction) {
  sg::Expected<MujocoPlayer> sut = make_player(R"(
[[object]]
id = "gripper_1"
type = "gripper"
p = [0, 0, 0.025]
[[object]]
id = "cube_1"
type = "cube"
p = [0, 0, 0.025]
[[step]]
action = "close"
[[step]]
action = "wait"
duration = 0.3
[[step]]
action = "move"
dp = [0, 0, 0.1]
duration = 1.0
[[step]]
action = "wait"
duration = 1.0
)");
  ASSERT_TRUE(sut.has_value()) << sut.error().message;
  const std::vector<LogFrame> frames = play(*sut);
  const LogFrame& last = frames.back();
  EXPECT_EQ(get(last, "gripper_1").closed, 1);
  // Lifted with the tool point to within 2 mm (it slips a little under its
  // weight: the contacts are soft).
  EXPECT_NEAR(get(last, "cube_1").p[2], 0.125, 2e-3);
  EXPECT_NEAR(get(last, "cube_1").p[0], 0, 1e-3);
}

TEST(MujocoModel, AnObjectAppearsWhereTheScenarioPutsIt) {
  sg::Expected<MujocoPlayer> sut = make_player(R"(
[[object]]
id = "cube_1"
type = "cube"
p = [0, 0, 0.025]
[[object]]
id = "cube_2"
type = "cube"
p = [0, 0, 0.075]
appear_at = 0.5
[[step]]
action = "wait"
duration = 1.0
)");
  ASSERT_TRUE(sut.has_value()) << sut.error().message;
  const std::vector<LogFrame> frames = play(*sut);
  EXPECT_EQ(frames[49].objects.size(), 1u);
  ASSERT_EQ(frames[50].objects.size(), 2u);
  EXPECT_NEAR(get(frames[50], "cube_2").p[2], 0.075, 1e-6);  // held in place until it appears
  EXPECT_NEAR(get(frames.back(), "cube_2").p[2], 0.075, 1e-3);  // then rests on cube_1
}

TEST(MujocoModel, TheSameSeedGivesTheSameFrames) {
  constexpr std::string_view kNoisy = R"(
[scenario]
noise_pos = 0.001
noise_rot = 0.01
seed = 4
[[object]]
id = "cube_1"
type = "cube"
p = [0, 0, 0.1]
rpy_deg = [10, 20, 0]
[[step]]
action = "wait"
duration = 0.5
)";
  sg::Expected<MujocoPlayer> a = make_player(kNoisy);
  sg::Expected<MujocoPlayer> b = make_player(kNoisy);
  ASSERT_TRUE(a.has_value() && b.has_value());
  const std::vector<LogFrame> fa = play(*a), fb = play(*b);
  ASSERT_EQ(fa.size(), fb.size());
  for (std::size_t k = 0; k < fa.size(); ++k) {
    EXPECT_EQ(fa[k].objects[0].p, fb[k].objects[0].p) << k;
    EXPECT_EQ(fa[k].objects[0].q, fb[k].objects[0].q) << k;
  }
}

TEST(MujocoModel, APointThatIsNoGripperCannotBeSimulated) {
  sg::Expected<MujocoPlayer> sut = make_player(R"(
[[object]]
id = "m"
type = "marker"
p = [0, 0, 0.1]
)");
  ASSERT_FALSE(sut.has_value());
  EXPECT_NE(sut.error().message.find("test.toml:4: 'm' is a marker, a point that is no gripper"), std::string::npos)
      << sut.error().message;
}

TEST(MujocoModel, ObjectsStartingInsideEachOtherGetANote) {
  sg::Expected<MujocoPlayer> sut = make_player(R"(
[[object]]
id = "cube_1"
type = "cube"
p = [0, 0, 0.025]
[[object]]
id = "cube_2"
type = "cube"
p = [0.001, 0, 0.06]
[[step]]
action = "wait"
duration = 1.0
)");
  ASSERT_TRUE(sut.has_value()) << sut.error().message;
  ASSERT_EQ(sut->notes().size(), 1u);
  EXPECT_NE(sut->notes()[0].find("t=0.000 s: cube_1 and cube_2 start "), std::string::npos)
      << sut->notes()[0];
  EXPECT_NE(sut->notes()[0].find(" mm inside each other (MuJoCo's contact depth); MuJoCo pushes them apart"), std::string::npos)
      << sut->notes()[0];
  // Pushed apart, then at rest one on the other, without a failure.
  const std::vector<LogFrame> frames = play(*sut);
  EXPECT_NEAR(get(frames.back(), "cube_2").p[2], 0.075, 1e-3);
}

TEST(MujocoModel, AModelMujocoRefusesIsAnErrorNamingTheScenario) {
  // A feather-light cube: MuJoCo's compiler rejects masses below mjMINVAL.
  sg::Expected<MujocoPlayer> sut = make_player(R"(
[[object]]
id = "cube_1"
type = "cube"
p = [0, 0, 0.025]
mass = 1e-30
)");
  ASSERT_FALSE(sut.has_value());
  EXPECT_NE(sut.error().message.find("test.toml: MuJoCo cannot build the model of this scenario"), std::string::npos)
      << sut.error().message;
  EXPECT_NE(sut.error().message.find("mass and inertia"), std::string::npos) << sut.error().message;
}

TEST(MujocoModel, MujocoKeysAreCheckedLikeEveryOther) {
  auto error_of = [](std::string_view toml) {
    const sg::Expected<sg::sim::Scenario> s = sg::sim::parse_scenario(toml, "test.toml");
    return s ? std::string() : s.error().message;
  };
  EXPECT_NE(error_of("[mujoco]\ntimestp = 0.001\n[[object]]\nid = \"a\"\ntype = \"cube\"\np = [0, 0, 0]\n")
                .find("test.toml:2: mujoco.timestp: unknown key (did you mean 'timestep'?)"),
            std::string::npos);
  EXPECT_NE(error_of("[mujoco]\ntimestep = 0.5\n[[object]]\nid = \"a\"\ntype = \"cube\"\np = [0, 0, 0]\n")
                .find("test.toml:2: mujoco.timestep: expected a value in (0, 0.01] seconds, got 0.5"),
            std::string::npos);
  EXPECT_NE(error_of("[[object]]\nid = \"a\"\ntype = \"cube\"\np = [0, 0, 0]\nmass = -1\n")
                .find("test.toml:5: object[0].mass: expected a value > 0 kg, got -1"),
            std::string::npos);
  const sg::Expected<sg::sim::Scenario> ok = sg::sim::parse_scenario(
      "[mujoco]\nphysics_only = true\ngrip_force = 5\n[[object]]\nid = \"a\"\ntype = \"cube\"\np = [0, 0, 0]\n"
      "mass = 0.2\n",
      "test.toml");
  ASSERT_TRUE(ok.has_value()) << ok.error().message;
  EXPECT_TRUE(ok->mujoco.physics_only);
  EXPECT_EQ(ok->mujoco.physics_only_line, 2u);
  EXPECT_EQ(ok->mujoco.grip_force, 5.0);
  EXPECT_EQ(ok->objects[0].mass, 0.2);
  EXPECT_FALSE(ok->objects[0].friction.has_value());
}

}  // namespace
