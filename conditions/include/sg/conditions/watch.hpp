// Watches: conditions kept and re-evaluated as the graph changes, each
// evaluated again only when a relation it uses changed (or the objects
// did), with each change of its truth reported as a flip. sgd keeps the
// cell's watches in one (docs/DDS.md "Conditions and watches").
#pragma once

#include <cstdint>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "sg/conditions/condition.hpp"
#include "sg/conditions/evaluate.hpp"

namespace sg::cond {

struct WatchFlip {
  std::uint32_t watch;
  bool holds;
};

class WatchSet {
 public:
  WatchSet(const CellModel& model, std::size_t capacity);
  // Error when full (counted in refused()) or when the name is taken. A new
  // watch does not hold until an update() evaluates it.
  Expected<std::uint32_t> add(std::string name, Condition condition);
  bool remove(std::uint32_t id);
  // Re-evaluates the watches using a relation in `changed` (all when
  // objects_changed); appends flips; returns how many evaluated.
  std::size_t update(const Graph& graph, std::span<const RelationId> changed, bool objects_changed,
                     std::vector<WatchFlip>& flips);
  [[nodiscard]] bool holds(std::uint32_t id) const;
  [[nodiscard]] const std::string& name(std::uint32_t id) const;
  [[nodiscard]] const Condition& condition(std::uint32_t id) const;
  [[nodiscard]] std::size_t size() const noexcept;
  [[nodiscard]] std::size_t capacity() const noexcept;
  [[nodiscard]] std::uint64_t refused() const noexcept;

 private:
  struct Watch {
    bool used = false;
    std::string name;
    Condition condition;
    std::set<std::uint32_t> relations;  // RelationId values its atoms use
    bool holds = false;
  };
  std::size_t capacity_;
  std::vector<Watch> watches_;  // by id; removed ones are reused
  std::size_t size_ = 0;
  std::uint64_t refused_ = 0;
};

}  // namespace sg::cond
