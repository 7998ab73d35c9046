// Times as text: the pose log's "t", --at, the bridge's time field, and the
// times the printers show. sg keeps every time as integer nanoseconds
// (std::int64_t, fields named t_ns), from any origin: a log stamped with
// Unix epoch times (t ~ 1.7e9 s, where neighbouring doubles are 2.4e-7 s
// apart) must be treated exactly as one that starts at 0, so a time goes
// from text to integer and back to text without ever being a double.
// parse_time_ns() neither allocates nor throws (sg-bridge-tcp parses each
// frame's time with it); the printers allocate. Not real-time code.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace sg::io {

inline constexpr std::int64_t kNsPerSecond = 1'000'000'000;
// Powers of ten from a unit to the nanosecond, for parse_time_ns().
inline constexpr int kSecondsDigits = 9;
inline constexpr int kMillisecondsDigits = 6;

enum class TimeTextStatus : std::uint8_t {
  kExact,       // the text's value, exactly
  kRounded,     // finer than 1 ns (more than 9 decimals of seconds): rounded
                // to the nearest ns, a tie away from zero
  kEmpty,       // no text
  kNotANumber,  // not [+|-]digits[.digits][(e|E)[+|-]digits]
  kOutOfRange,  // beyond int64 nanoseconds, about 292 years either side of 0
};

struct ParsedTime {
  std::int64_t ns = 0;  // when ok()
  TimeTextStatus status = TimeTextStatus::kEmpty;
  [[nodiscard]] bool ok() const noexcept {
    return status == TimeTextStatus::kExact || status == TimeTextStatus::kRounded;
  }
};

// Parses a decimal number's exact text (as JSON writes it, or strtod reads
// it: "1.25", "1700000000.123456789", "1.7e9", "17e-1", "-0.5", "+2", ".5",
// "5.") in a unit 10^-unit_digits s (9: seconds, 6: milliseconds) into
// nanoseconds. The value is exact whatever the number of digits; no
// whitespace, no "inf", "nan" or hexadecimal.
ParsedTime parse_time_ns(std::string_view text, int unit_digits = kSecondsDigits) noexcept;

// Why a parse failed, as a phrase: "is not a number", "is out of range
// (...)". Static text; "" for kExact and kRounded.
const char* describe(TimeTextStatus status) noexcept;

// Seconds, exactly, with the fewest decimals but at least one (so that a
// JSON reader takes it for a number with a fraction, as before): "1.25",
// "1700000000.123456789", "2.0", "-0.5". parse_time_ns() reads it back to
// the same nanosecond.
std::string exact_seconds_text(std::int64_t t_ns);
void append_exact_seconds(std::string& out, std::int64_t t_ns);

// Seconds with exactly `decimals` (0 to 9) decimals, rounded from the
// integer (a tie away from zero; no "-" on a value that rounds to zero):
// fixed_seconds_text(1'010'000'000, 3) == "1.010", and
// "1700000000.010" for a time of that size, to the millisecond.
std::string fixed_seconds_text(std::int64_t t_ns, int decimals);

// A duration given as a double in seconds (a cell's period), to the nearest
// nanosecond. For the config's durations only: a time never goes through a
// double.
std::int64_t round_to_ns(double seconds) noexcept;

}  // namespace sg::io
