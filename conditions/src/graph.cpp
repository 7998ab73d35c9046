#include "sg/conditions/graph.hpp"

#include <algorithm>
#include <atomic>
#include <cstring>

namespace sg::cond {
namespace {

constexpr std::size_t kMaxObjects = std::size_t{1} << 24;

std::atomic<std::uint64_t> next_version{1};

std::size_t power_of_two_at_least(std::size_t n) {
  std::size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

}  // namespace

Graph::Graph(const CellModel& model) : model_(&model), relations_(model.relations().size()) {
  allocate(8, 32);
  bump();
}

void Graph::bump() noexcept { version_ = next_version.fetch_add(1, std::memory_order_relaxed); }

void Graph::allocate(std::size_t objects, std::size_t triplets) {
  objects = std::min(std::max<std::size_t>(objects, 1), kMaxObjects);
  triplets = std::max<std::size_t>(triplets, 1);
  objects_cap_ = objects;
  ids_.assign(objects, {});
  id_length_.assign(objects, 0);
  types_.assign(objects, TypeId{});
  live_.assign(objects, 0);
  appearance_.assign(objects, 0);
  live_list_.clear();
  live_list_.reserve(objects);
  live_at_.assign(objects, kNone);
  type_lists_.assign(model_->types().size(), {});
  for (auto& l : type_lists_) l.reserve(objects);
  type_at_.assign(objects, kNone);
  by_name_.clear();
  by_name_.reserve(objects);
  facts_.assign(triplets, Fact{});
  for (std::size_t f = 0; f < triplets; ++f) facts_[f].rel_next = f + 1 < triplets ? static_cast<std::uint32_t>(f + 1) : kNone;
  free_fact_ = 0;
  rel_head_.assign(relations_, kNone);
  rel_count_.assign(relations_, 0);
  out_head_.assign(relations_ * objects, kNone);
  out_count_.assign(relations_ * objects, 0);
  in_head_.assign(relations_ * objects, kNone);
  in_count_.assign(relations_ * objects, 0);
  self_.assign(relations_ * objects, 0);
  table_.assign(power_of_two_at_least(triplets * 2), kNone);
  table_mask_ = table_.size() - 1;
  slot_count_ = 0;
  triplets_ = 0;
}

void Graph::grow(std::size_t objects, std::size_t triplets) {
  Graph old = std::move(*this);
  model_ = old.model_;
  relations_ = old.relations_;
  fixed_ = false;
  allocate(objects, triplets);
  for (std::uint32_t o = 0; o < old.slot_count_; ++o) {
    if (old.live(o) && add_at(o, old.id(o), old.types_[o])) appearance_[o] = old.appearance_[o];
  }
  for (std::uint32_t f = 0; f < old.facts_.size(); ++f) {
    const Fact& x = old.facts_[f];
    if (x.subject != kNone) insert(x.subject, x.relation, x.object);
  }
  fixed_ = old.fixed_;
  refused_ = old.refused_;
  bump();
}

void Graph::reserve(std::size_t objects, std::size_t triplets) {
  objects = std::max<std::size_t>(objects, slot_count_);
  triplets = std::max(triplets, triplets_);
  if (objects != objects_cap_ || triplets != facts_.size()) grow(objects, triplets);
  fixed_ = true;
}

Graph Graph::of(const SceneState& state) {
  Graph g(state.model());
  g.grow(std::max<std::size_t>(state.slot_count(), 8), std::max<std::size_t>(state.triplets().size(), 32));
  g.sync_objects(state);
  const TripletPool& pool = state.triplets();
  for (std::uint32_t i = 0; i < state.slot_count(); ++i) {
    const ObjectIndex x(i);
    if (!state.live(x)) continue;
    for (TripletSlot t = pool.first_as_subject(x); t.valid(); t = pool.next_as_subject(t)) {
      g.insert(pool.subject(t).value(), pool.relation(t), pool.object(t).value());
    }
  }
  return g;
}

std::string_view Graph::id(std::uint32_t object) const noexcept {
  return {ids_[object].data(), id_length_[object]};
}

std::span<const std::uint32_t> Graph::objects_of(TypeId type) const noexcept {
  if (!type.valid() || type.value() >= type_lists_.size()) return {};
  return type_lists_[type.value()];
}

int Graph::compare_id(std::uint32_t object, std::string_view id) const noexcept { return this->id(object).compare(id); }

std::optional<std::uint32_t> Graph::find(std::string_view id) const noexcept {
  const auto it = std::lower_bound(by_name_.begin(), by_name_.end(), id,
                                   [this](std::uint32_t o, std::string_view s) { return compare_id(o, s) < 0; });
  if (it == by_name_.end() || compare_id(*it, id) != 0) return std::nullopt;
  return *it;
}

std::optional<std::uint32_t> Graph::add_object(std::string_view id, TypeId type) {
  if (id.size() > kMaxIdLength || find(id)) return std::nullopt;
  std::uint32_t slot = slot_count_;
  if (slot >= objects_cap_) {  // a free number below, else room to grow
    slot = 0;
    while (slot < slot_count_ && live_[slot] != 0) ++slot;
  }
  if (slot >= objects_cap_) {
    if (fixed_) {
      ++refused_;
      return std::nullopt;
    }
    grow(objects_cap_ * 2, facts_.size());
  }
  if (!add_at(slot, id, type)) return std::nullopt;
  return slot;
}

bool Graph::add_at(std::uint32_t slot, std::string_view id, TypeId type) {
  if (slot >= objects_cap_) {
    if (fixed_ || slot >= kMaxObjects) {
      ++refused_;
      return false;
    }
    grow(std::max<std::size_t>(objects_cap_ * 2, slot + 1), facts_.size());
  }
  if (live_[slot] != 0 || id.size() > kMaxIdLength) return false;
  std::memcpy(ids_[slot].data(), id.data(), id.size());
  ids_[slot][id.size()] = '\0';
  id_length_[slot] = static_cast<std::uint8_t>(id.size());
  types_[slot] = type;
  live_[slot] = 1;
  appearance_[slot] = 0;
  slot_count_ = std::max(slot_count_, slot + 1);
  live_at_[slot] = static_cast<std::uint32_t>(live_list_.size());
  live_list_.push_back(slot);
  if (type.valid() && type.value() < type_lists_.size()) {
    auto& list = type_lists_[type.value()];
    type_at_[slot] = static_cast<std::uint32_t>(list.size());
    list.push_back(slot);
  }
  const auto at = std::lower_bound(by_name_.begin(), by_name_.end(), id,
                                   [this](std::uint32_t o, std::string_view s) { return compare_id(o, s) < 0; });
  by_name_.insert(at, slot);  // within the reserved capacity: moves, no allocation
  bump();
  return true;
}

bool Graph::remove_object(std::uint32_t object) noexcept {
  if (!live(object)) return false;
  for (std::size_t r = 0; r < relations_; ++r) {
    const RelationId rel(static_cast<RelationId::rep>(r));
    while (out_head_[cell(rel, object)] != kNone) erase_fact(out_head_[cell(rel, object)]);
    while (in_head_[cell(rel, object)] != kNone) erase_fact(in_head_[cell(rel, object)]);
  }
  const auto named = std::lower_bound(by_name_.begin(), by_name_.end(), id(object),
                                      [this](std::uint32_t o, std::string_view s) { return compare_id(o, s) < 0; });
  if (named != by_name_.end() && *named == object) by_name_.erase(named);
  const std::uint32_t at = live_at_[object];
  live_list_[at] = live_list_.back();
  live_at_[live_list_[at]] = at;
  live_list_.pop_back();
  const TypeId type = types_[object];
  if (type.valid() && type.value() < type_lists_.size()) {
    auto& list = type_lists_[type.value()];
    const std::uint32_t t = type_at_[object];
    list[t] = list.back();
    type_at_[list[t]] = t;
    list.pop_back();
  }
  live_[object] = 0;
  while (slot_count_ > 0 && live_[slot_count_ - 1] == 0) --slot_count_;
  bump();
  return true;
}

bool Graph::add(std::string_view subject, RelationId relation, std::string_view object) {
  const auto s = find(subject), o = find(object);
  if (!s || !o) return false;
  return insert(*s, relation, *o);
}

std::size_t Graph::home(RelationId r, std::uint32_t s, std::uint32_t o) const noexcept {
  const std::uint64_t key = (std::uint64_t{r.value()} << 48) ^ (std::uint64_t{s} << 24) ^ o;
  return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ULL) >> 20) & table_mask_;
}

std::uint32_t Graph::find_fact(RelationId r, std::uint32_t s, std::uint32_t o) const noexcept {
  for (std::size_t i = home(r, s, o);; i = (i + 1) & table_mask_) {
    const std::uint32_t f = table_[i];
    if (f == kNone) return kNone;
    const Fact& x = facts_[f];
    if (x.subject == s && x.object == o && x.relation == r) return f;
  }
}

bool Graph::insert(std::uint32_t subject, RelationId relation, std::uint32_t object) {
  if (!live(subject) || !live(object) || relation.value() >= relations_) return false;
  if (find_fact(relation, subject, object) != kNone) return true;
  if (free_fact_ == kNone) {
    if (fixed_) {
      ++refused_;
      return false;
    }
    grow(objects_cap_, facts_.size() * 2);
  }
  const std::uint32_t f = free_fact_;
  Fact& x = facts_[f];
  free_fact_ = x.rel_next;
  x = Fact{};
  x.subject = subject;
  x.object = object;
  x.relation = relation;
  auto push = [f, this](std::uint32_t& head, std::uint32_t Fact::*next, std::uint32_t Fact::*prev) {
    facts_[f].*next = head;
    if (head != kNone) facts_[head].*prev = f;
    head = f;
  };
  push(rel_head_[relation.value()], &Fact::rel_next, &Fact::rel_prev);
  push(out_head_[cell(relation, subject)], &Fact::out_next, &Fact::out_prev);
  push(in_head_[cell(relation, object)], &Fact::in_next, &Fact::in_prev);
  ++rel_count_[relation.value()];
  ++out_count_[cell(relation, subject)];
  ++in_count_[cell(relation, object)];
  if (subject == object) self_[cell(relation, subject)] = 1;
  std::size_t i = home(relation, subject, object);
  while (table_[i] != kNone) i = (i + 1) & table_mask_;
  table_[i] = f;
  ++triplets_;
  return true;
}

void Graph::erase_fact(std::uint32_t f) noexcept {
  const Fact x = facts_[f];
  auto unlink = [this, &x](std::uint32_t& head, std::uint32_t Fact::*next, std::uint32_t Fact::*prev) {
    if (x.*prev != kNone) {
      facts_[x.*prev].*next = x.*next;
    } else {
      head = x.*next;
    }
    if (x.*next != kNone) facts_[x.*next].*prev = x.*prev;
  };
  unlink(rel_head_[x.relation.value()], &Fact::rel_next, &Fact::rel_prev);
  unlink(out_head_[cell(x.relation, x.subject)], &Fact::out_next, &Fact::out_prev);
  unlink(in_head_[cell(x.relation, x.object)], &Fact::in_next, &Fact::in_prev);
  --rel_count_[x.relation.value()];
  --out_count_[cell(x.relation, x.subject)];
  --in_count_[cell(x.relation, x.object)];
  if (x.subject == x.object) self_[cell(x.relation, x.subject)] = 0;
  // The hash: linear probing, deletion by backward shift (no tombstones).
  std::size_t i = home(x.relation, x.subject, x.object);
  while (table_[i] != f) i = (i + 1) & table_mask_;
  for (std::size_t j = (i + 1) & table_mask_; table_[j] != kNone; j = (j + 1) & table_mask_) {
    const Fact& y = facts_[table_[j]];
    const std::size_t k = home(y.relation, y.subject, y.object);
    // Move y back into the hole unless its home lies cyclically in (i, j].
    const bool stays = i <= j ? (i < k && k <= j) : (i < k || k <= j);
    if (!stays) {
      table_[i] = table_[j];
      i = j;
    }
  }
  table_[i] = kNone;
  facts_[f] = Fact{};
  facts_[f].rel_next = free_fact_;
  free_fact_ = f;
  --triplets_;
}

bool Graph::remove(std::uint32_t subject, RelationId relation, std::uint32_t object) noexcept {
  if (!live(subject) || !live(object) || relation.value() >= relations_) return false;
  const std::uint32_t f = find_fact(relation, subject, object);
  if (f == kNone) return false;
  erase_fact(f);
  return true;
}

bool Graph::sync_objects(const SceneState& state) {
  bool changed = false;
  const std::uint32_t slots = state.slot_count();
  for (std::uint32_t i = 0; i < slots; ++i) {
    const ObjectIndex x(i);
    const bool want = state.live(x);
    const bool have = live(i);
    // A slot's arrival number tells one object from the next in it.
    if (have && (!want || appearance_[i] != state.object(x).appearance)) {
      remove_object(i);
      changed = true;
    }
    if (want && !live(i) && add_at(i, state.object_id(x), state.object(x).type)) {
      appearance_[i] = state.object(x).appearance;
      changed = true;
    }
  }
  for (std::uint32_t i = slots; i < slot_count_; ++i) changed = remove_object(i) || changed;
  return changed;
}

void Graph::apply(std::span<const Triplet> added, std::span<const Triplet> removed) {
  for (const Triplet& t : removed) remove(t.subject.value(), t.relation, t.object.value());
  for (const Triplet& t : added) insert(t.subject.value(), t.relation, t.object.value());
}

bool Graph::holds(RelationId r, std::uint32_t subject, std::uint32_t object) const noexcept {
  if (subject >= slot_count_ || object >= slot_count_ || r.value() >= relations_) return false;
  if (subject == object) return self_[cell(r, subject)] != 0;
  return find_fact(r, subject, object) != kNone;
}

bool Graph::any(RelationId r, std::optional<std::uint32_t> subject, std::optional<std::uint32_t> object) const noexcept {
  if (r.value() >= relations_) return false;
  if (subject && object) return holds(r, *subject, *object);
  if (subject) return count_from(r, *subject) != 0;
  if (object) return count_to(r, *object) != 0;
  return rel_count_[r.value()] != 0;
}

std::uint32_t Graph::count_from(RelationId r, std::uint32_t subject) const noexcept {
  return subject < slot_count_ && r.value() < relations_ ? out_count_[cell(r, subject)] : 0;
}

std::uint32_t Graph::count_to(RelationId r, std::uint32_t object) const noexcept {
  return object < slot_count_ && r.value() < relations_ ? in_count_[cell(r, object)] : 0;
}

}  // namespace sg::cond
