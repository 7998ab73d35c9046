// fake_evaluate_error — a valid attribute plugin (`round`) that answers
// SG_ERR_STATE for every sphere (as if it had forgotten a shape) and "holds"
// for everything else: `sg plugin-check` must report evaluate's errors.
#include "fake_common.hpp"

namespace {

// REAL-TIME.
int32_t evaluate_refusing_spheres(const void* /*instance*/, sg_relation_index /*relation_index*/, sg_mode /*mode*/,
                                  const sg_object_view* subject, const sg_object_view* /*object*/,
                                  const sg_host* /*host*/) noexcept {
  if (subject == nullptr || subject->shape == SG_SHAPE_SPHERE) return SG_ERR_STATE;
  return SG_HOLDS;
}

constexpr sg_relation_spec kRelations[] = {{"round"}};
constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION, sizeof(sg_plugin), "fake_evaluate_error", "test", SG_KIND_ATTRIBUTE,
    1, kRelations, 0, nullptr, fake::create_ok, evaluate_refusing_spheres, fake::reach_none,
    fake::destroy_none, nullptr,
};

}  // namespace

// NOT real-time.
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept { return &kPlugin; }
