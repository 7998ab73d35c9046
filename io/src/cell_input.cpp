#include "sg/io/cell_input.hpp"

#include "sg/suggest.hpp"

namespace sg::io {

CellInputCheck::CellInputCheck(const CellModel& model) : model_(model) {
  for (const ObjectType& t : model.types()) type_names_.emplace_back(t.name);
}

std::string CellInputCheck::refusal(const LogObject& o) {
  const PoseSample sample{o.id, o.type, o.p, o.q, o.closed};
  if (const SampleError e = validate_sample(sample); e != SampleError::kOk) return describe(e);
  if (!model_.find_type(o.type)) return "unknown type '" + o.type + "'" + did_you_mean(o.type, type_names_);
  const auto it = type_of_.find(o.id);
  if (it != type_of_.end()) {
    return it->second == o.type ? std::string() : "type '" + o.type + "', but it was '" + it->second + "' before";
  }
  const std::uint32_t capacity = model_.config().max_objects;
  if (type_of_.size() >= capacity) {
    return "more objects than the cell's capacity.objects (" + std::to_string(capacity) + ")";
  }
  type_of_.emplace(o.id, o.type);
  return {};
}

void CellInputCheck::left(const std::string& id) { type_of_.erase(id); }

}  // namespace sg::io
