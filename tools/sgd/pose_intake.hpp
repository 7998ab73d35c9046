// What sgd's I/O thread does with a pose sample before anything reaches the
// cycle thread: it tells the sources of the cell apart, checks each frame and
// each object, refuses and counts what is bad (by reason), and merges the rest
// into the pose mailbox; it retires objects unseen for [cell].retire_after_ms.
// Nothing refused is passed on, and nothing valid is lost to another object's
// or another source's fault: an over-long id costs that object alone, a
// frame whose stamp goes back costs that frame alone.
// No DDS call here: the I/O loop hands samples in, tests do too.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "sg/cell_model.hpp"
#include "sg/io/cell_input.hpp"
#include "sg/rt/pose_mailbox.hpp"
#include "sg_msgs.h"

namespace sg::service {

// Why input was refused: an object, for one of the engine's own reasons
// (SampleError, whose values the first group keeps: refusal()), or a frame
// or a removal, for one of the service's, numbered after them.
enum class Refusal : std::uint8_t {
  kStampBackwards = static_cast<std::uint8_t>(SampleError::kCount),  // a frame older than its source's last one
  kBadSource,       // the source name is not printable UTF-8 or too long
  kTooManySources,  // more sources than kMaxSources at once
  kBadRemoval,      // a removed id that cannot be an id
  kCount
};
constexpr Refusal refusal(SampleError e) noexcept { return static_cast<Refusal>(e); }
// "id_too_long", ...: the names Status_.input_errors_by_reason carries.
const char* refusal_name(Refusal r) noexcept;

class PoseIntake {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr std::size_t kMaxSources = 256;       // Status_.sources' bound
  static constexpr std::size_t kMaxStaleListed = 1024;  // Status_.stale_objects' bound

  struct Source {
    std::string name;
    std::uint64_t frames = 0;           // taken
    std::uint64_t frames_lost = 0;      // gaps in its sequence numbers
    std::uint64_t frames_refused = 0;   // refused whole (stamp going back)
    std::uint64_t objects_refused = 0;
    std::uint64_t restarts = 0;         // its sequence numbers began again
    std::uint64_t last_sequence_number = 0;
    std::int64_t last_stamp_ns = 0;
    bool has_frame = false;
    Clock::time_point last_seen{};
  };

  // `log`: one line per refusal worth saying (the caller rate-limits).
  PoseIntake(const CellModel& model, rt::PoseMailbox& mailbox, std::function<void(const std::string&)> log);

  // One sample of the poses topic, arrived `now`.
  void take(const sg_msgs_msg_dds__PoseArray_& msg, Clock::time_point now);
  // Objects unseen for the cell's retire_after_ms leave (none if it is 0),
  // and sources unseen for kForgetSource are forgotten. Call it now and then.
  void retire(Clock::time_point now);

  [[nodiscard]] std::uint64_t frames_received() const noexcept { return frames_received_; }
  [[nodiscard]] std::uint64_t frames_lost() const noexcept { return frames_lost_; }
  [[nodiscard]] std::uint64_t refused_total() const noexcept;
  [[nodiscard]] const std::array<std::uint64_t, static_cast<std::size_t>(Refusal::kCount)>& refused() const noexcept {
    return refused_;
  }
  [[nodiscard]] std::uint64_t objects_removed() const noexcept { return objects_removed_; }
  [[nodiscard]] std::uint64_t objects_retired() const noexcept { return objects_retired_; }
  // The sources, by name.
  [[nodiscard]] const std::map<std::string, Source, std::less<>>& sources() const noexcept { return sources_; }
  // Ids without a pose for longer than the cell's stale_after_ms (at most
  // kMaxStaleListed), sorted.
  [[nodiscard]] std::vector<std::string> stale(Clock::time_point now) const;

  // A source unseen this long is forgotten (its slot in the table freed).
  static constexpr std::chrono::seconds kForgetSource{60};

 private:
  void refuse(Refusal why, const std::string& what);
  Source* source_of(std::string_view name, Clock::time_point now);
  bool take_removal(std::string_view id, std::uint64_t sequence_number, Source& src);

  const CellModel& model_;
  rt::PoseMailbox& mailbox_;
  std::function<void(const std::string&)> log_;
  io::CellInputCheck check_;
  std::map<std::string, Source, std::less<>> sources_;
  struct Hash {
    using is_transparent = void;
    std::size_t operator()(std::string_view s) const noexcept { return std::hash<std::string_view>{}(s); }
  };
  std::unordered_map<std::string, Clock::time_point, Hash, std::equal_to<>> last_seen_;  // objects in the cell
  std::unordered_map<std::string_view, std::uint32_t> in_frame_;  // ids of the frame being taken: copies
  std::array<std::uint64_t, static_cast<std::size_t>(Refusal::kCount)> refused_{};
  std::uint64_t frames_received_ = 0, frames_lost_ = 0;
  std::uint64_t objects_removed_ = 0, objects_retired_ = 0;
  Clock::time_point next_forget_{};
};

}  // namespace sg::service
