// The per-object pose filter, before change detection (docs/SEMANTICS.md
// "Pose filter"): an outlier gate, then a One Euro filter (Casiez, Roussel
// and Vogel, "1€ Filter", CHI 2012) on position and orientation.
//
// Why this one: flicker comes from objects at rest (a cube on a cube, its
// contact gap wandering across a threshold with the noise), where a strong
// low-pass is what is wanted; delay matters for objects that move (grasp,
// carry, place), where a low-pass lags. The One Euro filter is a first-order
// low-pass whose cutoff rises with the object's own speed: strong at rest,
// nearly open in motion. It keeps no history beyond one pose and one speed,
// so it is a handful of arithmetic per sample and allocation-free. Its speed
// term is scaled by the declared noise, so that the noise itself (which looks
// like speed) barely opens it, whatever the noise level.
//
// Between the two: a sample further from the filtered pose than
// follow_sigma times the declared noise (6 sigma: 18 mm at 3 mm) is motion,
// not noise, and the filter follows it at once (a cube let go and landing,
// a fast start).
//
// The gate: a sample that jumps from the last accepted one by more than
// outlier_gate_m (or outlier_gate_deg) is held back; if the next sample
// agrees with it (within the gate), the object really moved and the filter
// restarts there, one sample late; if not, it was an outlier and is gone.
// If no sample of the object comes in the next cycle, the held one is taken
// too (step.cpp, confirm_held): a source that sends only what changed sends
// a move once.
// REAL-TIME safe: no allocation, no exception.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "engine/low_pass.hpp"
#include "sg/cell_config.hpp"
#include "sg/scene_state.hpp"

namespace sg {

enum class FilterResult { kAccepted, kHeldBack };

// Starts the filter afresh at (p, q): a first sample, or a jump taken.
inline void restart_filter(FilterState& f, const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                           std::uint64_t cycle) noexcept {
  f.primed = true;
  f.holding_back = false;
  f.last_cycle = cycle;
  f.position = {p.x(), p.y(), p.z()};
  f.last_position = f.position;
  f.orientation = {q.x(), q.y(), q.z(), q.w()};
  f.last_orientation = f.orientation;
  f.velocity = {0, 0, 0};
  f.spin = {0, 0, 0};
  f.samples = 1;
}

// Filters the sample (p, q) of an object in place. sigma_p, sigma_r: the
// type's declared noise (0: that part passes unfiltered, the gate still
// applies). `cycle` and `period_s` give the time since the last accepted
// sample. kHeldBack: the sample is held back (p, q are left as given, and
// the object keeps its pose).
inline FilterResult filter_pose(FilterState& f, const FilterConfig& config, double sigma_p, double sigma_r,
                                std::uint64_t cycle, double period_s, Eigen::Vector3d& p,
                                Eigen::Quaterniond& q) noexcept {
  using Eigen::Map;
  using Eigen::Quaterniond;
  using Eigen::Vector3d;
  auto quat = [](const std::array<double, 4>& a) { return Quaterniond(a[3], a[0], a[1], a[2]); };
  auto store = [](std::array<double, 4>& a, const Quaterniond& v) { a = {v.x(), v.y(), v.z(), v.w()}; };
  auto restart = [&] { restart_filter(f, p, q, cycle); };
  if (!f.primed) {
    restart();
    return FilterResult::kAccepted;
  }
  // The gate, against the last accepted raw sample (not the filtered pose,
  // which lags a moving object).
  const Vector3d last_p = Map<const Vector3d>(f.last_position.data());
  const Quaterniond last_q = quat(f.last_orientation);
  const double jump = (p - last_p).norm();
  const double turn = last_q.angularDistance(q);
  if ((config.outlier_gate_m > 0 && jump > config.outlier_gate_m) ||
      (config.outlier_gate_rad > 0 && turn > config.outlier_gate_rad)) {
    const bool agrees = f.holding_back &&
                        (p - Map<const Vector3d>(f.held_position.data())).norm() <= config.outlier_gate_m &&
                        quat(f.held_orientation).angularDistance(q) <= config.outlier_gate_rad;
    if (agrees) {  // two samples agree: the object moved, the filter follows at once
      restart();
      return FilterResult::kAccepted;
    }
    f.holding_back = true;
    f.held_cycle = cycle;
    Map<Vector3d>(f.held_position.data()) = p;
    store(f.held_orientation, q);
    return FilterResult::kHeldBack;
  }
  f.holding_back = false;

  const double dt = static_cast<double>(cycle - f.last_cycle) * period_s;
  f.last_cycle = cycle;
  Map<Vector3d>(f.last_position.data()) = p;
  store(f.last_orientation, q);
  const double alpha_speed = low_pass_alpha(config.speed_cutoff_hz, dt);
  // From a (re)start the filter begins as the running mean of the samples
  // so far, until the low-pass weighs the newest more: the first estimate
  // is not the first sample's error held for a whole time constant.
  if (f.samples < UINT32_MAX) ++f.samples;
  const double mean_weight = 1.0 / static_cast<double>(f.samples);

  if (sigma_p > 0) {
    Map<Vector3d> position(f.position.data());
    Map<Vector3d> velocity(f.velocity.data());
    velocity += alpha_speed * ((p - position) / dt - velocity);
    const double cutoff = config.min_cutoff_hz + config.beta * velocity.norm() / sigma_p;
    // Further from the estimate than noise goes: motion, followed at once.
    const bool follow = config.follow_sigma > 0 && (p - position).norm() > config.follow_sigma * sigma_p;
    position += (follow ? 1.0 : std::max(mean_weight, low_pass_alpha(cutoff, dt))) * (p - position);
    p = position;
  } else {
    Map<Vector3d>(f.position.data()) = p;
  }
  if (sigma_r > 0) {
    const Quaterniond filtered = quat(f.orientation);
    // The turn from the filtered orientation to the sample, as a rotation
    // vector per second (world frame).
    const Eigen::AngleAxisd delta(q * filtered.conjugate());
    const Vector3d turn_rate = delta.axis() * delta.angle() / dt;  // angle in [0, pi]
    Map<Vector3d> spin(f.spin.data());
    spin += alpha_speed * (turn_rate - spin);
    const double cutoff = config.min_cutoff_hz + config.beta * spin.norm() / sigma_r;
    const bool follow = config.follow_sigma > 0 && delta.angle() > config.follow_sigma * sigma_r;
    const Quaterniond next =
        follow ? q : filtered.slerp(std::max(mean_weight, low_pass_alpha(cutoff, dt)), q).normalized();
    store(f.orientation, next);
    q = next;
  } else {
    store(f.orientation, q);
  }
  return FilterResult::kAccepted;
}

}  // namespace sg
