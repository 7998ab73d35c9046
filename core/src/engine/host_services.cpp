#include "engine/host_services.hpp"

#include <cstdint>

#include "engine/scene_data.hpp"

namespace sg::engine {
namespace {

const SceneData& state_of(void* ctx) noexcept { return *static_cast<const SceneData*>(ctx); }

int32_t surface_distance(void* ctx, uint32_t a, uint32_t b, double* out) {
  const SceneData& s = state_of(ctx);
  if (!s.valid_object(a) || !s.valid_object(b) || out == nullptr) return SG_ERR_STATE;
  return s.geometry->surface_distance(ObjectIndex(a), ObjectIndex(b), out);
}

sg_contact_status support_contact(void* ctx, uint32_t upper, uint32_t lower, double max_tilt,
                                  sg_support_contact* out) {
  const SceneData& s = state_of(ctx);
  if (!s.valid_object(upper) || !s.valid_object(lower) || out == nullptr) return SG_CONTACT_ERROR;
  return s.geometry->support_contact(s.objects[upper].view, s.objects[lower].view, max_tilt, out);
}

uint32_t count_relations(void* ctx, uint32_t x, sg_relation_id relation, sg_role role) {
  const SceneData& s = state_of(ctx);
  if (!s.valid_object(x)) return 0;
  const TripletPool& pool = s.pool;
  const ObjectIndex object(x);
  std::uint32_t n = 0;
  if (role == SG_ROLE_SUBJECT) {
    for (TripletSlot t = pool.first_as_subject(object); t.valid(); t = pool.next_as_subject(t)) {
      n += !pool.descriptive(t) && pool.relation(t).value() == relation;
    }
  } else {
    for (TripletSlot t = pool.first_as_object(object); t.valid(); t = pool.next_as_object(t)) {
      n += pool.relation(t).value() == relation;
    }
  }
  return n;
}

}  // namespace

sg_host host_services(SceneData& state) noexcept {
  sg_host host{};
  host.ctx = &state;
  host.surface_distance = &surface_distance;
  host.support_contact = &support_contact;
  host.count_relations = &count_relations;
  return host;
}

}  // namespace sg::engine
