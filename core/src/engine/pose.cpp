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
    case SampleError::kCount: break;
  }
  return "unknown error";
}

SampleError validate_sample(const PoseSample& s) noexcept {
  if (s.id.empty()) return SampleError::kEmptyId;
  if (s.id.size() > kMaxIdLength) return SampleError::kIdTooLong;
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
