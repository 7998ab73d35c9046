#include "sg/conditions/watch.hpp"

#include <algorithm>

namespace sg::cond {

WatchSet::WatchSet(const CellModel& model, std::size_t capacity)
    : watches_(capacity), by_relation_(model.relations().size()), patterns_(model.relations().size()) {
  for (auto& list : by_relation_) list.reserve(capacity);
  ids_.reserve(capacity);
  fresh_.reserve(capacity);
  flips_.reserve(capacity);  // an update evaluates a watch once: at most one flip each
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
  for (const Node& n : w.condition.nodes) {
    if (n.kind != Node::Kind::kAtom || n.relation_id.value() >= patterns_.size()) continue;
    const auto side = [&](std::size_t i) {
      const std::size_t at = std::min<std::size_t>(i, n.args.size() - 1);  // an attribute: (x, a, x)
      return n.args[at].kind == Term::Kind::kObject ? name_index(n.args[at].name) : kAny;
    };
    const Pattern p{id, side(0), side(1)};
    auto& list = patterns_[n.relation_id.value()];
    if (std::none_of(list.begin(), list.end(), [&](const Pattern& q) {
          return q.watch == p.watch && q.subject == p.subject && q.object == p.object;
        })) {
      list.push_back(p);
    }
  }
  resolved_version_ = 0;  // names may have come: resolve again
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
  for (auto& list : patterns_) {
    list.erase(std::remove_if(list.begin(), list.end(), [id](const Pattern& p) { return p.watch == id; }), list.end());
  }
  ids_.erase(std::remove(ids_.begin(), ids_.end(), id), ids_.end());
  fresh_.erase(std::remove(fresh_.begin(), fresh_.end(), id), fresh_.end());
  w = Watch{};
  return true;
}

void WatchSet::evaluate(std::uint32_t id, const Graph& graph) noexcept {
  Watch& w = watches_[id];
  if (w.stamp == stamp_) return;
  w.stamp = stamp_;
  const bool now = w.evaluator->holds(graph);
  ++evaluated_;
  if (!w.evaluated || now != w.holds) flips_.push_back(WatchFlip{id, now});
  w.holds = now;
  w.evaluated = true;
}

std::uint32_t WatchSet::name_index(const std::string& id) {
  const auto it = std::find(names_.begin(), names_.end(), id);
  if (it != names_.end()) return static_cast<std::uint32_t>(it - names_.begin());
  names_.push_back(id);
  resolved_.push_back(kAny);
  return static_cast<std::uint32_t>(names_.size() - 1);
}

void WatchSet::begin(const Graph& graph) noexcept {
  ++stamp_;
  evaluated_ = 0;
  flips_.clear();
  for (const std::uint32_t id : fresh_) evaluate(id, graph);
  fresh_.clear();
}

std::uint32_t WatchSet::subject_of(const Pattern& p) const noexcept {
  return p.subject == kAny ? kAny : resolved_[p.subject];
}

void WatchSet::touched(const Graph& graph, const Triplet& t) noexcept {
  if (t.relation.value() >= patterns_.size()) return;
  const std::uint32_t s = t.subject.value(), o = t.object.value();
  const auto& list = patterns_[t.relation.value()];
  // Sorted by subject (resolve()): the patterns about s, then those about any.
  const auto by_subject = [this](const Pattern& p, std::uint32_t x) { return subject_of(p) < x; };
  for (auto it = std::lower_bound(list.begin(), list.end(), s, by_subject); it != list.end() && subject_of(*it) == s; ++it) {
    if (it->object == kAny || resolved_[it->object] == o) evaluate(it->watch, graph);
  }
  for (auto it = std::lower_bound(list.begin(), list.end(), kAny, by_subject); it != list.end(); ++it) {
    if (it->object == kAny || resolved_[it->object] == o) evaluate(it->watch, graph);
  }
}

void WatchSet::resolve(const Graph& graph) noexcept {
  for (std::size_t i = 0; i < names_.size(); ++i) resolved_[i] = graph.find(names_[i]).value_or(kAny - 1);
  resolved_version_ = graph.objects_version();
  for (auto& list : patterns_) {  // in place: std::sort allocates nothing
    std::sort(list.begin(), list.end(),
              [this](const Pattern& a, const Pattern& b) { return subject_of(a) < subject_of(b); });
  }
}

std::size_t WatchSet::update(const Graph& graph, std::span<const Triplet> added, std::span<const Triplet> removed,
                             bool objects_changed) {
  begin(graph);
  if (objects_changed || graph.objects_version() != resolved_version_) {
    // Objects came or left: everything may read otherwise; and the ids the
    // watches name are numbered again.
    resolve(graph);
    for (const std::uint32_t id : ids_) evaluate(id, graph);
    return evaluated_;
  }
  for (const Triplet& t : added) touched(graph, t);
  for (const Triplet& t : removed) touched(graph, t);
  return evaluated_;
}

std::size_t WatchSet::update(const Graph& graph, std::span<const RelationId> changed, bool objects_changed) {
  begin(graph);
  if (objects_changed) {
    for (const std::uint32_t id : ids_) evaluate(id, graph);
  } else {
    for (const RelationId r : changed) {
      if (r.value() >= by_relation_.size()) continue;
      for (const std::uint32_t id : by_relation_[r.value()]) evaluate(id, graph);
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
