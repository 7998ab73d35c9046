#include "pose_intake.hpp"

#include <algorithm>

#include "sg/dds/dds_edge.hpp"
#include "sg/io/text.hpp"
#include "sg/number_text.hpp"

namespace sg::service {
namespace {

// A name from a peer in a message: quoted, escaped, and cut at 80 bytes so
// that a 10 kB id does not make a 10 kB log line.
std::string shown(std::string_view name) {
  constexpr std::size_t kShown = 80;
  if (name.size() <= kShown) return "'" + io::printable(name) + "'";
  return "'" + io::printable(name.substr(0, kShown)) + "'... (" + std::to_string(name.size()) + " bytes)";
}

std::string frame_text(const PoseIntake::Source& src, std::uint64_t sequence_number) {
  return "source " + shown(src.name) + " frame " + std::to_string(sequence_number);
}

}  // namespace

const char* refusal_name(Refusal r) noexcept {
  if (static_cast<std::uint8_t>(r) < static_cast<std::uint8_t>(SampleError::kCount)) {
    switch (static_cast<SampleError>(r)) {
      case SampleError::kOk: return "ok";
      case SampleError::kEmptyId: return "empty_id";
      case SampleError::kIdTooLong: return "id_too_long";
      case SampleError::kNonFinite: return "non_finite";
      case SampleError::kZeroQuaternion: return "zero_quaternion";
      case SampleError::kUnnormalisedQuaternion: return "unnormalised_quaternion";
      case SampleError::kUnknownType: return "unknown_type";
      case SampleError::kTypeMismatch: return "type_mismatch";
      case SampleError::kDuplicateId: return "duplicate_id";
      case SampleError::kCapacityFull: return "capacity_full";
      case SampleError::kBadText: return "not_printable_utf8";
      case SampleError::kCount: break;
    }
    return "unknown";
  }
  switch (r) {
    case Refusal::kStampBackwards: return "stamp_backwards";
    case Refusal::kBadSource: return "bad_source_name";
    case Refusal::kTooManySources: return "too_many_sources";
    case Refusal::kBadRemoval: return "bad_removed_id";
    case Refusal::kCount: break;
  }
  return "unknown";
}

PoseIntake::PoseIntake(const CellModel& model, rt::PoseMailbox& mailbox, std::function<void(const std::string&)> log)
    : model_(model), mailbox_(mailbox), log_(std::move(log)), check_(model) {}

std::uint64_t PoseIntake::refused_total() const noexcept {
  std::uint64_t n = 0;
  for (const std::uint64_t c : refused_) n += c;
  return n;
}

void PoseIntake::refuse(Refusal why, const std::string& what) {
  ++refused_[static_cast<std::size_t>(why)];
  if (log_) log_(what);
}

PoseIntake::Source* PoseIntake::source_of(std::string_view name, Clock::time_point now) {
  if (const auto it = sources_.find(name); it != sources_.end()) return &it->second;
  if (sources_.size() >= kMaxSources) {
    retire(now);  // forget the long-silent ones first
    if (sources_.size() >= kMaxSources) return nullptr;
  }
  Source& s = sources_[std::string(name)];
  s.name = name;
  return &s;
}

void PoseIntake::take(const sg_msgs_msg_dds__PoseArray_& msg, Clock::time_point now) {
  ++frames_received_;
  const std::string_view source_name = dds::text_of(msg.source_);
  const std::uint64_t seq = msg.sequence_number_;
  if (source_name.size() > kMaxIdLength || !printable_utf8(source_name)) {
    refuse(Refusal::kBadSource, "frame " + std::to_string(seq) + " of source " + shown(source_name) +
                                    ": the source name is not printable UTF-8 of at most 63 bytes; frame skipped");
    return;
  }
  Source* src = source_of(source_name, now);
  if (src == nullptr) {
    refuse(Refusal::kTooManySources, "frame " + std::to_string(seq) + " of source " + shown(source_name) + ": " +
                                         std::to_string(kMaxSources) + " other sources spoke within " +
                                         std::to_string(kForgetSource.count()) + " s; frame skipped");
    return;
  }
  // Sequence numbers: a gap is frames lost on the way (or dropped by
  // Cyclone before sgd saw them: a sample it cannot decode); a number that
  // does not grow is the source starting over, with a clock of its own.
  bool restarted = false;
  if (src->has_frame) {
    if (seq > src->last_sequence_number + 1) {
      src->frames_lost += seq - src->last_sequence_number - 1;
      frames_lost_ += seq - src->last_sequence_number - 1;
    } else if (seq <= src->last_sequence_number) {
      ++src->restarts;
      restarted = true;
    }
  }
  const std::int64_t stamp = dds::from_stamp(msg.header_.stamp_);
  src->last_sequence_number = seq;
  src->last_seen = now;
  if (src->has_frame && !restarted && stamp < src->last_stamp_ns) {
    ++src->frames_refused;
    refuse(Refusal::kStampBackwards, frame_text(*src, seq) + ": stamp " + io::exact_seconds_text(stamp) +
                                         " s is before its previous frame's " +
                                         io::exact_seconds_text(src->last_stamp_ns) + " s; frame skipped");
    return;
  }
  ++src->frames;
  src->has_frame = true;
  src->last_stamp_ns = stamp;

  for (std::uint32_t i = 0; i < msg.removed_._length; ++i) take_removal(dds::text_of(msg.removed_._buffer[i]), seq, *src);

  // Ids given twice in one frame: which copy is right cannot be told, so
  // none is taken.
  in_frame_.clear();
  for (std::uint32_t i = 0; i < msg.objects_._length; ++i) ++in_frame_[dds::text_of(msg.objects_._buffer[i].id_)];
  for (std::uint32_t i = 0; i < msg.objects_._length; ++i) {
    const sg_msgs_msg_dds__ObjectPose_& m = msg.objects_._buffer[i];
    const std::string_view id = dds::text_of(m.id_);
    const auto closed = static_cast<std::int8_t>(m.closed_);
    const PoseSample sample{id,
                            dds::text_of(m.type_),
                            {m.pose_.position_.x_, m.pose_.position_.y_, m.pose_.position_.z_},
                            {m.pose_.orientation_.x_, m.pose_.orientation_.y_, m.pose_.orientation_.z_,
                             m.pose_.orientation_.w_},
                            static_cast<std::int8_t>(closed < 0 ? -1 : (closed > 0 ? 1 : 0))};
    const auto where = [&] { return frame_text(*src, seq) + ", object " + std::to_string(i) + " (" + shown(id) + "): "; };
    if (const std::uint32_t copies = in_frame_[id]; copies > 1) {
      ++src->objects_refused;
      refuse(refusal(SampleError::kDuplicateId), where() + "the id is in this frame " + std::to_string(copies) +
                                        " times; every copy skipped");
      continue;
    }
    SampleError error = SampleError::kOk;
    if (const std::string why = check_.refusal(sample, &error); !why.empty()) {
      ++src->objects_refused;
      refuse(refusal(error), where() + why + "; object skipped");
      continue;
    }
    if (!mailbox_.put(sample, stamp)) {
      ++src->objects_refused;
      refuse(refusal(SampleError::kCapacityFull), where() + "more objects in one cycle than capacity.objects; object skipped");
      continue;
    }
    if (const auto it = last_seen_.find(id); it != last_seen_.end()) {
      it->second = now;
    } else {
      last_seen_.emplace(std::string(id), now);
    }
  }
}

bool PoseIntake::take_removal(std::string_view id, std::uint64_t sequence_number, Source& src) {
  if (id.empty() || id.size() > kMaxIdLength || !printable_utf8(id)) {
    refuse(Refusal::kBadRemoval, frame_text(src, sequence_number) + ": removed id " + shown(id) +
                                     " is not 1 to 63 bytes of printable UTF-8; removal skipped");
    return false;
  }
  if (!mailbox_.remove(id)) {
    refuse(refusal(SampleError::kCapacityFull), frame_text(src, sequence_number) + ": removed id " + shown(id) +
                                       ": more removals in one cycle than capacity.objects; removal skipped");
    return false;
  }
  check_.left(id);
  if (const auto it = last_seen_.find(id); it != last_seen_.end()) {
    last_seen_.erase(it);
    ++objects_removed_;
  }
  return true;
}

void PoseIntake::retire(Clock::time_point now) {
  const double after_s = model_.config().retire_after_s;
  if (after_s > 0) {
    const auto after = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(after_s));
    for (auto it = last_seen_.begin(); it != last_seen_.end();) {
      if (now - it->second > after && mailbox_.remove(it->first)) {
        check_.left(it->first);
        ++objects_retired_;
        it = last_seen_.erase(it);
      } else {
        ++it;
      }
    }
  }
  if (now >= next_forget_) {
    next_forget_ = now + std::chrono::seconds(1);
    for (auto it = sources_.begin(); it != sources_.end();) {
      it = now - it->second.last_seen > kForgetSource ? sources_.erase(it) : std::next(it);
    }
  }
}

std::vector<std::string> PoseIntake::stale(Clock::time_point now) const {
  const auto after = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(model_.config().stale_after_s));
  std::vector<std::string> out;
  for (const auto& [id, seen] : last_seen_) {
    if (now - seen > after) out.push_back(id);
  }
  std::sort(out.begin(), out.end());
  if (out.size() > kMaxStaleListed) out.resize(kMaxStaleListed);
  return out;
}

}  // namespace sg::service
