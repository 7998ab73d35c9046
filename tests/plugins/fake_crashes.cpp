// fake_crashes — a valid predicate plugin (`crashes_on`) whose evaluate
// writes through a null pointer (SIGSEGV) when the subject is upside down
// (body z pointing down) and answers "does not hold" otherwise: `sg
// plugin-check` must survive it in its child and report the signal and input.
#include "fake_common.hpp"

namespace {

int* volatile g_nowhere = nullptr;  // volatile: the compiler cannot prove it null

// REAL-TIME (crashes on purpose).
int32_t evaluate_crashing(const void* /*instance*/, sg_relation_index /*relation_index*/, sg_mode /*mode*/,
                          const sg_object_view* subject, const sg_object_view* object,
                          const sg_host* /*host*/) noexcept {
  if (subject == nullptr || object == nullptr) return SG_ERR_STATE;
  if (subject->rotation[8] < -0.99) *g_nowhere = 1;  // column 2 (body z), world z component
  return SG_DOES_NOT_HOLD;
}

constexpr sg_relation_spec kRelations[] = {{"crashes_on"}};
constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION, sizeof(sg_plugin), "fake_crashes", "test", SG_KIND_PREDICATE,
    1, kRelations, 0, nullptr, fake::create_ok, evaluate_crashing, fake::reach_none,
    fake::destroy_none, nullptr,
};

}  // namespace

// NOT real-time.
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept { return &kPlugin; }
