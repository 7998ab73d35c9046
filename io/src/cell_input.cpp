#include "sg/io/cell_input.hpp"

#include "sg/sample_check.hpp"
#include "sg/suggest.hpp"

namespace sg::io {

CellInputCheck::CellInputCheck(const CellModel& model) : model_(model) {
  for (const ObjectType& t : model.types()) type_names_.emplace_back(t.name);
}

std::string CellInputCheck::refusal(const LogObject& o) {
  const PoseSample sample{o.id, o.type, o.p, o.q, o.closed};
  const auto known = type_of_.find(o.id);
  const std::string_view known_type = known == type_of_.end() ? std::string_view() : known->second;
  const std::uint32_t capacity = model_.config().max_objects;
  const SampleError e = check_sample(model_, sample, known_type, type_of_.size() >= capacity);
  switch (e) {
    case SampleError::kOk:
      if (known == type_of_.end()) type_of_.emplace(o.id, o.type);
      return {};
    case SampleError::kUnknownType:
      return "unknown type '" + o.type + "'" + did_you_mean(o.type, type_names_);
    case SampleError::kTypeMismatch:
      return "type '" + o.type + "', but it was '" + known->second + "' before";
    case SampleError::kCapacityFull:
      return "more objects than the cell's capacity.objects (" + std::to_string(capacity) + ")";
    default:
      return describe(e);
  }
}

void CellInputCheck::left(const std::string& id) { type_of_.erase(id); }

}  // namespace sg::io
