// The first-order low-pass behind the pose filter (pose_filter.hpp), and its
// noise gain, which the config loader's noise warnings use (cell_model.cpp)
// without the filter's dependence on SceneState. REAL-TIME safe.
#pragma once

#include <cmath>
#include <numbers>

#include "sg/cell_config.hpp"

namespace sg {

// The smoothing factor of a first-order low-pass at cutoff fc for a step dt.
inline double low_pass_alpha(double cutoff_hz, double dt_s) noexcept {
  const double tau = 1.0 / (2.0 * std::numbers::pi * cutoff_hz);
  return 1.0 / (1.0 + tau / dt_s);
}

// The noise gain of the filter at rest: the standard deviation of its
// output over that of white noise at its input, at the cutoff at rest
// (sqrt(alpha / (2 - alpha)) for a first-order low-pass).
inline double filter_noise_gain(const FilterConfig& config, double period_s) noexcept {
  const double alpha = low_pass_alpha(config.min_cutoff_hz, period_s);
  return std::sqrt(alpha / (2.0 - alpha));
}

}  // namespace sg
