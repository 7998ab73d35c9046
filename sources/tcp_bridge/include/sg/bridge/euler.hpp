// Euler angles as a TCP source sends them (one angle about each of x, y and
// z), turned into the unit quaternion [x, y, z, w] of docs/SEMANTICS.md "Model". Only
// Tait-Bryan conventions (three distinct axes): a proper-Euler convention
// (z-x-z, ...) repeats an axis and cannot be written as "an angle about x,
// about y, about z". docs/BRIDGE.md lists every name with its formula.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace sg::bridge {

enum class Axis : std::uint8_t { kX = 0, kY = 1, kZ = 2 };

// The order the three elemental rotations are applied in, and about which
// axes: extrinsic = about the fixed world axes, intrinsic = about the
// body's own axes as they move. Extrinsic a-b-c is the same rotation as
// intrinsic c-b-a (with each angle about the same-named axis).
//   extrinsic (a1, a2, a3): R = R_a3(θ_a3) · R_a2(θ_a2) · R_a1(θ_a1)
//   intrinsic (a1, a2, a3): R = R_a1(θ_a1) · R_a2(θ_a2) · R_a3(θ_a3)
struct EulerConvention {
  std::array<Axis, 3> order{Axis::kX, Axis::kY, Axis::kZ};
  bool intrinsic = false;
  friend bool operator==(const EulerConvention&, const EulerConvention&) = default;
};

// "extrinsic_xyz" ... "intrinsic_zyx" (the twelve orders of three distinct
// axes, extrinsic and intrinsic), and the aliases
//   "rpy"          = extrinsic_xyz: roll about world x, then pitch about
//                    world y, then yaw about world z (ROS, URDF, sg-sim's
//                    rpy_deg): R = Rz(yaw) Ry(pitch) Rx(roll);
//   "coppeliasim"  = intrinsic_xyz: CoppeliaSim's alpha, beta, gamma
//                    (sim.getObjectOrientation, PyRep's get_orientation):
//                    R = Rx(alpha) Ry(beta) Rz(gamma).
// nullopt for any other name.
std::optional<EulerConvention> euler_convention_named(std::string_view name) noexcept;

// Every accepted name, for messages and did-you-mean.
std::span<const std::string_view> euler_convention_names() noexcept;

// The quaternion [x, y, z, w] of the rotation given by the angle about x,
// about y and about z (radians), composed in `convention`'s order. Unit norm
// for finite angles; w >= 0 is not enforced. REAL-TIME safe (no allocation).
std::array<double, 4> quaternion_from_euler(const EulerConvention& convention, double about_x, double about_y,
                                            double about_z) noexcept;

}  // namespace sg::bridge
