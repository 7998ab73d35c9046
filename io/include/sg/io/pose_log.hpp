// The pose log (docs/SEMANTICS.md "Pose log"): JSON Lines, one frame a
// line, frames in time order.
//   {"t": 1.25, "objects": [{"id": "gripper_1", "type": "gripper",
//     "p": [0.1, 0.0, 0.3], "q": [0, 0, 0, 1], "closed": false}, ...],
//    "removed": ["cube_7"]}
// "removed" is optional: the objects listed leave the cell, before the
// frame's poses are taken (an id in both leaves and comes back as new).
// The simulator and the recorder write it; the evaluator and the replayer
// read it. Not real-time code.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sg/expected.hpp"
#include "sg/pose.hpp"

namespace sg::io {

struct LogObject {
  std::string id;
  std::string type;
  std::array<double, 3> p{};
  std::array<double, 4> q{0, 0, 0, 1};  // [x, y, z, w]
  std::int8_t closed = -1;              // -1: not given
};

struct LogFrame {
  // Integer nanoseconds, from any origin (Unix epoch times too): read from
  // the text of "t" and written back exactly (time_text.hpp).
  std::int64_t t_ns = 0;
  std::vector<LogObject> objects;
  std::uint32_t line = 0;  // 1-based line in the file it came from (0: not from a file)
  std::vector<std::string> removed{};  // ids that leave the cell, taken before `objects`
};

// A problem found in a log: its line and a sentence. The frame or object at
// fault is skipped; the rest of the log goes on.
struct LogIssue {
  std::uint32_t line = 0;
  std::string message;
};

// Parses one line. Returns the frame with its valid objects, or nothing if
// the line as a whole is unusable (not JSON, no "t", not an object, a "t"
// beyond int64 nanoseconds...). "t" is taken from the number's text, exactly;
// more than 9 decimals are rounded to the nearest nanosecond.
// Each bad object, and each bad line, adds an issue. Quaternions within
// kQuaternionNormTolerance of unit norm are renormalised.
std::optional<LogFrame> parse_frame_line(std::string_view line, std::uint32_t line_no,
                                         std::vector<LogIssue>& issues);

// Reads a whole log. Fails only if the file cannot be read; bad lines become
// issues. Blank lines are skipped silently. A frame whose t goes back in time
// is reported and skipped.
Expected<std::vector<LogFrame>> read_pose_log(const std::filesystem::path& file,
                                              std::vector<LogIssue>& issues);

// One line, without the trailing newline: t exactly (the fewest decimals of
// its nanoseconds, at least one), positions to 1e-6 m, quaternions to 1e-9.
std::string format_frame_line(const LogFrame& frame);

// The samples of a frame as the engine takes them (views into `frame`).
void to_samples(const LogFrame& frame, std::vector<PoseSample>& out);

}  // namespace sg::io
