// Planar faces of the cell's shapes in world coordinates, and the overlap of
// their vertical projections (SPEC §2 on_top_of). Pure functions, fixed-size
// arrays: REAL-TIME safe.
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

// Area of the projection onto the world xy plane.
double projected_area(const Polygon& p) noexcept;

// Area of the intersection of the xy projections of two convex polygons.
double projected_overlap(const Polygon& a, const Polygon& b) noexcept;

}  // namespace sg::geometry
