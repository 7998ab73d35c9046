// fake_before_explain — a valid attribute plugin (`never`) as built against
// ABI 2 before explain was appended: struct_size covers the descriptor up to
// destroy only (SG_PLUGIN_MIN_STRUCT_SIZE). Its explain field is set here to
// a function that would crash, standing for whatever lies past an old
// plugin's descriptor: the loader must not read it, and the plugin loads
// and passes `sg plugin-check` with "explain: not provided".
#include "fake_common.hpp"

namespace {

// Must never be called: the host may not read the field past struct_size.
int32_t explain_past_the_struct(const void* /*instance*/, sg_relation_index /*relation_index*/, sg_mode /*mode*/,
                                const sg_object_view* /*subject*/, const sg_object_view* /*object*/,
                                const sg_host* /*host*/, sg_explanation* /*out*/) noexcept {
  __builtin_trap();
}

constexpr sg_relation_spec kRelations[] = {{"never"}};
constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION, static_cast<uint32_t>(SG_PLUGIN_MIN_STRUCT_SIZE), "fake_before_explain", "test",
    SG_KIND_ATTRIBUTE, 1, kRelations, 0, nullptr, fake::create_ok, fake::evaluate_never, fake::reach_none,
    fake::destroy_none, explain_past_the_struct,
};

}  // namespace

// NOT real-time.
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept { return &kPlugin; }
