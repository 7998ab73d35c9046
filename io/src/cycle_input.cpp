#include "sg/io/cycle_input.hpp"

namespace sg::io {

void CycleInput::clear() {
  poses_.clear();
  pose_of_.clear();
  removed_.clear();
  removed_set_.clear();
  gone_.clear();
}

void CycleInput::add(const LogFrame& frame) {
  // Removals first, as the engine takes them: an id both removed and posed
  // in one frame leaves and comes back.
  for (const std::string& id : frame.removed) {
    if (const auto it = pose_of_.find(id); it != pose_of_.end()) {
      poses_[it->second].id.clear();
      pose_of_.erase(it);
    }
    if (removed_set_.insert(id).second) removed_.push_back(id);
    gone_.insert(id);
  }
  for (const LogObject& o : frame.objects) {
    gone_.erase(o.id);
    const auto [it, fresh] = pose_of_.emplace(o.id, poses_.size());
    if (fresh) {
      poses_.push_back(o);
      continue;
    }
    LogObject& pending = poses_[it->second];
    const std::int8_t closed = o.closed >= 0 ? o.closed : pending.closed;
    pending = o;
    pending.closed = closed;
  }
}

bool CycleInput::has_pose(std::string_view id) const { return pose_of_.contains(std::string(id)); }

bool CycleInput::removed_now(std::string_view id) const { return gone_.contains(std::string(id)); }

PoseFrame CycleInput::frame(std::int64_t t_ns) {
  samples_.clear();
  for (const LogObject& o : poses_) {
    if (o.id.empty()) continue;  // dropped by a later removal
    samples_.push_back(PoseSample{o.id, o.type, o.p, o.q, o.closed});
  }
  removed_views_.assign(removed_.begin(), removed_.end());
  return PoseFrame{t_ns, samples_, removed_views_};
}

}  // namespace sg::io
