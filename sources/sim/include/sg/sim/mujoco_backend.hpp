// The MuJoCo backend of sg-sim (--backend mujoco, docs/SCENARIOS.md "MuJoCo
// backend"): the same scenario files and the same Plan as the kinematic
// Player, played under gravity and contact.
//   - The model (mujoco_mjcf): a table plane at table_z; every object a body
//     with a free joint, its frame at the bounding-box centre (the pose the
//     log carries), its shape from the cell type (box half sizes, a cylinder,
//     a cone as a convex mesh, a sphere), its mass from [mujoco] density or
//     its own `mass`, its inertia computed for its shape; every gripper a
//     hand body with a free joint and two finger pads on slide joints along
//     the hand's y axis, closed by force-limited position actuators: a grasp
//     holds by friction alone.
//   - The hand is driven kinematically along the plan's tool-point
//     trajectory: before every physics step its pose and velocity are set to
//     the plan's (a MuJoCo mocap body would have the pose but no velocity,
//     and friction would then drag a grasped object backwards).
//   - Frames at the scenario's rate, a whole number of physics steps apart;
//     poses read from MuJoCo (w,x,y,z quaternions turned into the project's
//     x,y,z,w), then measurement noise as in the kinematic player.
//   - Deterministic: one thread, no randomness but the noise's seed.
// Start-up and offline code, not real-time: allocates.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sg/expected.hpp"
#include "sg/sim/plan.hpp"

namespace sg::sim {

// The gripper's fixed build (not scenario keys: a parallel gripper of a
// thesis-sized cell). Pads are boxes on the hand's ±y sides.
inline constexpr double kPadHalfX = 0.012;          // m, along the hand's x
inline constexpr double kPadHalfThickness = 0.004;  // m, along y
inline constexpr double kPadHalfZ = 0.012;          // m, along z
inline constexpr double kPadFriction = 1.2;         // rubber
inline constexpr double kFingerClearance = 0.015;   // m, open pad to the widest object's side
inline constexpr double kMinFingerOpening = 0.04;   // m, pad inner face to the tool point when open

// Mass, centre of mass (body frame, relative to the bounding-box centre) and
// principal moments of inertia (about the centre of mass, along the body
// axes) of a solid of this geometry.
struct MassProperties {
  double mass = 0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Vector3d inertia = Eigen::Vector3d::Zero();
};
// Volume in m^3 (0 for a point).
double solid_volume(const ObjectShape& geometry);
MassProperties mass_properties(const ObjectShape& geometry, double mass);

// How far each pad's inner face stands from the tool point when open: the
// widest non-gripper object's half width plus kFingerClearance, at least
// kMinFingerOpening.
double finger_opening(const Plan& plan);

// The MJCF of the plan's scene at t = 0. Errors: an object whose type MuJoCo
// cannot simulate (a point that is not a gripper), with the scenario's
// file:line.
Expected<std::string> mujoco_mjcf(const Plan& plan);

class MujocoPlayer final : public FrameSource {
 public:
  // Builds and compiles the model; a compile error comes back with the
  // scenario's file. Notes objects that start inside one another.
  static Expected<MujocoPlayer> create(Plan plan);

  MujocoPlayer(MujocoPlayer&&) noexcept;
  MujocoPlayer& operator=(MujocoPlayer&&) noexcept;
  ~MujocoPlayer() override;

  [[nodiscard]] const Scenario& scenario() const noexcept override;
  [[nodiscard]] double end_time() const noexcept override;
  [[nodiscard]] std::uint64_t frame_count() const noexcept override;
  [[nodiscard]] std::uint64_t frames_played() const noexcept override;
  [[nodiscard]] bool done() const noexcept override;
  // Steps the physics to the next frame time and writes the frame. False if
  // the physics diverged (a NaN, MuJoCo's bad-acceleration reset, an object
  // thrown faster than 20 m/s or more than 20 m away): error() names the
  // object and the time. No frame is written after a failure.
  bool next_frame(io::LogFrame& out) override;
  [[nodiscard]] const std::string& error() const noexcept override;
  [[nodiscard]] const std::vector<std::string>& notes() const noexcept override;
  [[nodiscard]] const std::vector<StepTime>& timeline() const noexcept override;

  // The physics step (s) and steps per frame actually used: the [mujoco]
  // timestep, shortened so that 1 / rate_hz is a whole number of steps.
  [[nodiscard]] double timestep() const noexcept;
  [[nodiscard]] int steps_per_frame() const noexcept;
  // The generated model, as compiled.
  [[nodiscard]] const std::string& mjcf() const noexcept;

 private:
  struct Impl;
  explicit MujocoPlayer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace sg::sim
