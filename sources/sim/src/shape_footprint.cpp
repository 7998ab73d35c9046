// Shape extents for settling. Circles are sampled for the outline only; the
// vertical extent is computed in closed form so that a resting height is exact.

#include "shape_footprint.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace sg::sim {

namespace {

constexpr int kCircleSamples = 64;
// Outlines closer than this do not overlap: cubes placed side by side,
// exactly touching, do not support each other.
constexpr double kOverlapEpsilon = 1e-6;

// Horizontal half-spread factor of a circle whose normal is `axis`: the
// circle of radius r spans r * this above and below its centre.
double circle_spread(const Eigen::Vector3d& axis) {
  return std::sqrt(std::max(0.0, 1.0 - axis.z() * axis.z()));
}

void add_circle(const Eigen::Vector3d& centre, const Eigen::Vector3d& axis, double radius,
                std::vector<Eigen::Vector2d>& out) {
  const Eigen::Vector3d u = axis.unitOrthogonal();
  const Eigen::Vector3d v = axis.cross(u);
  for (int i = 0; i < kCircleSamples; ++i) {
    const double a = 2.0 * std::numbers::pi * i / kCircleSamples;
    const Eigen::Vector3d p = centre + radius * (std::cos(a) * u + std::sin(a) * v);
    out.emplace_back(p.x(), p.y());
  }
}

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

}  // namespace

VerticalExtent vertical_extent(const ObjectShape& g, const Eigen::Vector3d& c, const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
  const Eigen::Vector3d axis = r.col(2);
  switch (g.shape) {
    case SG_SHAPE_BOX: {
      const double half = 0.5 * (std::abs(r(2, 0)) * g.dims[0] + std::abs(r(2, 1)) * g.dims[1] +
                                 std::abs(r(2, 2)) * g.dims[2]);
      return {c.z() - half, c.z() + half};
    }
    case SG_SHAPE_CYLINDER: {
      const double half = 0.5 * g.dims[1] * std::abs(axis.z()) + g.dims[0] * circle_spread(axis);
      return {c.z() - half, c.z() + half};
    }
    case SG_SHAPE_CONE: {
      const double apex = c.z() + 0.5 * g.dims[1] * axis.z();
      const double base = c.z() - 0.5 * g.dims[1] * axis.z();
      const double rim = g.dims[0] * circle_spread(axis);
      return {std::min(apex, base - rim), std::max(apex, base + rim)};
    }
    case SG_SHAPE_SPHERE:
      return {c.z() - g.dims[0], c.z() + g.dims[0]};
    case SG_SHAPE_POINT:
      break;
  }
  return {c.z(), c.z()};
}

Footprint footprint(const ObjectShape& g, const Eigen::Vector3d& c, const Eigen::Quaterniond& q) {
  Footprint f;
  const VerticalExtent e = vertical_extent(g, c, q);
  f.z_min = e.z_min;
  f.z_max = e.z_max;
  const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
  const Eigen::Vector3d axis = r.col(2);
  std::vector<Eigen::Vector2d> points;
  switch (g.shape) {
    case SG_SHAPE_BOX:
      for (int i = 0; i < 8; ++i) {
        const Eigen::Vector3d corner((i & 1 ? 0.5 : -0.5) * g.dims[0], (i & 2 ? 0.5 : -0.5) * g.dims[1],
                                     (i & 4 ? 0.5 : -0.5) * g.dims[2]);
        const Eigen::Vector3d p = c + r * corner;
        points.emplace_back(p.x(), p.y());
      }
      break;
    case SG_SHAPE_CYLINDER:
      add_circle(c - 0.5 * g.dims[1] * axis, axis, g.dims[0], points);
      add_circle(c + 0.5 * g.dims[1] * axis, axis, g.dims[0], points);
      break;
    case SG_SHAPE_CONE: {
      add_circle(c - 0.5 * g.dims[1] * axis, axis, g.dims[0], points);
      const Eigen::Vector3d apex = c + 0.5 * g.dims[1] * axis;
      points.emplace_back(apex.x(), apex.y());
      break;
    }
    case SG_SHAPE_SPHERE:
      add_circle(c, Eigen::Vector3d::UnitZ(), g.dims[0], points);
      break;
    case SG_SHAPE_POINT:
      points.emplace_back(c.x(), c.y());
      break;
  }
  f.outline = convex_hull(std::move(points));
  return f;
}

std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (pts.size() < 3) return pts;
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  std::size_t k = 0;
  for (const Eigen::Vector2d& p : pts) {  // lower hull
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 1e-15) --k;
    hull[k++] = p;
  }
  const std::size_t lower = k + 1;
  for (std::size_t i = pts.size() - 1; i-- > 0;) {  // upper hull
    while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i]) <= 1e-15) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  return hull;
}

bool footprints_overlap(const Footprint& a, const Footprint& b) {
  if (a.outline.size() < 3 || b.outline.size() < 3) return false;  // no area, no support
  // Separating axis theorem over both outlines' edge normals.
  for (const Footprint* f : {&a, &b}) {
    const std::vector<Eigen::Vector2d>& poly = f->outline;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Eigen::Vector2d edge = poly[(i + 1) % poly.size()] - poly[i];
      const double length = edge.norm();
      if (length <= 0) continue;
      const Eigen::Vector2d n(-edge.y() / length, edge.x() / length);
      double a_min = std::numeric_limits<double>::infinity(), a_max = -a_min;
      double b_min = a_min, b_max = -a_min;
      for (const Eigen::Vector2d& p : a.outline) {
        a_min = std::min(a_min, n.dot(p));
        a_max = std::max(a_max, n.dot(p));
      }
      for (const Eigen::Vector2d& p : b.outline) {
        b_min = std::min(b_min, n.dot(p));
        b_max = std::max(b_max, n.dot(p));
      }
      if (a_max <= b_min + kOverlapEpsilon || b_max <= a_min + kOverlapEpsilon) return false;
    }
  }
  return true;
}

}  // namespace sg::sim
