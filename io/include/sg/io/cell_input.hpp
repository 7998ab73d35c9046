// What a cell refuses of incoming objects, said in a sentence: the one check
// shared by every tool that feeds the engine (sg eval per log line, sgd per
// DDS sample), so that both refuse the same things with the same words. The
// engine refuses them too (counted in StepStats); this is for the reports.
// Not real-time code.
#pragma once

#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "sg/io/pose_log.hpp"
#include "sg/cell_model.hpp"

namespace sg::io {

class CellInputCheck {
 public:
  explicit CellInputCheck(const CellModel& model);

  // "" when the cell takes the object (and remembers its id and type), else
  // why not: a bad pose, an unknown type (with a suggestion), a type other
  // than the id had before, more objects than capacity.objects.
  std::string refusal(const LogObject& object);
  // The same for a sample; `error` (if given) gets the refusal's kind.
  std::string refusal(const PoseSample& sample, SampleError* error = nullptr);
  // Objects the check holds now.
  [[nodiscard]] std::size_t objects() const noexcept { return type_of_.size(); }
  // The object left the cell (a removal): its id may come back with any
  // type, and it no longer counts against capacity.objects. (The engine
  // frees its slot for the next cycle; this check does not see cycles, so
  // an object refused for capacity in the very cycle another left is
  // counted in the engine's statistics but not said here.)
  void left(std::string_view id);

 private:
  const CellModel& model_;
  std::vector<std::string_view> type_names_;
  struct Hash {
    using is_transparent = void;
    std::size_t operator()(std::string_view s) const noexcept { return std::hash<std::string_view>{}(s); }
  };
  std::unordered_map<std::string, std::string, Hash, std::equal_to<>> type_of_;
};

}  // namespace sg::io
