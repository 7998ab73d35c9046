// fake_wrong_abi — a plugin built against a future ABI: abi_version is
// SG_PLUGIN_ABI_VERSION + 1000, everything else valid. The loader must refuse it.
#include "fake_common.hpp"

namespace {
constexpr sg_relation_spec kRelations[] = {{"wrong_abi"}};
constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION + 1000u, sizeof(sg_plugin), "fake_wrong_abi", "test", SG_KIND_ATTRIBUTE,
    1, kRelations, 0, nullptr, fake::create_ok, fake::evaluate_never, fake::reach_none,
    fake::destroy_none, nullptr,
};
}  // namespace

// NOT real-time.
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept { return &kPlugin; }
