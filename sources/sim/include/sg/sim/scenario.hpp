// A scripted pick-and-place scenario as written in TOML (docs/SCENARIOS.md):
// a [scenario] table, [[object]] entries, then [[step]] entries. This layer
// checks form and values (types, ranges, NaN, unknown keys, quaternion norms)
// and keeps the line of every entry for later messages; it knows nothing of
// the cell: object types and grippers are checked by Player::create.
// Start-up code, not real-time: allocates.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "sg/expected.hpp"

namespace sg::sim {

inline constexpr double kDefaultRateHz = 100.0;
inline constexpr double kDefaultGraspRadiusM = 0.02;
inline constexpr std::uint64_t kDefaultSeed = 1;
// The cell a scenario plays in when it names none, relative to the scenario
// file: config/scenarios/ -> config/thesis_cell.toml.
inline constexpr std::string_view kDefaultCell = "../thesis_cell.toml";

struct ScenarioObject {
  std::string id;
  std::string type;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // bounding-box centre / tool point
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // unit
  bool closed = false;                                              // grippers: the flag at t = 0
  bool closed_given = false;  // `closed` was written (an error on non-grippers)
  double appear_at = 0;       // seconds; absent from frames before it
  bool appear_given = false;
  std::uint32_t line = 0;       // the [[object]] header
  std::uint32_t type_line = 0;  // the `type = ...` line
  std::uint32_t closed_line = 0;
  std::uint32_t appear_line = 0;
  // MuJoCo backend only (the kinematic player ignores them): kg, and the
  // sliding friction coefficient; unset: from [mujoco] density / friction.
  std::optional<double> mass;
  std::optional<double> friction;
};

enum class Action : std::uint8_t { kMove, kClose, kOpen, kWait };
const char* to_string(Action a) noexcept;

struct ScenarioStep {
  Action action = Action::kWait;
  std::string gripper;                            // empty: not named (the only gripper, if there is one)
  std::string label;                              // free text, quoted in messages
  std::optional<Eigen::Vector3d> position;        // move: `p`, absolute
  std::optional<Eigen::Vector3d> offset;          // move: `dp`, relative to the step's start
  std::optional<Eigen::Quaterniond> orientation;  // move: `q` or `rpy_deg`, absolute, unit
  double duration = 0;                            // move, wait: seconds, >= 0
  std::optional<double> at;                       // absolute start time, seconds
  std::uint32_t line = 0;                         // the [[step]] header
  std::uint32_t gripper_line = 0;                 // the `gripper = ...` line (0: not written)
};

// The optional [mujoco] table: how the MuJoCo backend models the scene
// (docs/SCENARIOS.md, MuJoCo backend). The kinematic player ignores it, but
// for physics_only, which it refuses.
inline constexpr double kDefaultTimestepS = 0.001;
inline constexpr double kDefaultDensityKgM3 = 700.0;  // beech wood, a toy block
inline constexpr double kDefaultFriction = 0.6;       // wood on wood
inline constexpr double kDefaultGripForceN = 10.0;
struct MujocoSettings {
  double timestep = kDefaultTimestepS;  // s; at most this, so that a frame is a whole number of steps
  double density = kDefaultDensityKgM3;  // kg/m^3, mass of objects without `mass`
  double friction = kDefaultFriction;    // sliding friction of objects without `friction`, and the table's
  double grip_force = kDefaultGripForceN;  // N, each finger's force limit
  bool physics_only = false;               // the scene means nothing without physics
  std::uint32_t line = 0;                  // the [mujoco] header (0: none)
  std::uint32_t physics_only_line = 0;
};

struct Scenario {
  std::filesystem::path source;  // the file it came from (as given)
  std::string name;              // default: the file's stem
  std::string description;
  std::filesystem::path cell;   // resolved against the scenario's directory
  std::uint32_t cell_line = 0;  // 0: the default cell
  double rate_hz = kDefaultRateHz;
  double table_z = 0;                          // metres, the table's top surface
  double grasp_radius = kDefaultGraspRadiusM;  // metres, tool point to object centre
  double noise_pos = 0;                        // metres, sigma per axis
  double noise_rot = 0;                        // radians, sigma per axis of a rotation vector
  double outliers_per_s = 0;                   // per object: samples off by outlier_m, a rate
  double outlier_m = 0.05;                     // metres, the size of an outlier's jump
  double dropout = 0;                          // per object and frame: the chance it is missing
  std::uint64_t seed = kDefaultSeed;
  std::vector<ScenarioObject> objects;  // in file order: the order of every frame
  std::vector<ScenarioStep> steps;      // in file order
  MujocoSettings mujoco;
};

// Reads and parses a scenario file. Errors are "file:line: what is wrong and
// what was expected", one a line when there are several.
Expected<Scenario> load_scenario(const std::filesystem::path& file);

// Same, from text. `source_name` appears in messages and is the base of the
// relative `cell` path.
Expected<Scenario> parse_scenario(std::string_view text, const std::filesystem::path& source_name);

// [roll, pitch, yaw] in degrees, fixed axes x, then y, then z:
// R = Rz(yaw) * Ry(pitch) * Rx(roll) (the ROS/URDF convention).
Eigen::Quaterniond quaternion_from_rpy_deg(double roll, double pitch, double yaw);

}  // namespace sg::sim
