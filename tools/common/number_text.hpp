// Numbers as text for the pose log and the graph printers. Not real-time code.
#pragma once

#include <charconv>
#include <cmath>
#include <string>

namespace sg::io {

// Appends v in fixed notation with `decimals` digits after the point, as
// printf's %.*f does, at any magnitude (a double's fixed form can be 300+
// digits long: no buffer may cut it short). A value that is not finite is
// written as the pose log's readers expect it: NaN, Infinity, -Infinity.
inline void append_fixed(std::string& out, double v, int decimals) {
  if (std::isnan(v)) {
    out += "NaN";
    return;
  }
  if (std::isinf(v)) {
    out += v < 0 ? "-Infinity" : "Infinity";
    return;
  }
  char buf[400];  // sign + 309 integer digits + point + decimals (<= 17 used)
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  if (ec == std::errc()) out.append(buf, end);
}

inline std::string fixed_text(double v, int decimals) {
  std::string out;
  append_fixed(out, v, decimals);
  return out;
}

}  // namespace sg::io
