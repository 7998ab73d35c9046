// fake_explain_overflow — a valid attribute plugin (`never`) whose explain
// agrees with evaluate but reports SG_EXPLAIN_MAX_MEASURES + 1 measures (it
// writes only the four that fit): `sg plugin-check` must report the count.
#include "fake_common.hpp"

namespace {

// REAL-TIME (breaks the count's bound on purpose).
int32_t explain_overflowing(const void* /*instance*/, sg_relation_index /*relation_index*/, sg_mode /*mode*/,
                            const sg_object_view* /*subject*/, const sg_object_view* /*object*/,
                            const sg_host* /*host*/, sg_explanation* out) noexcept {
  if (out == nullptr) return SG_ERR_STATE;
  *out = sg_explanation{};
  for (sg_measure& m : out->measures) m = sg_measure{"level", SG_UNIT_NONE, SG_PARAM_UPPER, 2.0, 1.0, 0};
  out->measure_count = SG_EXPLAIN_MAX_MEASURES + 1;
  return SG_DOES_NOT_HOLD;
}

constexpr sg_relation_spec kRelations[] = {{"never"}};
constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION, sizeof(sg_plugin), "fake_explain_overflow", "test", SG_KIND_ATTRIBUTE,
    1, kRelations, 0, nullptr, fake::create_ok, fake::evaluate_never, fake::reach_none,
    fake::destroy_none, explain_overflowing,
};

}  // namespace

// NOT real-time.
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept { return &kPlugin; }
