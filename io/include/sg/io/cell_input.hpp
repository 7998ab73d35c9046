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
  // The object left the cell (a removal): its id may come back with any
  // type, and it no longer counts against capacity.objects. (The engine
  // frees its slot for the next cycle; this check does not see cycles, so
  // an object refused for capacity in the very cycle another left is
  // counted in the engine's statistics but not said here.)
  void left(const std::string& id);

 private:
  const CellModel& model_;
  std::vector<std::string_view> type_names_;
  std::unordered_map<std::string, std::string> type_of_;
};

}  // namespace sg::io
