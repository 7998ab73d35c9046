// Pose samples as they arrive from a source, and their validation. Every
// sample is validated before anything reaches geometry: FCL 0.7 aborts the
// process on a NaN in distance() and answers wrongly on an unnormalised
// quaternion.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

namespace sg {

inline constexpr std::size_t kMaxIdLength = 63;  // bytes, without the NUL

// One object's pose in a frame. Quaternion in ROS order [x, y, z, w].
// The views must stay valid for the step() call that consumes the frame.
struct PoseSample {
  std::string_view id;
  std::string_view type;
  std::array<double, 3> position{};
  std::array<double, 4> orientation{0, 0, 0, 1};
  std::int8_t closed = -1;  // grippers: 1 closed, 0 open, -1 not given (keep last)
};

// One frame of a source: the samples it brings, and the ids of the objects
// that leave the cell with it (docs/SEMANTICS.md "Objects that leave"). The
// engine takes the removals first, then the samples: an id both removed and
// sampled in one frame leaves and comes back as a new object (of any type).
struct PoseFrame {
  // The frame's time, integer nanoseconds from the source's origin (any:
  // Unix epoch times too, which a double cannot keep to the nanosecond).
  // The engine does not read it; the tools keep it exactly.
  std::int64_t t_ns = 0;
  std::span<const PoseSample> samples;
  std::span<const std::string_view> removed{};
};

// Why a sample was refused. The first group is found by validate_sample()
// alone; the second needs the cell (step()).
enum class SampleError : std::uint8_t {
  kOk = 0,
  kEmptyId,
  kIdTooLong,
  kNonFinite,
  kZeroQuaternion,
  kUnnormalisedQuaternion,
  kUnknownType,
  kTypeMismatch,
  kDuplicateId,
  kCapacityFull,
  kBadText,
  kCount
};
const char* describe(SampleError e) noexcept;

// A quaternion whose norm differs from 1 by more than this is refused (it is
// a broken source, not rounding); closer ones are renormalised.
inline constexpr double kQuaternionNormTolerance = 1e-2;

// True when `text` is well-formed UTF-8 (no overlong forms, surrogates or
// code points past U+10FFFF) without control characters (U+0000-U+001F,
// U+007F-U+009F): what every id, type and name that sg takes in must be, so
// that any tool can print it and any JSON or ROS 2 reader decode it.
// REAL-TIME safe.
bool printable_utf8(std::string_view text) noexcept;

// The length of the longest prefix of `text` made of whole, well-formed
// UTF-8 characters (as printable_utf8 reads them; control characters
// count): where a text from outside is cut so that it stays UTF-8.
// REAL-TIME safe.
std::size_t utf8_prefix(std::string_view text) noexcept;

// Checks what can be checked without the cell. REAL-TIME safe.
SampleError validate_sample(const PoseSample& sample) noexcept;

}  // namespace sg
