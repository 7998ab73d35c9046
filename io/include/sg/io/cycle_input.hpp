// The frames of a pose log that fall into one cycle, merged into the one
// frame the engine takes, as the service's pose mailbox merges what arrives
// between two cycles (docs/SEMANTICS.md "Update cycle", "Objects that leave"):
// - the newest pose of each object wins; a gripper's open/closed flag that a
//   later pose leaves out is kept from the earlier one;
// - a removal drops the poses of that id earlier in the cycle and is passed
//   on (the engine takes removals before samples);
// - a pose after a removal, in a later frame or the same one, brings the id
//   back as a new object, of any type.
// Not real-time code: the offline evaluator's.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "sg/io/pose_log.hpp"
#include "sg/pose.hpp"

namespace sg::io {

class CycleInput {
 public:
  // Starts a new cycle: nothing pending.
  void clear();
  // Takes a frame due in this cycle, after those taken before it.
  void add(const LogFrame& frame);
  // Whether `id` has a pose pending in this cycle (after its last removal).
  [[nodiscard]] bool has_pose(std::string_view id) const;
  // Whether `id` is removed in this cycle and has not come back since.
  [[nodiscard]] bool removed_now(std::string_view id) const;
  // The merged frame at time t_ns: views into this object, valid until the
  // next clear() or add().
  [[nodiscard]] PoseFrame frame(std::int64_t t_ns);

 private:
  std::vector<LogObject> poses_;  // by first appearance this cycle; dropped ones have an empty id
  std::unordered_map<std::string, std::size_t> pose_of_;  // id -> index in poses_
  std::vector<std::string> removed_;                      // in the order listed, each once
  std::unordered_set<std::string> removed_set_;
  std::unordered_set<std::string> gone_;  // removed and not back since
  std::vector<PoseSample> samples_;
  std::vector<std::string_view> removed_views_;
};

}  // namespace sg::io
