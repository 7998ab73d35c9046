// derived — decides the derived attributes held, blocked, stacked and
// graspable of one object from the relations present in the graph (docs/SEMANTICS.md "Vocabulary",
// the thesis's "redundant descriptive triplets"):
//   held       x is the object of a holding triplet
//   blocked    x is the object of an on_top_of triplet
//   stacked    x is the subject of an on_top_of triplet and not blocked
//   graspable  x is neither blocked nor held
// None of them holds for a gripper. A cell without on_top_of or holding counts
// zero triplets of it. No parameters: counts are exact, both modes agree.
#include <sg/plugin_sdk.hpp>

namespace {

class Derived {
 public:
  static constexpr const char* kName = "derived";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr sg_plugin_kind kKind = SG_KIND_DERIVED;
  enum Relation : sg_relation_index { kHeld = 0, kBlocked = 1, kStacked = 2, kGraspable = 3 };
  static constexpr sg_relation_spec kRelations[] = {{"held"}, {"blocked"}, {"stacked"}, {"graspable"}};

  // NOT real-time. The cell's ids of the relations counted (SG_NO_RELATION
  // for one the cell lacks: it counts zero, the host is not asked).
  explicit Derived(const sg::sdk::Create& c)
      : on_top_of_(c.relation_id("on_top_of")), holding_(c.relation_id("holding")) {}

  // REAL-TIME (as real-time as the host's count_relations, which the ABI
  // promises is).
  int32_t evaluate(const sg::sdk::Call& call) const noexcept {
    if (!call.host.offers_count_relations()) return SG_ERR_STATE;
    const sg_object_view& x = call.subject;
    if (x.is_gripper != 0) return SG_DOES_NOT_HOLD;
    // Ask only for the counts the relation needs: each is a host query.
    const auto in_grasp = [&] { return call.host.count_relations(x, holding_, SG_ROLE_OBJECT); };
    const auto in_support = [&] { return call.host.count_relations(x, on_top_of_, SG_ROLE_OBJECT); };
    const auto out_support = [&] { return call.host.count_relations(x, on_top_of_, SG_ROLE_SUBJECT); };

    bool holds = false;
    switch (call.relation) {
      case kHeld: holds = in_grasp() > 0; break;
      case kBlocked: holds = in_support() > 0; break;
      case kStacked: holds = in_support() == 0 && out_support() > 0; break;
      default: holds = in_support() == 0 && in_grasp() == 0; break;
    }
    return holds ? SG_HOLDS : SG_DOES_NOT_HOLD;
  }

 private:
  sg_relation_id on_top_of_;
  sg_relation_id holding_;
};

}  // namespace

SG_SDK_PLUGIN(Derived)
