// Numbers as text, the one way sg writes them: in messages (`number_text`,
// as a user reads them), in the pose log and the graph printers
// (`append_fixed`, `fixed_text`). Not real-time code.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

namespace sg {

// v with at most `significant` significant digits and no trailing zeros, as
// printf's %g (and a default std::ostream) writes it: 0.05, 1e-07, 3.14159.
// 6 digits for messages; 12 where the text is read back as a number (the
// MuJoCo model) and a value must survive the trip. Not finite: nan, inf, -inf.
inline std::string number_text(double v, int significant = 6) {
  char buf[64];
  const int n = std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n < 64 ? n : 63)) : std::string();
}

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

}  // namespace sg
