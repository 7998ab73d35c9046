// close_to — decides the predicate close_to(a, b) (docs/SEMANTICS.md "Vocabulary"): the distance
// between the two objects' surfaces (the host's, with FCL) is at most
// distance_m. The distance is symmetric, so both directions come out alike. A
// create threshold of 0 disables the relation (the thesis's tests do): it then
// never holds, the host is never asked, and it reaches nothing.
#include <sg/plugin.h>

#include <cmath>
#include <new>

#include "plugin_support.hpp"

namespace {

using sg::plugins::Threshold;

enum Relation : uint32_t { kCloseTo = 0, kRelationCount = 1 };
enum Param : uint32_t { kDistance = 0, kParamCount = 1 };

constexpr sg_relation_spec kRelations[kRelationCount] = {{"close_to"}};

constexpr sg_param_spec kParams[kParamCount] = {
    {"distance_m", SG_PARAM_UPPER, 0.0, 0.0, 0.0, 10.0,
     "largest surface-to-surface distance in metres; 0 disables close_to"},
};

struct CloseTo {
  Threshold distance_m;
  // Nothing can be created under a create threshold of 0, so nothing is ever
  // there to keep: the destroy value does not matter then.
  bool disabled;
};

// NOT real-time.
int32_t create(const sg_param_value* values, uint32_t value_count, const sg_host* /*host*/,
               void** instance, char* err, size_t err_size) noexcept {
  if (instance == nullptr) return SG_ERR_STATE;
  *instance = nullptr;
  const int32_t checked = sg::plugins::check_values("close_to", kParams, kParamCount, values,
                                                    value_count, err, err_size);
  if (checked != SG_OK) return checked;
  auto* self = new (std::nothrow)
      CloseTo{sg::plugins::to_threshold(values[kDistance]), values[kDistance].create == 0.0};
  if (self == nullptr) return SG_ERR_NOMEM;
  *instance = self;
  return SG_OK;
}

// REAL-TIME (as real-time as the host's surface_distance, which the ABI
// promises is).
int32_t evaluate(void* instance, uint32_t relation, uint32_t mode, const sg_object_view* subject,
                 const sg_object_view* object, const sg_host* host) noexcept {
  if (instance == nullptr || subject == nullptr || object == nullptr ||
      relation >= kRelationCount || !sg::plugins::is_mode(mode)) {
    return SG_ERR_STATE;
  }
  const auto& self = *static_cast<const CloseTo*>(instance);
  if (self.disabled) return SG_DOES_NOT_HOLD;
  if (host == nullptr || host->surface_distance == nullptr) return SG_ERR_STATE;
  double distance = 0.0;
  const int32_t status =
      host->surface_distance(host->ctx, subject->index, object->index, &distance);
  if (status < 0) return status;
  if (!std::isfinite(distance)) return SG_ERR_STATE;
  return distance <= self.distance_m[mode] ? SG_HOLDS : SG_DOES_NOT_HOLD;
}

// NOT real-time. A disabled relation needs no pair from the broadphase.
double reach(void* instance, uint32_t /*relation*/) noexcept {
  if (instance == nullptr) return 0.0;
  const auto& self = *static_cast<const CloseTo*>(instance);
  return self.disabled ? 0.0 : self.distance_m[SG_MODE_DESTROY];
}

// NOT real-time.
void destroy(void* instance) noexcept { delete static_cast<CloseTo*>(instance); }

constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION,
    sizeof(sg_plugin),
    "close_to",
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
