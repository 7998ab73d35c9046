// fake_wrong_reach — a valid predicate plugin (`near_wrongly`) that holds
// within 5 cm of surface distance but declares a reach of 0, as an
// attribute would: the engine pairs only objects within the declared reach,
// so the triplet would come late and go early. `sg plugin-check` must
// report the first pair that holds beyond its reach, with the distance.
#include "fake_common.hpp"

namespace {

// REAL-TIME.
int32_t evaluate_near(const void* /*instance*/, sg_relation_index /*relation_index*/, sg_mode /*mode*/,
                      const sg_object_view* subject, const sg_object_view* object, const sg_host* host) noexcept {
  if (object == nullptr) return SG_ERR_STATE;
  double d = 0;
  const int32_t status = host->surface_distance(host->ctx, subject->index, object->index, &d);
  if (status < 0) return status;
  return d <= 0.05 ? SG_HOLDS : SG_DOES_NOT_HOLD;
}

constexpr sg_relation_spec kRelations[] = {{"near_wrongly"}};
constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION, sizeof(sg_plugin), "fake_wrong_reach", "test", SG_KIND_PREDICATE,
    1, kRelations, 0, nullptr, fake::create_ok, evaluate_near, fake::reach_none,  // the bug: reach 0
    fake::destroy_none, nullptr,
};

}  // namespace

// NOT real-time.
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept { return &kPlugin; }
