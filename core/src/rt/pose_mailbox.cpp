#include "sg/rt/pose_mailbox.hpp"

#include <bit>
#include <cstring>

namespace sg::rt {

void PoseMailbox::Buffer::clear() noexcept {
  samples.clear();
  std::fill(index.begin(), index.end(), UINT32_MAX);
  removed.clear();
  std::fill(removed_index.begin(), removed_index.end(), UINT32_MAX);
  t_ns = 0;
}

PoseMailbox::PoseMailbox(std::uint32_t max_objects) : max_objects_(max_objects), buffers_(3) {
  for (Buffer& b : buffers_) {
    b.strings.resize(max_objects);
    b.samples.reserve(max_objects);
    b.index.assign(std::bit_ceil(std::max<std::size_t>(16, std::size_t{max_objects} * 2)), UINT32_MAX);
    b.removed_ids.resize(max_objects);
    b.removed.reserve(max_objects);
    b.removed_index.assign(b.index.size(), UINT32_MAX);
  }
  pending_ = &buffers_[0];
  spare_.store(&buffers_[1]);
  current_ = &buffers_[2];
}

std::uint64_t PoseMailbox::bucket(std::string_view id, std::size_t size) noexcept {
  std::uint64_t h = 14695981039346656037ULL;
  for (const char c : id) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  return h & (size - 1);
}

std::uint64_t PoseMailbox::find(const Buffer& b, std::string_view id) noexcept {
  const std::uint64_t mask = b.index.size() - 1;
  std::uint64_t slot = bucket(id, b.index.size());
  while (b.index[slot] != UINT32_MAX && b.samples[b.index[slot]].id != id) slot = (slot + 1) & mask;
  return slot;
}

void PoseMailbox::erase(Buffer& b, std::uint64_t slot) noexcept {
  const std::uint64_t mask = b.index.size() - 1;
  const std::uint32_t gone = b.index[slot];
  // Backward-shift deletion: an entry after the hole moves into it unless
  // its home bucket lies cyclically in (hole, entry].
  std::uint64_t hole = slot;
  for (std::uint64_t j = (hole + 1) & mask; b.index[j] != UINT32_MAX; j = (j + 1) & mask) {
    const std::uint64_t home = bucket(b.samples[b.index[j]].id, b.index.size());
    const bool stays = hole <= j ? (hole < home && home <= j) : (hole < home || home <= j);
    if (!stays) {
      b.index[hole] = b.index[j];
      hole = j;
    }
  }
  b.index[hole] = UINT32_MAX;
  // The last sample fills the place of the one dropped.
  const auto last = static_cast<std::uint32_t>(b.samples.size() - 1);
  if (gone != last) {
    b.index[find(b, b.samples[last].id)] = gone;
    b.strings[gone] = b.strings[last];
    PoseSample moved = b.samples[last];
    moved.id = std::string_view(b.strings[gone].id.data(), moved.id.size());
    moved.type = std::string_view(b.strings[gone].type.data(), moved.type.size());
    b.samples[gone] = moved;
  }
  b.samples.pop_back();
}

bool PoseMailbox::remove(std::string_view id) noexcept {
  Buffer& b = *pending_;
  if (id.size() > kMaxIdLength) {
    ++refused_;
    return false;
  }
  if (const std::uint64_t slot = find(b, id); b.index[slot] != UINT32_MAX) erase(b, slot);
  const std::uint64_t mask = b.removed_index.size() - 1;
  std::uint64_t slot = bucket(id, b.removed_index.size());
  for (; b.removed_index[slot] != UINT32_MAX; slot = (slot + 1) & mask) {
    if (b.removed[b.removed_index[slot]] == id) return true;
  }
  if (b.removed.size() >= max_objects_) {
    ++refused_;
    return false;
  }
  const auto n = static_cast<std::uint32_t>(b.removed.size());
  std::memcpy(b.removed_ids[n].data(), id.data(), id.size());
  b.removed_ids[n][id.size()] = '\0';
  b.removed.emplace_back(b.removed_ids[n].data(), id.size());
  b.removed_index[slot] = n;
  return true;
}

bool PoseMailbox::put(const PoseSample& sample, std::int64_t t_ns) noexcept {
  Buffer& b = *pending_;
  if (sample.id.size() > kMaxIdLength || sample.type.size() > kMaxIdLength) {
    ++refused_;
    return false;
  }
  const std::uint64_t slot = find(b, sample.id);
  if (b.index[slot] != UINT32_MAX) {
    // Newest pose wins; a gripper flag not given keeps the older one.
    PoseSample& old = b.samples[b.index[slot]];
    const std::int8_t closed = sample.closed >= 0 ? sample.closed : old.closed;
    Stored& s = b.strings[b.index[slot]];
    std::memcpy(s.type.data(), sample.type.data(), sample.type.size());
    s.type[sample.type.size()] = '\0';
    old.type = std::string_view(s.type.data(), sample.type.size());
    old.position = sample.position;
    old.orientation = sample.orientation;
    old.closed = closed;
    b.t_ns = last_t_ns_ = t_ns;
    return true;
  }
  if (b.samples.size() >= max_objects_) {
    ++refused_;
    return false;
  }
  const auto n = static_cast<std::uint32_t>(b.samples.size());
  Stored& s = b.strings[n];
  std::memcpy(s.id.data(), sample.id.data(), sample.id.size());
  s.id[sample.id.size()] = '\0';
  std::memcpy(s.type.data(), sample.type.data(), sample.type.size());
  s.type[sample.type.size()] = '\0';
  PoseSample stored = sample;
  stored.id = std::string_view(s.id.data(), sample.id.size());
  stored.type = std::string_view(s.type.data(), sample.type.size());
  b.samples.push_back(stored);
  b.index[slot] = n;
  b.t_ns = last_t_ns_ = t_ns;
  return true;
}

bool PoseMailbox::publish() noexcept {
  if (pending_->samples.empty() && pending_->removed.empty()) return false;
  // Only the consumer empties `ready_`, and it returns its old buffer to
  // `spare_` right after; until both happened, keep merging.
  if (ready_.load(std::memory_order_acquire) != nullptr) return false;
  Buffer* fresh = spare_.exchange(nullptr, std::memory_order_acq_rel);
  if (fresh == nullptr) return false;
  ready_.store(pending_, std::memory_order_release);
  pending_ = fresh;
  pending_->clear();
  pending_->t_ns = last_t_ns_;  // a hand-over of removals alone stands at the newest pose time
  return true;
}

bool PoseMailbox::take(PoseFrame& frame) noexcept {
  Buffer* b = ready_.exchange(nullptr, std::memory_order_acq_rel);
  if (b == nullptr) return false;
  spare_.store(current_, std::memory_order_release);
  current_ = b;
  frame.t_ns = b->t_ns;
  frame.samples = b->samples;
  frame.removed = b->removed;
  return true;
}

}  // namespace sg::rt
