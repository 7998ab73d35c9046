#include "sg/sample_check.hpp"

#include <optional>

namespace sg {

SampleError check_sample(const CellModel& model, const PoseSample& sample, std::string_view known_type,
                         bool cell_full, TypeId* new_type) noexcept {
  if (const SampleError e = validate_sample(sample); e != SampleError::kOk) return e;
  if (!known_type.empty()) {
    // A known object's type is checked against its own, not searched for.
    if (sample.type == known_type) return SampleError::kOk;
    return model.find_type(sample.type) ? SampleError::kTypeMismatch : SampleError::kUnknownType;
  }
  const std::optional<TypeId> type = model.find_type(sample.type);
  if (!type) return SampleError::kUnknownType;
  if (cell_full) return SampleError::kCapacityFull;
  if (new_type != nullptr) *new_type = *type;
  return SampleError::kOk;
}

}  // namespace sg
