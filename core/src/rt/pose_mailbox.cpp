#include "sg/rt/pose_mailbox.hpp"

#include <bit>
#include <cstring>

namespace sg::rt {

void PoseMailbox::Buffer::clear() noexcept {
  samples.clear();
  std::fill(index.begin(), index.end(), UINT32_MAX);
  t_ns = 0;
}

PoseMailbox::PoseMailbox(std::uint32_t max_objects) : max_objects_(max_objects), buffers_(3) {
  for (Buffer& b : buffers_) {
    b.strings.resize(max_objects);
    b.samples.reserve(max_objects);
    b.index.assign(std::bit_ceil(std::max<std::size_t>(16, std::size_t{max_objects} * 2)), UINT32_MAX);
  }
  pending_ = &buffers_[0];
  spare_.store(&buffers_[1]);
  current_ = &buffers_[2];
}

std::uint64_t PoseMailbox::bucket(std::string_view id, const Buffer& b) const noexcept {
  std::uint64_t h = 14695981039346656037ULL;
  for (const char c : id) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  return h & (b.index.size() - 1);
}

bool PoseMailbox::put(const PoseSample& sample, std::int64_t t_ns) noexcept {
  Buffer& b = *pending_;
  if (sample.id.size() > kMaxIdLength || sample.type.size() > kMaxIdLength) {
    ++refused_;
    return false;
  }
  const std::uint64_t mask = b.index.size() - 1;
  std::uint64_t slot = bucket(sample.id, b);
  for (; b.index[slot] != UINT32_MAX; slot = (slot + 1) & mask) {
    PoseSample& old = b.samples[b.index[slot]];
    if (old.id == sample.id) {
      // Newest pose wins; a gripper flag not given keeps the older one.
      const std::int8_t closed = sample.closed >= 0 ? sample.closed : old.closed;
      Stored& s = b.strings[b.index[slot]];
      std::memcpy(s.type.data(), sample.type.data(), sample.type.size());
      s.type[sample.type.size()] = '\0';
      old.type = std::string_view(s.type.data(), sample.type.size());
      old.position = sample.position;
      old.orientation = sample.orientation;
      old.closed = closed;
      b.t_ns = t_ns;
      return true;
    }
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
  b.t_ns = t_ns;
  return true;
}

bool PoseMailbox::publish() noexcept {
  if (pending_->samples.empty()) return false;
  // Only the consumer empties `ready_`, and it returns its old buffer to
  // `spare_` right after; until both happened, keep merging.
  if (ready_.load(std::memory_order_acquire) != nullptr) return false;
  Buffer* fresh = spare_.exchange(nullptr, std::memory_order_acq_rel);
  if (fresh == nullptr) return false;
  ready_.store(pending_, std::memory_order_release);
  pending_ = fresh;
  pending_->clear();
  return true;
}

bool PoseMailbox::take(PoseFrame& frame) noexcept {
  Buffer* b = ready_.exchange(nullptr, std::memory_order_acq_rel);
  if (b == nullptr) return false;
  spare_.store(current_, std::memory_order_release);
  current_ = b;
  frame.t_ns = b->t_ns;
  frame.samples = b->samples;
  return true;
}

}  // namespace sg::rt
