#include "geometry/faces.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace sg::geometry {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

double cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

double signed_area(const Outline& p) noexcept {
  double a = 0;
  for (int i = 0; i < p.n; ++i) a += cross(p.v[i], p.v[(i + 1) % p.n]);
  return 0.5 * a;
}

// Body-frame face k: its outward normal and its vertices, in cyclic order.
struct BodyFace {
  Vector3d normal;
  Polygon polygon;
};

int body_faces(const sg_object_view& o, std::array<BodyFace, 6>& faces) noexcept {
  const double* d = o.dims;
  switch (o.shape) {
    case SG_SHAPE_BOX: {
      const Vector3d half(d[0] / 2, d[1] / 2, d[2] / 2);
      int n = 0;
      for (int axis = 0; axis < 3; ++axis) {
        const int i = (axis + 1) % 3, j = (axis + 2) % 3;
        for (const double sign : {1.0, -1.0}) {
          BodyFace& f = faces[n++];
          f.normal = Vector3d::Zero();
          f.normal[axis] = sign;
          const double corners[4][2] = {{1, 1}, {-1, 1}, {-1, -1}, {1, -1}};
          f.polygon.n = 4;
          for (int c = 0; c < 4; ++c) {
            Vector3d v = Vector3d::Zero();
            v[axis] = sign * half[axis];
            v[i] = corners[c][0] * half[i];
            v[j] = corners[c][1] * half[j];
            f.polygon.v[c] = v;
          }
        }
      }
      return n;
    }
    case SG_SHAPE_CYLINDER:
    case SG_SHAPE_CONE: {
      const double r = d[0], h = d[1];
      const bool cone = o.shape == SG_SHAPE_CONE;
      int n = 0;
      for (const double sign : {-1.0, 1.0}) {
        if (cone && sign > 0) continue;  // the apex is no face
        BodyFace& f = faces[n++];
        f.normal = Vector3d(0, 0, sign);
        f.polygon.n = kDiscVertices;
        for (int k = 0; k < kDiscVertices; ++k) {
          const double a = 2 * std::numbers::pi * k / kDiscVertices;
          f.polygon.v[k] = Vector3d(r * std::cos(a), r * std::sin(a), sign * h / 2);
        }
      }
      return n;
    }
    default:
      return 0;
  }
}

}  // namespace

double nearest_face(const sg_object_view& o, FaceSide side, Face& out) noexcept {
  std::array<BodyFace, 6> faces;
  const int n = body_faces(o, faces);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(o.rotation);
  const Eigen::Map<const Vector3d> p(o.position);
  const Vector3d wanted(0, 0, side == FaceSide::kTop ? 1.0 : -1.0);
  int best = -1;
  double best_cos = -2;
  for (int k = 0; k < n; ++k) {
    const double c = (R * faces[k].normal).dot(wanted);
    if (c > best_cos) {
      best_cos = c;
      best = k;
    }
  }
  if (best < 0) return std::numeric_limits<double>::infinity();
  const BodyFace& f = faces[best];
  out.normal = R * f.normal;
  out.tilt = std::acos(std::clamp(best_cos, -1.0, 1.0));
  out.polygon.n = f.polygon.n;
  out.centroid = Vector3d::Zero();
  for (int i = 0; i < f.polygon.n; ++i) {
    out.polygon.v[i] = R * f.polygon.v[i] + p;
    out.centroid += out.polygon.v[i];
  }
  out.centroid /= f.polygon.n;
  return out.tilt;
}

bool support_face(const sg_object_view& o, FaceSide side, double max_tilt, Face& out) noexcept {
  return nearest_face(o, side, out) <= max_tilt;
}

Outline project(const Polygon& p) noexcept {
  Outline out;
  out.n = p.n;
  for (int i = 0; i < p.n; ++i) out.v[i] = p.v[i].head<2>();
  if (signed_area(out) < 0) std::reverse(out.v.begin(), out.v.begin() + out.n);
  return out;
}

double area(const Outline& o) noexcept { return o.n < 3 ? 0.0 : std::abs(signed_area(o)); }

Outline intersect(const Outline& a, const Outline& b) noexcept {
  // Sutherland-Hodgman: clip a by each edge of b (both convex, CCW).
  Outline subject = a;
  if (subject.n < 3 || b.n < 3) return Outline{};
  Outline next;
  for (int e = 0; e < b.n && subject.n > 0; ++e) {
    const Vector2d& c0 = b.v[e];
    const Vector2d& c1 = b.v[(e + 1) % b.n];
    const Vector2d edge = c1 - c0;
    auto inside = [&](const Vector2d& q) { return cross(edge, q - c0) >= 0; };
    next.n = 0;
    for (int i = 0; i < subject.n; ++i) {
      const Vector2d& cur = subject.v[i];
      const Vector2d& prev = subject.v[(i + subject.n - 1) % subject.n];
      const bool cur_in = inside(cur), prev_in = inside(prev);
      if (cur_in != prev_in) {
        const Vector2d d = cur - prev;
        const double denom = cross(edge, d);
        if (denom != 0 && next.n < static_cast<int>(next.v.size())) {
          const double s = cross(edge, c0 - prev) / denom;
          next.v[next.n++] = prev + s * d;
        }
      }
      if (cur_in && next.n < static_cast<int>(next.v.size())) next.v[next.n++] = cur;
    }
    subject = next;
  }
  if (subject.n < 3) subject.n = 0;
  return subject;
}

bool contains(const Outline& o, const Vector2d& q) noexcept {
  if (o.n < 3) return false;
  for (int e = 0; e < o.n; ++e) {
    if (cross(o.v[(e + 1) % o.n] - o.v[e], q - o.v[e]) < 0) return false;
  }
  return true;
}

bool clip_segment(const Outline& o, const Vector2d& a, const Vector2d& b, double& s0, double& s1) noexcept {
  // Cyrus-Beck: each edge's half-plane bounds the parameter range.
  if (o.n < 3) return false;
  s0 = 0;
  s1 = 1;
  const Vector2d d = b - a;
  for (int e = 0; e < o.n; ++e) {
    const Vector2d edge = o.v[(e + 1) % o.n] - o.v[e];
    const double at_a = cross(edge, a - o.v[e]);  // >= 0 inside
    const double rate = cross(edge, d);
    if (rate == 0) {
      if (at_a < 0) return false;  // parallel and outside
      continue;
    }
    const double s = -at_a / rate;
    if (rate > 0) {
      s0 = std::max(s0, s);  // entering
    } else {
      s1 = std::min(s1, s);  // leaving
    }
    if (s0 > s1) return false;
  }
  return true;
}

double width_along(const Outline& o, const Vector2d& dir) noexcept {
  if (o.n == 0) return 0;
  double lo = o.v[0].dot(dir), hi = lo;
  for (int i = 1; i < o.n; ++i) {
    const double x = o.v[i].dot(dir);
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  return hi - lo;
}

double projected_area(const Polygon& p) noexcept { return area(project(p)); }

double projected_overlap(const Polygon& a, const Polygon& b) noexcept { return area(intersect(project(a), project(b))); }

}  // namespace sg::geometry
