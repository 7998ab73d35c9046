#include "sg/io/cell_input.hpp"

#include "sg/sample_check.hpp"
#include "sg/io/text.hpp"
#include "sg/suggest.hpp"

namespace sg::io {

CellInputCheck::CellInputCheck(const CellModel& model) : model_(model) {
  for (const ObjectType& t : model.types()) type_names_.emplace_back(t.name);
}

std::string CellInputCheck::refusal(const LogObject& o) { return refusal(PoseSample{o.id, o.type, o.p, o.q, o.closed}); }

std::string CellInputCheck::refusal(const PoseSample& o, SampleError* error) {
  const PoseSample& sample = o;
  const auto known = type_of_.find(o.id);
  const std::string_view known_type = known == type_of_.end() ? std::string_view() : known->second;
  const std::uint32_t capacity = model_.config().max_objects;
  const SampleError e = check_sample(model_, sample, known_type, type_of_.size() >= capacity);
  if (error != nullptr) *error = e;
  switch (e) {
    case SampleError::kOk:
      if (known == type_of_.end()) type_of_.emplace(o.id, o.type);
      return {};
    case SampleError::kUnknownType:
      return "unknown type '" + printable(o.type) + "'" + did_you_mean(std::string(o.type), type_names_);
    case SampleError::kTypeMismatch:
      return "type '" + printable(o.type) + "', but it was '" + known->second + "' before";
    case SampleError::kCapacityFull:
      return "more objects than the cell's capacity.objects (" + std::to_string(capacity) + ")";
    default:
      return describe(e);
  }
}

void CellInputCheck::left(std::string_view id) {
  if (const auto it = type_of_.find(id); it != type_of_.end()) type_of_.erase(it);
}

}  // namespace sg::io
