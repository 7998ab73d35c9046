// derived — decides the derived attributes held, blocked, stacked and
// graspable of one object from the relations present in the graph (docs/SEMANTICS.md "Vocabulary",
// the thesis's "redundant descriptive triplets"):
//   held       x is the object of a holding triplet
//   blocked    x is the object of an on_top_of triplet
//   stacked    x is the subject of an on_top_of triplet and not blocked
//   graspable  x is neither blocked nor held
// None of them holds for a gripper. A cell without on_top_of or holding counts
// zero triplets of it. No parameters: counts are exact, both modes agree.
#include <sg/plugin.h>

#include <cstdint>
#include <new>

#include "plugin_support.hpp"

namespace {

enum Relation : uint32_t {
  kHeld = 0,
  kBlocked = 1,
  kStacked = 2,
  kGraspable = 3,
  kRelationCount = 4
};

constexpr sg_relation_spec kRelations[kRelationCount] = {
    {"held"}, {"blocked"}, {"stacked"}, {"graspable"}};

constexpr uint32_t kNoRelation = UINT32_MAX;

struct Derived {
  uint32_t on_top_of;  // host relation id, or kNoRelation
  uint32_t holding;
};

// NOT real-time.
int32_t create(const sg_param_value* values, uint32_t value_count, const sg_host* host,
               void** instance, char* err, size_t err_size) noexcept {
  if (instance == nullptr) return SG_ERR_STATE;
  *instance = nullptr;
  const int32_t checked =
      sg::plugins::check_values("derived", nullptr, 0, values, value_count, err, err_size);
  if (checked != SG_OK) return checked;
  if (host == nullptr || host->relation_id == nullptr) {
    sg::plugins::write_error(err, err_size,
                             "derived: the host must offer relation_id at create, to find the "
                             "on_top_of and holding relations");
    return SG_ERR_STATE;
  }
  auto* self = new (std::nothrow)
      Derived{host->relation_id(host->ctx, "on_top_of"), host->relation_id(host->ctx, "holding")};
  if (self == nullptr) return SG_ERR_NOMEM;
  *instance = self;
  return SG_OK;
}

// REAL-TIME (as real-time as the host's count_relations, which the ABI
// promises is). The number of `relation` triplets in which x plays `role`.
uint32_t count(const sg_host& host, uint32_t x, uint32_t relation, uint32_t role) noexcept {
  return relation == kNoRelation ? 0u : host.count_relations(host.ctx, x, relation, role);
}

// REAL-TIME.
int32_t evaluate(void* instance, uint32_t relation, uint32_t mode, const sg_object_view* subject,
                 const sg_object_view* /*object: NULL for derived attributes*/,
                 const sg_host* host) noexcept {
  if (instance == nullptr || subject == nullptr || host == nullptr ||
      host->count_relations == nullptr || relation >= kRelationCount ||
      !sg::plugins::is_mode(mode)) {
    return SG_ERR_STATE;
  }
  if (subject->is_gripper != 0) return SG_DOES_NOT_HOLD;
  const auto& self = *static_cast<const Derived*>(instance);
  const uint32_t x = subject->index;
  // Ask only for the counts the relation needs: each is a host query.
  const auto in_grasp = [&] { return count(*host, x, self.holding, SG_ROLE_OBJECT); };
  const auto in_support = [&] { return count(*host, x, self.on_top_of, SG_ROLE_OBJECT); };
  const auto out_support = [&] { return count(*host, x, self.on_top_of, SG_ROLE_SUBJECT); };

  bool holds = false;
  switch (relation) {
    case kHeld: holds = in_grasp() > 0; break;
    case kBlocked: holds = in_support() > 0; break;
    case kStacked: holds = in_support() == 0 && out_support() > 0; break;
    default: holds = in_support() == 0 && in_grasp() == 0; break;
  }
  return holds ? SG_HOLDS : SG_DOES_NOT_HOLD;
}

// NOT real-time. Derived attributes have no reach.
double reach(void* /*instance*/, uint32_t /*relation*/) noexcept { return 0.0; }

// NOT real-time.
void destroy(void* instance) noexcept { delete static_cast<Derived*>(instance); }

constexpr sg_plugin kPlugin = {
    SG_PLUGIN_ABI_VERSION,
    sizeof(sg_plugin),
    "derived",
    "1.0.0",
    SG_KIND_DERIVED,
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
