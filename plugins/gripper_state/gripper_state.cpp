// gripper_state — decides the attributes open and closed of a gripper from its
// flag (docs/SEMANTICS.md "Vocabulary"): open when the flag is clear, closed
// when it is set. Neither holds for an object that is not a gripper. No
// parameters: the flag is exact, so both modes give the same answer.
#include <sg/plugin_sdk.hpp>

namespace {

class GripperState {
 public:
  static constexpr const char* kName = "gripper_state";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr sg_plugin_kind kKind = SG_KIND_ATTRIBUTE;
  enum Relation : sg_relation_index { kOpen = 0, kClosed = 1 };
  static constexpr sg_relation_spec kRelations[] = {{"open"}, {"closed"}};

  // REAL-TIME. evaluate and explain: the flag, in words.
  int32_t decide(const sg::sdk::Call& call, sg::sdk::Explain& why) const noexcept {
    const sg_object_view& x = call.subject;
    if (x.is_gripper == 0) return why.fail(x.id, " is not a gripper");
    const bool closed = x.closed != 0;
    const char* state = closed ? " is closed" : " is open";
    if ((call.relation == kClosed) != closed) return why.fail(x.id, state);
    why.note(x.id, state);
    return why.verdict();
  }
};

}  // namespace

SG_SDK_PLUGIN(GripperState)
