#include "sg/bridge/euler.hpp"

#include <cmath>

namespace sg::bridge {
namespace {

struct Named {
  std::string_view name;
  EulerConvention convention;
};

constexpr Axis X = Axis::kX, Y = Axis::kY, Z = Axis::kZ;

constexpr Named kNamed[] = {
    {"coppeliasim", {{X, Y, Z}, true}},    {"rpy", {{X, Y, Z}, false}},
    {"extrinsic_xyz", {{X, Y, Z}, false}}, {"extrinsic_xzy", {{X, Z, Y}, false}},
    {"extrinsic_yxz", {{Y, X, Z}, false}}, {"extrinsic_yzx", {{Y, Z, X}, false}},
    {"extrinsic_zxy", {{Z, X, Y}, false}}, {"extrinsic_zyx", {{Z, Y, X}, false}},
    {"intrinsic_xyz", {{X, Y, Z}, true}},  {"intrinsic_xzy", {{X, Z, Y}, true}},
    {"intrinsic_yxz", {{Y, X, Z}, true}},  {"intrinsic_yzx", {{Y, Z, X}, true}},
    {"intrinsic_zxy", {{Z, X, Y}, true}},  {"intrinsic_zyx", {{Z, Y, X}, true}},
};

constexpr std::string_view kNames[] = {
    "coppeliasim",   "rpy",           "extrinsic_xyz", "extrinsic_xzy", "extrinsic_yxz",
    "extrinsic_yzx", "extrinsic_zxy", "extrinsic_zyx", "intrinsic_xyz", "intrinsic_xzy",
    "intrinsic_yxz", "intrinsic_yzx", "intrinsic_zxy", "intrinsic_zyx",
};
static_assert(std::size(kNames) == std::size(kNamed));

using Quat = std::array<double, 4>;  // x, y, z, w

// a ⊗ b: the rotation b first, then a (both as seen from the same frame).
Quat multiply(const Quat& a, const Quat& b) noexcept {
  return {a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
          a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
          a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
          a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2]};
}

Quat elemental(Axis axis, double angle) noexcept {
  Quat q{0, 0, 0, std::cos(angle / 2)};
  q[static_cast<std::size_t>(axis)] = std::sin(angle / 2);
  return q;
}

}  // namespace

std::optional<EulerConvention> euler_convention_named(std::string_view name) noexcept {
  for (const Named& n : kNamed) {
    if (n.name == name) return n.convention;
  }
  return std::nullopt;
}

std::span<const std::string_view> euler_convention_names() noexcept { return kNames; }

std::array<double, 4> quaternion_from_euler(const EulerConvention& convention, double about_x, double about_y,
                                            double about_z) noexcept {
  const double angles[3] = {about_x, about_y, about_z};
  const Quat q1 = elemental(convention.order[0], angles[static_cast<std::size_t>(convention.order[0])]);
  const Quat q2 = elemental(convention.order[1], angles[static_cast<std::size_t>(convention.order[1])]);
  const Quat q3 = elemental(convention.order[2], angles[static_cast<std::size_t>(convention.order[2])]);
  // Intrinsic a1-a2-a3 is R_a1 R_a2 R_a3; extrinsic is the reverse product.
  Quat q = convention.intrinsic ? multiply(multiply(q1, q2), q3) : multiply(multiply(q3, q2), q1);
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (double& c : q) c /= n;
  return q;
}

}  // namespace sg::bridge
