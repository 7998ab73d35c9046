#include "geometry/support.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace sg::geometry {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using RowMajor3 = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

Vector3d centre_of(const sg_object_view& o) { return {o.position[0], o.position[1], o.position[2]}; }
// Body z (a cylinder's or cone's axis, towards the apex) in world coordinates.
Vector3d axis_of(const sg_object_view& o) { return {o.rotation[2], o.rotation[5], o.rotation[8]}; }

// The tilt of the curved surface of o at its lowest (wanted = -z) or
// highest (+z) region: the angle between `wanted` and the nearest outward
// normal of that surface; infinity for shapes without one.
double curved_tilt(const sg_object_view& o, const Vector3d& wanted) noexcept {
  switch (o.shape) {
    case SG_SHAPE_SPHERE:
      return 0;
    case SG_SHAPE_CYLINDER:
      // Lateral normals are perpendicular to the axis: the nearest one is
      // as far from `wanted` as the axis is from the horizontal plane.
      return std::asin(std::clamp(std::abs(axis_of(o).dot(wanted)), 0.0, 1.0));
    case SG_SHAPE_CONE: {
      // Lateral normals lean towards the apex by the half-angle alpha: with
      // beta the angle of `wanted` above the plane normal to the axis
      // (towards the apex), the nearest normal is |alpha - beta| away.
      const double alpha = std::atan2(o.dims[0], o.dims[1]);
      const double beta = std::asin(std::clamp(axis_of(o).dot(wanted), -1.0, 1.0));
      return std::abs(alpha - beta);
    }
    default:
      return kInfinity;
  }
}

// The vertical distance from q to the plane through p0 with unit normal n,
// positive on the side n points to.
double vertical_clearance(const Vector3d& q, const Vector3d& p0, const Vector3d& n) noexcept {
  return n.dot(q - p0) / std::abs(n.z());
}

// z of the (non-vertical) plane through p0 with normal n above (x, y).
double plane_height(const Vector3d& p0, const Vector3d& n, const Vector2d& xy) noexcept {
  return p0.z() - (n.x() * (xy.x() - p0.x()) + n.y() * (xy.y() - p0.y())) / n.z();
}

// The part [low, high] of [lo, hi] where a s^2 + b s + c <= 0, given that it
// is an interval (a convex body cut by a line); false when it is empty.
bool quadratic_interval(double a, double b, double c, double lo, double hi, double& low, double& high) noexcept {
  if (!(lo <= hi)) return false;
  std::array<double, 4> cuts{lo, hi, 0, 0};
  int n = 2;
  const double scale = std::max({std::abs(a), std::abs(b), std::abs(c), 1e-300});
  if (std::abs(a) <= 1e-12 * scale) {
    if (b != 0) cuts[n++] = -c / b;
  } else {
    const double disc = b * b - 4 * a * c;
    if (disc >= 0) {
      const double root = std::sqrt(disc);
      // The stable pair of roots (no cancellation).
      const double q = -0.5 * (b + std::copysign(root, b));
      cuts[n++] = q / a;
      if (q != 0) cuts[n++] = c / q;
    }
  }
  std::sort(cuts.begin(), cuts.begin() + n);
  bool found = false;
  auto value = [&](double s) { return (a * s + b) * s + c; };
  for (int i = 0; i + 1 < n; ++i) {
    const double s0 = std::clamp(cuts[i], lo, hi), s1 = std::clamp(cuts[i + 1], lo, hi);
    if (s1 < s0) continue;
    if (value(0.5 * (s0 + s1)) <= 0) {
      if (!found) low = s0;
      high = s1;
      found = true;
    }
  }
  if (!found && lo == hi && value(lo) <= 0) {
    low = high = lo;
    found = true;
  }
  return found;
}

// The part of the line p0 + s d (body frame) within |p_k| <= half_k.
bool slab(double p0, double d, double half, double& lo, double& hi) noexcept {
  if (std::abs(d) < 1e-15) return std::abs(p0) <= half;
  double s0 = (-half - p0) / d, s1 = (half - p0) / d;
  if (s0 > s1) std::swap(s0, s1);
  lo = std::max(lo, s0);
  hi = std::min(hi, s1);
  return lo <= hi;
}

// The line's segment in the segment-like support set, within the outline:
// clearance at its two clipped ends (min) and the fraction it covers.
bool segment_over(const Segment& s, const Outline& under, const Vector3d& p0, const Vector3d& n,
                  SurfaceContact& out) noexcept {
  const Vector2d a = s.a.head<2>(), b = s.b.head<2>();
  double s0 = 0, s1 = 0;
  if (!clip_segment(under, a, b, s0, s1)) return false;
  const Vector3d e0 = s.a + s0 * (s.b - s.a), e1 = s.a + s1 * (s.b - s.a);
  out.gap = std::min(vertical_clearance(e0, p0, n), vertical_clearance(e1, p0, n));
  const double length = (b - a).norm();
  if (length < 1e-12) {
    out.overlap_fraction = 1;  // a point, over the face
  } else {
    const double reference = std::min(length, width_along(under, (b - a) / length));
    out.overlap_fraction = reference > 0 ? std::min(1.0, (s1 - s0) * length / reference) : 1.0;
  }
  out.at = 0.5 * (e0 + e1).head<2>();
  return true;
}

}  // namespace

SupportSurface support_surface(const sg_object_view& o, FaceSide side, double max_tilt) noexcept {
  SupportSurface out;
  const double face_tilt = nearest_face(o, side, out.face);
  const double round_tilt = curved_tilt(o, Vector3d(0, 0, side == FaceSide::kTop ? 1.0 : -1.0));
  if (face_tilt <= round_tilt && face_tilt <= max_tilt) {
    out.kind = SurfaceKind::kFace;
    out.tilt = face_tilt;
  } else if (round_tilt <= max_tilt) {
    out.kind = SurfaceKind::kCurved;
    out.tilt = round_tilt;
  }
  return out;
}

Segment curved_support(const sg_object_view& o, const Vector3d& d) noexcept {
  const Vector3d c = centre_of(o);
  switch (o.shape) {
    case SG_SHAPE_SPHERE: {
      const Vector3d p = c + o.dims[0] * d;
      return {p, p};
    }
    case SG_SHAPE_CYLINDER:
    case SG_SHAPE_CONE: {
      const Vector3d axis = axis_of(o);
      const double r = o.dims[0], half_h = o.dims[1] / 2;
      Vector3d u = d - d.dot(axis) * axis;  // towards d, across the axis
      const double across = u.norm();
      if (across < 1e-12) {
        // d along the axis: the end on d's side (its centre stands for it).
        const Vector3d p = c + std::copysign(half_h, d.dot(axis)) * axis;
        return {p, p};
      }
      u /= across;
      if (o.shape == SG_SHAPE_CYLINDER) return {c - half_h * axis + r * u, c + half_h * axis + r * u};
      return {c - half_h * axis + r * u, c + half_h * axis};  // base rim to apex
    }
    default:
      return {c, c};
  }
}

bool vertical_extent(const sg_object_view& o, double x, double y, double& low, double& high) noexcept {
  const RowMajor3 R(o.rotation);
  // The line (x, y, s) in body coordinates: p0 + s d, s being world z.
  const Vector3d p0 = R.transpose() * (Vector3d(x, y, 0) - centre_of(o));
  const Vector3d d = R.transpose() * Vector3d::UnitZ();
  double lo = -kInfinity, hi = kInfinity;
  switch (o.shape) {
    case SG_SHAPE_BOX:
      for (int k = 0; k < 3; ++k) {
        if (!slab(p0[k], d[k], o.dims[k] / 2, lo, hi)) return false;
      }
      break;
    case SG_SHAPE_SPHERE: {
      const double r = o.dims[0];
      // |p0 + s d|^2 <= r^2 (d a unit vector) lies within |s| <= |p0| + r.
      const double reach = p0.norm() + r + 1;
      if (!quadratic_interval(1.0, 2 * p0.dot(d), p0.squaredNorm() - r * r, -reach, reach, lo, hi)) return false;
      break;
    }
    case SG_SHAPE_CYLINDER: {
      const double r = o.dims[0], half_h = o.dims[1] / 2;
      if (!slab(p0.z(), d.z(), half_h, lo, hi)) return false;
      const double a = d.x() * d.x() + d.y() * d.y();
      const double b = 2 * (p0.x() * d.x() + p0.y() * d.y());
      const double c = p0.x() * p0.x() + p0.y() * p0.y() - r * r;
      if (std::isinf(lo) || std::isinf(hi)) {
        // Parallel to the ends' planes: the slab bounds nothing along s.
        const double reach = p0.norm() + r + half_h + 1;
        lo = std::max(lo, -reach);
        hi = std::min(hi, reach);
      }
      double l = 0, h = 0;
      if (!quadratic_interval(a, b, c, lo, hi, l, h)) return false;
      lo = l;
      hi = h;
      break;
    }
    case SG_SHAPE_CONE: {
      // Inside: |z| <= h/2 and rho <= k (h/2 - z), k = r/h; within the slab
      // (h/2 - z >= 0) that is rho^2 - k^2 (h/2 - z)^2 <= 0, a convex set.
      const double r = o.dims[0], height = o.dims[1], half_h = height / 2, k = r / height;
      if (!slab(p0.z(), d.z(), half_h, lo, hi)) return false;
      if (std::isinf(lo) || std::isinf(hi)) {
        const double reach = p0.norm() + r + half_h + 1;
        lo = std::max(lo, -reach);
        hi = std::min(hi, reach);
      }
      const double w0 = half_h - p0.z(), wd = -d.z();  // h/2 - z along the line
      const double a = d.x() * d.x() + d.y() * d.y() - k * k * wd * wd;
      const double b = 2 * (p0.x() * d.x() + p0.y() * d.y() - k * k * w0 * wd);
      const double c = p0.x() * p0.x() + p0.y() * p0.y() - k * k * w0 * w0;
      double l = 0, h = 0;
      if (!quadratic_interval(a, b, c, lo, hi, l, h)) return false;
      lo = l;
      hi = h;
      break;
    }
    default:
      return false;
  }
  if (!(lo <= hi) || std::isinf(lo) || std::isinf(hi)) return false;
  low = lo;
  high = hi;
  return true;
}

bool face_on_face(const Face& bottom, const Face& top, SurfaceContact& out) noexcept {
  const Outline lower = project(bottom.polygon), upper_of_top = project(top.polygon);
  const Outline overlap = intersect(lower, upper_of_top);
  const double overlap_area = area(overlap);
  if (overlap.n < 3 || !(overlap_area > 0)) return false;
  // The clearance between two planes is affine over the overlap: its
  // smallest value is at a vertex.
  double gap = kInfinity;
  Vector2d centroid = Vector2d::Zero();
  for (int i = 0; i < overlap.n; ++i) {
    const Vector2d& xy = overlap.v[i];
    gap = std::min(gap, plane_height(bottom.centroid, bottom.normal, xy) - plane_height(top.centroid, top.normal, xy));
    centroid += xy;
  }
  const double smaller = std::min(area(lower), area(upper_of_top));
  out.gap = gap;
  out.overlap_fraction = smaller > 0 ? std::min(1.0, overlap_area / smaller) : 0.0;
  out.at = centroid / overlap.n;
  return std::isfinite(out.gap);
}

bool curved_on_face(const sg_object_view& upper, const Face& top, SurfaceContact& out) noexcept {
  // The upper object first touches the face's plane with its points
  // farthest along the plane's inward normal.
  const Segment s = curved_support(upper, -top.normal);
  return segment_over(s, project(top.polygon), top.centroid, top.normal, out);
}

bool face_on_curved(const Face& bottom, const sg_object_view& lower, SurfaceContact& out) noexcept {
  const Segment s = curved_support(lower, -bottom.normal);
  return segment_over(s, project(bottom.polygon), bottom.centroid, bottom.normal, out);
}

}  // namespace sg::geometry
