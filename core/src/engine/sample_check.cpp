#include "sg/sample_check.hpp"

namespace sg {

SampleError check_sample(const CellModel& model, const PoseSample& sample, std::string_view known_type,
                         bool cell_full) noexcept {
  if (const SampleError e = validate_sample(sample); e != SampleError::kOk) return e;
  if (!known_type.empty()) {
    // A known object's type is checked against its own, not searched for.
    if (sample.type == known_type) return SampleError::kOk;
    return model.find_type(sample.type) ? SampleError::kTypeMismatch : SampleError::kUnknownType;
  }
  if (!model.find_type(sample.type)) return SampleError::kUnknownType;
  return cell_full ? SampleError::kCapacityFull : SampleError::kOk;
}

}  // namespace sg
