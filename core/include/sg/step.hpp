// The update cycle (thesis algorithms 2.1-2.6, docs/SEMANTICS.md "Update cycle"). One free function
// used by every tool: sg eval, sgd and sg-perf differ only in their clock and
// their I/O.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "sg/cell_model.hpp"
#include "sg/ids.hpp"
#include "sg/pose.hpp"
#include "sg/scene_state.hpp"

namespace sg {

struct Triplet {
  ObjectIndex subject;
  RelationId relation;
  ObjectIndex object;
  constexpr bool operator==(const Triplet&) const noexcept = default;
};

// The stable order in which tools print triplets: SceneState::stable_less.

// Where a plugin first failed in a cycle: the relation, the objects (object
// == subject for an attribute) and the negative status evaluate returned.
// Indexes, not names: the cycle path copies no string.
struct PluginErrorAt {
  RelationId relation;
  ObjectIndex subject;
  ObjectIndex object;
  std::int32_t status = 0;
};

// "plugin 'inside' (relation 'inside') on (part_3, tray_1): evaluate returned
// -3 (SG_ERR_STATE)": an error named as sg plugin-check names it. Not
// real-time (it builds a string); the ids are passed in because the objects
// may have left by the time a tool words it.
std::string plugin_error_text(const CellModel& model, const PluginErrorAt& at, std::string_view subject_id,
                              std::string_view object_id);

// Counters of one cycle. Nothing on the cycle path logs: it counts.
struct StepStats {
  std::uint32_t samples = 0;            // samples in the frame
  std::uint32_t changed_objects = 0;    // objects past the change thresholds
  std::uint32_t candidate_pairs = 0;    // pairs the broadphase found close enough
  std::uint32_t evaluations = 0;        // plugin evaluate calls
  std::uint32_t plugin_errors = 0;      // evaluate returned a negative status
  PluginErrorAt first_plugin_error;     // the first of them (when plugin_errors > 0)
  std::uint32_t pool_full = 0;          // triplets that did not fit the pool
  std::uint32_t change_overflow = 0;    // changes that did not fit the change list
  std::uint32_t objects_removed = 0;    // objects that left with the frame
  std::uint32_t removals_unknown = 0;   // removed ids that were not in the cell
  std::uint32_t pending = 0;            // triplets waiting out their dwell, after the cycle
  std::uint32_t pending_full = 0;       // changes made at once: no room to wait (capacity.triplets)
  std::uint32_t outliers_held = 0;      // samples the pose filter's gate held back
  std::array<std::uint32_t, static_cast<std::size_t>(SampleError::kCount)> rejected{};
  [[nodiscard]] std::uint32_t rejected_total() const noexcept;
};

struct StepResult {
  std::uint64_t cycle = 0;                 // 1 for the first step()
  bool changed = false;                    // the graph changed this cycle
  std::span<const Triplet> added;          // net changes, valid until the next step()
  std::span<const Triplet> removed;
  StepStats stats;
};

// REAL-TIME: noexcept, no allocation, no lock, no system call (after the
// SceneState's construction). Takes the newest pose of every object in
// `frame` (objects absent keep their last pose), detects change, prunes
// under destroy thresholds, creates under create thresholds for changed
// objects and pairs with a changed member close enough in the broadphase,
// and re-derives derived attributes wherever the relations under them moved.
// A relation with a dwell changes a triplet only once its test has passed
// (create) or failed (destroy) at every cycle over the dwell; until then the
// triplet is pending and its test is evaluated every cycle, moved or not
// (docs/SEMANTICS.md "Dwell"). The cell's rules are the state's model
// (SceneState::model()).
StepResult step(SceneState& state, const PoseFrame& frame) noexcept;

}  // namespace sg
