// The triplets waiting out their dwell (docs/SEMANTICS.md "Dwell"): each is
// either absent with its create test passing (to be added) or present with
// its destroy test failing (to be removed), every cycle since `since`.
// A fixed-capacity set: a dense array (iterated once a cycle) and an
// open-addressing index over it (looked up on every add and remove).
// REAL-TIME safe after the constructor: no allocation, no exception.
#pragma once

#include <bit>
#include <cstdint>
#include <span>
#include <vector>

#include "sg/step.hpp"

namespace sg {

struct Pending {
  Triplet triplet;
  bool destroy = false;        // false: waiting to be added; true: to be removed
  std::uint64_t since = 0;     // the first cycle of the run of passes (or failures)
  std::uint64_t checked = 0;   // the last cycle its test was evaluated
};

class PendingSet {
 public:
  // Allocates (start-up only).
  explicit PendingSet(std::uint32_t capacity)
      : index_(std::bit_ceil(std::max<std::size_t>(16, std::size_t{capacity} * 2)), kEmpty) {
    dense_.reserve(capacity);
  }

  [[nodiscard]] std::uint32_t size() const noexcept { return static_cast<std::uint32_t>(dense_.size()); }
  [[nodiscard]] std::uint32_t capacity() const noexcept { return static_cast<std::uint32_t>(dense_.capacity()); }
  [[nodiscard]] Pending& at(std::uint32_t i) noexcept { return dense_[i]; }
  [[nodiscard]] const Pending& at(std::uint32_t i) const noexcept { return dense_[i]; }

  // The entry of t, or nullptr.
  [[nodiscard]] Pending* find(const Triplet& t) noexcept {
    const std::uint32_t b = bucket_of(t);
    return b == kEmpty ? nullptr : &dense_[index_[b]];
  }

  // Adds t (absent), or returns nullptr when the set is full.
  Pending* insert(const Triplet& t, bool destroy, std::uint64_t since) noexcept {
    if (dense_.size() == dense_.capacity()) return nullptr;
    const std::uint64_t mask = index_.size() - 1;
    std::uint64_t b = hash(t) & mask;
    while (index_[b] != kEmpty) b = (b + 1) & mask;
    index_[b] = size();
    dense_.push_back(Pending{t, destroy, since, since});  // within the reserved capacity
    return &dense_.back();
  }

  // Removes t's entry if there is one.
  void erase(const Triplet& t) noexcept {
    const std::uint32_t b = bucket_of(t);
    if (b != kEmpty) erase_bucket(b);
  }

  // Removes the entry at dense position i; the last entry takes its place
  // (iterate with care: position i holds another entry afterwards).
  void erase_at(std::uint32_t i) noexcept { erase_bucket(bucket_of(dense_[i].triplet)); }

  void clear() noexcept {
    dense_.clear();
    std::fill(index_.begin(), index_.end(), kEmpty);
  }

 private:
  static constexpr std::uint32_t kEmpty = UINT32_MAX;

  static std::uint64_t hash(const Triplet& t) noexcept {
    std::uint64_t h = (std::uint64_t{t.subject.value()} << 32) ^ (std::uint64_t{t.relation.value()} << 20) ^
                      t.object.value();
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdULL;
    h ^= h >> 33;
    return h;
  }

  // The index bucket holding t, or kEmpty.
  [[nodiscard]] std::uint32_t bucket_of(const Triplet& t) const noexcept {
    const std::uint64_t mask = index_.size() - 1;
    for (std::uint64_t b = hash(t) & mask; index_[b] != kEmpty; b = (b + 1) & mask) {
      if (dense_[index_[b]].triplet == t) return static_cast<std::uint32_t>(b);
    }
    return kEmpty;
  }

  void erase_bucket(std::uint32_t bucket) noexcept {
    const std::uint64_t mask = index_.size() - 1;
    const std::uint32_t position = index_[bucket];
    // The last dense entry moves into the hole; its bucket follows it.
    const std::uint32_t last = size() - 1;
    if (position != last) {
      const std::uint32_t moved = bucket_of(dense_[last].triplet);
      dense_[position] = dense_[last];
      index_[moved] = position;
    }
    dense_.pop_back();
    // Backward-shift deletion: no tombstones, lookups stay short.
    std::uint64_t hole = bucket;
    for (std::uint64_t next = (hole + 1) & mask; index_[next] != kEmpty; next = (next + 1) & mask) {
      const std::uint64_t home = hash(dense_[index_[next]].triplet) & mask;
      // Move next into the hole unless its home lies cyclically in (hole, next].
      const bool stays = hole < next ? (home > hole && home <= next) : (home > hole || home <= next);
      if (stays) continue;
      index_[hole] = index_[next];
      hole = next;
    }
    index_[hole] = kEmpty;
  }

  std::vector<Pending> dense_;
  std::vector<std::uint32_t> index_;  // bucket -> position in dense_, kEmpty when free
};

}  // namespace sg
