// shape_distance — the signed distance from a world point to an object's
// surface, from the object's view alone (shape, dimensions, pose): negative
// inside, zero on the surface, positive outside. Exact for every shape the
// host knows (box, cylinder, cone, sphere); a tool point has no inside.
// Header-only and internal to plugins/ (not installed, unlike <sg/plugin_sdk.hpp>). REAL-TIME:
// a few dozen flops, no allocation.
#ifndef SG_PLUGINS_SHAPE_DISTANCE_HPP
#define SG_PLUGINS_SHAPE_DISTANCE_HPP

#include <sg/plugin.h>

#include <algorithm>
#include <cmath>

namespace sg::plugins {

namespace detail {

// Distance from (x, y) to the segment (ax, ay)-(bx, by) in a plane.
inline double segment_distance(double x, double y, double ax, double ay, double bx, double by) noexcept {
  const double dx = bx - ax, dy = by - ay;
  const double length2 = dx * dx + dy * dy;
  const double s = length2 > 0 ? std::clamp(((x - ax) * dx + (y - ay) * dy) / length2, 0.0, 1.0) : 0.0;
  return std::hypot(x - (ax + s * dx), y - (ay + s * dy));
}

// Signed distance to a box of half sizes (hx, hy) in a plane, centred.
inline double rectangle_distance(double x, double y, double hx, double hy) noexcept {
  const double qx = std::abs(x) - hx, qy = std::abs(y) - hy;
  return std::hypot(std::max(qx, 0.0), std::max(qy, 0.0)) + std::min(std::max(qx, qy), 0.0);
}

}  // namespace detail

// REAL-TIME. Signed distance in metres from the world point p to the
// surface of `object`; NaN for a shape without an inside (a tool point).
inline double signed_distance(const sg_object_view& object, const double p[3]) noexcept {
  // The point in the object's body frame: R^T (p - c), R row-major.
  const double* R = object.rotation;
  const double w[3] = {p[0] - object.position[0], p[1] - object.position[1], p[2] - object.position[2]};
  const double x = R[0] * w[0] + R[3] * w[1] + R[6] * w[2];
  const double y = R[1] * w[0] + R[4] * w[1] + R[7] * w[2];
  const double z = R[2] * w[0] + R[5] * w[1] + R[8] * w[2];
  const double* d = object.dims;
  switch (object.shape) {
    case SG_SHAPE_BOX: {
      const double qx = std::abs(x) - d[0] / 2, qy = std::abs(y) - d[1] / 2, qz = std::abs(z) - d[2] / 2;
      const double ox = std::max(qx, 0.0), oy = std::max(qy, 0.0), oz = std::max(qz, 0.0);
      return std::sqrt(ox * ox + oy * oy + oz * oz) + std::min(std::max({qx, qy, qz}), 0.0);
    }
    case SG_SHAPE_SPHERE:
      return std::sqrt(x * x + y * y + z * z) - d[0];
    case SG_SHAPE_CYLINDER:
      // A rectangle in the (radius, height) half-plane, turned about the axis.
      return detail::rectangle_distance(std::hypot(x, y), z, d[0], d[1] / 2);
    case SG_SHAPE_CONE: {
      // A triangle in the (radius, height) half-plane: base from (0, -h/2) to
      // (r, -h/2), slant from (r, -h/2) to the apex (0, h/2).
      const double r = d[0], half_h = d[1] / 2, rho = std::hypot(x, y);
      const double to_base = detail::segment_distance(rho, z, 0, -half_h, r, -half_h);
      const double to_slant = detail::segment_distance(rho, z, r, -half_h, 0, half_h);
      const double nearest = std::min(to_base, to_slant);
      const bool inside = z >= -half_h && z <= half_h && rho <= r * (half_h - z) / d[1];
      return inside ? -nearest : nearest;
    }
    default:
      return std::nan("");
  }
}

}  // namespace sg::plugins

#endif  // SG_PLUGINS_SHAPE_DISTANCE_HPP
