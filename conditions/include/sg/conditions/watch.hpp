// Watches (docs/CONDITIONS.md "Watches"): named conditions the service keeps
// true or false as the graph changes, re-evaluating each only when a cycle
// changed a relation it names (or objects came or left), and saying which
// flipped. The conditions are compiled (evaluator.hpp) when added; update()
// is real-time after warm-up: no allocation, no lock, no system call.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sg/conditions/condition.hpp"
#include "sg/conditions/evaluator.hpp"
#include "sg/conditions/graph.hpp"
#include "sg/expected.hpp"

namespace sg::cond {

// A watch whose truth changed in an update, and its truth now. A watch's
// first evaluation (its first update after add) always gives one, true or
// false: the watcher learns where it starts.
struct WatchFlip {
  std::uint32_t watch;
  bool holds;
};

class WatchSet {
 public:
  // Room for `capacity` watches, allocated now. Not real-time.
  WatchSet(const CellModel& model, std::size_t capacity);

  // Not real-time. Adds a watch; an error when the set is full (counted in
  // refused()), the name is taken or empty, or the condition cannot be
  // compiled. The watch is evaluated at the next update(), whatever changed.
  // Its id is the lowest free one: an id is reused once its watch is removed.
  Expected<std::uint32_t> add(std::string name, Condition condition);
  // Not real-time. False if there is no such watch.
  bool remove(std::uint32_t id);

  // Real-time after warm-up, no allocation: re-evaluates only the watches
  // that use a relation in `changed` (all of them when `objects_changed`:
  // objects came or left, which can change what a variable or `not`/`forall`
  // ranges over), and the watches added since the last update, against
  // `graph`. Returns how many were evaluated; flips() says which of them
  // flipped.
  std::size_t update(const Graph& graph, std::span<const RelationId> changed, bool objects_changed);
  // The same, finer: told the cycle's changed triplets (numbered as
  // `graph`'s objects: StepResult::added and ::removed when the graph is
  // numbered as the state, Graph::of / sync_objects), it re-evaluates only
  // the watches with an atom that could read one of them (its relation, and
  // its ids where it names ids: on_top_of(cube_1, ?y) reads no triplet about
  // cube_2 on cube_3). Real-time after warm-up, no allocation.
  std::size_t update(const Graph& graph, std::span<const Triplet> added, std::span<const Triplet> removed,
                     bool objects_changed);
  // The watches whose truth the last update flipped (each once, in the order
  // evaluated), with their truth now; valid until the next update. The room
  // for them is the set's own, allocated with it: none is ever lost.
  [[nodiscard]] std::span<const WatchFlip> flips() const noexcept { return flips_; }

  // Its truth at the last update (false before its first).
  [[nodiscard]] bool holds(std::uint32_t id) const;
  // Whether an update has evaluated it yet.
  [[nodiscard]] bool evaluated(std::uint32_t id) const;
  [[nodiscard]] const std::string& name(std::uint32_t id) const;
  [[nodiscard]] const Condition& condition(std::uint32_t id) const;
  [[nodiscard]] std::optional<std::uint32_t> find(std::string_view name) const;
  [[nodiscard]] std::size_t size() const noexcept { return ids_.size(); }
  [[nodiscard]] std::size_t capacity() const noexcept { return watches_.size(); }
  // Watches refused because the set was full.
  [[nodiscard]] std::uint64_t refused() const noexcept { return refused_; }
  // ids of live watches, for listing, in the order they were added.
  [[nodiscard]] std::span<const std::uint32_t> ids() const noexcept { return ids_; }

 private:
  struct Watch {
    bool live = false;
    bool evaluated = false;
    bool holds = false;
    std::uint64_t stamp = 0;  // the update that last evaluated it
    std::string name;
    Condition condition;
    std::optional<Evaluator> evaluator;
    std::vector<RelationId> relations;
  };
  // An atom of a watch as a pattern over triplets: its relation's list
  // holds (watch, subject, object), ids as indices into names_, or kAny.
  static constexpr std::uint32_t kAny = UINT32_MAX;
  struct Pattern {
    std::uint32_t watch;
    std::uint32_t subject, object;
  };
  void evaluate(std::uint32_t id, const Graph& graph) noexcept;
  void begin(const Graph& graph) noexcept;
  void touched(const Graph& graph, const Triplet& t) noexcept;
  std::uint32_t name_index(const std::string& id);
  void resolve(const Graph& graph) noexcept;
  [[nodiscard]] std::uint32_t subject_of(const Pattern& p) const noexcept;

  std::vector<Watch> watches_;
  std::vector<std::vector<std::uint32_t>> by_relation_;  // per relation: the watches that name it
  std::vector<std::vector<Pattern>> patterns_;           // per relation: the atoms that name it
  std::vector<std::string> names_;                       // ids the watches name
  std::vector<std::uint32_t> resolved_;                  // their numbers in the graph (kAny: not in it)
  std::uint64_t resolved_version_ = 0;
  std::vector<std::uint32_t> ids_;                       // live, in the order added
  std::vector<std::uint32_t> fresh_;                     // not evaluated yet
  std::vector<WatchFlip> flips_;                         // the last update's; capacity() reserved
  std::uint64_t refused_ = 0, stamp_ = 0;
  std::size_t evaluated_ = 0;
};

}  // namespace sg::cond
