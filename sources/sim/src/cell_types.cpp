#include "sg/sim/player.hpp"

namespace sg::sim {

std::vector<TypeGeometry> type_geometry_of(const CellConfig& cell) {
  std::vector<TypeGeometry> out;
  out.reserve(cell.types.size());
  for (const TypeConfig& t : cell.types) out.push_back({t.name, t.shape, t.dims, t.is_gripper});
  return out;
}

}  // namespace sg::sim
