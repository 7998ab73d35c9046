#include "sg/scene_state.hpp"

#include <algorithm>
#include <bit>
#include <cstring>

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
      geometry_(std::make_unique<GeometryWorld>(model, model.config().max_objects, model.max_reach())) {
  const std::uint32_t n = model.config().max_objects;
  changed_.reserve(n);
  dirty_.reserve(n);
  near_.resize(n);
  // Net changes in one cycle never exceed the pool: what is added is present
  // at the end, what is removed was present at the start.
  added_.reserve(model.config().max_triplets);
  removed_.reserve(model.config().max_triplets);
  install_host_services(*this, host_);
}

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
  if (object_count_ >= objects_.size() || id.size() > kMaxIdLength) return ObjectIndex();
  const ObjectIndex index(object_count_++);
  ObjectSlot& o = objects_[index.value()];
  std::memcpy(o.id.data(), id.data(), id.size());
  o.id[id.size()] = '\0';
  o.type = type;
  const ObjectType& t = model_->type(type);
  o.view = sg_object_view{};
  o.view.index = index.value();
  o.view.id = o.id.data();
  o.view.type = t.name.c_str();
  o.view.shape = static_cast<std::uint32_t>(t.shape);
  for (int k = 0; k < 3; ++k) o.view.dims[k] = t.dims[k];
  o.view.is_gripper = t.is_gripper ? 1 : 0;
  const std::uint64_t mask = id_index_.size() - 1;
  std::uint64_t b = id_bucket(id);
  while (id_index_[b] != ObjectIndex::kInvalid) b = (b + 1) & mask;
  id_index_[b] = index.value();
  return index;
}

void SceneState::snapshot(std::vector<Triplet>& out) const {
  const std::size_t first = out.size();
  for (std::uint32_t i = 0; i < object_count_; ++i) {
    const ObjectIndex x(i);
    for (TripletSlot t = pool_.first_as_subject(x); t.valid(); t = pool_.next_as_subject(t)) {
      out.push_back(Triplet{pool_.subject(t), pool_.relation(t), pool_.object(t)});
    }
  }
  std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(), stable_less);
}

}  // namespace sg
