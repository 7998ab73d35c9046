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

  // REAL-TIME.
  int32_t evaluate(const sg::sdk::Call& call) const noexcept {
    if (call.subject.is_gripper == 0) return SG_DOES_NOT_HOLD;
    const bool closed = call.subject.closed != 0;
    return (call.relation == kClosed) == closed ? SG_HOLDS : SG_DOES_NOT_HOLD;
  }
};

}  // namespace

SG_SDK_PLUGIN(GripperState)
