#include "sg/io/time_text.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>

namespace sg::io {
namespace {

constexpr bool is_digit(char c) noexcept { return c >= '0' && c <= '9'; }

// An exponent beyond this makes any number of digits a text can hold zero
// or out of range; capping it keeps the arithmetic below free of overflow.
constexpr std::int64_t kExponentCap = 1'000'000'000'000'000;

// int64 holds at most 19 decimal digits; 10^19 - 1 still fits a uint64.
constexpr std::int64_t kMaxIntegerDigits = 19;

constexpr std::uint64_t kMaxMagnitude = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());

constexpr std::uint64_t magnitude_of(std::int64_t v) noexcept {
  // 0 - v in unsigned arithmetic: the magnitude of INT64_MIN too.
  return v < 0 ? 0 - static_cast<std::uint64_t>(v) : static_cast<std::uint64_t>(v);
}

void append_unsigned(std::string& out, std::uint64_t v) {
  std::array<char, 24> buf{};
  const auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  if (ec == std::errc()) out.append(buf.data(), end);
}

// `v` as exactly `width` digits, zeros in front.
void append_padded(std::string& out, std::uint64_t v, int width) {
  std::array<char, 24> buf{};
  for (int i = width - 1; i >= 0; --i) {
    buf[static_cast<std::size_t>(i)] = static_cast<char>('0' + v % 10);
    v /= 10;
  }
  out.append(buf.data(), static_cast<std::size_t>(width));
}

constexpr std::uint64_t pow10(int n) noexcept {
  std::uint64_t p = 1;
  for (int i = 0; i < n; ++i) p *= 10;
  return p;
}

}  // namespace

ParsedTime parse_time_ns(std::string_view text, int unit_digits) noexcept {
  ParsedTime r;
  const std::size_t n = text.size();
  if (n == 0) return r;
  r.status = TimeTextStatus::kNotANumber;
  std::size_t i = 0;
  const bool negative = text[0] == '-';
  if (text[0] == '+' || text[0] == '-') ++i;
  const std::size_t int_begin = i;
  while (i < n && is_digit(text[i])) ++i;
  const std::size_t int_count = i - int_begin;
  std::size_t frac_begin = i;
  std::size_t frac_count = 0;
  if (i < n && text[i] == '.') {
    frac_begin = ++i;
    while (i < n && is_digit(text[i])) ++i;
    frac_count = i - frac_begin;
  }
  if (int_count + frac_count == 0) return r;
  std::int64_t exponent = 0;
  if (i < n && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    const bool exponent_negative = i < n && text[i] == '-';
    if (i < n && (text[i] == '+' || text[i] == '-')) ++i;
    const std::size_t exponent_begin = i;
    for (; i < n && is_digit(text[i]); ++i) {
      if (exponent < kExponentCap) exponent = exponent * 10 + (text[i] - '0');
    }
    if (i == exponent_begin) return r;
    if (exponent_negative) exponent = -exponent;
  }
  if (i != n) return r;

  // The digits as one sequence d[0..total), the point after int_count of
  // them: the value is (d as an integer) * 10^(exponent - frac_count) in
  // the unit, so (d as an integer) * 10^scale in nanoseconds.
  const std::size_t total = int_count + frac_count;
  auto digit = [&](std::size_t k) -> int {
    return text[k < int_count ? int_begin + k : frac_begin + (k - int_count)] - '0';
  };
  std::size_t lead = 0;
  while (lead < total && digit(lead) == 0) ++lead;
  r.status = TimeTextStatus::kExact;
  if (lead == total) return r;  // zero, "-0" too
  const auto significant = static_cast<std::int64_t>(total - lead);
  const std::int64_t scale = exponent - static_cast<std::int64_t>(frac_count) + unit_digits;
  // How many of the significant digits (and zeros after them) stand before
  // the nanosecond's point.
  const std::int64_t integer_digits = significant + scale;
  if (integer_digits > kMaxIntegerDigits) {
    r.status = TimeTextStatus::kOutOfRange;
    return r;
  }
  std::uint64_t magnitude = 0;
  for (std::int64_t k = 0; k < integer_digits; ++k) {
    magnitude = magnitude * 10 + (k < significant ? static_cast<std::uint64_t>(digit(lead + static_cast<std::size_t>(k))) : 0);
  }
  if (integer_digits < significant) {
    // Digits below the nanosecond: the first decides the rounding, any
    // non-zero one makes the result inexact.
    const std::int64_t first_dropped = std::max<std::int64_t>(integer_digits, 0);
    if (integer_digits >= 0 && digit(lead + static_cast<std::size_t>(first_dropped)) >= 5) ++magnitude;
    r.status = TimeTextStatus::kRounded;
  }
  if (magnitude > kMaxMagnitude + (negative ? 1 : 0)) {
    r.status = TimeTextStatus::kOutOfRange;
    return r;
  }
  // C++20 conversions are modular: 2^63 becomes INT64_MIN.
  r.ns = negative ? static_cast<std::int64_t>(0 - magnitude) : static_cast<std::int64_t>(magnitude);
  return r;
}

const char* describe(TimeTextStatus status) noexcept {
  switch (status) {
    case TimeTextStatus::kExact:
    case TimeTextStatus::kRounded:
      return "";
    case TimeTextStatus::kEmpty:
      return "is empty";
    case TimeTextStatus::kNotANumber:
      return "is not a number (expected digits, an optional point and decimals, an optional exponent)";
    case TimeTextStatus::kOutOfRange:
      return "is out of range (times are kept as integer nanoseconds: -9223372036.854775808 to "
             "9223372036.854775807 s)";
  }
  return "?";
}

void append_exact_seconds(std::string& out, std::int64_t t_ns) {
  const std::uint64_t magnitude = magnitude_of(t_ns);
  const auto per_second = static_cast<std::uint64_t>(kNsPerSecond);
  if (t_ns < 0) out += '-';
  append_unsigned(out, magnitude / per_second);
  out += '.';
  std::uint64_t fraction = magnitude % per_second;
  int width = kSecondsDigits;
  while (width > 1 && fraction % 10 == 0) {
    fraction /= 10;
    --width;
  }
  append_padded(out, fraction, width);
}

std::string exact_seconds_text(std::int64_t t_ns) {
  std::string out;
  append_exact_seconds(out, t_ns);
  return out;
}

std::string fixed_seconds_text(std::int64_t t_ns, int decimals) {
  decimals = std::clamp(decimals, 0, kSecondsDigits);
  const std::uint64_t step = pow10(kSecondsDigits - decimals);
  // At most 2^63 + 5e8: no overflow of a uint64.
  const std::uint64_t rounded = (magnitude_of(t_ns) + step / 2) / step;
  const std::uint64_t per_unit = pow10(decimals);
  std::string out;
  if (t_ns < 0 && rounded != 0) out += '-';
  append_unsigned(out, rounded / per_unit);
  if (decimals > 0) {
    out += '.';
    append_padded(out, rounded % per_unit, decimals);
  }
  return out;
}

std::int64_t round_to_ns(double seconds) noexcept {
  constexpr double kLimit = 9.2e9;  // just inside int64 nanoseconds
  if (!(std::abs(seconds) < kLimit)) {
    if (std::isnan(seconds)) return 0;
    return seconds < 0 ? std::numeric_limits<std::int64_t>::min() : std::numeric_limits<std::int64_t>::max();
  }
  return std::llround(seconds * 1e9);
}

}  // namespace sg::io
