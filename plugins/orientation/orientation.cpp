// orientation — decides the attributes upright, on_a_side and upside_down of
// one object from its rotation alone (docs/SEMANTICS.md "Orientation"):
//   upright      angle(body z+, world z+)                      <= upright_deg
//   upside_down  angle(body z+, world z-)                      <= upside_down_deg
//   on_a_side    a box (and any other shape): min over body x, y of
//                angle(axis line, world z) <= on_a_side_deg;
//                a cylinder: its axis (body z) within on_a_side_deg of the
//                horizontal, whatever its roll about it (a rolling can);
//                a cone: the same, or within on_a_side_deg of the slant it
//                rests on when it falls over (axis atan(r/h) below the
//                horizontal, apex down) — but never within upside_down's
//                destroy band, so that a wide cone's bands cannot meet.
// Between the bands none holds (a cube half-way through a tilt). create()
// refuses thresholds whose destroy bands could meet, so no pose is ever two of
// the three at once. Whether a type may be upside_down at all (a cone) is the
// admissibility table's matter, not this plugin's.
#include <sg/plugin_sdk.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace {

using sg::sdk::Threshold;

constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;

// acos rounds: a pose built at exactly the threshold comes back a few ulps
// beyond it. 1e-9 rad (0.2 milli-arc-seconds) is far below any pose noise and
// keeps "at the threshold" inclusive, as the sg_param_kind contract says.
constexpr double kAngleToleranceRad = 1e-9;

// REAL-TIME. Angle in [0, pi] whose cosine is c; rotation entries of a unit
// quaternion can stray a few ulps beyond [-1, 1], where acos would give NaN.
double angle_from_cosine(double c) noexcept { return std::acos(std::clamp(c, -1.0, 1.0)); }

class Orientation {
 public:
  static constexpr const char* kName = "orientation";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr sg_plugin_kind kKind = SG_KIND_ATTRIBUTE;
  enum Relation : sg_relation_index { kUpright = 0, kOnASide = 1, kUpsideDown = 2, kRelationCount = 3 };
  // The parameter of each relation has the relation's index.
  static constexpr sg_relation_spec kRelations[kRelationCount] = {{"upright"}, {"on_a_side"}, {"upside_down"}};
  // What explain calls the angle each relation measures.
  static constexpr const char* kMeasureNames[kRelationCount] = {"angle from upright", "angle from a side",
                                                                "angle from upside down"};
  static constexpr sg_param_spec kParams[kRelationCount] = {
      sg::sdk::upper("upright_deg", 10.0, 25.0, 0.0, 90.0,
                     "largest angle in degrees between body z+ and world z+ for upright"),
      sg::sdk::upper("on_a_side_deg", 10.0, 25.0, 0.0, 90.0,
                     "largest angle in degrees between body x or y and the world vertical for on_a_side"),
      sg::sdk::upper("upside_down_deg", 10.0, 25.0, 0.0, 90.0,
                     "largest angle in degrees between body z+ and world z- for upside_down"),
  };

  // NOT real-time. Refuses thresholds whose destroy bands could meet.
  explicit Orientation(const sg::sdk::Create& c) {
    // Body x and y are perpendicular to body z, so with body z within a of the
    // vertical, body x or y is at least 90 - a away from it: the upright and
    // on_a_side bands can meet only when a + c >= 90 (likewise upside_down).
    // Upright and upside_down meet only at 90 + 90, already caught here.
    const double side = c.value("on_a_side_deg").destroy;
    for (const Relation end : {kUpright, kUpsideDown}) {
      const double end_destroy = c.value(kParams[end].name).destroy;
      if (end_destroy + side >= 90.0) {
        throw sg::sdk::Refusal(sg::sdk::format(
            "%s destroy (%g) + on_a_side_deg destroy (%g) must be below 90 degrees, otherwise one pose could "
            "be both %s and on_a_side",
            kParams[end].name, end_destroy, side, kRelations[end].name));
      }
    }
    for (uint32_t r = 0; r < kRelationCount; ++r) limit_rad_[r] = c.threshold(kParams[r].name, kRadiansPerDegree);
  }

  // REAL-TIME. evaluate and explain: the one angle of the relation against
  // its band.
  int32_t decide(const sg::sdk::Call& call, sg::sdk::Explain& why) const noexcept {
    // Row 2 of a body-to-world rotation holds the world-z components of the
    // three body axes: r[6] = x·z, r[7] = y·z, r[8] = z·z.
    const double* r = call.subject.rotation;
    if (!sg::sdk::all_finite(r + 6, 3)) return SG_ERR_STATE;
    double angle = 0.0;
    switch (call.relation) {
      case kUpright: angle = angle_from_cosine(r[8]); break;
      case kUpsideDown: angle = angle_from_cosine(-r[8]); break;
      default: angle = side_angle(call.subject); break;
    }
    const double limit = limit_rad_[call.relation][call.mode];
    why.measure(kMeasureNames[call.relation], SG_UNIT_RADIANS, SG_PARAM_UPPER, angle, limit,
                angle <= limit + kAngleToleranceRad);
    return why.verdict();
  }

 private:
  // REAL-TIME. How far x is from lying on a side, by its shape.
  double side_angle(const sg_object_view& x) const noexcept {
    const double* r = x.rotation;
    if (x.shape != SG_SHAPE_CYLINDER && x.shape != SG_SHAPE_CONE) {
      return angle_from_cosine(std::max(std::fabs(r[6]), std::fabs(r[7])));
    }
    // The axis's elevation above the horizontal, by the axis alone.
    const double elevation = std::asin(std::clamp(r[8], -1.0, 1.0));
    double angle = std::fabs(elevation);
    if (x.shape == SG_SHAPE_CONE && x.dims[1] > 0) {
      const double slant = std::atan2(x.dims[0], x.dims[1]);  // half-angle
      const bool upside_down =
          angle_from_cosine(-r[8]) <= limit_rad_[kUpsideDown][SG_MODE_DESTROY] + kAngleToleranceRad;
      if (!upside_down) angle = std::min(angle, std::fabs(elevation + slant));
    }
    return angle;
  }

  Threshold limit_rad_[kRelationCount] = {};
};

}  // namespace

SG_SDK_PLUGIN(Orientation)
