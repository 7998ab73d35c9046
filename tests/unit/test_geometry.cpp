// Geometry: faces of every shape, the overlap of their projections, and the
// FCL adapter's host services (surface distance, support contact, broadphase).

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "cell_fixture.hpp"
#include "geometry/faces.hpp"
#include "geometry/geometry_world.hpp"

namespace sg::test {
namespace {

using geometry::Face;
using geometry::FaceSide;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

sg_object_view view(sg_shape shape, std::array<double, 3> dims, std::array<double, 3> p,
                    std::array<double, 4> q = {0, 0, 0, 1}, std::uint32_t index = 0) {
  sg_object_view v{};
  v.index = index;
  v.shape = shape;
  for (int k = 0; k < 3; ++k) v.dims[k] = dims[k];
  for (int k = 0; k < 3; ++k) v.position[k] = p[k];
  const Eigen::Matrix3d R = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) v.rotation[r * 3 + c] = R(r, c);
  }
  return v;
}

sg_object_view box(std::array<double, 3> p, std::array<double, 4> q = {0, 0, 0, 1}, std::uint32_t index = 0) {
  return view(SG_SHAPE_BOX, {0.05, 0.05, 0.05}, p, q, index);
}

TEST(Faces, ABoxHasATopAndABottomFace) {
  Face f;
  ASSERT_TRUE(geometry::support_face(box({0, 0, 0.025}), FaceSide::kTop, 10 * kDeg, f));
  EXPECT_NEAR(f.centroid.z(), 0.05, 1e-12);
  EXPECT_NEAR(f.tilt, 0, 1e-12);
  EXPECT_NEAR(geometry::projected_area(f.polygon), 0.0025, 1e-12);
  ASSERT_TRUE(geometry::support_face(box({0, 0, 0.025}), FaceSide::kBottom, 10 * kDeg, f));
  EXPECT_NEAR(f.centroid.z(), 0.0, 1e-12);
  EXPECT_NEAR(f.normal.z(), -1.0, 1e-12);
}

TEST(Faces, ATurnedBoxOffersTheFaceNowOnTop) {
  Face f;
  // Rolled 90° about x: body y+ points to world z+, the y+ face is on top.
  ASSERT_TRUE(geometry::support_face(box({0, 0, 0.025}, rpy_deg(90, 0, 0)), FaceSide::kTop, 10 * kDeg, f));
  EXPECT_NEAR(f.centroid.z(), 0.05, 1e-12);
  // Tilted 45°: no face within 10° of vertical.
  EXPECT_FALSE(geometry::support_face(box({0, 0, 0.025}, rpy_deg(45, 0, 0)), FaceSide::kTop, 10 * kDeg, f));
  // Tilted 8°: the top face, with its tilt.
  ASSERT_TRUE(geometry::support_face(box({0, 0, 0.025}, rpy_deg(8, 0, 0)), FaceSide::kTop, 10 * kDeg, f));
  EXPECT_NEAR(f.tilt, 8 * kDeg, 1e-9);
}

TEST(Faces, AConeHasABaseButItsApexIsNoTopFace) {
  const auto cone = view(SG_SHAPE_CONE, {0.025, 0.05, 0}, {0, 0, 0.025});
  Face f;
  EXPECT_FALSE(geometry::support_face(cone, FaceSide::kTop, 10 * kDeg, f));
  ASSERT_TRUE(geometry::support_face(cone, FaceSide::kBottom, 10 * kDeg, f));
  EXPECT_NEAR(f.centroid.z(), 0.0, 1e-12);
  // An inscribed 16-gon: within 3 % of the disc's area.
  EXPECT_NEAR(geometry::projected_area(f.polygon), kPi * 0.025 * 0.025, 0.03 * kPi * 0.025 * 0.025);
  // Upside down, its base is on top.
  const auto flipped = view(SG_SHAPE_CONE, {0.025, 0.05, 0}, {0, 0, 0.025}, rpy_deg(180, 0, 0));
  ASSERT_TRUE(geometry::support_face(flipped, FaceSide::kTop, 10 * kDeg, f));
  EXPECT_NEAR(f.centroid.z(), 0.05, 1e-12);
}

TEST(Faces, CylindersHaveBothEndsSpheresAndPointsNone) {
  Face f;
  const auto can = view(SG_SHAPE_CYLINDER, {0.03, 0.1, 0}, {0, 0, 0.05});
  ASSERT_TRUE(geometry::support_face(can, FaceSide::kTop, 10 * kDeg, f));
  EXPECT_NEAR(f.centroid.z(), 0.1, 1e-12);
  EXPECT_TRUE(geometry::support_face(can, FaceSide::kBottom, 10 * kDeg, f));
  EXPECT_FALSE(geometry::support_face(view(SG_SHAPE_SPHERE, {0.02, 0, 0}, {0, 0, 0.02}), FaceSide::kTop, kPi, f));
  EXPECT_FALSE(geometry::support_face(view(SG_SHAPE_POINT, {0, 0, 0}, {0, 0, 0.02}), FaceSide::kBottom, kPi, f));
}

TEST(Faces, OverlapOfProjections) {
  Face a, b;
  geometry::support_face(box({0, 0, 0.075}), FaceSide::kBottom, 10 * kDeg, a);
  geometry::support_face(box({0, 0, 0.025}), FaceSide::kTop, 10 * kDeg, b);
  EXPECT_NEAR(geometry::projected_overlap(a.polygon, b.polygon), 0.0025, 1e-12) << "aligned: full overlap";
  geometry::support_face(box({0.025, 0, 0.075}), FaceSide::kBottom, 10 * kDeg, a);
  EXPECT_NEAR(geometry::projected_overlap(a.polygon, b.polygon), 0.00125, 1e-12) << "half off";
  geometry::support_face(box({0.05, 0, 0.075}), FaceSide::kBottom, 10 * kDeg, a);
  EXPECT_NEAR(geometry::projected_overlap(a.polygon, b.polygon), 0.0, 1e-12) << "edge to edge: none";
  geometry::support_face(box({0, 0, 0.075}, rpy_deg(0, 0, 45)), FaceSide::kBottom, 10 * kDeg, a);
  // A square turned 45° over an equal square: the overlap is a regular octagon.
  const double octagon = 0.0025 * 2 * (std::sqrt(2.0) - 1);
  EXPECT_NEAR(geometry::projected_overlap(a.polygon, b.polygon), octagon, 1e-9);
  EXPECT_NEAR(geometry::projected_overlap(b.polygon, a.polygon), octagon, 1e-9) << "symmetric";
}

// The FCL adapter on a small world built from the thesis cell.
class World : public ::testing::Test {
 protected:
  void SetUp() override {
    Expected<CellModel> m = build_model(shipped_thesis_text());
    ASSERT_TRUE(m) << m.error().message;
    model_ = std::make_unique<CellModel>(std::move(m).value());
    sut_ = std::make_unique<GeometryWorld>(*model_, 8, model_->max_reach());
  }
  sg_object_view place(std::uint32_t i, std::array<double, 3> p, std::array<double, 4> q = {0, 0, 0, 1}) {
    const sg_object_view v = box(p, q, i);
    sut_->place(ObjectIndex(i), *model_->find_type("cube"), v);
    sut_->commit();
    return v;
  }
  std::unique_ptr<CellModel> model_;
  std::unique_ptr<GeometryWorld> sut_;
};

TEST_F(World, SurfaceDistanceBetweenBoxes) {
  place(0, {0, 0, 0.025});
  place(1, {0.07, 0, 0.025});
  double d = -1;
  ASSERT_EQ(sut_->surface_distance(ObjectIndex(0), ObjectIndex(1), &d), SG_OK);
  EXPECT_NEAR(d, 0.02, 1e-6);
  place(1, {0.04, 0, 0.025});  // overlapping
  ASSERT_EQ(sut_->surface_distance(ObjectIndex(0), ObjectIndex(1), &d), SG_OK);
  EXPECT_EQ(d, 0.0);
  EXPECT_EQ(sut_->surface_distance(ObjectIndex(0), ObjectIndex(5), &d), SG_ERR_STATE) << "slot 5 was never placed";
}

TEST_F(World, SupportContactGapAndOverlap) {
  const auto lower = place(0, {0, 0, 0.025});
  sg_support_contact c{};
  auto upper = place(1, {0.01, 0, 0.078});  // 3 mm above, shifted 1 cm
  ASSERT_EQ(sut_->support_contact(upper, lower, 10 * kDeg, &c), SG_CONTACT_FOUND);
  EXPECT_NEAR(c.gap, 0.003, 1e-6);
  EXPECT_NEAR(c.overlap_fraction, 0.8, 1e-9);
  upper = place(1, {0, 0, 0.073});  // 2 mm into it
  ASSERT_EQ(sut_->support_contact(upper, lower, 10 * kDeg, &c), SG_CONTACT_FOUND);
  EXPECT_NEAR(c.gap, -0.002, 1e-9);
  // Reversed: the lower box is the one underneath.
  EXPECT_EQ(sut_->support_contact(lower, upper, 10 * kDeg, &c), SG_CONTACT_NONE);
  upper = place(1, {0.05, 0, 0.025});  // beside, touching: the faces do not face each other
  EXPECT_EQ(sut_->support_contact(upper, lower, 10 * kDeg, &c), SG_CONTACT_NONE);
  upper = place(1, {0.049, 0, 0.025});  // beside, a millimetre over its edge, at the same height
  EXPECT_EQ(sut_->support_contact(upper, lower, 10 * kDeg, &c), SG_CONTACT_NONE) << "not above it";
  upper = place(1, {0.049, 0, 0.030});  // the same, 5 mm higher: above it, far into it
  ASSERT_EQ(sut_->support_contact(upper, lower, 10 * kDeg, &c), SG_CONTACT_FOUND);
  EXPECT_NEAR(c.gap, -0.045, 1e-9);
  EXPECT_NEAR(c.overlap_fraction, 0.02, 1e-9);
  upper = place(1, {0, 0, 0.075}, rpy_deg(45, 0, 0));
  EXPECT_EQ(sut_->support_contact(upper, lower, 10 * kDeg, &c), SG_CONTACT_NOT_APPLICABLE) << "no bottom face";
}

TEST_F(World, TheBroadphasePairsOnlyObjectsWithinReach) {
  place(0, {0, 0, 0.025});
  place(1, {0.05 + 0.006, 0, 0.025});  // 6 mm apart: within the cell's 1 cm reach
  place(2, {0.05 + 0.2, 0, 0.025});    // 20 cm apart
  ObjectIndex near[8];
  const std::uint32_t n = sut_->near_objects(ObjectIndex(0), near, 8);
  ASSERT_EQ(n, 1u);
  EXPECT_EQ(near[0], ObjectIndex(1));
  EXPECT_TRUE(sut_->near(ObjectIndex(0), ObjectIndex(1)));
  EXPECT_FALSE(sut_->near(ObjectIndex(0), ObjectIndex(2)));
  EXPECT_FALSE(sut_->near(ObjectIndex(0), ObjectIndex(3))) << "never placed";
  place(2, {0, 0, 0.075});  // moved next to 0
  EXPECT_EQ(sut_->near_objects(ObjectIndex(0), near, 8), 2u);
}

}  // namespace
}  // namespace sg::test
