#include "sg/scene_state.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "engine/pending_set.hpp"
#include "geometry/geometry_world.hpp"
#include "sg/step.hpp"

namespace sg {

void install_host_services(SceneState& state, sg_host& host) noexcept;  // step.cpp

SceneState::SceneState(const CellModel& model)
    : model_(&model),
      objects_(model.config().max_objects),
      id_index_(std::bit_ceil(std::max<std::size_t>(16, std::size_t{model.config().max_objects} * 2)),
                ObjectIndex::kInvalid),
      pool_(model.config().max_triplets, model.config().max_objects),
      geometry_(std::make_unique<GeometryWorld>(model, model.config().max_objects, model.max_reach())),
      // A pending triplet is one the pool holds (waiting to go) or one it
      // would hold without the dwell (waiting to come): at most twice it.
      pending_(std::make_unique<PendingSet>(2 * model.config().max_triplets)) {
  const std::uint32_t n = model.config().max_objects;
  free_slots_.reserve(n);
  released_slots_.reserve(n);
  changed_.reserve(n);
  dirty_.reserve(n);
  near_.resize(n);
  // Net changes in one cycle never exceed the pool: what is added is present
  // at the end, what is removed was present at the start.
  added_.reserve(model.config().max_triplets);
  removed_.reserve(model.config().max_triplets);
  due_.reserve(pending_->capacity());
  entering_.reserve(n);
  held_.reserve(n);
  set_period_ns(static_cast<std::int64_t>(std::llround(model.config().period_s * 1e9)));
  install_host_services(*this, host_);
}

void SceneState::set_period_ns(std::int64_t period_ns) noexcept {
  period_ns_ = std::max<std::int64_t>(1, period_ns);
  const auto relations = model_->relations();
  for (std::size_t r = 0; r < relations.size(); ++r) {
    // Whole cycles, rounded up: a 50 ms dwell at 10 ms is 5 cycles after the
    // first that passes (the test has held for 50 ms), at 15 ms it is 4.
    const double cycles = std::ceil(relations[r].dwell_s * 1e9 / static_cast<double>(period_ns_) - 1e-9);
    dwell_cycles_[r] = cycles <= 0 ? 0 : static_cast<std::uint32_t>(std::min(cycles, 4e9));
  }
  entry_cycles_ = 0;
  for (std::size_t r = 0; r < relations.size(); ++r) entry_cycles_ = std::max(entry_cycles_, dwell_cycles_[r]);
}

std::uint32_t SceneState::pending_count() const noexcept { return pending_->size(); }

SceneState::~SceneState() = default;

std::uint64_t SceneState::id_bucket(std::string_view id) const noexcept {
  std::uint64_t h = 14695981039346656037ULL;  // FNV-1a
  for (const char c : id) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  return h & (id_index_.size() - 1);
}

std::optional<ObjectIndex> SceneState::find_object(std::string_view id) const noexcept {
  const std::uint64_t mask = id_index_.size() - 1;
  for (std::uint64_t b = id_bucket(id);; b = (b + 1) & mask) {
    const std::uint32_t slot = id_index_[b];
    if (slot == ObjectIndex::kInvalid) return std::nullopt;
    if (id == objects_[slot].view.id) return ObjectIndex(slot);
  }
}

ObjectIndex SceneState::insert_object(std::string_view id, TypeId type) noexcept {
  if (id.size() > kMaxIdLength) return ObjectIndex();
  std::uint32_t slot = 0;
  if (!free_slots_.empty()) {
    slot = free_slots_.back();
    free_slots_.pop_back();
  } else if (slot_count_ < objects_.size()) {
    slot = slot_count_++;
  } else {
    return ObjectIndex();
  }
  const ObjectIndex index(slot);
  ObjectSlot& o = objects_[slot];
  std::memcpy(o.id.data(), id.data(), id.size());
  o.id[id.size()] = '\0';
  o.type = type;
  const ObjectType& t = model_->type(type);
  o.view = sg_object_view{};
  o.view.index = slot;
  o.view.id = o.id.data();
  o.view.type = t.name.c_str();
  o.view.shape = t.shape;
  for (int k = 0; k < 3; ++k) o.view.dims[k] = t.dims[k];
  o.view.is_gripper = t.is_gripper ? 1 : 0;
  o.orientation = {0, 0, 0, 1};
  o.filter = FilterState{};
  o.seen_cycle = 0;
  o.changed_cycle = 0;
  o.appearance = ++appearances_;
  o.live = true;
  ++live_count_;
  const std::uint64_t mask = id_index_.size() - 1;
  std::uint64_t b = id_bucket(id);
  while (id_index_[b] != ObjectIndex::kInvalid) b = (b + 1) & mask;
  id_index_[b] = slot;
  return index;
}

void SceneState::release_object(ObjectIndex i) noexcept {
  ObjectSlot& o = objects_[i.value()];
  if (!o.live) return;
  // Off the id index by backward-shift deletion (linear probing without
  // tombstones): every later entry of the probe run that may move into the
  // hole moves, so no look-up ever stops at it and the table never fills
  // with dead marks however many objects pass through.
  const std::uint64_t mask = id_index_.size() - 1;
  std::uint64_t hole = id_bucket(o.view.id);
  while (id_index_[hole] != i.value()) hole = (hole + 1) & mask;
  for (std::uint64_t next = (hole + 1) & mask; id_index_[next] != ObjectIndex::kInvalid; next = (next + 1) & mask) {
    const std::uint64_t home = id_bucket(objects_[id_index_[next]].view.id);
    // The entry at `next` may fill the hole unless its home lies cyclically
    // in (hole, next].
    const bool stays = hole <= next ? (hole < home && home <= next) : (hole < home || home <= next);
    if (!stays) {
      id_index_[hole] = id_index_[next];
      hole = next;
    }
  }
  id_index_[hole] = ObjectIndex::kInvalid;
  o.live = false;
  --live_count_;
  released_slots_.push_back(i.value());  // capacity = max objects
}

void SceneState::recycle_released() noexcept {
  for (const std::uint32_t slot : released_slots_) free_slots_.push_back(slot);
  released_slots_.clear();
}

bool SceneState::stable_less(const Triplet& a, const Triplet& b) const noexcept {
  if (a.subject != b.subject) return objects_[a.subject.value()].appearance < objects_[b.subject.value()].appearance;
  const bool a_attr = a.subject == a.object, b_attr = b.subject == b.object;
  if (a_attr != b_attr) return a_attr;
  if (a.relation != b.relation) return a.relation < b.relation;
  return objects_[a.object.value()].appearance < objects_[b.object.value()].appearance;
}

void SceneState::snapshot(std::vector<Triplet>& out) const {
  const std::size_t first = out.size();
  for (std::uint32_t i = 0; i < slot_count_; ++i) {
    const ObjectIndex x(i);
    for (TripletSlot t = pool_.first_as_subject(x); t.valid(); t = pool_.next_as_subject(t)) {
      out.push_back(Triplet{pool_.subject(t), pool_.relation(t), pool_.object(t)});
    }
  }
  std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(), stable_order());
}

}  // namespace sg
