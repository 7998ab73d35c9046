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

namespace engine {
struct SceneData;  // core/src/engine/scene_data.hpp: the engine's side
}

class SceneState {
 public:
  // Allocates everything: object slots, geometry, broadphase, pool, scratch.
  explicit SceneState(const CellModel& model);
  ~SceneState();
  SceneState(const SceneState&) = delete;
  SceneState& operator=(const SceneState&) = delete;

  // The cell model this state was built from: the one step() uses.
  [[nodiscard]] const CellModel& model() const noexcept;

  // Read access for tools. REAL-TIME safe.
  [[nodiscard]] std::uint64_t cycle() const noexcept;
  // Objects in the cell now.
  [[nodiscard]] std::uint32_t object_count() const noexcept;
  // Slots ever taken: every live object's index is below it (iterate up to
  // it and skip the slots that are not live()).
  [[nodiscard]] std::uint32_t slot_count() const noexcept;
  [[nodiscard]] bool live(ObjectIndex i) const noexcept;
  // A slot keeps the id and type of the object that left it until the slot
  // is taken again, never in the cycle it was freed: the removals a step()
  // reports still name the object that left.
  [[nodiscard]] const ObjectSlot& object(ObjectIndex i) const noexcept;
  [[nodiscard]] std::string_view object_id(ObjectIndex i) const noexcept;
  [[nodiscard]] std::optional<ObjectIndex> find_object(std::string_view id) const noexcept;
  [[nodiscard]] const TripletPool& triplets() const noexcept;
  // The services plugins get from the host (surface distance, support
  // contact, relation counts), bound to this state: what step() passes to
  // every evaluate, for tools that call a plugin themselves (sg plugin-check).
  [[nodiscard]] const sg_host& host() const noexcept;

  // The period the cell is stepped at (by default the config's
  // [cell].period_ms): dwells count whole cycles of it, ceil(dwell / period).
  // Start-up: call before the first step().
  void set_period_ns(std::int64_t period_ns) noexcept;
  [[nodiscard]] std::int64_t period_ns() const noexcept;
  // The cycles a relation's test must hold (or fail) before its triplet
  // changes: 0 changes it in the cycle the test decides.
  [[nodiscard]] std::uint32_t dwell_cycles(RelationId r) const noexcept;
  // The cycles a new object waits before its triplets are decided: the
  // longest dwell of the cell (0 without dwells).
  [[nodiscard]] std::uint32_t entry_cycles() const noexcept;
  // Triplets waiting out their dwell now.
  [[nodiscard]] std::uint32_t pending_count() const noexcept;

  // Benchmarks only (sg-perf): the naive mode. Start-up: call before the
  // first step().
  void set_mode(EvaluationMode mode) noexcept;
  [[nodiscard]] EvaluationMode mode() const noexcept;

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

  // The engine's side (step(), the host services): a type only core/src
  // defines, so nothing outside the engine reads or writes through it.
  [[nodiscard]] engine::SceneData& data() noexcept { return *data_; }

 private:
  std::unique_ptr<engine::SceneData> data_;
};

}  // namespace sg
