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
#include <sg/plugin.h>

#include <algorithm>
#include <cmath>
#include <new>
#include <numbers>

#include "plugin_support.hpp"

namespace {

using sg::plugins::Threshold;

enum Relation : uint32_t { kUpright = 0, kOnASide = 1, kUpsideDown = 2, kRelationCount = 3 };

// The parameter of each relation has the relation's index.
constexpr sg_relation_spec kRelations[kRelationCount] = {{"upright"}, {"on_a_side"},
                                                         {"upside_down"}};

constexpr sg_param_spec kParams[kRelationCount] = {
    {"upright_deg", SG_PARAM_UPPER, 10.0, 25.0, 0.0, 90.0,
     "largest angle in degrees between body z+ and world z+ for upright"},
    {"on_a_side_deg", SG_PARAM_UPPER, 10.0, 25.0, 0.0, 90.0,
     "largest angle in degrees between body x or y and the world vertical for on_a_side"},
    {"upside_down_deg", SG_PARAM_UPPER, 10.0, 25.0, 0.0, 90.0,
     "largest angle in degrees between body z+ and world z- for upside_down"},
};

constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;

// acos rounds: a pose built at exactly the threshold comes back a few ulps
// beyond it. 1e-9 rad (0.2 milli-arc-seconds) is far below any pose noise and
// keeps "at the threshold" inclusive, as the sg_param_kind contract says.
constexpr double kAngleToleranceRad = 1e-9;

struct Orientation {
  Threshold limit_rad[kRelationCount];
};

// REAL-TIME. Angle in [0, pi] whose cosine is c; rotation entries of a unit
// quaternion can stray a few ulps beyond [-1, 1], where acos would give NaN.
double angle_from_cosine(double c) noexcept { return std::acos(std::clamp(c, -1.0, 1.0)); }

// NOT real-time.
int32_t create(const sg_param_value* values, uint32_t value_count, const sg_host* /*host*/,
               void** instance, char* err, size_t err_size) noexcept {
  if (instance == nullptr) return SG_ERR_STATE;
  *instance = nullptr;
  const int32_t checked = sg::plugins::check_values("orientation", kParams, kRelationCount, values,
                                                    value_count, err, err_size);
  if (checked != SG_OK) return checked;

  // Body x and y are perpendicular to body z, so with body z within a of the
  // vertical, body x or y is at least 90 - a away from it: the upright and
  // on_a_side bands can meet only when a + c >= 90 (likewise upside_down).
  // Upright and upside_down meet only at 90 + 90, already caught here.
  const double side = values[kOnASide].destroy;
  for (const uint32_t end : {static_cast<uint32_t>(kUpright), static_cast<uint32_t>(kUpsideDown)}) {
    const double end_destroy = values[end].destroy;
    if (end_destroy + side >= 90.0) {
      sg::plugins::write_error(
          err, err_size,
          "orientation: %s destroy (%g) + on_a_side_deg destroy (%g) must be below 90 degrees, "
          "otherwise one pose could be both %s and on_a_side",
          kParams[end].name, end_destroy, side, kRelations[end].name);
      return SG_ERR_PARAM;
    }
  }

  auto* self = new (std::nothrow) Orientation{};
  if (self == nullptr) return SG_ERR_NOMEM;
  for (uint32_t r = 0; r < kRelationCount; ++r) {
    self->limit_rad[r] = sg::plugins::to_threshold(values[r], kRadiansPerDegree);
  }
  *instance = self;
  return SG_OK;
}

// REAL-TIME.
int32_t evaluate(void* instance, uint32_t relation, uint32_t mode, const sg_object_view* subject,
                 const sg_object_view* /*object: NULL for attributes*/,
                 const sg_host* /*host*/) noexcept {
  if (instance == nullptr || subject == nullptr || relation >= kRelationCount ||
      !sg::plugins::is_mode(mode)) {
    return SG_ERR_STATE;
  }
  // Row 2 of a body-to-world rotation holds the world-z components of the
  // three body axes: r[6] = x·z, r[7] = y·z, r[8] = z·z.
  const double* r = subject->rotation;
  if (!sg::plugins::all_finite(r + 6, 3)) return SG_ERR_STATE;
  const auto& self = *static_cast<const Orientation*>(instance);
  const double limit = self.limit_rad[relation][mode] + kAngleToleranceRad;

  double angle = 0.0;
  switch (relation) {
    case kUpright: angle = angle_from_cosine(r[8]); break;
    case kUpsideDown: angle = angle_from_cosine(-r[8]); break;
    default:
      if (subject->shape == SG_SHAPE_CYLINDER || subject->shape == SG_SHAPE_CONE) {
        // The axis's elevation above the horizontal, by the axis alone.
        const double elevation = std::asin(std::clamp(r[8], -1.0, 1.0));
        angle = std::fabs(elevation);
        if (subject->shape == SG_SHAPE_CONE && subject->dims[1] > 0) {
          const double slant = std::atan2(subject->dims[0], subject->dims[1]);  // half-angle
          const bool upside_down =
              angle_from_cosine(-r[8]) <= self.limit_rad[kUpsideDown][SG_MODE_DESTROY] + kAngleToleranceRad;
          if (!upside_down) angle = std::min(angle, std::fabs(elevation + slant));
        }
      } else {
        angle = angle_from_cosine(std::max(std::fabs(r[6]), std::fabs(r[7])));
      }
      break;
  }
  return angle <= limit ? SG_HOLDS : SG_DOES_NOT_HOLD;
}

// NOT real-time. Attributes have no reach.
double reach(void* /*instance*/, uint32_t /*relation*/) noexcept { return 0.0; }

// NOT real-time.
void destroy(void* instance) noexcept { delete static_cast<Orientation*>(instance); }

constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION,
    sizeof(sg_plugin),
    "orientation",
    "1.0.0",
    SG_KIND_ATTRIBUTE,
    kRelationCount,
    kRelations,
    kRelationCount,
    kParams,
    create,
    evaluate,
    reach,
    destroy,
};

}  // namespace

// NOT real-time (called once by the loader).
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept { return &kPlugin; }
