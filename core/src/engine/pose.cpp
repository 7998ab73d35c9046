#include "sg/pose.hpp"

#include <cmath>

namespace sg {

const char* describe(SampleError e) noexcept {
  switch (e) {
    case SampleError::kOk: return "ok";
    case SampleError::kEmptyId: return "empty object id";
    case SampleError::kIdTooLong: return "object id longer than 63 bytes";
    case SampleError::kNonFinite: return "non-finite number in the pose";
    case SampleError::kZeroQuaternion: return "zero quaternion";
    case SampleError::kUnnormalisedQuaternion: return "quaternion not of unit norm";
    case SampleError::kUnknownType: return "type unknown to the cell";
    case SampleError::kTypeMismatch: return "object seen before with another type";
    case SampleError::kDuplicateId: return "object id twice in one frame";
    case SampleError::kCapacityFull: return "more objects than the cell's capacity";
    case SampleError::kBadText: return "id or type not printable UTF-8 (invalid bytes or control characters)";
    case SampleError::kCount: break;
  }
  return "unknown error";
}

namespace {

// The well-formed UTF-8 character at p (before end): its length (1-4) and
// code point; 0 when there is none (a continuation byte first, an overlong
// form, a surrogate, past U+10FFFF, or cut short).
int utf8_character(const unsigned char* p, const unsigned char* end, std::uint32_t& cp) noexcept {
  const unsigned char c = *p;
  if (c < 0x80) {
    cp = c;
    return 1;
  }
  int n = 0;
  if (c >= 0xC2 && c <= 0xDF) {
    n = 1;
    cp = c & 0x1Fu;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 2;
    cp = c & 0x0Fu;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 3;
    cp = c & 0x07u;
  } else {
    return 0;  // a continuation byte first, an overlong lead (C0, C1) or past U+10FFFF (F5-FF)
  }
  if (end - p <= n) return 0;
  for (int k = 1; k <= n; ++k) {
    if ((p[k] & 0xC0u) != 0x80u) return 0;
    cp = (cp << 6) | (p[k] & 0x3Fu);
  }
  const std::uint32_t least[] = {0, 0x80, 0x800, 0x10000};
  if (cp < least[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n + 1;
}

}  // namespace

bool printable_utf8(std::string_view text) noexcept {
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const auto* end = p + text.size();
  while (p < end) {
    std::uint32_t cp = 0;
    const int n = utf8_character(p, end, cp);
    if (n == 0 || cp < 0x20 || (cp >= 0x7F && cp <= 0x9F)) return false;  // controls: C0, DEL, C1
    p += n;
  }
  return true;
}

std::size_t utf8_prefix(std::string_view text) noexcept {
  const auto* begin = reinterpret_cast<const unsigned char*>(text.data());
  const auto* end = begin + text.size();
  const auto* p = begin;
  while (p < end) {
    std::uint32_t cp = 0;
    const int n = utf8_character(p, end, cp);
    if (n == 0) break;
    p += n;
  }
  return static_cast<std::size_t>(p - begin);
}

SampleError validate_sample(const PoseSample& s) noexcept {
  if (s.id.empty()) return SampleError::kEmptyId;
  if (s.id.size() > kMaxIdLength) return SampleError::kIdTooLong;
  if (!printable_utf8(s.id) || !printable_utf8(s.type)) return SampleError::kBadText;
  for (const double v : s.position) {
    if (!std::isfinite(v)) return SampleError::kNonFinite;
  }
  double norm2 = 0;
  for (const double v : s.orientation) {
    if (!std::isfinite(v)) return SampleError::kNonFinite;
    norm2 += v * v;
  }
  if (norm2 < 1e-12) return SampleError::kZeroQuaternion;
  if (std::abs(std::sqrt(norm2) - 1.0) > kQuaternionNormTolerance) return SampleError::kUnnormalisedQuaternion;
  return SampleError::kOk;
}

}  // namespace sg
