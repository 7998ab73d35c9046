#include "sg/triplet_pool.hpp"

#include <bit>
#include <cassert>
#include <cstdlib>

namespace sg {

TripletPool::TripletPool(std::uint32_t capacity, std::uint32_t max_objects)
    : nodes_(capacity),
      index_(std::bit_ceil(std::max<std::uint64_t>(16, std::uint64_t{capacity} * 2)), kNone),
      subject_head_(max_objects, kNone),
      object_head_(max_objects, kNone) {
  // Free list in slot order, so that a fresh pool fills from slot 0.
  for (std::uint32_t i = capacity; i-- > 0;) {
    nodes_[i].free_next = free_head_;
    free_head_ = i;
  }
}

std::uint64_t TripletPool::bucket_of(ObjectIndex s, RelationId r, ObjectIndex o) const noexcept {
  // splitmix64 finaliser over the packed key.
  std::uint64_t x = (std::uint64_t{s.value()} << 32) ^ (std::uint64_t{o.value()}) ^
                    (std::uint64_t{r.value()} << 48) ^ (std::uint64_t{r.value()} << 7);
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 31;
  return x & (index_.size() - 1);
}

TripletSlot TripletPool::find(ObjectIndex s, RelationId r, ObjectIndex o) const noexcept {
  const std::uint64_t mask = index_.size() - 1;
  for (std::uint64_t b = bucket_of(s, r, o);; b = (b + 1) & mask) {
    const std::uint32_t slot = index_[b];
    if (slot == kNone) return TripletSlot();
    const Node& n = nodes_[slot];
    if (n.subject == s && n.relation == r && n.object == o) return TripletSlot(slot);
  }
}

TripletSlot TripletPool::insert(ObjectIndex s, RelationId r, ObjectIndex o) noexcept {
  if (free_head_ == kNone) return TripletSlot();
  const std::uint32_t slot = free_head_;
  Node& n = nodes_[slot];
  free_head_ = n.free_next;
  n = Node{};
  n.subject = s;
  n.relation = r;
  n.object = o;
  n.used = true;

  const std::uint64_t mask = index_.size() - 1;
  std::uint64_t b = bucket_of(s, r, o);
  while (index_[b] != kNone) b = (b + 1) & mask;  // load factor <= 1/2: terminates
  index_[b] = slot;

  n.subject_next = subject_head_[s.value()];
  if (n.subject_next != kNone) nodes_[n.subject_next].subject_prev = slot;
  subject_head_[s.value()] = slot;
  if (s != o) {
    n.object_next = object_head_[o.value()];
    if (n.object_next != kNone) nodes_[n.object_next].object_prev = slot;
    object_head_[o.value()] = slot;
  }
  ++size_;
  return TripletSlot(slot);
}

void TripletPool::erase(TripletSlot t) noexcept {
  const std::uint32_t slot = t.value();
  Node& n = nodes_[slot];
  if (!n.used) std::abort();  // a broken invariant: erasing what is not there

  // Hash index: linear probing with backward-shift deletion (no tombstones).
  const std::uint64_t mask = index_.size() - 1;
  std::uint64_t hole = bucket_of(n.subject, n.relation, n.object);
  while (index_[hole] != slot) hole = (hole + 1) & mask;
  for (std::uint64_t next = (hole + 1) & mask; index_[next] != kNone; next = (next + 1) & mask) {
    const Node& m = nodes_[index_[next]];
    const std::uint64_t home = bucket_of(m.subject, m.relation, m.object);
    // Move `next` into the hole if its home is not in (hole, next] cyclically.
    const bool home_in_between = hole <= next ? (hole < home && home <= next) : (hole < home || home <= next);
    if (!home_in_between) {
      index_[hole] = index_[next];
      hole = next;
    }
  }
  index_[hole] = kNone;

  if (n.subject_prev != kNone) {
    nodes_[n.subject_prev].subject_next = n.subject_next;
  } else {
    subject_head_[n.subject.value()] = n.subject_next;
  }
  if (n.subject_next != kNone) nodes_[n.subject_next].subject_prev = n.subject_prev;
  if (n.subject != n.object) {
    if (n.object_prev != kNone) {
      nodes_[n.object_prev].object_next = n.object_next;
    } else {
      object_head_[n.object.value()] = n.object_next;
    }
    if (n.object_next != kNone) nodes_[n.object_next].object_prev = n.object_prev;
  }
  n.used = false;
  n.free_next = free_head_;
  free_head_ = slot;
  --size_;
}

}  // namespace sg
