// PoseMailbox: the lock-free hand-over of poses from the I/O thread to the
// cycle thread (docs/ARCHITECTURE.md "Real time"). Single producer, single
// consumer, wait-free on both sides, three buffers carved once.
//
// The producer merges every frame it receives into its own buffer, newest pose
// per object winning, and hands that buffer over whenever the consumer has
// taken the previous one. So a cycle sees the newest pose of every object that
// spoke since the last cycle — none is lost because a later frame did not list
// it — and the cycle never waits. Removals (an object that leaves the cell)
// ride along: a removal drops that object's pending pose, and the cycle takes
// the removals before the poses (PoseFrame), so a pose that came after a
// removal brings the object back as new.
#pragma once

#include <atomic>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "sg/pose.hpp"

namespace sg::rt {

class PoseMailbox {
 public:
  // Start-up (allocates): room for `max_objects` objects per hand-over.
  explicit PoseMailbox(std::uint32_t max_objects);
  PoseMailbox(const PoseMailbox&) = delete;
  PoseMailbox& operator=(const PoseMailbox&) = delete;

  // Producer side (the I/O thread). Merges one sample into the pending
  // buffer; false (and counted) if it holds max_objects others already.
  // Ids and types longer than kMaxIdLength are refused the same way.
  // `t_ns`: the frame's time (the newest put() before a hand-over gives the
  // hand-over's PoseFrame::t_ns).
  bool put(const PoseSample& sample, std::int64_t t_ns) noexcept;
  // Producer side: `id` leaves the cell with the next hand-over (its pose
  // merged so far is dropped). false (and counted) if max_objects removals
  // wait already, or the id is longer than kMaxIdLength. Removing an id
  // twice before a hand-over is one removal.
  bool remove(std::string_view id) noexcept;
  // Hands the pending buffer over if the consumer took the last one. Call it
  // after each frame, and again now and then while frames pause.
  bool publish() noexcept;
  [[nodiscard]] std::uint64_t refused() const noexcept { return refused_; }

  // Consumer side (the cycle thread). REAL-TIME. True and a frame (views
  // valid until the next take) when a hand-over is waiting.
  bool take(PoseFrame& frame) noexcept;

 private:
  struct Stored {
    std::array<char, kMaxIdLength + 1> id{};
    std::array<char, kMaxIdLength + 1> type{};
  };
  struct Buffer {
    std::int64_t t_ns = 0;
    std::vector<Stored> strings;      // capacity max_objects
    std::vector<PoseSample> samples;  // views into strings
    std::vector<std::uint32_t> index; // open addressing by id, power of two
    std::vector<std::array<char, kMaxIdLength + 1>> removed_ids;  // capacity max_objects
    std::vector<std::string_view> removed;                        // views into removed_ids
    std::vector<std::uint32_t> removed_index;                     // open addressing, as `index`
    void clear() noexcept;
  };
  static std::uint64_t bucket(std::string_view id, std::size_t size) noexcept;
  // The index slot holding `id` in b.index, or the empty slot where it goes.
  static std::uint64_t find(const Buffer& b, std::string_view id) noexcept;
  // Drops the sample in index slot `slot` (linear probing: the entries after
  // it shift back; the last sample moves into its place).
  static void erase(Buffer& b, std::uint64_t slot) noexcept;

  std::uint32_t max_objects_;
  std::vector<Buffer> buffers_;  // three, never reallocated
  Buffer* pending_;              // producer's
  Buffer* current_;              // consumer's
  std::atomic<Buffer*> ready_{nullptr};
  std::atomic<Buffer*> spare_;
  std::uint64_t refused_ = 0;
  std::int64_t last_t_ns_ = 0;  // producer's: the newest put()'s time
};

// A bounded single-producer single-consumer ring (realtime_tools' idea): the
// producer never blocks — full means the item is dropped and counted.
template <typename T>
class SpscRing {
 public:
  // Start-up: capacity is rounded up to a power of two.
  explicit SpscRing(std::size_t capacity) {
    std::size_t n = 2;
    while (n < capacity) n *= 2;
    items_.resize(n);
    mask_ = n - 1;
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  // Producer. REAL-TIME.
  bool push(const T& item) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) > mask_) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    items_[head & mask_] = item;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  // Producer: free slots now (at least this many pushes will succeed).
  [[nodiscard]] std::size_t free_slots() const noexcept {
    return mask_ + 1 - (head_.load(std::memory_order_relaxed) - tail_.load(std::memory_order_acquire));
  }
  // Consumer.
  bool pop(T& item) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    item = items_[tail & mask_];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::vector<T> items_;
  std::size_t mask_ = 0;
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace sg::rt
