// GeometryWorld: FCL behind one adapter (Drake's geometry/ idea). One FCL
// collision object per object slot, a dynamic AABB tree as broadphase, and
// the host services plugins use (surface distance, support contact). Nothing
// outside core/src/geometry includes FCL.
//
// Callers validate every pose before it gets here (finite, unit quaternion):
// FCL 0.7 aborts on NaN and answers wrongly on unnormalised rotations.
#pragma once

#include <cstdint>
#include <memory>

#include "sg/cell_model.hpp"
#include "sg/ids.hpp"
#include "sg/plugin.h"

namespace sg {

class GeometryWorld {
 public:
  // Allocates one FCL object per slot and registers all of them, parked far
  // away, so that an object appearing later costs no allocation. `margin` is
  // the broadphase reach: two objects are paired when their boxes, inflated
  // by margin/2 each, overlap.
  GeometryWorld(const CellModel& model, std::uint32_t capacity, double margin);
  ~GeometryWorld();
  GeometryWorld(const GeometryWorld&) = delete;
  GeometryWorld& operator=(const GeometryWorld&) = delete;

  // REAL-TIME from here on.
  // Binds slot i to its type's shape and places it; queued for the broadphase.
  void place(ObjectIndex i, TypeId type, const sg_object_view& pose) noexcept;
  // Takes slot i out of the cell: parked far away, paired with nothing,
  // until place() binds it again; queued for the broadphase.
  void remove(ObjectIndex i) noexcept;
  // Applies the queued placements to the broadphase.
  void commit() noexcept;
  // Close enough to interact (inflated boxes overlap).
  [[nodiscard]] bool near(ObjectIndex a, ObjectIndex b) const noexcept;
  // The placed objects near `a` (not `a` itself), at most `cap` of them.
  std::uint32_t near_objects(ObjectIndex a, ObjectIndex* out, std::uint32_t cap) const noexcept;
  // Surface distance, >= 0 (0 when touching or overlapping).
  std::int32_t surface_distance(ObjectIndex a, ObjectIndex b, double* out) const noexcept;
  // See sg_host.support_contact.
  sg_contact_status support_contact(const sg_object_view& upper, const sg_object_view& lower, double max_tilt,
                                    sg_support_contact* out) const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sg
