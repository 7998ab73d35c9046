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
  // promises is). evaluate and explain: the counts each relation needs,
  // against 0 (none may be) or 1 (one must be).
  int32_t decide(const sg::sdk::Call& call, sg::sdk::Explain& why) const noexcept {
    if (!call.host.offers_count_relations()) return SG_ERR_STATE;
    const sg_object_view& x = call.subject;
    if (x.is_gripper != 0) return why.fail(x.id, " is a gripper");
    // Each relation asks for its own counts only: each is a host query.
    const auto none = [&](const char* name, sg_relation_id relation, sg_role role) {
      return why.measure(name, SG_UNIT_COUNT, SG_PARAM_UPPER, count(call, relation, role), 0.0);
    };
    const auto some = [&](const char* name, sg_relation_id relation, sg_role role) {
      return why.measure(name, SG_UNIT_COUNT, SG_PARAM_LOWER, count(call, relation, role), 1.0);
    };
    switch (call.relation) {
      case kHeld: some(kHolders, holding_, SG_ROLE_OBJECT); break;
      case kBlocked: some(kOnIt, on_top_of_, SG_ROLE_OBJECT); break;
      // The second count decides nothing once the first is unmet: on the
      // cycle (evaluate) it is not asked; explain gives it to the reader.
      case kStacked:
        if (none(kOnIt, on_top_of_, SG_ROLE_OBJECT) || why.explaining()) some(kUnderIt, on_top_of_, SG_ROLE_SUBJECT);
        break;
      default:
        if (none(kOnIt, on_top_of_, SG_ROLE_OBJECT) || why.explaining()) none(kHolders, holding_, SG_ROLE_OBJECT);
        break;
    }
    return why.verdict();
  }

 private:
  // The names explain gives the counts: triplets (?, holding, x), (?,
  // on_top_of, x) and (x, on_top_of, ?).
  static constexpr const char* kHolders = "grippers holding it";
  static constexpr const char* kOnIt = "objects on top of it";
  static constexpr const char* kUnderIt = "objects it is on top of";

  static double count(const sg::sdk::Call& call, sg_relation_id relation, sg_role role) noexcept {
    return static_cast<double>(call.host.count_relations(call.subject, relation, role));
  }

  sg_relation_id on_top_of_;
  sg_relation_id holding_;
};

}  // namespace

SG_SDK_PLUGIN(Derived)
