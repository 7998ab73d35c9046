// gripper_state — decides the attributes open and closed of a gripper from its
// flag (docs/SEMANTICS.md "Vocabulary"): open when the flag is clear, closed
// when it is set. Neither
// holds for an object that is not a gripper. No parameters: the flag is exact,
// so both modes give the same answer.
#include <sg/plugin.h>

#include <new>

#include "plugin_support.hpp"

namespace {

enum Relation : uint32_t { kOpen = 0, kClosed = 1, kRelationCount = 2 };

constexpr sg_relation_spec kRelations[kRelationCount] = {{"open"}, {"closed"}};

// No state: every instance is this one object (not null, which the host
// refuses), and nothing is allocated or freed.
constexpr char kNoState = 0;

// NOT real-time.
int32_t create(const sg_param_value* values, uint32_t value_count, const sg_host* /*host*/,
               void** instance, char* err, size_t err_size) noexcept {
  if (instance == nullptr) return SG_ERR_STATE;
  *instance = nullptr;
  const int32_t checked =
      sg::plugins::check_values("gripper_state", nullptr, 0, values, value_count, err, err_size);
  if (checked != SG_OK) return checked;
  *instance = const_cast<char*>(&kNoState);  // never written through
  return SG_OK;
}

// REAL-TIME.
int32_t evaluate(void* instance, uint32_t relation, uint32_t mode, const sg_object_view* subject,
                 const sg_object_view* /*object: NULL for attributes*/,
                 const sg_host* /*host*/) noexcept {
  if (instance == nullptr || subject == nullptr || relation >= kRelationCount ||
      !sg::plugins::is_mode(mode)) {
    return SG_ERR_STATE;
  }
  if (subject->is_gripper == 0) return SG_DOES_NOT_HOLD;
  const bool closed = subject->closed != 0;
  return (relation == kClosed) == closed ? SG_HOLDS : SG_DOES_NOT_HOLD;
}

// NOT real-time. Attributes have no reach.
double reach(void* /*instance*/, uint32_t /*relation*/) noexcept { return 0.0; }

// NOT real-time.
void destroy(void* /*instance: kNoState*/) noexcept {}

constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION,
    sizeof(sg_plugin),
    "gripper_state",
    "1.0.0",
    SG_KIND_ATTRIBUTE,
    kRelationCount,
    kRelations,
    0,
    nullptr,
    create,
    evaluate,
    reach,
    destroy,
};

}  // namespace

// NOT real-time (called once by the loader).
extern "C" SG_PLUGIN_EXPORT const sg_plugin* sg_plugin_entry(void) noexcept { return &kPlugin; }
