// A synthetic cell for sg-perf: N cubes and cones in towers of 1-3 and rows on
// a grid with free spots, and grippers that pick the top of a tower and place
// it on another tower's top or a free spot, over several cycles (approach,
// descend, close, lift, carry, lower, open, retreat). Each cycle a fraction F
// of the objects changes: the objects the grippers carry, plus objects nudged
// past the change threshold (a toggle of a couple of millimetres, as a jittery
// perception would report), so that about F*N objects change per cycle.
// Optional Gaussian noise on every published pose. Everything follows from the
// seed: two runs with the same options see the same frames, whatever the
// engine's mode or timing.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "options.hpp"
#include "sg/expected.hpp"
#include "sg/pose.hpp"

namespace sg::perf {

// Grippers for `objects` objects: one per `per_gripper`, at least one.
std::uint32_t gripper_count(const SceneOptions& scene) noexcept;

// The thesis cell's TOML text (config/thesis_cell.toml, embedded at build
// time) with [capacity] sized for the scene, and close_to set if asked.
// Not real-time.
Expected<std::string> synthetic_cell_config(const SceneOptions& scene);

class SyntheticCell {
 public:
  // Lays the scene out (allocates everything; start-up). `cube_height` and
  // `cone_height` come from the built cell model.
  SyntheticCell(const SceneOptions& options, double cube_height, double cone_height);

  // REAL-TIME (no allocation, no system call): moves the scene on by one
  // cycle and returns its frame, valid until the next call. The first call
  // gives every object.
  PoseFrame next_frame(std::int64_t t_ns) noexcept;

  [[nodiscard]] std::uint32_t object_count() const noexcept { return static_cast<std::uint32_t>(bodies_.size()); }
  [[nodiscard]] std::uint32_t gripper_count() const noexcept { return static_cast<std::uint32_t>(grippers_.size()); }
  [[nodiscard]] std::uint32_t cell_count() const noexcept { return static_cast<std::uint32_t>(cells_.size()); }
  [[nodiscard]] std::uint32_t tower_count() const noexcept { return towers_; }
  // Objects (not grippers) that moved in the last next_frame().
  [[nodiscard]] std::uint32_t moved_last() const noexcept { return moved_last_; }
  // Objects carried by a gripper in the last next_frame().
  [[nodiscard]] std::uint32_t carried_last() const noexcept { return carried_last_; }
  // Completed pick-and-place operations.
  [[nodiscard]] std::uint64_t placements() const noexcept { return placements_; }

 private:
  static constexpr std::uint32_t kMaxHeight = 3;
  static constexpr std::uint32_t kNone = UINT32_MAX;

  enum class Phase : std::uint8_t { kIdle, kApproach, kDescend, kClose, kLift, kCarry, kLower, kOpen, kRetreat };

  struct Body {
    std::array<double, 3> base{};   // resting position (bounding-box centre), without nudge
    std::array<double, 4> q{0, 0, 0, 1};
    double height = 0;
    bool cone = false;
    bool carried = false;
    bool nudged = false;           // offset by nudge_m along x
    std::uint64_t moved_cycle = 0;
  };
  struct Cell {
    double x = 0, y = 0;
    std::uint32_t height = 0;
    std::array<std::uint32_t, kMaxHeight> stack{};  // bottom first
    bool reserved = false;
  };
  struct Gripper {
    std::array<double, 3> position{};
    bool closed = false;
    Phase phase = Phase::kIdle;
    std::uint32_t step = 0, steps = 0;
    std::array<double, 3> from{}, to{};
    std::uint32_t at_cell = 0, source = kNone, target = kNone, carried = kNone;
    std::uint64_t moved_cycle = 0;
  };

  [[nodiscard]] std::array<double, 3> body_position(std::uint32_t i) const noexcept;
  [[nodiscard]] std::array<double, 3> hover(std::uint32_t cell) const noexcept;
  [[nodiscard]] double stack_top(std::uint32_t cell) const noexcept;
  [[nodiscard]] std::uint32_t random_cell_near(std::uint32_t cell, int radius) noexcept;
  bool choose_task(Gripper& g) noexcept;
  void begin(Gripper& g, Phase phase, std::array<double, 3> to, std::uint32_t steps) noexcept;
  void advance(Gripper& g) noexcept;
  void end_phase(Gripper& g) noexcept;
  void nudge(std::uint32_t count) noexcept;
  void publish() noexcept;
  void write_sample(std::size_t k, std::uint32_t id_index, std::string_view type, std::array<double, 3> p,
                    std::array<double, 4> q, std::int8_t closed) noexcept;

  SceneOptions options_;
  double cube_height_;
  double travel_z_;
  std::uint32_t grid_width_ = 1;
  std::uint32_t towers_ = 0;
  std::vector<Body> bodies_;
  std::vector<Cell> cells_;
  std::vector<Gripper> grippers_;
  std::vector<std::string> ids_;           // objects, then grippers; stable for the views
  std::vector<PoseSample> samples_;
  std::vector<std::uint32_t> nudge_order_; // a permutation, partly reshuffled each cycle
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  std::uint64_t cycle_ = 0;
  double budget_ = 0;                      // objects still to move, carried over between cycles
  std::uint32_t moved_last_ = 0, carried_last_ = 0;
  std::uint64_t placements_ = 0;
  std::size_t frame_size_ = 0;
};

}  // namespace sg::perf
