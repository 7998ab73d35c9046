// fake_nondeterministic — a valid attribute plugin (`flips`) that carries
// state from one evaluate to the next (a call counter): the same views give
// alternating answers, which `sg plugin-check` must report as nondeterminism.
#include "fake_common.hpp"

namespace {

unsigned g_calls = 0;  // state carried across calls: the bug on purpose

// REAL-TIME (breaks determinism on purpose).
int32_t evaluate_flipping(const void* /*instance*/, sg_relation_index /*relation_index*/, sg_mode /*mode*/,
                          const sg_object_view* /*subject*/, const sg_object_view* /*object*/,
                          const sg_host* /*host*/) noexcept {
  return (++g_calls % 2u) != 0 ? SG_HOLDS : SG_DOES_NOT_HOLD;
}

constexpr sg_relation_spec kRelations[] = {{"flips"}};
constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION, sizeof(sg_plugin), "fake_nondeterministic", "test", SG_KIND_ATTRIBUTE,
    1, kRelations, 0, nullptr, fake::create_ok, evaluate_flipping, fake::reach_none,
    fake::destroy_none, nullptr,
};

}  // namespace

// NOT real-time.
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept { return &kPlugin; }
