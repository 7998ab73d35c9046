// The bridge's map (TOML): what the numbers of a TCP frame are. It names
// the objects in frame order with their types, the Euler convention, the
// units, whether a time field leads the frame, how a gripper's state is
// encoded, and the largest frame accepted. Format: docs/BRIDGE.md.
// Start-up only: allocates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "sg/bridge/euler.hpp"
#include "sg/cell_config.hpp"
#include "sg/expected.hpp"

namespace sg::bridge {

// How a gripper's state number reads.
enum class GripperEncoding : std::uint8_t {
  kNone,        // the object sends no state number
  kClosedFlag,  // exactly 0 (open) or 1 (closed)
  kOpenFlag,    // exactly 1 (open) or 0 (closed)
  kOpening,     // an opening (a width, PyRep's open amount, ...): >= 0, closed when below closed_below
};
const char* to_string(GripperEncoding e) noexcept;

// What the frame's leading time field holds.
enum class TimeField : std::uint8_t { kNone, kSeconds, kMilliseconds };

struct MapObject {
  std::string id;
  std::string type;
  GripperEncoding gripper = GripperEncoding::kNone;
  double closed_below = 0;   // kOpening: the threshold, in the units the number is sent in
  std::uint32_t line = 0;    // of its [[object]] in the map
  std::uint32_t first = 0;   // index of its x among the frame's numbers (0-based)
};

inline constexpr std::size_t kDefaultMaxFrameBytes = std::size_t{64} * 1024;
inline constexpr std::size_t kMaxFrameBytesLimit = std::size_t{16} * 1024 * 1024;

struct Map {
  std::filesystem::path source;
  std::string euler_name = "coppeliasim";
  EulerConvention euler{{Axis::kX, Axis::kY, Axis::kZ}, true};
  double metres_per_unit = 1.0;   // "m": 1, "mm": 0.001
  double radians_per_unit = 1.0;  // "rad": 1, "deg": pi / 180
  TimeField time = TimeField::kNone;
  std::size_t max_frame_bytes = kDefaultMaxFrameBytes;  // the largest payload taken
  std::vector<MapObject> objects;                       // in frame order
  std::uint32_t numbers = 0;                            // numbers in a frame

  // "cube_1 rx", "gripper_1 gripper state", "time": what number `index`
  // (0-based) of a frame is.
  [[nodiscard]] std::string field_name(std::uint32_t index) const;
};

// Parses a map. Every problem becomes a "file:line: ..." line (all of them,
// in line order); unknown keys and names get a did-you-mean. With `cell`,
// each object's type must be one of the cell's types, and an object that
// sends a gripper state must be of a gripper type; without it, types are
// checked by sgd when the poses arrive.
Expected<Map> parse_map(std::string_view text, const std::filesystem::path& source_name, const CellConfig* cell);
Expected<Map> load_map(const std::filesystem::path& file, const CellConfig* cell);

}  // namespace sg::bridge
