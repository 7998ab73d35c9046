#include "sg/conditions/watch.hpp"

#include <algorithm>

namespace sg::cond {

WatchSet::WatchSet(const CellModel& model, std::size_t capacity)
    : watches_(capacity), by_relation_(model.relations().size()) {
  for (auto& list : by_relation_) list.reserve(capacity);
  ids_.reserve(capacity);
  fresh_.reserve(capacity);
}

Expected<std::uint32_t> WatchSet::add(std::string name, Condition condition) {
  if (name.empty()) return Error{"a watch needs a name"};
  if (find(name)) return Error{"a watch named '" + name + "' is already set"};
  const auto free = std::find_if(watches_.begin(), watches_.end(), [](const Watch& w) { return !w.live; });
  if (free == watches_.end()) {
    ++refused_;
    return Error{"the watch set is full (" + std::to_string(watches_.size()) + " watches): '" + name + "' is refused"};
  }
  Expected<Evaluator> evaluator = Evaluator::compile(condition);
  if (!evaluator) return Error{"watch '" + name + "': " + evaluator.error().message};
  const auto id = static_cast<std::uint32_t>(free - watches_.begin());
  Watch& w = *free;
  w.live = true;
  w.evaluated = false;
  w.holds = false;
  w.stamp = 0;
  w.name = std::move(name);
  w.relations = condition.relations();
  w.condition = std::move(condition);
  w.evaluator.emplace(std::move(*evaluator));
  for (const RelationId r : w.relations) {
    if (r.value() < by_relation_.size()) by_relation_[r.value()].push_back(id);
  }
  ids_.push_back(id);
  fresh_.push_back(id);
  return id;
}

bool WatchSet::remove(std::uint32_t id) {
  if (id >= watches_.size() || !watches_[id].live) return false;
  Watch& w = watches_[id];
  for (const RelationId r : w.relations) {
    if (r.value() >= by_relation_.size()) continue;
    auto& list = by_relation_[r.value()];
    list.erase(std::remove(list.begin(), list.end(), id), list.end());
  }
  ids_.erase(std::remove(ids_.begin(), ids_.end(), id), ids_.end());
  fresh_.erase(std::remove(fresh_.begin(), fresh_.end(), id), fresh_.end());
  w = Watch{};
  return true;
}

void WatchSet::evaluate(std::uint32_t id, const Graph& graph, std::vector<WatchFlip>& flips) noexcept {
  Watch& w = watches_[id];
  if (w.stamp == stamp_) return;
  w.stamp = stamp_;
  const bool now = w.evaluator->holds(graph);
  ++evaluated_;
  if (!w.evaluated || now != w.holds) {
    if (flips.size() < flips.capacity()) {
      flips.push_back(WatchFlip{id, now});
    } else {
      ++dropped_;
    }
  }
  w.holds = now;
  w.evaluated = true;
}

std::size_t WatchSet::update(const Graph& graph, std::span<const RelationId> changed, bool objects_changed,
                             std::vector<WatchFlip>& flips) {
  ++stamp_;
  evaluated_ = 0;
  for (const std::uint32_t id : fresh_) evaluate(id, graph, flips);
  fresh_.clear();
  if (objects_changed) {
    for (const std::uint32_t id : ids_) evaluate(id, graph, flips);
  } else {
    for (const RelationId r : changed) {
      if (r.value() >= by_relation_.size()) continue;
      for (const std::uint32_t id : by_relation_[r.value()]) evaluate(id, graph, flips);
    }
  }
  return evaluated_;
}

bool WatchSet::holds(std::uint32_t id) const { return watches_.at(id).holds; }
bool WatchSet::evaluated(std::uint32_t id) const { return watches_.at(id).evaluated; }
const std::string& WatchSet::name(std::uint32_t id) const { return watches_.at(id).name; }
const Condition& WatchSet::condition(std::uint32_t id) const { return watches_.at(id).condition; }

std::optional<std::uint32_t> WatchSet::find(std::string_view name) const {
  for (const std::uint32_t id : ids_) {
    if (watches_[id].name == name) return id;
  }
  return std::nullopt;
}

}  // namespace sg::cond
