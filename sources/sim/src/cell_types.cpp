#include "sg/sim/player.hpp"

namespace sg::sim {

std::vector<ObjectShape> type_geometry_of(const CellConfig& cell) {
  std::vector<ObjectShape> out;
  out.reserve(cell.types.size());
  for (const TypeConfig& t : cell.types) out.push_back(t);  // its ObjectShape
  return out;
}

}  // namespace sg::sim
