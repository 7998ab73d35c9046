// fake_explain_unterminated — a valid attribute plugin (`never`) whose
// explain agrees with evaluate but fills all SG_EXPLAIN_TEXT_SIZE bytes of
// its text without a NUL: `sg plugin-check` must report the text.
#include "fake_common.hpp"

namespace {

// REAL-TIME (breaks the text's rule on purpose).
int32_t explain_unterminated(const void* /*instance*/, sg_relation_index /*relation_index*/, sg_mode /*mode*/,
                             const sg_object_view* /*subject*/, const sg_object_view* /*object*/,
                             const sg_host* /*host*/, sg_explanation* out) noexcept {
  if (out == nullptr) return SG_ERR_STATE;
  out->measure_count = 0;
  for (char& c : out->text) c = 'x';
  return SG_DOES_NOT_HOLD;
}

constexpr sg_relation_spec kRelations[] = {{"never"}};
constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION, sizeof(sg_plugin), "fake_explain_unterminated", "test", SG_KIND_ATTRIBUTE,
    1, kRelations, 0, nullptr, fake::create_ok, fake::evaluate_never, fake::reach_none,
    fake::destroy_none, explain_unterminated,
};

}  // namespace

// NOT real-time.
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept { return &kPlugin; }
