// Planar faces of the cell's shapes in world coordinates, and the plane
// geometry of their vertical projections (docs/SEMANTICS.md "on_top_of").
// Pure functions, fixed-size arrays: REAL-TIME safe.
#pragma once

#include <Eigen/Core>
#include <array>

#include "sg/plugin.h"

namespace sg::geometry {

// Discs (cylinder ends, cone base) are inscribed regular polygons.
inline constexpr int kDiscVertices = 16;
inline constexpr int kMaxPolygon = 2 * kDiscVertices + 4;

struct Polygon {
  std::array<Eigen::Vector3d, kMaxPolygon> v;
  int n = 0;
};

struct Face {
  Polygon polygon;            // world coordinates
  Eigen::Vector3d normal;     // outward, world
  Eigen::Vector3d centroid;   // world
  double tilt = 0;            // radians between the normal and the wanted direction
};

enum class FaceSide { kTop, kBottom };

// The face of `object` whose outward normal is nearest world +z (kTop) or -z
// (kBottom), if that normal is within `max_tilt` radians of it. Boxes have six
// faces, cylinders two, cones one (the base: the apex is no top face),
// spheres and points none.
bool support_face(const sg_object_view& object, FaceSide side, double max_tilt, Face& out) noexcept;
// The same face whatever its tilt; returns the tilt (infinity, and `out`
// untouched, for shapes without faces).
double nearest_face(const sg_object_view& object, FaceSide side, Face& out) noexcept;

// A convex polygon in the world xy plane, counter-clockwise: the vertical
// projection of a face, or the overlap of two.
struct Outline {
  std::array<Eigen::Vector2d, std::size_t{kMaxPolygon} * 2> v;
  int n = 0;
};

// The xy projection of a planar convex polygon, counter-clockwise.
Outline project(const Polygon& p) noexcept;
double area(const Outline& o) noexcept;
// The intersection of two convex outlines (empty: n < 3).
Outline intersect(const Outline& a, const Outline& b) noexcept;
// Whether q lies in the outline (its boundary included).
bool contains(const Outline& o, const Eigen::Vector2d& q) noexcept;
// The part of segment a-b inside the outline, as parameters 0 <= s0 <= s1 <= 1
// along it; false when no part is inside.
bool clip_segment(const Outline& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double& s0,
                  double& s1) noexcept;
// The outline's width along a unit direction: max - min of v·dir.
double width_along(const Outline& o, const Eigen::Vector2d& dir) noexcept;

// Area of the projection onto the world xy plane.
double projected_area(const Polygon& p) noexcept;

// Area of the intersection of the xy projections of two convex polygons.
double projected_overlap(const Polygon& a, const Polygon& b) noexcept;

}  // namespace sg::geometry
