// The two halves of reading a TCP pose stream, kept free of sockets so that
// tests and a fuzzer drive them with bytes:
//   - Deframer: bytes in, frames (payloads) out, for either framing, with a
//     fixed buffer — a length prefix beyond the maximum is never allocated;
//   - parse_frame(): one payload (numbers as text) into pose samples, per
//     the map, without allocating.
// Formats: docs/BRIDGE.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "sg/bridge/map.hpp"
#include "sg/pose.hpp"

namespace sg::bridge {

enum class Framing : std::uint8_t {
  kNewline,  // payload, then '\n' (a '\r' before it is dropped); empty lines are ignored
  kLength,   // 4-byte big-endian payload length, then the payload; length 0 is a heartbeat
};

// Splits a byte stream into frames. Construction allocates the buffer once
// (max_payload bytes); nothing else allocates. Not thread-safe.
class Deframer {
 public:
  struct Event {
    enum class Kind : std::uint8_t {
      kNone,       // the bytes given were used up without completing a frame
      kFrame,      // `payload` is a whole frame (valid until the next call)
      kOversized,  // a frame longer than max_payload: it is being skipped
    };
    Kind kind = Kind::kNone;
    std::string_view payload;
    // kOversized: the declared length (length framing), or 0 when unknown
    // (newline framing: more than max_payload bytes came without a newline).
    std::uint64_t declared = 0;
  };

  Deframer(Framing framing, std::size_t max_payload);

  // Consumes bytes from the front of `bytes` until one event completes (and
  // returns it) or `bytes` is empty (kNone). Call again with the rest.
  Event next(std::string_view& bytes) noexcept;

  // Whether a frame has begun and is not complete: if the stream ends now,
  // it is truncated. (An oversized frame being skipped does not count: it
  // was reported already.)
  [[nodiscard]] bool mid_frame() const noexcept;
  // The bytes of the unfinished frame received so far (its prefix included),
  // and how many it would have had (0: unknown, newline framing).
  [[nodiscard]] std::uint64_t pending_bytes() const noexcept;
  [[nodiscard]] std::uint64_t expected_bytes() const noexcept;

  // Forgets any partial frame (a new connection).
  void reset() noexcept;

  [[nodiscard]] Framing framing() const noexcept { return framing_; }
  [[nodiscard]] std::size_t max_payload() const noexcept { return max_payload_; }

 private:
  enum class State : std::uint8_t { kHeader, kPayload, kSkipping };
  Framing framing_;
  std::size_t max_payload_;
  std::unique_ptr<char[]> buffer_;
  std::size_t used_ = 0;         // payload bytes in buffer_
  unsigned char header_[4] = {0, 0, 0, 0};
  std::size_t header_used_ = 0;
  std::uint64_t length_ = 0;     // length framing: the current frame's payload length
  std::uint64_t skip_left_ = 0;  // length framing: bytes of an oversized frame still to skip
  State state_ = State::kHeader;
};

// What was wrong with a frame.
enum class FrameErrorKind : std::uint8_t {
  kOk = 0,
  kEmpty,            // no number at all
  kTooFewNumbers,    // count = how many came
  kTooManyNumbers,   // count = how many came (counted to the end)
  kNotANumber,       // field = the number's index; token = its text
  kNonFinite,        // NaN, Inf, or out of the range of a double
  kBadGripperValue,  // not 0 or 1 for a flag, negative for an opening
  kSyntax,           // a stray character, an empty field (",,"), an unclosed '[': detail says which
  kTimeOutOfRange,   // the time field beyond int64 nanoseconds (about 292 years either side of 0)
  kCount
};

struct FrameError {
  FrameErrorKind kind = FrameErrorKind::kOk;
  std::uint32_t field = 0;   // 0-based index of the offending number
  std::uint32_t count = 0;   // numbers found (count errors)
  std::size_t token_offset = 0;  // the offending text in the payload
  std::size_t token_length = 0;
  double value = 0;          // kBadGripperValue: the value
  const char* detail = "";   // kSyntax: what was wrong (a static string)
  explicit operator bool() const noexcept { return kind != FrameErrorKind::kOk; }
};

// A short name of the kind, for counters: "wrong count", "not a number",
// "non-finite", "bad gripper value", "syntax", "empty", "time out of range".
const char* reason_name(FrameErrorKind kind) noexcept;

// A sentence a person can act on: "number 8 of 25 (cube_1 ry): not a number:
// 'abc'". Allocates; not for a cycle thread.
std::string describe(const FrameError& error, const Map& map, std::string_view payload);

// The samples of one frame, sized once from the map (views into the map's
// ids and types: the map must outlive it).
struct BridgeFrame {
  bool has_time = false;
  // When has_time: the time field, integer nanoseconds, exactly from its
  // text (an epoch time in s or ms too; finer than 1 ns is rounded).
  std::int64_t t_ns = 0;
  std::vector<PoseSample> samples;
};

// Sizes `out` for `map` (allocates). Call once before parse_frame().
void prepare_frame(const Map& map, BridgeFrame& out);

// Parses one payload (a wrong count is reported before a bad value: it
// makes the field names moot): exactly map.numbers numbers, as text, separated by
// commas and/or whitespace (optionally inside one pair of brackets, as
// Python prints a list); each a decimal or exponent float as strtod reads
// it, with an optional leading '+'. Converts units, Euler angles to a
// quaternion, and the gripper state to a flag; the time field (s or ms) is
// read from its text into nanoseconds without passing through a double. On kOk `out` holds the frame;
// on an error its content is unspecified. No allocation, no exception:
// REAL-TIME safe. Precondition: prepare_frame(map, out).
FrameError parse_frame(std::string_view payload, const Map& map, BridgeFrame& out) noexcept;

}  // namespace sg::bridge
