// plugin_support — what every sg plugin shares: re-checking its resolved
// parameter values in create (NOT real-time) and picking the create or destroy
// value of a threshold in evaluate (REAL-TIME). Header-only and internal to
// plugins/: each .so gets its own copy, so nothing here is part of the ABI.
#ifndef SG_PLUGINS_PLUGIN_SUPPORT_HPP
#define SG_PLUGINS_PLUGIN_SUPPORT_HPP

#include <sg/plugin.h>

#include <cmath>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
#include <cstdio>

namespace sg::plugins {

// NOT real-time. Writes one NUL-terminated sentence into err (when there is
// room); a host that passes no buffer gets the status alone.
#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
inline void write_error(char* err, std::size_t err_size, const char* format, ...) noexcept {
  if (err == nullptr || err_size == 0) return;
  va_list args;
  va_start(args, format);
  (void)std::vsnprintf(err, err_size, format, args);  // a longer message is cut to err_size
  va_end(args);
}

// NOT real-time. The host's config loader already checks count, range and
// create/destroy order against the specs; the plugin checks again so that a
// host that forgot (or a test calling create directly) gets SG_ERR_PARAM and a
// sentence, never a plugin running on values it cannot honour.
inline int32_t check_values(const char* plugin, const sg_param_spec* specs, uint32_t spec_count,
                            const sg_param_value* values, uint32_t value_count, char* err,
                            std::size_t err_size) noexcept {
  if (value_count != spec_count || (spec_count > 0 && values == nullptr)) {
    write_error(err, err_size, "%s: expected %u parameter values, got %u", plugin,
                static_cast<unsigned>(spec_count), static_cast<unsigned>(value_count));
    return SG_ERR_PARAM;
  }
  for (uint32_t i = 0; i < spec_count; ++i) {
    const sg_param_spec& spec = specs[i];
    const sg_param_value& value = values[i];
    if (!std::isfinite(value.create) || !std::isfinite(value.destroy)) {
      write_error(err, err_size, "%s: %s must be a finite number", plugin, spec.name);
      return SG_ERR_PARAM;
    }
    if (value.create < spec.min || value.create > spec.max || value.destroy < spec.min ||
        value.destroy > spec.max) {
      write_error(err, err_size, "%s: %s (create %g, destroy %g) must lie in [%g, %g]", plugin,
                  spec.name, value.create, value.destroy, spec.min, spec.max);
      return SG_ERR_PARAM;
    }
    const bool ordered = (spec.kind == SG_PARAM_UPPER && value.create <= value.destroy) ||
                         (spec.kind == SG_PARAM_LOWER && value.create >= value.destroy) ||
                         (spec.kind == SG_PARAM_NUMBER && value.create == value.destroy);
    if (!ordered) {
      write_error(err, err_size,
                  "%s: %s create value %g is looser than its destroy value %g (the create "
                  "threshold must be the strict one)",
                  plugin, spec.name, value.create, value.destroy);
      return SG_ERR_PARAM;
    }
  }
  return SG_OK;
}

// REAL-TIME. Only the two modes of sg_mode are meaningful.
inline bool is_mode(uint32_t mode) noexcept {
  return mode == SG_MODE_CREATE || mode == SG_MODE_DESTROY;
}

// A threshold resolved for both modes, indexed by sg_mode.
struct Threshold {
  double by_mode[2];

  // REAL-TIME. Precondition: is_mode(mode).
  double operator[](uint32_t mode) const noexcept { return by_mode[mode]; }
};

// NOT real-time (create). The create/destroy pair of a parameter as a Threshold,
// each value multiplied by `scale` (e.g. degrees to radians).
inline Threshold to_threshold(const sg_param_value& value, double scale = 1.0) noexcept {
  return Threshold{{value.create * scale, value.destroy * scale}};
}

// REAL-TIME. True when every one of the n values is finite.
inline bool all_finite(const double* v, std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

}  // namespace sg::plugins

#endif  // SG_PLUGINS_PLUGIN_SUPPORT_HPP
