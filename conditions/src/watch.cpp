#include "sg/conditions/watch.hpp"

namespace sg::cond {

// The conditions were checked against the model when parsed; this simple
// set needs nothing more of it.
WatchSet::WatchSet(const CellModel& /*model*/, std::size_t capacity) : capacity_(capacity) {}

Expected<std::uint32_t> WatchSet::add(std::string name, Condition condition) {
  for (const Watch& w : watches_) {
    if (w.used && w.name == name) return Error{"a watch named '" + name + "' exists already"};
  }
  if (size_ >= capacity_) {
    ++refused_;
    return Error{"the watch list is full (" + std::to_string(capacity_) + " watches)"};
  }
  std::uint32_t id = 0;
  while (id < watches_.size() && watches_[id].used) ++id;
  if (id == watches_.size()) watches_.emplace_back();
  Watch& w = watches_[id];
  w.used = true;
  w.name = std::move(name);
  w.relations.clear();
  for (const Node& n : condition.nodes) {
    if (n.kind == Node::Kind::kAtom) w.relations.insert(n.relation_id.value());
  }
  w.condition = std::move(condition);
  w.holds = false;
  ++size_;
  return id;
}

bool WatchSet::remove(std::uint32_t id) {
  if (id >= watches_.size() || !watches_[id].used) return false;
  watches_[id] = Watch{};
  --size_;
  return true;
}

std::size_t WatchSet::update(const Graph& graph, std::span<const RelationId> changed, bool objects_changed,
                             std::vector<WatchFlip>& flips) {
  std::size_t evaluated = 0;
  for (std::uint32_t id = 0; id < watches_.size(); ++id) {
    Watch& w = watches_[id];
    if (!w.used) continue;
    bool due = objects_changed;
    for (const RelationId r : changed) {
      if (due) break;
      due = w.relations.count(r.value()) != 0;
    }
    if (!due) continue;
    ++evaluated;
    const bool now = evaluate(w.condition, graph, 0).holds;
    if (now != w.holds) {
      w.holds = now;
      flips.push_back({id, now});
    }
  }
  return evaluated;
}

bool WatchSet::holds(std::uint32_t id) const { return watches_.at(id).holds; }
const std::string& WatchSet::name(std::uint32_t id) const { return watches_.at(id).name; }
const Condition& WatchSet::condition(std::uint32_t id) const { return watches_.at(id).condition; }
std::size_t WatchSet::size() const noexcept { return size_; }
std::size_t WatchSet::capacity() const noexcept { return capacity_; }
std::uint64_t WatchSet::refused() const noexcept { return refused_; }

}  // namespace sg::cond
