// Scenes of support and orientation beyond the thesis's cubes, each through
// the real plugins and step(): large and tilted faces (a tray, a plank from
// the table onto a cube's edge), curved supports (a ball, a lying can, a
// fallen cone; on a face, under a face, on each other), a cone's apex, and
// round shapes on a side whatever their roll. Each threshold is crossed on
// both sides, fresh (create) and after resting (destroy).

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "cell_fixture.hpp"

namespace sg::test {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;

// A cell of many shapes; on_top_of admitted between any two of them (a cube
// on a cone too, to see that the apex supports nothing). Thresholds as the
// thesis cell's: contact 5/10 mm, tilt 10/20 deg, overlap 0.2/0.1.
const char* const kCell = R"(
[cell]
name = "shapes"
period_ms = 10.0

[types.table]
shape = "box"
size_m = [2.0, 2.0, 0.02]
[types.tray]
shape = "box"
size_m = [1.0, 0.4, 0.02]
[types.plank]
shape = "box"
size_m = [0.4, 0.1, 0.02]
[types.sheet]
shape = "box"
size_m = [0.2, 0.2, 0.002]
[types.cube]
shape = "cube"
edge_m = 0.05
[types.ball]
shape = "sphere"
radius_m = 0.03
[types.can]
shape = "cylinder"
radius_m = 0.03
height_m = 0.12
[types.cone]
shape = "cone"
radius_m = 0.025
height_m = 0.05
[types.gripper]
shape = "gripper"

[[plugin]]
name = "orientation"
upright_deg = { create = 10.0, destroy = 25.0 }
on_a_side_deg = { create = 10.0, destroy = 25.0 }
upside_down_deg = { create = 10.0, destroy = 25.0 }

[[plugin]]
name = "on_top_of"
contact_gap_m = { create = 0.005, destroy = 0.01 }
face_tilt_deg = { create = 10.0, destroy = 20.0 }
overlap_fraction = { create = 0.2, destroy = 0.1 }

[tables.attributes]
cube = ["upright", "on_a_side", "upside_down"]
can = ["upright", "on_a_side", "upside_down"]
cone = ["upright", "on_a_side", "upside_down"]

[tables]
predicates = [
  ["sheet", "on_top_of", "sheet"], ["sheet", "on_top_of", "table"],
  ["tray", "on_top_of", "table"], ["plank", "on_top_of", "table"], ["plank", "on_top_of", "cube"],
  ["plank", "on_top_of", "can"], ["plank", "on_top_of", "ball"],
  ["cube", "on_top_of", "table"], ["cube", "on_top_of", "tray"], ["cube", "on_top_of", "plank"],
  ["cube", "on_top_of", "cube"], ["cube", "on_top_of", "ball"], ["cube", "on_top_of", "can"],
  ["cube", "on_top_of", "cone"],
  ["ball", "on_top_of", "table"], ["ball", "on_top_of", "tray"], ["ball", "on_top_of", "cube"],
  ["ball", "on_top_of", "ball"], ["ball", "on_top_of", "can"], ["ball", "on_top_of", "plank"],
  ["can", "on_top_of", "table"], ["can", "on_top_of", "plank"], ["can", "on_top_of", "cube"],
  ["can", "on_top_of", "can"], ["can", "on_top_of", "tray"],
  ["cone", "on_top_of", "table"], ["cone", "on_top_of", "plank"], ["cone", "on_top_of", "cube"],
  ["cone", "on_top_of", "can"],
]
exclusive = [["upright", "on_a_side", "upside_down"]]
)";

std::array<double, 4> quaternion(const Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return {q.x(), q.y(), q.z(), q.w()};
}
Obj at(const std::string& id, const std::string& type, const Vector3d& c, const Matrix3d& R = Matrix3d::Identity()) {
  return Obj{id, type, {c.x(), c.y(), c.z()}, quaternion(R), -1};
}
Matrix3d about(const Vector3d& axis, double degrees) {
  return Eigen::AngleAxisd(degrees * kDeg, axis.normalized()).toRotationMatrix();
}

// The table's top is at z = 0.
Obj table() { return at("table_1", "table", {0, 0, -0.01}); }

bool has(Cell& cell, const std::string& fact) { return cell.graph().count(fact) != 0; }

// A fresh cell that sees `objects` once.
bool fresh_has(const std::vector<Obj>& objects, const std::string& fact) {
  Cell cell(kCell, true);
  cell.step(objects);
  return has(cell, fact);
}

// ---------------------------------------------------------------------------
// Large and tilted faces

struct Tray {
  Vector3d centre;
  Matrix3d R;
  // A world point of the tray's top face, at x along its length and y across it.
  [[nodiscard]] Vector3d top_point(double x, double y = 0) const { return centre + R * Vector3d(x, y, 0.01); }
  [[nodiscard]] Vector3d normal() const { return R.col(2); }
};

// A 1 m tray tilted by `degrees` about y (its -x end low), its low end's
// bottom edge on the table.
Tray tilted_tray(double degrees) {
  Tray t;
  t.R = about(Vector3d::UnitY(), -degrees);  // body +x rises
  // Place the low end's bottom edge (body (-0.5, 0, -0.01)) on the table.
  const Vector3d low_edge = t.R * Vector3d(-0.5, 0, -0.01);
  const Vector3d high_edge = t.R * Vector3d(0.5, 0, -0.01);
  const double lowest = std::min(low_edge.z(), high_edge.z());
  t.centre = Vector3d(0, 0, -lowest);
  return t;
}

TEST(SupportScenes, ACubeFlushOnTheLowEndOfATrayTiltedThreeDegreesIsOnTopOfIt) {
  const Tray tray = tilted_tray(3);
  for (const double x : {-0.45, 0.0, 0.45}) {  // the low end, the middle, the high end
    const Vector3d c = tray.top_point(x) + tray.normal() * 0.025;
    const std::vector<Obj> scene = {table(), at("tray_1", "tray", tray.centre, tray.R), at("cube_1", "cube", c, tray.R)};
    Cell cell(kCell, true);
    cell.step(scene);
    EXPECT_TRUE(has(cell, "cube_1 on_top_of tray_1")) << "at x = " << x;
    EXPECT_TRUE(has(cell, "cube_1 upright")) << "3 degrees is upright";
    EXPECT_TRUE(has(cell, "tray_1 on_top_of table_1")) << "the tray's low edge rests on the table";
  }
}

TEST(SupportScenes, ACubeHoveringFifteenMillimetresAboveATrayTiltedEightDegreesIsNotOnTopOfItUntilItTouches) {
  const Tray tray = tilted_tray(8);
  const Obj t = table(), tr = at("tray_1", "tray", tray.centre, tray.R);
  Cell cell(kCell, true);
  // Hovering 15 mm above the low end (along the tray's normal), level.
  const Vector3d hover = tray.top_point(-0.45) + tray.normal() * (0.025 + 0.015);
  cell.step({t, tr, at("cube_1", "cube", hover, tray.R)});
  EXPECT_FALSE(has(cell, "cube_1 on_top_of tray_1"));
  // Lowered onto it: on_top_of, and it stays while it touches.
  const Vector3d touch = tray.top_point(-0.45) + tray.normal() * 0.025;
  cell.step({at("cube_1", "cube", touch, tray.R)});
  EXPECT_TRUE(has(cell, "cube_1 on_top_of tray_1"));
  // A cube resting level (not tilted with the tray) on its low end: it
  // touches with one edge, its bottom face 8 degrees off the tray's.
  const Vector3d edge = tray.top_point(-0.45);
  cell.step({at("cube_1", "cube", Vector3d(edge.x(), edge.y(), edge.z() + 0.025 + 0.025 * std::tan(8 * kDeg)))});
  EXPECT_TRUE(has(cell, "cube_1 on_top_of tray_1"));
}

TEST(SupportScenes, APlankFromTheTableOntoACubesEdgeIsOnTopOfBoth) {
  // The plank's bottom face rises from the table at x_a and rests on the
  // cube's near top edge (x = -0.025, z = 0.05), 8 degrees up.
  constexpr double kTilt = 8;
  const Matrix3d R = about(Vector3d::UnitY(), -kTilt);  // body +x rises
  const double x_a = -0.025 - 0.05 / std::tan(kTilt * kDeg);
  const Vector3d plank = Vector3d(x_a, 0, 0) - R * Vector3d(-0.2, 0, -0.01);  // lower edge on the table
  const std::vector<Obj> scene = {table(), at("cube_1", "cube", {0, 0, 0.025}), at("plank_1", "plank", plank, R)};
  Cell cell(kCell, true);
  cell.step(scene);
  EXPECT_TRUE(has(cell, "plank_1 on_top_of cube_1"));
  EXPECT_TRUE(has(cell, "plank_1 on_top_of table_1")) << "a part bridging two supports rests on both";
  EXPECT_TRUE(has(cell, "cube_1 on_top_of table_1"));
  EXPECT_FALSE(has(cell, "cube_1 on_top_of plank_1"));
  // Tilted beyond the face limit (the same construction at 15 degrees):
  // not created; a plank that rested on the cube at 8 degrees keeps it
  // through 15 (destroy limit 20).
  const Matrix3d steep = about(Vector3d::UnitY(), -15);
  const double x_s = -0.025 - 0.05 / std::tan(15 * kDeg);
  const Vector3d steep_plank = Vector3d(x_s, 0, 0) - steep * Vector3d(-0.2, 0, -0.01);
  EXPECT_FALSE(fresh_has({table(), at("cube_1", "cube", {0, 0, 0.025}), at("plank_1", "plank", steep_plank, steep)},
                         "plank_1 on_top_of cube_1"));
  cell.step({at("plank_1", "plank", steep_plank, steep)});
  EXPECT_TRUE(has(cell, "plank_1 on_top_of cube_1"));
}

TEST(SupportScenes, ALevelPlankAcrossTwoCubesIsOnTopOfBoth) {
  const std::vector<Obj> scene = {table(), at("cube_1", "cube", {-0.15, 0, 0.025}), at("cube_2", "cube", {0.15, 0, 0.025}),
                                  at("plank_1", "plank", {0, 0, 0.06})};
  Cell cell(kCell, true);
  cell.step(scene);
  EXPECT_TRUE(has(cell, "plank_1 on_top_of cube_1"));
  EXPECT_TRUE(has(cell, "plank_1 on_top_of cube_2"));
  EXPECT_FALSE(has(cell, "plank_1 on_top_of table_1")) << "5 cm above the table";
}

TEST(SupportScenes, TwoThinSheetsAreTheRightWayRound) {
  // A 2 mm sheet on a 2 mm sheet: the reversed pair's gap (-4 mm) is within
  // the contact range; the objects' extents along the vertical tell them
  // apart.
  Cell cell(kCell, true);
  cell.step({table(), at("sheet_1", "sheet", {0, 0, 0.001}), at("sheet_2", "sheet", {0.05, 0, 0.003})});
  EXPECT_TRUE(has(cell, "sheet_2 on_top_of sheet_1"));
  EXPECT_FALSE(has(cell, "sheet_1 on_top_of sheet_2"));
  EXPECT_TRUE(has(cell, "sheet_1 on_top_of table_1"));
  // (sheet_2 is also on_top_of table_1: 2 mm above it, within the 5 mm
  // contact range. A sheet thinner than the range is not seen between.)
}

// ---------------------------------------------------------------------------
// Curved supports

TEST(SupportScenes, ABallOnACubeWithItsGapThresholds) {
  const Obj cube = at("cube_1", "cube", {0, 0, 0.025});
  auto ball = [](double gap, double x = 0) { return at("ball_1", "ball", {x, 0, 0.05 + 0.03 + gap}); };
  EXPECT_TRUE(fresh_has({cube, ball(0)}, "ball_1 on_top_of cube_1"));
  EXPECT_TRUE(fresh_has({cube, ball(-0.004)}, "ball_1 on_top_of cube_1")) << "4 mm into it: pose noise";
  EXPECT_TRUE(fresh_has({cube, ball(0.0049)}, "ball_1 on_top_of cube_1"));
  EXPECT_FALSE(fresh_has({cube, ball(0.0051)}, "ball_1 on_top_of cube_1"));
  // Its lowest point beyond the cube's top face: it would roll off.
  EXPECT_TRUE(fresh_has({cube, ball(0, 0.024)}, "ball_1 on_top_of cube_1"));
  EXPECT_FALSE(fresh_has({cube, ball(0, 0.026)}, "ball_1 on_top_of cube_1"));
  // Rested, then lifted: kept to the destroy gap.
  Cell cell(kCell, true);
  cell.step({cube, ball(0)});
  cell.step({ball(0.0095)});
  EXPECT_TRUE(has(cell, "ball_1 on_top_of cube_1"));
  cell.step({ball(0.0105)});
  EXPECT_FALSE(has(cell, "ball_1 on_top_of cube_1"));
}

TEST(SupportScenes, ABallOnATiltedTrayTouchesItAlongTheNormal) {
  const Tray tray = tilted_tray(8);
  const Vector3d touch = tray.top_point(0.1) + tray.normal() * 0.03;
  Cell cell(kCell, true);
  cell.step({table(), at("tray_1", "tray", tray.centre, tray.R), at("ball_1", "ball", touch)});
  EXPECT_TRUE(has(cell, "ball_1 on_top_of tray_1"));
  EXPECT_FALSE(fresh_has({table(), at("tray_1", "tray", tray.centre, tray.R),
                          at("ball_1", "ball", touch + tray.normal() * 0.006)},
                         "ball_1 on_top_of tray_1"));
}

TEST(SupportScenes, ACubeOnABall) {
  const Obj ball = at("ball_1", "ball", {0, 0, 0.03});
  EXPECT_TRUE(fresh_has({ball, at("cube_1", "cube", {0.01, 0, 0.06 + 0.025})}, "cube_1 on_top_of ball_1"));
  EXPECT_TRUE(fresh_has({ball, at("cube_1", "cube", {0, 0, 0.06 + 0.025 + 0.004})}, "cube_1 on_top_of ball_1"));
  EXPECT_FALSE(fresh_has({ball, at("cube_1", "cube", {0, 0, 0.06 + 0.025 + 0.006})}, "cube_1 on_top_of ball_1"));
  // The ball's top is not under the cube's face.
  EXPECT_FALSE(fresh_has({ball, at("cube_1", "cube", {0.03, 0, 0.06 + 0.025})}, "cube_1 on_top_of ball_1"));
}

TEST(SupportScenes, ALyingCanOnAPlankAtAnyRollIsOnTopOfItAndOnASide) {
  const Obj plank = at("plank_1", "plank", {0, 0, 0.01});
  for (const double roll : {0.0, 30.0, 45.0, 90.0, 137.0}) {
    // Axis along x (body z turned onto world x), then rolled about it.
    const Matrix3d R = about(Vector3d::UnitX(), roll) * about(Vector3d::UnitY(), 90);
    Cell cell(kCell, true);
    cell.step({table(), plank, at("can_1", "can", {0, 0, 0.02 + 0.03}, R)});
    EXPECT_TRUE(has(cell, "can_1 on_top_of plank_1")) << "roll " << roll;
    EXPECT_TRUE(has(cell, "can_1 on_a_side")) << "roll " << roll;
    EXPECT_FALSE(has(cell, "can_1 upright") || has(cell, "can_1 upside_down")) << "roll " << roll;
  }
}

TEST(SupportScenes, ALyingCanOverTheEdgeOfACubeByItsLineFraction) {
  // The can along x, its line contact over the cube's 5 cm top for a part:
  // fraction = length over the face / min(12 cm, 5 cm).
  const Obj cube = at("cube_1", "cube", {0, 0, 0.025});
  const Matrix3d lying = about(Vector3d::UnitY(), 90);
  auto can = [&](double over) { return at("can_1", "can", {0.025 + 0.06 - over, 0, 0.05 + 0.03}, lying); };
  EXPECT_TRUE(fresh_has({cube, can(0.012)}, "can_1 on_top_of cube_1")) << "fraction 0.24";
  EXPECT_FALSE(fresh_has({cube, can(0.008)}, "can_1 on_top_of cube_1")) << "fraction 0.16";
  Cell cell(kCell, true);
  cell.step({cube, can(0.05)});
  cell.step({can(0.008)});
  EXPECT_TRUE(has(cell, "can_1 on_top_of cube_1")) << "kept above the destroy fraction 0.1";
  cell.step({can(0.004)});
  EXPECT_FALSE(has(cell, "can_1 on_top_of cube_1"));
}

TEST(SupportScenes, ACanTiltedFromTheHorizontalByItsAxis) {
  // One end lower: resting on the plank by its lower rim, the axis `tilt`
  // above the horizontal. Lowest point: centre z - L sin(t) - r cos(t).
  const Obj plank = at("plank_1", "plank", {0, 0, 0.01});
  auto can = [&](double tilt) {
    const Matrix3d R = about(Vector3d::UnitY(), 90 - tilt);  // body z towards +x, rising
    const double z = 0.02 + 0.06 * std::sin(tilt * kDeg) + 0.03 * std::cos(tilt * kDeg);
    return at("can_1", "can", {0, 0, z}, R);
  };
  EXPECT_TRUE(fresh_has({plank, can(8)}, "can_1 on_top_of plank_1"));
  EXPECT_FALSE(fresh_has({plank, can(12)}, "can_1 on_top_of plank_1"));
  Cell cell(kCell, true);
  cell.step({plank, can(0)});
  cell.step({can(15)});
  EXPECT_TRUE(has(cell, "can_1 on_top_of plank_1")) << "within the destroy tilt";
  cell.step({can(22)});
  EXPECT_FALSE(has(cell, "can_1 on_top_of plank_1"));
}

TEST(SupportScenes, APlankOnALyingCan) {
  const Obj can = at("can_1", "can", {0, 0, 0.03}, about(Vector3d::UnitX(), 90));  // axis along y
  EXPECT_TRUE(fresh_has({can, at("plank_1", "plank", {0.1, 0, 0.06 + 0.01})}, "plank_1 on_top_of can_1"));
  EXPECT_TRUE(fresh_has({can, at("plank_1", "plank", {0.1, 0, 0.06 + 0.01 + 0.0045})}, "plank_1 on_top_of can_1"));
  EXPECT_FALSE(fresh_has({can, at("plank_1", "plank", {0.1, 0, 0.06 + 0.01 + 0.0055})}, "plank_1 on_top_of can_1"));
  EXPECT_FALSE(fresh_has({can, at("plank_1", "plank", {0.25, 0, 0.06 + 0.01})}, "plank_1 on_top_of can_1"))
      << "the can's top line is not under the plank";
}

// A cone (r 2.5 cm, h 5 cm) fallen on its slant: axis atan(r/h) below the
// horizontal, apex down, its lower generator on the support at height `top`.
Obj fallen_cone(double x, double top, double roll_about_world_z = 0) {
  const double alpha = std::atan2(0.025, 0.05);
  const Matrix3d R = about(Vector3d::UnitZ(), roll_about_world_z) * about(Vector3d::UnitY(), 90 + alpha / kDeg);
  return at("cone_1", "cone", {x, 0, top + 0.025 * std::sin(alpha)}, R);
}

TEST(SupportScenes, AConeFallenOnItsSlantIsOnTopOfWhatItLiesOnAndOnASide) {
  Cell cell(kCell, true);
  cell.step({table(), at("plank_1", "plank", {0, 0, 0.01}), fallen_cone(0, 0.02)});
  EXPECT_TRUE(has(cell, "cone_1 on_top_of plank_1"));
  EXPECT_TRUE(has(cell, "cone_1 on_a_side"));
  EXPECT_FALSE(has(cell, "cone_1 upright") || has(cell, "cone_1 upside_down"));
  // Lying level (axis horizontal) is on a side too; upright on its base is
  // upright and on top of the plank by its base face.
  EXPECT_TRUE(fresh_has({at("cone_1", "cone", {0, 0, 0.045}, about(Vector3d::UnitY(), 90))}, "cone_1 on_a_side"));
  Cell up(kCell, true);
  up.step({at("plank_1", "plank", {0, 0, 0.01}), at("cone_1", "cone", {0, 0, 0.045})});
  EXPECT_TRUE(has(up, "cone_1 upright") && has(up, "cone_1 on_top_of plank_1"));
  // Half-way between upright and fallen: none of the three.
  const Matrix3d half = about(Vector3d::UnitY(), 45);
  Cell tilted(kCell, true);
  tilted.step({at("cone_1", "cone", {0, 0, 0.5}, half)});
  for (const char* a : {"upright", "on_a_side", "upside_down"}) EXPECT_FALSE(has(tilted, std::string("cone_1 ") + a));
}

TEST(SupportScenes, AConesApexSupportsNothing) {
  // A cube balanced on an upright cone's apex; and on the base of one upside down.
  EXPECT_FALSE(fresh_has({at("cone_1", "cone", {0, 0, 0.025}), at("cube_1", "cube", {0, 0, 0.05 + 0.025})},
                         "cube_1 on_top_of cone_1"));
  EXPECT_TRUE(fresh_has({at("cone_1", "cone", {0, 0, 0.025}, about(Vector3d::UnitX(), 180)),
                         at("cube_1", "cube", {0, 0, 0.05 + 0.025})},
                        "cube_1 on_top_of cone_1"));
}

TEST(SupportScenes, CurvedOnCurved) {
  // A ball on a lying can, right above its axis; 2 cm aside the contact
  // normal leans 19.5 degrees: beyond the tilt.
  const Obj can = at("can_1", "can", {0, 0, 0.03}, about(Vector3d::UnitY(), 90));
  auto ball_on_can = [&](double y, double gap) {
    const double up = std::sqrt(0.06 * 0.06 - y * y);
    return at("ball_1", "ball", {0, y, 0.03 + up + gap});
  };
  EXPECT_TRUE(fresh_has({can, ball_on_can(0, 0)}, "ball_1 on_top_of can_1"));
  EXPECT_TRUE(fresh_has({can, ball_on_can(0, 0.0045)}, "ball_1 on_top_of can_1"));
  EXPECT_FALSE(fresh_has({can, ball_on_can(0, 0.0055)}, "ball_1 on_top_of can_1"));
  EXPECT_TRUE(fresh_has({can, ball_on_can(0, -0.003)}, "ball_1 on_top_of can_1")) << "3 mm into it";
  EXPECT_TRUE(fresh_has({can, ball_on_can(0.008, 0)}, "ball_1 on_top_of can_1")) << "7.7 degrees aside";
  EXPECT_FALSE(fresh_has({can, ball_on_can(0.02, 0)}, "ball_1 on_top_of can_1")) << "19.5 degrees aside";
  // A ball on a ball; a can across a lying can.
  EXPECT_TRUE(fresh_has({at("ball_2", "ball", {0, 0, 0.03}), at("ball_1", "ball", {0, 0, 0.09})},
                        "ball_1 on_top_of ball_2"));
  EXPECT_TRUE(fresh_has({can, at("can_2", "can", {0, 0, 0.09}, about(Vector3d::UnitX(), 90))}, "can_2 on_top_of can_1"));
  EXPECT_FALSE(fresh_has({can, at("can_2", "can", {0, 0, 0.09}, about(Vector3d::UnitX(), 90))}, "can_1 on_top_of can_2"));
  // A cone fallen on its slant across a lying can.
  const double alpha = std::atan2(0.025, 0.05);
  EXPECT_TRUE(fresh_has({can, fallen_cone(0, 0.06, 90)}, "cone_1 on_top_of can_1")) << "alpha " << alpha;
}

// ---------------------------------------------------------------------------
// Round shapes by their axis

TEST(SupportScenes, ACanIsUprightUpsideDownOrOnASideByItsAxisAlone) {
  auto facts = [](const Matrix3d& R) {
    Cell cell(kCell, true);
    cell.step({at("can_1", "can", {0, 0, 0.5}, R)});
    return cell.graph();
  };
  for (const double roll : {0.0, 17.0, 30.0, 45.0, 60.0}) {
    EXPECT_TRUE(facts(about(Vector3d::UnitZ(), roll) * about(Vector3d::UnitX(), 0)).count("can_1 upright"));
    EXPECT_TRUE(facts(about(Vector3d::UnitY(), 90) * about(Vector3d::UnitZ(), roll)).count("can_1 on_a_side"))
        << "rolled " << roll << " about its own axis";
    EXPECT_TRUE(facts(about(Vector3d::UnitX(), 180) * about(Vector3d::UnitZ(), roll)).count("can_1 upside_down"));
  }
  EXPECT_TRUE(facts(about(Vector3d::UnitY(), 82)).count("can_1 on_a_side")) << "8 degrees above the horizontal";
  EXPECT_FALSE(facts(about(Vector3d::UnitY(), 78)).count("can_1 on_a_side")) << "12 degrees above";
  EXPECT_TRUE(facts(about(Vector3d::UnitY(), 45)).empty()) << "half-way: none";
}

}  // namespace
}  // namespace sg::test
