// What both sg-sim backends share: the checked, planned scenario (every
// gripper's tool-point trajectory as a pure function of time, the close /
// open / appear events in time order, the frame times), the measurement
// noise added to every pose written, and the interface sg-sim's output loop
// drives (FrameSource). The kinematic Player and the MuJoCo backend both
// build on one Plan, so that a scenario moves its grippers identically on
// either.
// Start-up and offline code, not real-time: allocates.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "sg/cell_config.hpp"
#include "sg/io/pose_log.hpp"
#include "sg/expected.hpp"
#include "sg/sim/scenario.hpp"

namespace sg::sim {

// Events and frames closer than this are simultaneous: durations that sum to
// 2.0 in decimal may land on 2.0000000000000004 in binary.
inline constexpr double kTimeEpsilon = 1e-9;

// When a step runs, and what its author called it.
struct StepTime {
  double start = 0;
  double end = 0;
  std::string label;  // the step's `label`, or "" if it has none
};

// One move of a gripper: linear in position, slerp in orientation.
struct GripperSegment {
  double start = 0;
  double end = 0;
  Eigen::Vector3d p0, p1;
  Eigen::Quaterniond q0, q1;
};

enum class PlanEventKind : std::uint8_t { kAppear, kClose, kOpen };

struct PlanEvent {
  double t = 0;
  PlanEventKind kind = PlanEventKind::kAppear;
  std::size_t object = 0;  // the object appearing, or the gripper
  std::size_t order = 0;   // file order among events of equal time
};

struct PlannedObject {
  std::size_t type = 0;  // index into Plan::types()
  bool is_gripper = false;
  bool present_at_start = true;          // false: appears at an event
  std::vector<GripperSegment> segments;  // grippers: in time order, not overlapping
};

class Plan {
 public:
  // Checks the scenario against the cell's types (every object's type exists,
  // steps name real grippers, a gripper's steps do not overlap in time, no
  // close of a closed gripper...) and plans every gripper's motion. The
  // scenario's rate, noise and seed are used as they are: apply command-line
  // overrides to it first. Errors are "file:line: ...", one a line.
  static Expected<Plan> create(Scenario scenario, std::vector<ObjectShape> types);

  [[nodiscard]] const Scenario& scenario() const noexcept { return scenario_; }
  [[nodiscard]] const std::vector<ObjectShape>& types() const noexcept { return types_; }
  [[nodiscard]] const std::vector<PlannedObject>& objects() const noexcept { return objects_; }
  [[nodiscard]] const ObjectShape& geometry(std::size_t object) const { return types_[objects_[object].type]; }
  // Sorted by time; at equal times appearances first, then file order.
  [[nodiscard]] const std::vector<PlanEvent>& events() const noexcept { return events_; }
  [[nodiscard]] const std::vector<StepTime>& timeline() const noexcept { return timeline_; }
  // The end of the last step, seconds (0 without steps).
  [[nodiscard]] double end_time() const noexcept { return end_time_; }
  // Frames at t = k / rate_hz for k = 0 .. frame_count() - 1.
  [[nodiscard]] std::uint64_t frame_count() const noexcept { return frame_count_; }
  // Frame k's time as written: k · 1e9 / rate_hz nanoseconds, rounded to the
  // nearest (a tie up), from k alone and in integers, so nothing accumulates
  // and any log of the scenario carries the same times.
  [[nodiscard]] std::int64_t frame_time_ns(std::uint64_t k) const noexcept;
  // The same in seconds, for the motion (events and poses are planned in
  // seconds from 0, where a double is exact to far below a nanosecond).
  [[nodiscard]] double frame_time(std::uint64_t k) const noexcept {
    return static_cast<double>(frame_time_ns(k)) / 1e9;
  }

  // The tool point of gripper `object` at time t (its initial pose before its
  // first move, its last target after its last move).
  void tool_pose(std::size_t object, double t, Eigen::Vector3d& p, Eigen::Quaterniond& q) const;

 private:
  Scenario scenario_;
  std::vector<ObjectShape> types_;
  std::vector<PlannedObject> objects_;  // scenario.objects order
  std::vector<PlanEvent> events_;
  std::vector<StepTime> timeline_;
  double end_time_ = 0;
  std::uint64_t frame_count_ = 0;
};

// Measurement noise (docs/SCENARIOS.md, Noise): six standard normal draws per
// object whenever a sigma is non-zero, from one std::mt19937_64 seeded with
// the scenario's seed. Both backends draw in the same order.
class MeasurementNoise {
 public:
  MeasurementNoise(double sigma_pos, double sigma_rot, std::uint64_t seed);
  // The scenario's noise: Gaussian, outliers and dropouts.
  explicit MeasurementNoise(const Scenario& scenario);
  [[nodiscard]] bool active() const noexcept { return sigma_pos_ > 0 || sigma_rot_ > 0; }
  // Applies the noise to one object's sample; false: the sample is missing
  // from this frame (a dropout). Outliers and dropouts draw from a stream of
  // their own, so that turning them on leaves the Gaussian noise as it was.
  bool apply(Eigen::Vector3d& p, Eigen::Quaterniond& q);

 private:
  double sigma_pos_;
  double sigma_rot_;
  double outlier_chance_ = 0;  // per sample
  double outlier_m_ = 0;
  double dropout_ = 0;
  std::mt19937_64 rng_;
  std::mt19937_64 faults_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

// Fills one pose-log object: q written with w >= 0; `closed` < 0 for
// non-grippers.
void write_log_object(io::LogObject& out, const ScenarioObject& object, const Eigen::Vector3d& p,
                      const Eigen::Quaterniond& q, std::int8_t closed);

// What sg-sim's output loop drives: one frame after another.
class FrameSource {
 public:
  FrameSource() = default;
  FrameSource(const FrameSource&) = delete;
  FrameSource& operator=(const FrameSource&) = delete;
  virtual ~FrameSource() = default;

  [[nodiscard]] virtual const Scenario& scenario() const noexcept = 0;
  [[nodiscard]] virtual double end_time() const noexcept = 0;
  [[nodiscard]] virtual std::uint64_t frame_count() const noexcept = 0;
  [[nodiscard]] virtual std::uint64_t frames_played() const noexcept = 0;
  [[nodiscard]] virtual bool done() const noexcept = 0;
  // Advances to the next frame and writes it into `out` (reusing its
  // storage). False if the simulation failed (then error() says why and
  // `out` is not to be used). Precondition: !done().
  virtual bool next_frame(io::LogFrame& out) = 0;
  [[nodiscard]] virtual const std::string& error() const noexcept = 0;
  // What happened that a scenario author may not have meant, in time order,
  // "t=2.000 s: ...".
  [[nodiscard]] virtual const std::vector<std::string>& notes() const noexcept = 0;
  [[nodiscard]] virtual const std::vector<StepTime>& timeline() const noexcept = 0;

 protected:
  FrameSource(FrameSource&&) noexcept = default;
  FrameSource& operator=(FrameSource&&) noexcept = default;
};

}  // namespace sg::sim
