// fake_minimal — a valid predicate plugin (`never_near`) with neither reach
// nor destroy (both optional in ABI 2): the host must reach 0 for it and free
// nothing. Its instance is a static object.
#include "fake_common.hpp"

namespace {

constexpr sg_relation_spec kRelations[] = {{"never_near"}};
constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION, sizeof(sg_plugin), "fake_minimal", "test", SG_KIND_PREDICATE,
    1, kRelations, 0, nullptr, fake::create_ok, fake::evaluate_never, nullptr, nullptr, nullptr,
};

}  // namespace

// NOT real-time.
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept { return &kPlugin; }
