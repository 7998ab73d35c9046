// fake_allocates — a valid attribute plugin (`allocates`) whose evaluate
// allocates and frees a buffer on every call: the real-time rule `sg
// plugin-check` must catch (allocations per call > 0).
#include <cstdlib>

#include "fake_common.hpp"

namespace {

void* volatile g_sink = nullptr;  // volatile: the allocation cannot be elided

// REAL-TIME (breaks the rule on purpose).
int32_t evaluate_allocating(const void* /*instance*/, sg_relation_index /*relation_index*/, sg_mode /*mode*/,
                            const sg_object_view* subject, const sg_object_view* /*object*/,
                            const sg_host* /*host*/) noexcept {
  g_sink = std::malloc(32);
  std::free(g_sink);
  return subject != nullptr && subject->position[2] > 0 ? SG_HOLDS : SG_DOES_NOT_HOLD;
}

constexpr sg_relation_spec kRelations[] = {{"allocates"}};
constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION, sizeof(sg_plugin), "fake_allocates", "test", SG_KIND_ATTRIBUTE,
    1, kRelations, 0, nullptr, fake::create_ok, evaluate_allocating, fake::reach_none,
    fake::destroy_none, nullptr,
};

}  // namespace

// NOT real-time.
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept { return &kPlugin; }
