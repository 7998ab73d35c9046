// fake_small_struct — a descriptor claiming struct_size = 8 (smaller than any
// sg_plugin), everything else valid. The loader must refuse it before reading
// any field past struct_size.
#include "fake_common.hpp"

namespace {
constexpr sg_relation_spec kRelations[] = {{"small_struct"}};
constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION, 8u, "fake_small_struct", "test", SG_KIND_ATTRIBUTE,
    1, kRelations, 0, nullptr, fake::create_ok, fake::evaluate_never, fake::reach_none,
    fake::destroy_none, nullptr,
};
}  // namespace

// NOT real-time.
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept { return &kPlugin; }
