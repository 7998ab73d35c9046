#include "sg/scene_state.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "engine/host_services.hpp"
#include "engine/scene_data.hpp"

namespace sg {
namespace engine {

SceneData::SceneData(const CellModel& cell_model)
    : model(cell_model),
      objects(cell_model.config().max_objects),
      id_index(std::bit_ceil(std::max<std::size_t>(16, std::size_t{cell_model.config().max_objects} * 2)),
               ObjectIndex::kInvalid),
      pool(cell_model.config().max_triplets, cell_model.config().max_objects),
      geometry(std::make_unique<GeometryWorld>(cell_model, cell_model.config().max_objects, cell_model.max_reach())),
      // A pending triplet is one the pool holds (waiting to go) or one it
      // would hold without the dwell (waiting to come): at most twice it.
      pending(std::make_unique<PendingSet>(2 * cell_model.config().max_triplets)) {
  const std::uint32_t n = cell_model.config().max_objects;
  free_slots.reserve(n);
  released_slots.reserve(n);
  changed.reserve(n);
  dirty.reserve(n);
  near.resize(n);
  // Net changes in one cycle never exceed the pool: what is added is present
  // at the end, what is removed was present at the start.
  added.reserve(cell_model.config().max_triplets);
  removed.reserve(cell_model.config().max_triplets);
  due.reserve(pending->capacity());
  entering.reserve(n);
  held.reserve(n);
  set_period_ns(static_cast<std::int64_t>(std::llround(cell_model.config().period_s * 1e9)));
  host = host_services(*this);
}

void SceneData::set_period_ns(std::int64_t period) noexcept {
  period_ns = std::max<std::int64_t>(1, period);
  const auto relations = model.relations();
  for (std::size_t r = 0; r < relations.size(); ++r) {
    // Whole cycles, rounded up: a 50 ms dwell at 10 ms is 5 cycles after the
    // first that passes (the test has held for 50 ms), at 15 ms it is 4.
    const double cycles = std::ceil(relations[r].dwell_s * 1e9 / static_cast<double>(period_ns) - 1e-9);
    dwell_cycles[r] = cycles <= 0 ? 0 : static_cast<std::uint32_t>(std::min(cycles, 4e9));
  }
  entry_cycles = 0;
  for (std::size_t r = 0; r < relations.size(); ++r) entry_cycles = std::max(entry_cycles, dwell_cycles[r]);
}

std::uint64_t SceneData::id_bucket(std::string_view id) const noexcept {
  std::uint64_t h = 14695981039346656037ULL;  // FNV-1a
  for (const char c : id) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  return h & (id_index.size() - 1);
}

std::optional<ObjectIndex> SceneData::find_object(std::string_view id) const noexcept {
  const std::uint64_t mask = id_index.size() - 1;
  for (std::uint64_t b = id_bucket(id);; b = (b + 1) & mask) {
    const std::uint32_t slot = id_index[b];
    if (slot == ObjectIndex::kInvalid) return std::nullopt;
    if (id == objects[slot].view.id) return ObjectIndex(slot);
  }
}

ObjectIndex SceneData::insert_object(std::string_view id, TypeId type) noexcept {
  if (id.size() > kMaxIdLength) return ObjectIndex();
  std::uint32_t slot = 0;
  if (!free_slots.empty()) {
    slot = free_slots.back();
    free_slots.pop_back();
  } else if (slot_count < objects.size()) {
    slot = slot_count++;
  } else {
    return ObjectIndex();
  }
  const ObjectIndex index(slot);
  ObjectSlot& o = objects[slot];
  std::memcpy(o.id.data(), id.data(), id.size());
  o.id[id.size()] = '\0';
  o.type = type;
  const ObjectType& t = model.type(type);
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
  o.appearance = ++appearances;
  o.live = true;
  ++live_count;
  const std::uint64_t mask = id_index.size() - 1;
  std::uint64_t b = id_bucket(id);
  while (id_index[b] != ObjectIndex::kInvalid) b = (b + 1) & mask;
  id_index[b] = slot;
  return index;
}

void SceneData::release_object(ObjectIndex i) noexcept {
  ObjectSlot& o = objects[i.value()];
  if (!o.live) return;
  // Off the id index by backward-shift deletion (linear probing without
  // tombstones): every later entry of the probe run that may move into the
  // hole moves, so no look-up ever stops at it and the table never fills
  // with dead marks however many objects pass through.
  const std::uint64_t mask = id_index.size() - 1;
  std::uint64_t hole = id_bucket(o.view.id);
  while (id_index[hole] != i.value()) hole = (hole + 1) & mask;
  for (std::uint64_t next = (hole + 1) & mask; id_index[next] != ObjectIndex::kInvalid; next = (next + 1) & mask) {
    const std::uint64_t home = id_bucket(objects[id_index[next]].view.id);
    // The entry at `next` may fill the hole unless its home lies cyclically
    // in (hole, next].
    const bool stays = hole <= next ? (hole < home && home <= next) : (hole < home || home <= next);
    if (!stays) {
      id_index[hole] = id_index[next];
      hole = next;
    }
  }
  id_index[hole] = ObjectIndex::kInvalid;
  o.live = false;
  --live_count;
  released_slots.push_back(i.value());  // capacity = max objects
}

void SceneData::recycle_released() noexcept {
  for (const std::uint32_t slot : released_slots) free_slots.push_back(slot);
  released_slots.clear();
}

}  // namespace engine

SceneState::SceneState(const CellModel& model) : data_(std::make_unique<engine::SceneData>(model)) {}
SceneState::~SceneState() = default;

const CellModel& SceneState::model() const noexcept { return data_->model; }
std::uint64_t SceneState::cycle() const noexcept { return data_->cycle; }
std::uint32_t SceneState::object_count() const noexcept { return data_->live_count; }
std::uint32_t SceneState::slot_count() const noexcept { return data_->slot_count; }
bool SceneState::live(ObjectIndex i) const noexcept { return data_->objects[i.value()].live; }
const ObjectSlot& SceneState::object(ObjectIndex i) const noexcept { return data_->objects[i.value()]; }
std::string_view SceneState::object_id(ObjectIndex i) const noexcept { return data_->objects[i.value()].view.id; }
std::optional<ObjectIndex> SceneState::find_object(std::string_view id) const noexcept {
  return data_->find_object(id);
}
const TripletPool& SceneState::triplets() const noexcept { return data_->pool; }
const sg_host& SceneState::host() const noexcept { return data_->host; }
void SceneState::set_period_ns(std::int64_t period_ns) noexcept { data_->set_period_ns(period_ns); }
std::int64_t SceneState::period_ns() const noexcept { return data_->period_ns; }
std::uint32_t SceneState::dwell_cycles(RelationId r) const noexcept { return data_->dwell_cycles[r.value()]; }
std::uint32_t SceneState::entry_cycles() const noexcept { return data_->entry_cycles; }
std::uint32_t SceneState::pending_count() const noexcept { return data_->pending->size(); }
void SceneState::set_mode(EvaluationMode mode) noexcept { data_->mode = mode; }
EvaluationMode SceneState::mode() const noexcept { return data_->mode; }

bool SceneState::stable_less(const Triplet& a, const Triplet& b) const noexcept {
  if (a.subject != b.subject) return data_->objects[a.subject.value()].appearance < data_->objects[b.subject.value()].appearance;
  const bool a_attr = a.subject == a.object, b_attr = b.subject == b.object;
  if (a_attr != b_attr) return a_attr;
  if (a.relation != b.relation) return a.relation < b.relation;
  return data_->objects[a.object.value()].appearance < data_->objects[b.object.value()].appearance;
}

void SceneState::snapshot(std::vector<Triplet>& out) const {
  const TripletPool& pool = data_->pool;
  const std::size_t first = out.size();
  for (std::uint32_t i = 0; i < data_->slot_count; ++i) {
    const ObjectIndex x(i);
    for (TripletSlot t = pool.first_as_subject(x); t.valid(); t = pool.next_as_subject(t)) {
      out.push_back(Triplet{pool.subject(t), pool.relation(t), pool.object(t)});
    }
  }
  std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(), stable_order());
}

}  // namespace sg
