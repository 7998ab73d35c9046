// on_top_of — decides the predicate on_top_of(a, b) (docs/SEMANTICS.md
// "on_top_of"): where they meet, a's surface faces down and b's up (a flat
// face, or a curved surface at its lowest / highest region, within
// face_tilt_deg of the vertical), the vertical gap between those surfaces
// where they face each other is within contact_gap_m either way (|gap|: a
// small interpenetration from pose noise still counts as contact), and the
// contact covers at least overlap_fraction (two faces: of the smaller face;
// a line on a face: of the line or the face's width along it; a point: it
// lies over the face). The geometry is the host's (support_contact), which
// also finds that a rests on b and not b on a; this plugin holds the
// thresholds. Grippers are never on top of or under anything.
#include <sg/plugin.h>

#include <cmath>
#include <new>
#include <numbers>

#include "plugin_support.hpp"

namespace {

using sg::plugins::Threshold;

enum Relation : uint32_t { kOnTopOf = 0, kRelationCount = 1 };
enum Param : uint32_t { kContactGap = 0, kFaceTilt = 1, kOverlap = 2, kParamCount = 3 };

constexpr sg_relation_spec kRelations[kRelationCount] = {{"on_top_of"}};

constexpr sg_param_spec kParams[kParamCount] = {
    {"contact_gap_m", SG_PARAM_UPPER, 0.005, 0.01, 0.0, 0.1,
     "largest vertical gap in metres, either way, between the upper's support surface and the "
     "lower's where they face each other"},
    {"face_tilt_deg", SG_PARAM_UPPER, 10.0, 20.0, 0.0, 45.0,
     "largest angle in degrees between a support surface's normal and the world vertical"},
    {"overlap_fraction", SG_PARAM_LOWER, 0.2, 0.1, 0.0, 1.0,
     "smallest overlap of the two support surfaces in vertical projection, as a fraction of the "
     "smaller (faces) or of the line (a lying can or cone)"},
};

constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;

struct OnTopOf {
  Threshold contact_gap_m;
  Threshold face_tilt_rad;
  Threshold overlap_fraction;
};

// NOT real-time.
int32_t create(const sg_param_value* values, uint32_t value_count, const sg_host* /*host*/,
               void** instance, char* err, size_t err_size) noexcept {
  if (instance == nullptr) return SG_ERR_STATE;
  *instance = nullptr;
  const int32_t checked = sg::plugins::check_values("on_top_of", kParams, kParamCount, values,
                                                    value_count, err, err_size);
  if (checked != SG_OK) return checked;
  auto* self = new (std::nothrow) OnTopOf{
      sg::plugins::to_threshold(values[kContactGap]),
      sg::plugins::to_threshold(values[kFaceTilt], kRadiansPerDegree),
      sg::plugins::to_threshold(values[kOverlap]),
  };
  if (self == nullptr) return SG_ERR_NOMEM;
  *instance = self;
  return SG_OK;
}

// REAL-TIME (as real-time as the host's support_contact, which the ABI
// promises is).
int32_t evaluate(void* instance, uint32_t relation, uint32_t mode, const sg_object_view* subject,
                 const sg_object_view* object, const sg_host* host) noexcept {
  if (instance == nullptr || subject == nullptr || object == nullptr || host == nullptr ||
      host->support_contact == nullptr || relation >= kRelationCount ||
      !sg::plugins::is_mode(mode)) {
    return SG_ERR_STATE;
  }
  if (subject->is_gripper != 0 || object->is_gripper != 0) return SG_DOES_NOT_HOLD;

  const auto& self = *static_cast<const OnTopOf*>(instance);
  sg_support_contact contact{};
  const int32_t found = host->support_contact(host->ctx, subject->index, object->index,
                                              self.face_tilt_rad[mode], &contact);
  if (found < 0) return found;
  if (found == SG_DOES_NOT_HOLD) return SG_DOES_NOT_HOLD;  // no support surfaces facing each other
  if (found != SG_HOLDS) return SG_ERR_STATE;
  if (!std::isfinite(contact.gap) || !std::isfinite(contact.overlap_fraction)) {
    return SG_ERR_STATE;
  }
  const bool in_contact = std::fabs(contact.gap) <= self.contact_gap_m[mode];
  const bool overlapping = contact.overlap_fraction >= self.overlap_fraction[mode];
  return in_contact && overlapping ? SG_HOLDS : SG_DOES_NOT_HOLD;
}

// NOT real-time. Beyond the destroy gap the surfaces cannot be in contact
// (the objects' distance is at most the vertical gap).
double reach(void* instance, uint32_t /*relation*/) noexcept {
  return instance == nullptr ? 0.0
                             : static_cast<const OnTopOf*>(instance)->contact_gap_m[SG_MODE_DESTROY];
}

// NOT real-time.
void destroy(void* instance) noexcept { delete static_cast<OnTopOf*>(instance); }

constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION,
    sizeof(sg_plugin),
    "on_top_of",
    "1.0.0",
    SG_KIND_PREDICATE,
    kRelationCount,
    kRelations,
    kParamCount,
    kParams,
    create,
    evaluate,
    reach,
    destroy,
};

}  // namespace

// NOT real-time (called once by the loader).
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept { return &kPlugin; }
