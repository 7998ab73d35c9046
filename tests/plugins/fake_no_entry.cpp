// fake_no_entry — a shared object with a valid descriptor exported under the
// wrong name (sg_plugin_entry_v0), so sg_plugin_entry is missing. The loader
// must report the missing symbol.
#include "fake_common.hpp"

namespace {
constexpr sg_relation_spec kRelations[] = {{"no_entry"}};
constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION, sizeof(sg_plugin), "fake_no_entry", "test", SG_KIND_ATTRIBUTE,
    1, kRelations, 0, nullptr, fake::create_ok, fake::evaluate_never, fake::reach_none,
    fake::destroy_none, nullptr,
};
}  // namespace

// NOT real-time.
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry_v0(void) noexcept { return &kPlugin; }
