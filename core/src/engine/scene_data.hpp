// The engine's side of a SceneState: every field step() reads and writes,
// in one plain struct that only core/src includes. SceneState (the public
// face, core/include/sg/scene_state.hpp) owns one and gives read access to
// tools; step() (step.cpp) and the host services (host_services.cpp) work
// on it directly. Sized once at construction; nothing here allocates after.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "engine/pending_set.hpp"
#include "geometry/geometry_world.hpp"
#include "sg/cell_model.hpp"
#include "sg/plugin.h"
#include "sg/scene_state.hpp"
#include "sg/step.hpp"
#include "sg/triplet_pool.hpp"

namespace sg::engine {

struct SceneData {
  // Allocates everything: object slots, geometry, broadphase, pool, scratch.
  explicit SceneData(const CellModel& cell_model);

  // The one model of this state (step() takes it from here).
  const CellModel& model;
  EvaluationMode mode = EvaluationMode::kIncremental;
  std::uint64_t cycle = 0;
  std::uint32_t slot_count = 0;   // slots ever taken
  std::uint32_t live_count = 0;   // objects in the cell
  std::uint64_t appearances = 0;  // objects that ever came
  std::vector<ObjectSlot> objects;
  std::vector<std::uint32_t> free_slots;      // reusable now (a stack)
  std::vector<std::uint32_t> released_slots;  // freed this cycle: reusable from the next
  std::vector<std::uint32_t> id_index;  // open addressing over the live objects' ids
  TripletPool pool;
  std::unique_ptr<GeometryWorld> geometry;
  std::unique_ptr<PendingSet> pending;  // triplets waiting out their dwell
  std::int64_t period_ns = 0;
  std::array<std::uint32_t, kMaxRelations> dwell_cycles{};
  std::uint32_t entry_cycles = 0;
  sg_host host{};  // the host services bound to this state (host_services.hpp)

  // Scratch for one cycle, sized at construction.
  std::vector<ObjectIndex> changed;
  std::vector<ObjectIndex> dirty;
  std::vector<Triplet> added;
  std::vector<Triplet> removed;
  std::vector<ObjectIndex> near;     // broadphase candidates of one object
  std::vector<Pending> due;          // pending triplets whose dwell ends this cycle
  std::vector<ObjectIndex> entering;  // new objects whose triplets are not decided yet
  std::vector<ObjectIndex> held;      // objects whose last sample the filter's gate held back

  // The object table. REAL-TIME safe.
  [[nodiscard]] std::optional<ObjectIndex> find_object(std::string_view id) const noexcept;
  // A slot for a new object (invalid when the cell is full or the id too long).
  ObjectIndex insert_object(std::string_view id, TypeId type) noexcept;
  // Frees a live object's slot (its triplets must be gone): off the id index
  // now, taken again from the next cycle on.
  void release_object(ObjectIndex i) noexcept;
  // Slots freed in earlier cycles become free to take.
  void recycle_released() noexcept;
  [[nodiscard]] bool valid_object(std::uint32_t i) const noexcept { return i < slot_count && objects[i].live; }
  void set_period_ns(std::int64_t period) noexcept;

 private:
  [[nodiscard]] std::uint64_t id_bucket(std::string_view id) const noexcept;
};

}  // namespace sg::engine
