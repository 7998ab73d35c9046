// Where an object is, seen from above and from the side: its vertical extent
// and the convex outline of its vertical projection. The player uses them to
// decide what an object rests on. Not real-time: allocates.
#pragma once

#include <vector>

#include <Eigen/Geometry>

#include "sg/sim/player.hpp"

namespace sg::sim {

struct Footprint {
  double z_min = 0;
  double z_max = 0;
  std::vector<Eigen::Vector2d> outline;  // convex, counter-clockwise
};

// Vertical extent exact; outline exact for boxes, an inscribed 64-gon for
// circles (0.12 % of the radius inside the true outline).
Footprint footprint(const ObjectShape& geometry, const Eigen::Vector3d& position,
                    const Eigen::Quaterniond& orientation);

// True if the two outlines share an area (touching edges do not count).
bool footprints_overlap(const Footprint& a, const Footprint& b);

// The convex hull of points, counter-clockwise, without collinear points.
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> points);

}  // namespace sg::sim
