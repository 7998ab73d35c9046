// SceneState: everything about a running cell that changes — object slots,
// their poses and geometry, the triplet pool — sized once from a CellModel
// (Pinocchio's Model/Data split). Construction allocates (start-up); after
// it, step() allocates nothing.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "sg/cell_model.hpp"
#include "sg/ids.hpp"
#include "sg/plugin.h"
#include "sg/pose.hpp"
#include "sg/triplet_pool.hpp"

namespace sg {

struct Triplet;
struct Pending;
class GeometryWorld;  // FCL behind this name, in core/src/geometry
class PendingSet;     // core/src/engine/pending_set.hpp

// The pose filter's memory of one object (docs/SEMANTICS.md "Pose filter").
struct FilterState {
  bool primed = false;                        // a first sample has come
  bool holding_back = false;                  // the last sample jumped past the gate
  std::uint64_t last_cycle = 0;               // the cycle of the last accepted sample
  std::uint32_t samples = 0;                  // accepted since the last (re)start
  std::uint64_t held_cycle = 0;               // the cycle the held-back sample came
  std::array<double, 3> position{};           // filtered
  std::array<double, 4> orientation{0, 0, 0, 1};
  std::array<double, 3> velocity{};           // low-passed, m/s
  std::array<double, 3> spin{};               // low-passed angular velocity, rad/s
  std::array<double, 3> last_position{};      // the last accepted raw sample
  std::array<double, 4> last_orientation{0, 0, 0, 1};
  std::array<double, 3> held_position{};      // the sample held back
  std::array<double, 4> held_orientation{0, 0, 0, 1};
};

struct ObjectSlot {
  std::array<char, kMaxIdLength + 1> id{};
  TypeId type;
  sg_object_view view{};                     // the pose the graph was last evaluated at
  std::array<double, 4> orientation{0, 0, 0, 1};  // [x, y, z, w] of that pose
  std::uint64_t seen_cycle = 0;              // last cycle a sample came (duplicates)
  std::uint64_t changed_cycle = 0;           // last cycle it counted as changed
  std::uint64_t dirty_cycle = 0;             // last cycle its derived attributes were due
  std::uint64_t enters_cycle = 0;            // the cycle its triplets are first decided (docs/SEMANTICS.md "Dwell")
  FilterState filter;
  std::uint64_t appearance = 0;              // when it came (1, 2, ...): the stable print order
  bool live = false;                         // in the cell now (false: free, or left)
};

// How step() decides what to evaluate. kIncremental is the product
// (docs/SEMANTICS.md "Update cycle").
// kNaive is the thesis's algorithm taken literally, for benchmarks: every
// object counts as changed every cycle, and every admissible pair is
// evaluated, with no broadphase.
enum class EvaluationMode { kIncremental, kNaive };

class SceneState {
 public:
  // Allocates everything: object slots, geometry, broadphase, pool, scratch.
  explicit SceneState(const CellModel& model);
  ~SceneState();
  SceneState(const SceneState&) = delete;
  SceneState& operator=(const SceneState&) = delete;

  // Read access for tools. REAL-TIME safe.
  [[nodiscard]] std::uint64_t cycle() const noexcept { return cycle_; }
  // Objects in the cell now.
  [[nodiscard]] std::uint32_t object_count() const noexcept { return live_count_; }
  // Slots ever taken: every live object's index is below it (iterate up to
  // it and skip the slots that are not live()).
  [[nodiscard]] std::uint32_t slot_count() const noexcept { return slot_count_; }
  [[nodiscard]] bool live(ObjectIndex i) const noexcept { return objects_[i.value()].live; }
  // A slot keeps the id and type of the object that left it until the slot
  // is taken again, never in the cycle it was freed: the removals a step()
  // reports still name the object that left.
  [[nodiscard]] const ObjectSlot& object(ObjectIndex i) const noexcept { return objects_[i.value()]; }
  [[nodiscard]] std::string_view object_id(ObjectIndex i) const noexcept {
    return objects_[i.value()].view.id;
  }
  [[nodiscard]] std::optional<ObjectIndex> find_object(std::string_view id) const noexcept;
  [[nodiscard]] const TripletPool& triplets() const noexcept { return pool_; }
  // The services plugins get from the host (surface distance, support
  // contact, relation counts), bound to this state: what step() passes to
  // every evaluate, for tools that call a plugin themselves (sg plugin-check).
  [[nodiscard]] const sg_host& host() const noexcept { return host_; }

  // The period the cell is stepped at (by default the config's
  // [cell].period_ms): dwells count whole cycles of it, ceil(dwell / period).
  // Start-up: call before the first step().
  void set_period_ns(std::int64_t period_ns) noexcept;
  [[nodiscard]] std::int64_t period_ns() const noexcept { return period_ns_; }
  // The cycles a relation's test must hold (or fail) before its triplet
  // changes: 0 changes it in the cycle the test decides.
  [[nodiscard]] std::uint32_t dwell_cycles(RelationId r) const noexcept { return dwell_cycles_[r.value()]; }
  // The cycles a new object waits before its triplets are decided: the
  // longest dwell of the cell (0 without dwells).
  [[nodiscard]] std::uint32_t entry_cycles() const noexcept { return entry_cycles_; }
  // Triplets waiting out their dwell now.
  [[nodiscard]] std::uint32_t pending_count() const noexcept;

  void set_mode(EvaluationMode mode) noexcept { mode_ = mode; }
  [[nodiscard]] EvaluationMode mode() const noexcept { return mode_; }

  // The stable order of triplets (docs/SEMANTICS.md "Output order"): by
  // subject in order of appearance, its attributes before its relations,
  // then by relation (plugin order), then by object in order of appearance.
  // REAL-TIME safe.
  [[nodiscard]] bool stable_less(const Triplet& a, const Triplet& b) const noexcept;
  // stable_less as a function object, for std::sort and ordered sets.
  struct StableOrder {
    const SceneState* state;
    bool operator()(const Triplet& a, const Triplet& b) const noexcept { return state->stable_less(a, b); }
  };
  [[nodiscard]] StableOrder stable_order() const noexcept { return StableOrder{this}; }

  // The whole graph in the stable order. NOT real-time (appends to `out`).
  void snapshot(std::vector<Triplet>& out) const;

 private:
  friend struct StepEngine;

  ObjectIndex insert_object(std::string_view id, TypeId type) noexcept;
  // Frees a live object's slot (its triplets must be gone): off the id index
  // now, taken again from the next cycle on.
  void release_object(ObjectIndex i) noexcept;
  // Slots freed in earlier cycles become free to take.
  void recycle_released() noexcept;
  std::uint64_t id_bucket(std::string_view id) const noexcept;
  [[nodiscard]] bool valid_object(std::uint32_t i) const noexcept { return i < slot_count_ && objects_[i].live; }

  const CellModel* model_;
  EvaluationMode mode_ = EvaluationMode::kIncremental;
  std::uint64_t cycle_ = 0;
  std::uint32_t slot_count_ = 0;   // slots ever taken
  std::uint32_t live_count_ = 0;   // objects in the cell
  std::uint64_t appearances_ = 0;  // objects that ever came
  std::vector<ObjectSlot> objects_;
  std::vector<std::uint32_t> free_slots_;      // reusable now (a stack)
  std::vector<std::uint32_t> released_slots_;  // freed this cycle: reusable from the next
  std::vector<std::uint32_t> id_index_;  // open addressing over the live objects' ids
  TripletPool pool_;
  std::unique_ptr<GeometryWorld> geometry_;
  std::unique_ptr<PendingSet> pending_;  // triplets waiting out their dwell
  std::int64_t period_ns_ = 0;
  std::array<std::uint32_t, kMaxRelations> dwell_cycles_{};
  std::uint32_t entry_cycles_ = 0;
  sg_host host_{};

  // Scratch for one cycle, sized at construction.
  std::vector<ObjectIndex> changed_;
  std::vector<ObjectIndex> dirty_;
  std::vector<Triplet> added_;
  std::vector<Triplet> removed_;
  std::vector<ObjectIndex> near_;  // broadphase candidates of one object
  std::vector<Pending> due_;       // pending triplets whose dwell ends this cycle
  std::vector<ObjectIndex> entering_;  // new objects whose triplets are not decided yet
  std::vector<ObjectIndex> held_;      // objects whose last sample the filter's gate held back
};

}  // namespace sg
