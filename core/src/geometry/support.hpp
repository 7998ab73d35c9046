// Support surfaces and the contact between them: the geometry of on_top_of
// (docs/SEMANTICS.md "on_top_of"). Pure functions on object views, fixed-size
// data: REAL-TIME safe. The contact of two curved surfaces needs FCL and is
// GeometryWorld's; everything with a flat face in it is here.
//
// Gaps are vertical: how far the upper object would fall straight down
// before its support surface touches the lower's, where the two face each
// other (negative: how far it reaches into the lower one, also vertically).
// The measure is the same for faces of any size, anywhere on them, at any
// tilt, and it is zero exactly when the two surfaces touch.
#pragma once

#include <Eigen/Core>

#include "geometry/faces.hpp"
#include "sg/plugin.h"

namespace sg::geometry {

// How an object can rest on something or bear something.
enum class SurfaceKind {
  kNone,    // no surface within the tilt: a box on an edge, a cone's apex, a tilted can
  kFace,    // a flat face (a box's, a cylinder's end, a cone's base)
  kCurved,  // a sphere anywhere, a cylinder lying on its side, a cone fallen on its slant
};

struct SupportSurface {
  SurfaceKind kind = SurfaceKind::kNone;
  double tilt = 0;  // radians between the surface's outward normal there and world -z (bottom) or +z (top)
  Face face;        // kFace only
};

// The surface of `object` that faces world -z (kBottom: what it rests on)
// or +z (kTop: what it bears), if its outward normal there is within
// max_tilt of that direction: the flat face whose normal is nearest, or the
// curved surface at its lowest (highest) region, whichever is nearer; a face
// when both are equally near.
SupportSurface support_surface(const sg_object_view& object, FaceSide side, double max_tilt) noexcept;

// A segment of world points; a point when both ends are equal.
struct Segment {
  Eigen::Vector3d a, b;
};

// The points of a curved object farthest along the world unit direction d:
// for a sphere, a point; for a cylinder or cone, the generator of its
// lateral surface on d's side (a cylinder's farthest points are on it; a
// cone's farthest point is one of its two ends). Boxes and points: the
// centre.
Segment curved_support(const sg_object_view& object, const Eigen::Vector3d& d) noexcept;

// Where the vertical line through (x, y) enters and leaves the object
// (world z); false when it misses it.
bool vertical_extent(const sg_object_view& object, double x, double y, double& low, double& high) noexcept;

// Two support surfaces where they face each other.
struct SurfaceContact {
  double gap = 0;               // vertical, metres (see the header comment)
  double overlap_fraction = 0;  // faces: overlap area / smaller area; a line: length over the face /
                                // min(its length, the face's width along it); a point: 1
  Eigen::Vector2d at{0, 0};     // a world xy point of the contact region
};

// Each is false when the two do not face each other: their vertical
// projections do not overlap.
// A flat bottom face on a flat top face.
bool face_on_face(const Face& bottom, const Face& top, SurfaceContact& out) noexcept;
// A curved upper object on a flat top face.
bool curved_on_face(const sg_object_view& upper, const Face& top, SurfaceContact& out) noexcept;
// A flat bottom face on a curved lower object.
bool face_on_curved(const Face& bottom, const sg_object_view& lower, SurfaceContact& out) noexcept;

}  // namespace sg::geometry
