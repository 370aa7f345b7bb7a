#pragma once
// Euler angles as BVH writes them, and unit quaternions.
//
// Convention: the channel order is the order of the intrinsic rotations as
// listed, on column vectors. `Zrotation Xrotation Yrotation` with angles
// (a, b, c) means R = Rz(a) * Rx(b) * Ry(c): a point is first rotated about y
// by c, then about x by b, then about z by a (all about the parent's fixed
// axes read right to left, or about the moving axes read left to right).
// Angles are in degrees (BVH's unit), rotations right-handed.
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <string>

namespace tryon::motion {

enum class Axis : std::uint8_t { X = 0, Y = 1, Z = 2 };

/// Three distinct axes in channel order, e.g. {Z, X, Y} for "ZXY".
using EulerOrder = std::array<Axis, 3>;

/// The six orders, XYZ first, for loops in tests and tools.
const std::array<EulerOrder, 6>& all_euler_orders();

/// "ZXY" for {Z, X, Y}.
std::string to_string(const EulerOrder& order);

/// Parses "ZXY" (case-insensitive, three distinct letters); throws InvalidInput otherwise.
EulerOrder parse_euler_order(const std::string& text);

/// Unit quaternion of the rotation by `angle_deg` degrees about `axis`.
Eigen::Quaterniond axis_rotation_degrees(Axis axis, double angle_deg);

/// R = R_{order[0]}(angles_deg[0]) * R_{order[1]}(angles_deg[1]) * R_{order[2]}(angles_deg[2]),
/// as a unit quaternion. Any angles (no range restriction).
Eigen::Quaterniond quaternion_from_euler_degrees(const EulerOrder& order, const Eigen::Vector3d& angles_deg);

/// The inverse: angles (degrees) with quaternion_from_euler_degrees(order, result) equal to `q`
/// (q need not be normalised; q and -q give the same angles). The middle angle is in [-90, 90],
/// the others in [-180, 180]. At gimbal lock (middle angle +-90) only first +- last is defined;
/// the last angle is then (up to rounding) 0. The angles always reproduce the rotation to about
/// 1e-15; near gimbal lock the split between first and last angle is ill-conditioned.
Eigen::Vector3d euler_degrees_from_quaternion(const Eigen::Quaterniond& q, const EulerOrder& order);

}  // namespace tryon::motion
