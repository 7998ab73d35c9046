// inside — an example sg plugin, built out of tree against the installed
// package (find_package(sg), sg_add_plugin) on its C++ SDK, <sg/plugin_sdk.hpp>:
// the plugin is a class with its parameter list and its evaluate function. It decides the predicate
// inside(x, c): part x lies in container c, an open box such as a tray, a
// kitting box or a bin.
//
// The thesis's vocabulary cannot say this: a part resting in a tray sits
// below the tray's rim, so it is not on_top_of the tray (its bottom face is
// far below the tray's top face), and close_to says only "near". Yet "the
// part is in the tray" is the precondition of picking from a tray and the
// postcondition of kitting, so a robot cell needs it.
//
// The container is a box type of the cell (shape "box" or "cube"; its
// dimensions are the outer ones) with walls wall_m thick and a floor floor_m
// thick. In the container's own frame, inside(x, c) holds when:
//   - the container stands upright: its body z+ within tilt_deg of world z+;
//   - x's footprint lies within the inner footprint (the outer one less the
//     walls), sticking out by at most margin_m on any side;
//   - x's lowest point lies between the inner floor (less margin_m) and the
//     rim (plus margin_m): x has been lowered into the container, not hovering
//     above it, not under it.
// The footprint and the lowest point come from x's exact shape (box, cylinder,
// cone, sphere) through its support function, so a part turned on its side
// or about z is judged by what it really occupies. Grippers are never inside
// anything, and nothing is inside a gripper or a non-box object.
//
// margin_m is the hysteresis: create with the strict value (the part must be
// fully in), destroy with the loose one (pose noise of a few millimetres on a
// part at rest against a wall does not make it flicker out).
#include <sg/plugin_sdk.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace {

constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;

// The geometry comes from the SDK (<sg/plugin_sdk.hpp> "geometry"): body
// axes, and the support function of each shape, which is how far a part
// reaches along a direction whatever its pose.
using sg::sdk::axis;
using sg::sdk::dot;
using sg::sdk::support;
using Vec = sg::sdk::Vec3;

class Inside {
 public:
  static constexpr const char* kName = "inside";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr sg_plugin_kind kKind = SG_KIND_PREDICATE;
  static constexpr sg_relation_spec kRelations[] = {{"inside"}};
  static constexpr sg_param_spec kParams[] = {
      sg::sdk::number("wall_m", 0.005, 0.0, 0.5,
                      "thickness in metres of the container's side walls (inner footprint = outer less two walls)"),
      sg::sdk::number("floor_m", 0.005, 0.0, 0.5,
                      "thickness in metres of the container's floor (inner floor = outer bottom plus the floor)"),
      sg::sdk::upper("margin_m", 0.0, 0.005, 0.0, 0.05,
                     "how far in metres the part may stick out of the inner footprint, sink below the inner "
                     "floor or rise above the rim"),
      sg::sdk::upper("tilt_deg", 10.0, 20.0, 0.0, 90.0,
                     "largest angle in degrees between the container's body z+ and world z+"),
  };

  // NOT real-time. The SDK has checked the values against kParams (count,
  // range, create/destroy order) before this runs.
  explicit Inside(const sg::sdk::Create& c)
      : wall_m_(c.number("wall_m")),
        floor_m_(c.number("floor_m")),
        margin_m_(c.threshold("margin_m")),
        cos_tilt_{std::cos(c.value("tilt_deg").create * kRadiansPerDegree),
                  std::cos(c.value("tilt_deg").destroy * kRadiansPerDegree)} {}

  // REAL-TIME. No allocation, no lock, no I/O, a fixed amount of arithmetic.
  int32_t evaluate(const sg::sdk::Call& call) const noexcept {
    const sg_object_view& part = call.subject;
    const sg_object_view& box = *call.object;
    if (part.is_gripper != 0 || part.shape == SG_SHAPE_POINT || box.is_gripper != 0 || box.shape != SG_SHAPE_BOX) {
      return SG_DOES_NOT_HOLD;
    }
    if (!sg::sdk::all_finite(part.position, 3) || !sg::sdk::all_finite(box.position, 3)) return SG_ERR_STATE;
    const Vec ez = axis(box, 2);
    if (ez.z < cos_tilt_[call.mode]) return SG_DOES_NOT_HOLD;  // tipped over: holds nothing
    const Vec offset = sg::sdk::centre(part) - sg::sdk::centre(box);
    const double margin = margin_m_[call.mode];
    if (!within_footprint(part, box, offset, margin)) return SG_DOES_NOT_HOLD;

    // Height: x's lowest point (along the container's z) between the inner
    // floor and the rim.
    const double bottom = dot(offset, ez) - support(part, -ez);
    const double inner_floor = -0.5 * box.dims[2] + floor_m_;
    const double rim = 0.5 * box.dims[2];
    if (!std::isfinite(bottom)) return SG_ERR_STATE;
    return bottom >= inner_floor - margin && bottom <= rim + margin ? SG_HOLDS : SG_DOES_NOT_HOLD;
  }

  // NOT real-time. A part inside a container overlaps the container's solid
  // bounding box, at surface distance 0; the broadphase needs no more reach
  // than the margin.
  double reach(sg_relation_index /*relation*/) const noexcept { return margin_m_[SG_MODE_DESTROY]; }

 private:
  // REAL-TIME. x's extent along the container's x and y lies within the walls
  // (give or take the margin).
  bool within_footprint(const sg_object_view& part, const sg_object_view& box, const Vec& offset,
                        double margin) const noexcept {
    const Vec axes[2] = {axis(box, 0), axis(box, 1)};
    for (int k = 0; k < 2; ++k) {
      const double inner_half = 0.5 * box.dims[k] - wall_m_;
      if (!(inner_half > 0.0)) return false;  // walls thicker than this container
      const Vec& e = axes[k];
      const double centre = dot(offset, e);
      const double high = centre + support(part, e);
      const double low = centre - support(part, -e);
      if (high > inner_half + margin || low < -inner_half - margin) return false;
    }
    return true;
  }

  double wall_m_;
  double floor_m_;
  sg::sdk::Threshold margin_m_;
  double cos_tilt_[2];  // cosine of the largest tilt, by sg_mode
};

}  // namespace

SG_SDK_PLUGIN(Inside)
