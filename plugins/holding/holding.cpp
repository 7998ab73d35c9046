// holding — decides the predicate holding(g, x) (docs/SEMANTICS.md
// "holding"): g is a closed gripper, x is not a gripper, and g's tool point
// is inside x: its signed distance to x's surface (negative inside) is at
// most surface_distance_m. Wherever x is grasped — a plank at its end, a
// lying can off its centre, a box near a corner — not only near its centre.
// The gripper's closing flag, not contact geometry, says whether it grasps;
// a tool point inside two touching parts holds both.
#include <sg/plugin.h>

#include <algorithm>
#include <cmath>
#include <new>

#include "plugin_support.hpp"
#include "shape_distance.hpp"

namespace {

using sg::plugins::Threshold;

enum Relation : uint32_t { kHolding = 0, kRelationCount = 1 };
enum Param : uint32_t { kDistance = 0, kParamCount = 1 };

constexpr sg_relation_spec kRelations[kRelationCount] = {{"holding"}};

constexpr sg_param_spec kParams[kParamCount] = {
    {"surface_distance_m", SG_PARAM_UPPER, 0.0, 0.01, -1.0, 1.0,
     "largest signed distance in metres from the gripper's tool point to the held object's "
     "surface (negative: inside it; 0: inside or on it)"},
};

struct Holding {
  Threshold distance_m;
};

// NOT real-time.
int32_t create(const sg_param_value* values, uint32_t value_count, const sg_host* /*host*/,
               void** instance, char* err, size_t err_size) noexcept {
  if (instance == nullptr) return SG_ERR_STATE;
  *instance = nullptr;
  const int32_t checked =
      sg::plugins::check_values("holding", kParams, kParamCount, values, value_count, err, err_size);
  if (checked != SG_OK) return checked;
  auto* self = new (std::nothrow) Holding{sg::plugins::to_threshold(values[kDistance])};
  if (self == nullptr) return SG_ERR_NOMEM;
  *instance = self;
  return SG_OK;
}

// REAL-TIME.
int32_t evaluate(void* instance, uint32_t relation, uint32_t mode, const sg_object_view* subject,
                 const sg_object_view* object, const sg_host* /*host*/) noexcept {
  if (instance == nullptr || subject == nullptr || object == nullptr ||
      relation >= kRelationCount || !sg::plugins::is_mode(mode)) {
    return SG_ERR_STATE;
  }
  if (subject->is_gripper == 0 || subject->closed == 0 || object->is_gripper != 0) {
    return SG_DOES_NOT_HOLD;
  }
  const double distance = sg::plugins::signed_distance(*object, subject->position);
  if (!std::isfinite(distance)) return SG_ERR_STATE;  // a shape without an inside, or a bad pose
  const auto& self = *static_cast<const Holding*>(instance);
  return distance <= self.distance_m[mode] ? SG_HOLDS : SG_DOES_NOT_HOLD;
}

// NOT real-time. The tool point is at most the destroy distance from the
// object's surface (nothing when it must be inside).
double reach(void* instance, uint32_t /*relation*/) noexcept {
  return instance == nullptr ? 0.0
                             : std::max(0.0, static_cast<const Holding*>(instance)->distance_m[SG_MODE_DESTROY]);
}

// NOT real-time.
void destroy(void* instance) noexcept { delete static_cast<Holding*>(instance); }

constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION,
    sizeof(sg_plugin),
    "holding",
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
