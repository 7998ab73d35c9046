// The SDK's geometry helpers (<sg/plugin_sdk.hpp> "geometry"), against the
// shapes' own points: random poses of every shape, the support function and
// its point against the maximum over sampled surface points, the world
// bounds against the support along each world axis, a box's faces.

#include <gtest/gtest.h>

#include <sg/plugin_sdk.hpp>

#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace {

using sg::sdk::Vec3;

Vec3 unit(Vec3 v) { return (1.0 / std::sqrt(sg::sdk::dot(v, v))) * v; }

// A view of `shape` with dims at a random position and rotation.
sg_object_view random_view(sg_shape shape, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.01, 0.2);
  double q[4] = {g(rng), g(rng), g(rng), g(rng)};
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (double& c : q) c /= n;
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  sg_object_view v{};
  v.shape = shape;
  v.id = "x";
  v.type = "t";
  v.dims[0] = u(rng);
  v.dims[1] = shape == SG_SHAPE_SPHERE ? 0 : u(rng);
  v.dims[2] = shape == SG_SHAPE_BOX ? u(rng) : 0;
  v.position[0] = g(rng);
  v.position[1] = g(rng);
  v.position[2] = g(rng);
  const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
                       2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                       2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
  for (int i = 0; i < 9; ++i) v.rotation[i] = r[i];
  return v;
}

// Points of the shape's surface where its support is attained for some
// direction: a box's corners, a cylinder's two rims, a cone's apex and base
// rim, a sphere's surface (sampled).
std::vector<Vec3> extreme_points(const sg_object_view& v) {
  using sg::sdk::axis;
  const Vec3 c = sg::sdk::centre(v);
  std::vector<Vec3> out;
  constexpr int kRim = 720;
  if (v.shape == SG_SHAPE_BOX) {
    for (int m = 0; m < 8; ++m) {
      Vec3 p = c;
      for (int k = 0; k < 3; ++k) p = p + (((m >> k) & 1 ? 0.5 : -0.5) * v.dims[k]) * axis(v, k);
      out.push_back(p);
    }
  } else if (v.shape == SG_SHAPE_CYLINDER || v.shape == SG_SHAPE_CONE) {
    const double h = 0.5 * v.dims[1];
    for (int i = 0; i < kRim; ++i) {
      const double a = 2 * std::numbers::pi * i / kRim;
      const Vec3 radial = (v.dims[0] * std::cos(a)) * axis(v, 0) + (v.dims[0] * std::sin(a)) * axis(v, 1);
      out.push_back(c + radial - h * axis(v, 2));
      if (v.shape == SG_SHAPE_CYLINDER) out.push_back(c + radial + h * axis(v, 2));
    }
    if (v.shape == SG_SHAPE_CONE) out.push_back(c + h * axis(v, 2));
  } else if (v.shape == SG_SHAPE_SPHERE) {
    for (int i = 0; i < kRim; ++i) {
      for (int j = 0; j <= 90; ++j) {
        const double a = 2 * std::numbers::pi * i / kRim, b = std::numbers::pi * j / 90;
        out.push_back(c + v.dims[0] * Vec3{std::sin(b) * std::cos(a), std::sin(b) * std::sin(a), std::cos(b)});
      }
    }
  }
  return out;
}

double max_along(const std::vector<Vec3>& points, const Vec3& c, const Vec3& u) {
  double best = -1e300;
  for (const Vec3& p : points) best = std::max(best, sg::sdk::dot(p - c, u));
  return best;
}

TEST(SdkGeometry, TheSupportIsTheFarthestPointOfTheShapeAlongADirection) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  for (const sg_shape shape : {SG_SHAPE_BOX, SG_SHAPE_CYLINDER, SG_SHAPE_CONE, SG_SHAPE_SPHERE}) {
    for (int trial = 0; trial < 40; ++trial) {
      const sg_object_view v = random_view(shape, rng);
      const std::vector<Vec3> points = extreme_points(v);
      const Vec3 c = sg::sdk::centre(v);
      for (int d = 0; d < 20; ++d) {
        const Vec3 u = unit({g(rng), g(rng), g(rng)});
        const double s = sg::sdk::support(v, u);
        // Sampled rims fall short of the true maximum by at most
        // r(1 - cos(pi/720)) = 1e-5 r; the sphere's 2-degree grid by
        // r(1 - cos(1 deg)) = 1.5e-4 r.
        const double tolerance = shape == SG_SHAPE_BOX      ? 1e-12
                                 : shape == SG_SHAPE_SPHERE ? 3e-4 * v.dims[0]
                                                            : 2e-5 * v.dims[0] + 1e-12;
        EXPECT_NEAR(s, max_along(points, c, u), tolerance) << "shape " << shape;
        EXPECT_GE(s + 1e-12, max_along(points, c, u)) << "nothing of the shape lies beyond it";
        // The support point is on the shape's extreme and attains it.
        const Vec3 p = sg::sdk::support_point(v, u);
        EXPECT_NEAR(sg::sdk::dot(p - c, u), s, 1e-12) << "shape " << shape;
      }
    }
  }
}

TEST(SdkGeometry, WorldBoundsAreTheSupportAlongEachWorldAxis) {
  std::mt19937_64 rng(11);
  for (const sg_shape shape : {SG_SHAPE_BOX, SG_SHAPE_CYLINDER, SG_SHAPE_CONE, SG_SHAPE_SPHERE, SG_SHAPE_POINT}) {
    for (int trial = 0; trial < 20; ++trial) {
      const sg_object_view v = random_view(shape, rng);
      const sg::sdk::Bounds b = sg::sdk::world_bounds(v);
      const std::vector<Vec3> points = extreme_points(v);
      for (const Vec3& p : points) {
        EXPECT_GE(p.x, b.lo.x - 1e-12);
        EXPECT_LE(p.x, b.hi.x + 1e-12);
        EXPECT_GE(p.y, b.lo.y - 1e-12);
        EXPECT_LE(p.y, b.hi.y + 1e-12);
        EXPECT_GE(p.z, b.lo.z - 1e-12);
        EXPECT_LE(p.z, b.hi.z + 1e-12);
      }
      if (shape == SG_SHAPE_BOX) {  // tight: a corner on each side
        const Vec3 c = sg::sdk::centre(v);
        EXPECT_NEAR(b.hi.z - c.z, max_along(points, c, {0, 0, 1}), 1e-12);
        EXPECT_NEAR(c.x - b.lo.x, max_along(points, c, {-1, 0, 0}), 1e-12);
      }
      if (shape == SG_SHAPE_POINT) {
        EXPECT_EQ(b.lo.x, b.hi.x);
        EXPECT_EQ(b.lo.z, v.position[2]);
      }
    }
  }
}

TEST(SdkGeometry, ABoxFaceIsTheOneFacingTheDirectionCounterClockwiseFromOutside) {
  sg_object_view box{};
  box.shape = SG_SHAPE_BOX;
  box.dims[0] = 0.2;
  box.dims[1] = 0.1;
  box.dims[2] = 0.04;
  box.position[2] = 0.02;
  box.rotation[0] = box.rotation[4] = box.rotation[8] = 1;
  const sg::sdk::Face bottom = sg::sdk::box_face(box, {0, 0, -1});
  EXPECT_EQ(bottom.normal.z, -1);
  EXPECT_NEAR(bottom.centre.z, 0.0, 1e-15);
  const sg::sdk::Face top = sg::sdk::box_face(box, {0.1, 0, 1});
  EXPECT_EQ(top.normal.z, 1);
  EXPECT_NEAR(top.centre.z, 0.04, 1e-15);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const sg_object_view v = random_view(SG_SHAPE_BOX, rng);
    const Vec3 d{g(rng), g(rng), g(rng)};
    const sg::sdk::Face f = sg::sdk::box_face(v, d);
    // The face whose normal is closest to d; its corners on the box, its
    // plane at the box's support along the normal; (c1 - c0) x (c2 - c1)
    // along the normal: counter-clockwise seen from outside.
    double best = -2;
    for (int k = 0; k < 3; ++k) {
      best = std::max(best, std::fabs(sg::sdk::dot(unit(d), sg::sdk::axis(v, k))));
    }
    EXPECT_NEAR(sg::sdk::dot(unit(d), f.normal), best, 1e-12);
    const Vec3 c = sg::sdk::centre(v);
    for (const Vec3& p : f.corners) EXPECT_NEAR(sg::sdk::dot(p - c, f.normal), sg::sdk::support(v, f.normal), 1e-12);
    const Vec3 e1 = f.corners[1] - f.corners[0], e2 = f.corners[2] - f.corners[1];
    const Vec3 cross{e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z, e1.x * e2.y - e1.y * e2.x};
    EXPECT_GT(sg::sdk::dot(cross, f.normal), 0) << "counter-clockwise from outside";
  }
  sg_object_view ball = box;
  ball.shape = SG_SHAPE_SPHERE;
  EXPECT_EQ(sg::sdk::box_face(ball, {0, 0, 1}).normal.z, 0) << "no flat face";
}

}  // namespace
