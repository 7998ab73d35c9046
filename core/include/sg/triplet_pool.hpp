// A fixed-capacity pool of triplets (docs/ARCHITECTURE.md "The triplet pool"):
// slots from a free list, an open-addressing hash index for O(1) presence,
// and per-object intrusive lists so an object's triplets come without a scan.
// Sized once at construction; full means "no", never growth.
#pragma once

#include <cstdint>
#include <vector>

#include "sg/ids.hpp"

namespace sg {

struct Triplet;

class TripletPool {
 public:
  // Allocates (start-up only).
  TripletPool(std::uint32_t capacity, std::uint32_t max_objects);

  // All below: REAL-TIME safe, no allocation.
  [[nodiscard]] TripletSlot find(ObjectIndex s, RelationId r, ObjectIndex o) const noexcept;
  [[nodiscard]] bool contains(ObjectIndex s, RelationId r, ObjectIndex o) const noexcept {
    return find(s, r, o).valid();
  }
  // Inserts a triplet that is not present. Returns an invalid slot when full.
  TripletSlot insert(ObjectIndex s, RelationId r, ObjectIndex o) noexcept;
  void erase(TripletSlot slot) noexcept;

  [[nodiscard]] ObjectIndex subject(TripletSlot t) const noexcept { return nodes_[t.value()].subject; }
  [[nodiscard]] RelationId relation(TripletSlot t) const noexcept { return nodes_[t.value()].relation; }
  [[nodiscard]] ObjectIndex object(TripletSlot t) const noexcept { return nodes_[t.value()].object; }
  [[nodiscard]] bool descriptive(TripletSlot t) const noexcept {
    return nodes_[t.value()].subject == nodes_[t.value()].object;
  }

  // Per-object lists. `as_subject`: every triplet with x as subject, the
  // descriptive ones included. `as_object`: relational triplets with x as
  // object. Iterate with next_*; the end is an invalid slot. Erasing the
  // current slot is safe if its successor was read first.
  [[nodiscard]] TripletSlot first_as_subject(ObjectIndex x) const noexcept {
    return TripletSlot(subject_head_[x.value()]);
  }
  [[nodiscard]] TripletSlot next_as_subject(TripletSlot t) const noexcept {
    return TripletSlot(nodes_[t.value()].subject_next);
  }
  [[nodiscard]] TripletSlot first_as_object(ObjectIndex x) const noexcept {
    return TripletSlot(object_head_[x.value()]);
  }
  [[nodiscard]] TripletSlot next_as_object(TripletSlot t) const noexcept {
    return TripletSlot(nodes_[t.value()].object_next);
  }

  // A per-triplet stamp for the engine (e.g. the cycle it was checked in).
  [[nodiscard]] std::uint64_t stamp(TripletSlot t) const noexcept { return nodes_[t.value()].stamp; }
  void set_stamp(TripletSlot t, std::uint64_t v) noexcept { nodes_[t.value()].stamp = v; }

  [[nodiscard]] std::uint32_t size() const noexcept { return size_; }
  [[nodiscard]] std::uint32_t capacity() const noexcept { return static_cast<std::uint32_t>(nodes_.size()); }

 private:
  static constexpr std::uint32_t kNone = TripletSlot::kInvalid;
  struct Node {
    ObjectIndex subject;
    ObjectIndex object;
    RelationId relation;
    bool used = false;
    std::uint32_t subject_next = kNone, subject_prev = kNone;
    std::uint32_t object_next = kNone, object_prev = kNone;
    std::uint32_t free_next = kNone;
    std::uint64_t stamp = 0;
  };
  [[nodiscard]] std::uint64_t bucket_of(ObjectIndex s, RelationId r, ObjectIndex o) const noexcept;

  std::vector<Node> nodes_;
  std::vector<std::uint32_t> index_;  // hash buckets: slot or kNone; size is a power of two
  std::vector<std::uint32_t> subject_head_;
  std::vector<std::uint32_t> object_head_;
  std::uint32_t free_head_ = kNone;
  std::uint32_t size_ = 0;
};

}  // namespace sg
