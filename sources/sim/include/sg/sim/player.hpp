// The scenario player behind sg-sim (docs/SEMANTICS.md "Commands"): a kinematic simulation of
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

#include "sg/io/pose_log.hpp"
#include "sg/cell_config.hpp"
#include "sg/expected.hpp"
#include "sg/plugin.h"
#include "sg/sim/plan.hpp"
#include "sg/sim/scenario.hpp"

namespace sg::sim {

// The types of a loaded cell config.
std::vector<ObjectShape> type_geometry_of(const CellConfig& cell);

// Lowest and highest point of an object of this geometry at this pose
// (exact for every shape), in world z.
struct VerticalExtent {
  double z_min = 0;
  double z_max = 0;
};
VerticalExtent vertical_extent(const ObjectShape& geometry, const Eigen::Vector3d& position,
                               const Eigen::Quaterniond& orientation);

// The kinematic backend (sg-sim --backend kinematic, the default).
class Player final : public FrameSource {
 public:
  // Checks the scenario against the cell's types (every object's type exists,
  // steps name real grippers, a gripper's steps do not overlap in time, no
  // close of a closed gripper...) and plans every gripper's motion. The
  // scenario's rate, noise and seed are used as they are: apply command-line
  // overrides to it first. Errors are "file:line: ...", one a line.
  static Expected<Player> create(Scenario scenario, std::vector<ObjectShape> types);
  // The same, from a plan already made (Plan::create does the checks).
  static Player create(Plan plan);

  Player(Player&&) noexcept;
  Player& operator=(Player&&) noexcept;
  ~Player() override;

  [[nodiscard]] const Scenario& scenario() const noexcept override;
  [[nodiscard]] const Plan& plan() const noexcept;
  // The end of the last step, seconds (0 without steps).
  [[nodiscard]] double end_time() const noexcept override;
  // Frames at t = k / rate_hz for k = 0 .. frame_count() - 1, the last at or
  // just before end_time() (inclusive).
  [[nodiscard]] std::uint64_t frame_count() const noexcept override;
  [[nodiscard]] std::uint64_t frames_played() const noexcept override;
  [[nodiscard]] bool done() const noexcept override;

  // Advances to the next frame and writes it into `out` (reusing its
  // storage): every present object in scenario order, with noise applied.
  // Always true: kinematics cannot fail. Precondition: !done().
  bool next_frame(io::LogFrame& out) override;
  // Always empty.
  [[nodiscard]] const std::string& error() const noexcept override;

  // What happened that a scenario author may not have meant, in time order:
  // a close that grasped nothing, objects carried along on top of a grasped
  // one. One sentence each, "t=2.000 s: ...".
  [[nodiscard]] const std::vector<std::string>& notes() const noexcept override;

  // Every step's start and end, in scenario order.
  [[nodiscard]] const std::vector<StepTime>& timeline() const noexcept override;

 private:
  struct Impl;
  explicit Player(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace sg::sim
