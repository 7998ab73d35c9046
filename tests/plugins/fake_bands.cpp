// fake_bands — an attribute plugin for the engine's own rules, with what the
// built-in plugins never do. `high` (z >= high_m) and `low` (z <= low_m)
// have hysteresis bands that overlap on the destroy side, so that only the
// exclusive-attribute rule keeps them apart; `flip` holds under its create
// test and never under its destroy test, so an object that moves loses it in
// pruning and gains it back in creation within one cycle — which the
// net-change rule must report as no change.
#include <sg/plugin.h>

#include <cstdio>
#include <new>

namespace {

enum Relation : uint32_t { kHigh = 0, kLow = 1, kFlip = 2, kRelationCount = 3 };
constexpr sg_relation_spec kRelations[kRelationCount] = {{"high"}, {"low"}, {"flip"}};
constexpr sg_param_spec kParams[] = {
    {"high_m", SG_PARAM_LOWER, 0.2, 0.1, -10.0, 10.0, "high: z at least this"},
    {"low_m", SG_PARAM_UPPER, 0.1, 0.3, -10.0, 10.0, "low: z at most this"},
};

struct FakeBands {
  sg_param_value high, low;
};

// NOT real-time.
int32_t create(const sg_param_value* values, uint32_t value_count, const sg_create_host* /*host*/,
               void** instance, char* err, size_t err_size) noexcept {
  if (instance == nullptr) return SG_ERR_STATE;
  *instance = nullptr;
  if (value_count != 2 || values == nullptr) {
    if (err != nullptr && err_size > 0) {
      (void)std::snprintf(err, err_size, "fake_bands: expected 2 parameter values, got %u", value_count);
    }
    return SG_ERR_PARAM;
  }
  *instance = new (std::nothrow) FakeBands{values[0], values[1]};
  return *instance == nullptr ? SG_ERR_NOMEM : SG_OK;
}

// REAL-TIME.
int32_t evaluate(const void* instance, sg_relation_index relation, sg_mode mode, const sg_object_view* subject,
                 const sg_object_view* /*object*/, const sg_host* /*host*/) noexcept {
  if (instance == nullptr || subject == nullptr || relation >= kRelationCount) return SG_ERR_STATE;
  const auto& self = *static_cast<const FakeBands*>(instance);
  const bool create = mode == SG_MODE_CREATE;
  const double z = subject->position[2];
  switch (relation) {
    case kHigh: return z >= (create ? self.high.create : self.high.destroy) ? SG_HOLDS : SG_DOES_NOT_HOLD;
    case kLow: return z <= (create ? self.low.create : self.low.destroy) ? SG_HOLDS : SG_DOES_NOT_HOLD;
    default: return create ? SG_HOLDS : SG_DOES_NOT_HOLD;
  }
}

// NOT real-time.
double reach(const void* /*instance*/, sg_relation_index /*relation_index*/) noexcept { return 0.0; }

// NOT real-time.
void destroy(void* instance) noexcept { delete static_cast<FakeBands*>(instance); }

constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION, sizeof(sg_plugin), "fake_bands", "test", SG_KIND_ATTRIBUTE,
    kRelationCount, kRelations, 2, kParams, create, evaluate, reach, destroy, nullptr,
};

}  // namespace

// NOT real-time.
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept { return &kPlugin; }
