// fake_null_evaluate — a descriptor whose evaluate slot is NULL, everything
// else valid: a bad descriptor the loader must refuse (it never guesses a
// version from NULL slots, it rejects them).
#include "fake_common.hpp"

namespace {
constexpr sg_relation_spec kRelations[] = {{"null_evaluate"}};
constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION, sizeof(sg_plugin), "fake_null_evaluate", "test", SG_KIND_ATTRIBUTE,
    1, kRelations, 0, nullptr, fake::create_ok, nullptr, fake::reach_none, fake::destroy_none, nullptr,
};
}  // namespace

// NOT real-time.
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept { return &kPlugin; }
