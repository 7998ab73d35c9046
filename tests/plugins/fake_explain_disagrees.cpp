// fake_explain_disagrees — a valid attribute plugin (`holds_always`) whose
// evaluate always holds while its explain says, for subjects lying below
// z = 0.1 m, that it does not: `sg plugin-check` must report explain
// answering otherwise than evaluate.
#include "fake_common.hpp"

namespace {

// REAL-TIME.
int32_t evaluate_always(const void* /*instance*/, sg_relation_index /*relation_index*/, sg_mode /*mode*/,
                        const sg_object_view* /*subject*/, const sg_object_view* /*object*/,
                        const sg_host* /*host*/) noexcept {
  return SG_HOLDS;
}

// REAL-TIME (contradicts evaluate on purpose).
int32_t explain_low_never(const void* /*instance*/, sg_relation_index /*relation_index*/, sg_mode /*mode*/,
                          const sg_object_view* subject, const sg_object_view* /*object*/, const sg_host* /*host*/,
                          sg_explanation* out) noexcept {
  if (subject == nullptr || out == nullptr) return SG_ERR_STATE;
  *out = sg_explanation{};
  if (subject->position[2] >= 0.1) return SG_HOLDS;
  const char reason[] = "it lies low";
  for (unsigned i = 0; i < sizeof reason; ++i) out->text[i] = reason[i];
  return SG_DOES_NOT_HOLD;
}

constexpr sg_relation_spec kRelations[] = {{"holds_always"}};
constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION, sizeof(sg_plugin), "fake_explain_disagrees", "test", SG_KIND_ATTRIBUTE,
    1, kRelations, 0, nullptr, fake::create_ok, evaluate_always, fake::reach_none,
    fake::destroy_none, explain_low_never,
};

}  // namespace

// NOT real-time.
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept { return &kPlugin; }
