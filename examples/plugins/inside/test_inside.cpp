// Tests of the inside plugin through its one exported symbol: the test loads
// the built inside.so as the host does (dlopen, sg_plugin_entry) and calls
// create and evaluate on hand-made sg_object_views.
#include <dlfcn.h>
#include <sg/plugin.h>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace {

using Rotation = std::array<double, 9>;

constexpr Rotation kIdentity = {1, 0, 0, 0, 1, 0, 0, 0, 1};

Rotation about_x(double deg) {
  const double a = deg * M_PI / 180.0, c = std::cos(a), s = std::sin(a);
  return {1, 0, 0, 0, c, -s, 0, s, c};
}
Rotation about_y(double deg) {
  const double a = deg * M_PI / 180.0, c = std::cos(a), s = std::sin(a);
  return {c, 0, s, 0, 1, 0, -s, 0, c};
}
Rotation about_z(double deg) {
  const double a = deg * M_PI / 180.0, c = std::cos(a), s = std::sin(a);
  return {c, -s, 0, s, c, 0, 0, 0, 1};
}

sg_object_view view(uint32_t index, const char* id, sg_shape shape, std::array<double, 3> dims,
                    std::array<double, 3> position, const Rotation& rotation = kIdentity) {
  sg_object_view v{};
  v.index = index;
  v.id = id;
  v.type = id;
  v.shape = shape;
  for (int i = 0; i < 3; ++i) v.dims[i] = dims[static_cast<std::size_t>(i)];
  for (int i = 0; i < 3; ++i) v.position[i] = position[static_cast<std::size_t>(i)];
  for (int i = 0; i < 9; ++i) v.rotation[i] = rotation[static_cast<std::size_t>(i)];
  return v;
}

// The example cell's tray: outer 0.20 x 0.15 x 0.04 m, its bottom on the table
// (z = 0), centred at x = 0.3. With the default 5 mm walls and floor its
// inner footprint is 0.19 x 0.14 m and its inner floor at z = 0.005.
sg_object_view tray(const Rotation& r = kIdentity) { return view(1, "tray_1", SG_SHAPE_BOX, {0.2, 0.15, 0.04}, {0.3, 0, 0.02}, r); }

// A 5 cm cube whose centre is at (x, y, z).
sg_object_view cube(double x, double y, double z, const Rotation& r = kIdentity) {
  return view(2, "cube_1", SG_SHAPE_BOX, {0.05, 0.05, 0.05}, {x, y, z}, r);
}

constexpr double kRestZ = 0.005 + 0.025 + 0.0005;  // a cube resting on the inner floor, 0.5 mm of noise

class InsidePlugin : public ::testing::Test {
 protected:
  void SetUp() override {
    library_ = dlopen(INSIDE_PLUGIN_FILE, RTLD_NOW | RTLD_LOCAL);
    ASSERT_NE(library_, nullptr) << dlerror();
    auto entry = reinterpret_cast<sg_plugin_entry_fn>(dlsym(library_, SG_PLUGIN_ENTRY_SYMBOL));
    ASSERT_NE(entry, nullptr) << "no " << SG_PLUGIN_ENTRY_SYMBOL;
    plugin_ = entry();
    ASSERT_NE(plugin_, nullptr);
  }
  void TearDown() override {
    if (sut_ != nullptr) plugin_->destroy(sut_);
    if (library_ != nullptr) dlclose(library_);
  }

  // The declared defaults, as the host resolves a config that sets nothing.
  std::vector<sg_param_value> defaults() const {
    std::vector<sg_param_value> v;
    for (uint32_t i = 0; i < plugin_->param_count; ++i) {
      v.push_back({plugin_->params[i].default_create, plugin_->params[i].default_destroy});
    }
    return v;
  }
  int32_t create(const std::vector<sg_param_value>& values) {
    if (sut_ != nullptr) plugin_->destroy(sut_);
    sut_ = nullptr;
    error_[0] = '\0';
    return plugin_->create(values.data(), static_cast<uint32_t>(values.size()), nullptr, &sut_, error_,
                           sizeof error_);
  }
  int32_t evaluate(const sg_object_view& part, const sg_object_view& box, sg_mode mode = SG_MODE_CREATE) {
    return plugin_->evaluate(sut_, 0, mode, &part, &box, nullptr);
  }
  // Asserts create and destroy answers at once: {create, destroy}.
  std::pair<int32_t, int32_t> both(const sg_object_view& part, const sg_object_view& box) {
    return {evaluate(part, box, SG_MODE_CREATE), evaluate(part, box, SG_MODE_DESTROY)};
  }

  void* library_ = nullptr;
  const sg_plugin* plugin_ = nullptr;
  void* sut_ = nullptr;
  char error_[256] = {};
};

using Answers = std::pair<int32_t, int32_t>;
const Answers kHolds{SG_HOLDS, SG_HOLDS};
const Answers kDoesNotHold{SG_DOES_NOT_HOLD, SG_DOES_NOT_HOLD};
const Answers kKeptOnly{SG_DOES_NOT_HOLD, SG_HOLDS};  // not created, but kept: the hysteresis band

TEST_F(InsidePlugin, DescribesItselfAsTheLoaderRequires) {
  EXPECT_EQ(plugin_->abi_version, SG_PLUGIN_ABI_VERSION);
  EXPECT_EQ(plugin_->struct_size, sizeof(sg_plugin));
  EXPECT_STREQ(plugin_->name, "inside");
  EXPECT_EQ(plugin_->kind, SG_KIND_PREDICATE);
  ASSERT_EQ(plugin_->relation_count, 1u);
  EXPECT_STREQ(plugin_->relations[0].name, "inside");
  ASSERT_EQ(plugin_->param_count, 4u);
  EXPECT_STREQ(plugin_->params[0].name, "wall_m");
  EXPECT_STREQ(plugin_->params[2].name, "margin_m");
  EXPECT_NE(plugin_->create, nullptr);
  EXPECT_NE(plugin_->evaluate, nullptr);
  EXPECT_NE(plugin_->reach, nullptr);
  EXPECT_NE(plugin_->destroy, nullptr);
}

TEST_F(InsidePlugin, ACubeOnTheInnerFloorIsInside) {
  ASSERT_EQ(create(defaults()), SG_OK) << error_;
  EXPECT_EQ(both(cube(0.3, 0, kRestZ), tray()), kHolds);
  EXPECT_EQ(both(cube(0.3 + 0.06, 0.04, kRestZ), tray()), kHolds);           // in a corner, clear of the walls
  EXPECT_EQ(both(cube(0.3, 0, kRestZ, about_z(30)), tray()), kHolds);          // turned about z, still fits
}

TEST_F(InsidePlugin, ACubeOverAWallOrBesideTheTrayIsNot) {
  ASSERT_EQ(create(defaults()), SG_OK) << error_;
  EXPECT_EQ(both(cube(0.3 + 0.08, 0, kRestZ), tray()), kDoesNotHold);   // 1 cm into the wall
  EXPECT_EQ(both(cube(0.3, -0.06, kRestZ), tray()), kDoesNotHold);      // y: inner half 0.07, cube reaches 0.085
  EXPECT_EQ(both(cube(0.0, 0, 0.025), tray()), kDoesNotHold);           // on the table beside it
  // Turned 45° about z the cube's footprint is 7.07 cm wide: 5 cm from the
  // centre in x it reaches 8.54 cm, within the inner 9.5 cm.
  EXPECT_EQ(both(cube(0.35, 0, kRestZ, about_z(45)), tray()), kHolds);
  // At 6.5 cm it reaches 10.04 cm, past the wall even with the 5 mm margin.
  EXPECT_EQ(both(cube(0.365, 0, kRestZ, about_z(45)), tray()), kDoesNotHold);
}

TEST_F(InsidePlugin, AFewMillimetresIntoTheWallIsKeptButNotCreated) {
  ASSERT_EQ(create(defaults()), SG_OK) << error_;
  // The cube's side 3 mm past the inner wall face (inner half 0.095).
  EXPECT_EQ(both(cube(0.3 + 0.073, 0, kRestZ), tray()), kKeptOnly);
  // Its bottom 3 mm above the rim (z = 0.04).
  EXPECT_EQ(both(cube(0.3, 0, 0.043 + 0.025), tray()), kKeptOnly);
  // Its bottom 3 mm below the inner floor (noise, or a soft tray).
  EXPECT_EQ(both(cube(0.3, 0, 0.002 + 0.025), tray()), kKeptOnly);
}

TEST_F(InsidePlugin, APartIsInsideOnceItsBottomIsBelowTheRim) {
  ASSERT_EQ(create(defaults()), SG_OK) << error_;
  EXPECT_EQ(both(cube(0.3, 0, 0.035 + 0.025), tray()), kHolds);        // being lowered in, bottom below the rim
  EXPECT_EQ(both(cube(0.3, 0, 0.06 + 0.025), tray()), kDoesNotHold);   // carried above it
  EXPECT_EQ(both(cube(0.3, 0, -0.03), tray()), kDoesNotHold);          // under the tray
}

TEST_F(InsidePlugin, ATippedTrayHoldsNothing) {
  ASSERT_EQ(create(defaults()), SG_OK) << error_;
  // Only the tray's attitude matters here: the part sits at its centre.
  const sg_object_view centred = view(2, "cube_1", SG_SHAPE_BOX, {0.02, 0.02, 0.02}, {0.3, 0, 0.02});
  EXPECT_EQ(both(centred, tray(about_x(5))), kHolds);
  EXPECT_EQ(both(centred, tray(about_x(15))), kKeptOnly);   // tilt_deg 10 / 20
  EXPECT_EQ(both(centred, tray(about_y(60))), kDoesNotHold);
  EXPECT_EQ(both(centred, tray(about_x(180))), kDoesNotHold);   // upside down
}

TEST_F(InsidePlugin, TheFootprintIsTakenInTheTraysOwnFrame) {
  ASSERT_EQ(create(defaults()), SG_OK) << error_;
  // A long part, 18 cm along its body x, lying in the tray.
  auto bar = [](const Rotation& r) {
    return view(2, "bar_1", SG_SHAPE_BOX, {0.18, 0.04, 0.03}, {0.3, 0, 0.005 + 0.015 + 0.0005}, r);
  };
  EXPECT_EQ(both(bar(kIdentity), tray()), kHolds);                 // along the tray's 19 cm
  EXPECT_EQ(both(bar(kIdentity), tray(about_z(90))), kDoesNotHold);   // across its 14 cm
  EXPECT_EQ(both(bar(about_z(90)), tray(about_z(90))), kHolds);   // both turned: fits again
}

TEST_F(InsidePlugin, RoundShapesAreJudgedByWhatTheyOccupy) {
  ASSERT_EQ(create(defaults()), SG_OK) << error_;
  // A cylinder r = 2 cm, h = 12 cm: standing, its bottom is 6 cm below its centre.
  const sg_object_view standing = view(2, "can_1", SG_SHAPE_CYLINDER, {0.02, 0.12, 0}, {0.3, 0, 0.005 + 0.06 + 0.0005});
  EXPECT_EQ(both(standing, tray()), kHolds);
  // Lying along x (axis turned about y), its bottom is 2 cm below its centre,
  // and it spans 12 cm of the tray's 19.
  const sg_object_view lying =
      view(2, "can_1", SG_SHAPE_CYLINDER, {0.02, 0.12, 0}, {0.3, 0, 0.005 + 0.02 + 0.0005}, about_y(90));
  EXPECT_EQ(both(lying, tray()), kHolds);
  // Lying across the tray (along y) it spans 12 cm of the inner 14: 2 cm off
  // centre in y its end is 8 cm out, past the wall.
  const sg_object_view across =
      view(2, "can_1", SG_SHAPE_CYLINDER, {0.02, 0.12, 0}, {0.3, 0.02, 0.005 + 0.02 + 0.0005}, about_x(90));
  EXPECT_EQ(both(across, tray()), kDoesNotHold);
  // A cone (base r 2.5 cm, h 5 cm) upright on the floor: its base is its lowest point.
  EXPECT_EQ(both(view(2, "cone_1", SG_SHAPE_CONE, {0.025, 0.05, 0}, {0.3, 0, kRestZ}), tray()), kHolds);
  // Upside down its apex is its lowest point, as far below its centre as the
  // base was: inside at the same height.
  EXPECT_EQ(both(view(2, "cone_1", SG_SHAPE_CONE, {0.025, 0.05, 0}, {0.3, 0, kRestZ}, about_x(180)), tray()), kHolds);
  // A sphere of r 8 cm is wider than the tray's inner 14 cm.
  EXPECT_EQ(both(view(2, "ball_1", SG_SHAPE_SPHERE, {0.08, 0, 0}, {0.3, 0, 0.085 + 0.0005}), tray()), kDoesNotHold);
  EXPECT_EQ(both(view(2, "ball_1", SG_SHAPE_SPHERE, {0.03, 0, 0}, {0.3, 0, 0.035 + 0.0005}), tray()), kHolds);
}

TEST_F(InsidePlugin, GrippersAndNonBoxContainersAreNeverInvolved) {
  ASSERT_EQ(create(defaults()), SG_OK) << error_;
  sg_object_view gripper = view(3, "gripper_1", SG_SHAPE_POINT, {0, 0, 0}, {0.3, 0, 0.02});
  gripper.is_gripper = 1;
  gripper.closed = 1;
  EXPECT_EQ(both(gripper, tray()), kDoesNotHold);
  EXPECT_EQ(both(cube(0.3, 0, kRestZ), gripper), kDoesNotHold);
  const sg_object_view bucket = view(1, "bucket_1", SG_SHAPE_CYLINDER, {0.1, 0.04, 0}, {0.3, 0, 0.02});
  EXPECT_EQ(both(cube(0.3, 0, kRestZ), bucket), kDoesNotHold);
}

TEST_F(InsidePlugin, WallsThickerThanTheTrayLeaveNoRoom) {
  std::vector<sg_param_value> v = defaults();
  v[0] = {0.08, 0.08};  // walls of 8 cm: the 15 cm side has no inside
  ASSERT_EQ(create(v), SG_OK) << error_;
  EXPECT_EQ(both(view(2, "pin_1", SG_SHAPE_SPHERE, {0.001, 0, 0}, {0.3, 0, 0.01}), tray()), kDoesNotHold);
}

TEST_F(InsidePlugin, RefusesBadParametersWithASentence) {
  std::vector<sg_param_value> v = defaults();
  v[0] = {0.005, 0.006};  // a plain number with two values
  EXPECT_EQ(create(v), SG_ERR_PARAM);
  EXPECT_NE(std::string(error_).find("wall_m"), std::string::npos) << error_;
  EXPECT_EQ(sut_, nullptr);

  v = defaults();
  v[2] = {0.01, 0.005};  // margin: create looser than destroy
  EXPECT_EQ(create(v), SG_ERR_PARAM);
  EXPECT_NE(std::string(error_).find("margin_m"), std::string::npos) << error_;

  v = defaults();
  v[3] = {std::numeric_limits<double>::quiet_NaN(), 20};
  EXPECT_EQ(create(v), SG_ERR_PARAM);
  EXPECT_NE(std::string(error_).find("tilt_deg"), std::string::npos) << error_;

  v = defaults();
  v[1] = {-0.001, -0.001};  // below the range
  EXPECT_EQ(create(v), SG_ERR_PARAM);
  EXPECT_NE(std::string(error_).find("floor_m"), std::string::npos) << error_;

  v = defaults();
  v.pop_back();
  EXPECT_EQ(create(v), SG_ERR_PARAM);
  EXPECT_NE(std::string(error_).find("expected 4"), std::string::npos) << error_;
}

TEST_F(InsidePlugin, AnswersNonsenseWithAnErrorStatus) {
  ASSERT_EQ(create(defaults()), SG_OK) << error_;
  const sg_object_view part = cube(0.3, 0, kRestZ), box = tray();
  EXPECT_EQ(plugin_->evaluate(sut_, 1, SG_MODE_CREATE, &part, &box, nullptr), SG_ERR_STATE);   // no relation 1
  EXPECT_EQ(plugin_->evaluate(sut_, 0, static_cast<sg_mode>(7), &part, &box, nullptr), SG_ERR_STATE);  // no mode 7
  EXPECT_EQ(plugin_->evaluate(sut_, 0, SG_MODE_CREATE, &part, nullptr, nullptr), SG_ERR_STATE);
  EXPECT_EQ(plugin_->evaluate(nullptr, 0, SG_MODE_CREATE, &part, &box, nullptr), SG_ERR_STATE);
  EXPECT_EQ(evaluate(cube(std::nan(""), 0, kRestZ), box), SG_ERR_STATE);
}

TEST_F(InsidePlugin, ReachesAsFarAsItsDestroyMargin) {
  std::vector<sg_param_value> v = defaults();
  v[2] = {0.001, 0.004};
  ASSERT_EQ(create(v), SG_OK) << error_;
  EXPECT_DOUBLE_EQ(plugin_->reach(sut_, 0), 0.004);
}

}  // namespace
