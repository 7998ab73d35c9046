// The scenario player behind sg-sim (SPEC §6): a kinematic simulation of
// grippers moving, closing and opening, and of the objects they carry.
//   - A gripper follows its steps: a move interpolates the tool point
//     linearly and the orientation by slerp over the step's duration.
//   - On close it grasps the nearest present, free, non-gripper object whose
//     centre is within the grasp radius of the tool point (or nothing), and
//     from then on carries it rigidly: the object keeps the gripper-relative
//     transform it had at the moment of closing. Objects resting on the
//     grasped one are carried along the same way (a lifted stack stays a
//     stack).
//   - On open it releases what it carries; each released object drops
//     straight down, keeping its orientation, until its lowest point rests on
//     the highest top under its footprint (another object's or the table's).
//   - Objects with appear_at are absent from frames before that time.
//   - Noise is measurement noise, added to the output only: it never changes
//     what is grasped or where things settle.
// Start-up and offline code, not real-time: allocates.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pose_log.hpp"
#include "sg/cell_config.hpp"
#include "sg/expected.hpp"
#include "sg/plugin.h"
#include "sg/sim/scenario.hpp"

namespace sg::sim {

// The geometry of one object type (a copy of the cell config's): the player
// needs it to know where objects' bottoms and tops are.
struct TypeGeometry {
  std::string name;
  sg_shape shape = SG_SHAPE_BOX;
  std::array<double, 3> dims{};  // as sg_object_view.dims (see sg/plugin.h)
  bool is_gripper = false;
};

// The types of a loaded cell config.
std::vector<TypeGeometry> type_geometry_of(const CellConfig& cell);

// Lowest and highest point of an object of this geometry at this pose
// (exact for every shape), in world z.
struct VerticalExtent {
  double z_min = 0;
  double z_max = 0;
};
VerticalExtent vertical_extent(const TypeGeometry& geometry, const Eigen::Vector3d& position,
                               const Eigen::Quaterniond& orientation);

// When a step runs, and what its author called it.
struct StepTime {
  double start = 0;
  double end = 0;
  std::string label;  // the step's `label`, or "" if it has none
};

class Player {
 public:
  // Checks the scenario against the cell's types (every object's type exists,
  // steps name real grippers, a gripper's steps do not overlap in time, no
  // close of a closed gripper...) and plans every gripper's motion. The
  // scenario's rate, noise and seed are used as they are: apply command-line
  // overrides to it first. Errors are "file:line: ...", one a line.
  static Expected<Player> create(Scenario scenario, std::vector<TypeGeometry> types);

  Player(Player&&) noexcept;
  Player& operator=(Player&&) noexcept;
  Player(const Player&) = delete;
  Player& operator=(const Player&) = delete;
  ~Player();

  [[nodiscard]] const Scenario& scenario() const noexcept;
  // The end of the last step, seconds (0 without steps).
  [[nodiscard]] double end_time() const noexcept;
  // Frames at t = k / rate_hz for k = 0 .. frame_count() - 1, the last at or
  // just before end_time() (inclusive).
  [[nodiscard]] std::uint64_t frame_count() const noexcept;
  [[nodiscard]] std::uint64_t frames_played() const noexcept;
  [[nodiscard]] bool done() const noexcept;

  // Advances to the next frame and writes it into `out` (reusing its
  // storage): every present object in scenario order, with noise applied.
  // Precondition: !done().
  void next_frame(io::LogFrame& out);

  // What happened that a scenario author may not have meant, in time order:
  // a close that grasped nothing, objects carried along on top of a grasped
  // one. One sentence each, "t=2.000 s: ...".
  [[nodiscard]] const std::vector<std::string>& notes() const noexcept;

  // Every step's start and end, in scenario order.
  [[nodiscard]] const std::vector<StepTime>& timeline() const noexcept;

 private:
  struct Impl;
  explicit Player(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace sg::sim
