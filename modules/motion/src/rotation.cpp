#include "tryon/motion/rotation.h"

#include "tryon/core/errors.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace tryon::motion {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
constexpr double kRadToDeg = 180.0 / kPi;

}  // namespace

const std::array<EulerOrder, 6>& all_euler_orders() {
  static const std::array<EulerOrder, 6> orders = {{{Axis::X, Axis::Y, Axis::Z},
                                                    {Axis::X, Axis::Z, Axis::Y},
                                                    {Axis::Y, Axis::X, Axis::Z},
                                                    {Axis::Y, Axis::Z, Axis::X},
                                                    {Axis::Z, Axis::X, Axis::Y},
                                                    {Axis::Z, Axis::Y, Axis::X}}};
  return orders;
}

std::string to_string(const EulerOrder& order) {
  std::string s;
  for (Axis a : order) s += static_cast<char>('X' + static_cast<int>(a));
  return s;
}

EulerOrder parse_euler_order(const std::string& text) {
  EulerOrder order{};
  bool seen[3] = {false, false, false};
  if (text.size() == 3) {
    bool ok = true;
    for (int i = 0; i < 3 && ok; ++i) {
      const int c = std::toupper(static_cast<unsigned char>(text[i])) - 'X';
      if (c < 0 || c > 2 || seen[c]) {
        ok = false;
      } else {
        seen[c] = true;
        order[i] = static_cast<Axis>(c);
      }
    }
    if (ok) return order;
  }
  throw InvalidInput("rotation order '" + text + "' is not a permutation of XYZ (e.g. ZXY)");
}

Eigen::Quaterniond axis_rotation_degrees(Axis axis, double angle_deg) {
  const double half = 0.5 * angle_deg * kDegToRad;
  const double s = std::sin(half);
  Eigen::Quaterniond q(std::cos(half), 0, 0, 0);
  q.vec()[static_cast<int>(axis)] = s;
  return q;
}

Eigen::Quaterniond quaternion_from_euler_degrees(const EulerOrder& order, const Eigen::Vector3d& angles_deg) {
  Eigen::Quaterniond q = axis_rotation_degrees(order[0], angles_deg[0]) *
                         axis_rotation_degrees(order[1], angles_deg[1]) *
                         axis_rotation_degrees(order[2], angles_deg[2]);
  q.normalize();
  return q;
}

Eigen::Vector3d euler_degrees_from_quaternion(const Eigen::Quaterniond& q, const EulerOrder& order) {
  const int i = static_cast<int>(order[0]);
  const int j = static_cast<int>(order[1]);
  const int k = static_cast<int>(order[2]);
  TRYON_ASSERT(i != j && j != k && i != k, "euler_degrees_from_quaternion needs three distinct axes");
  // s = +1 for the cyclic orders (XYZ, YZX, ZXY), where e_i x e_j = e_k.
  const double s = (j == (i + 1) % 3) ? 1.0 : -1.0;
  const Eigen::Quaterniond qn = q.normalized();
  const Eigen::Matrix3d R = qn.toRotationMatrix();
  // For R = R_i(a) R_j(b) R_k(c): R(i,k) = s sin b; R(j,k) = -s sin a cos b; R(k,k) = cos a cos b;
  // R(i,j) = -s cos b sin c; R(i,i) = cos b cos c. b from atan2 (well conditioned near +-90
  // degrees, unlike asin), a from column k, then c from what is left, R_k(c) = R_j(b)^T R_i(a)^T R,
  // so the three angles reproduce R even where a and c are ill-determined.
  const double cos_b = std::hypot(R(i, i), R(i, j));
  const double b = std::atan2(s * R(i, k), cos_b);
  double a = 0;
  if (cos_b > 1e-12) {
    a = std::atan2(-s * R(j, k), R(k, k));
  } else {
    // Gimbal lock: only a +- c is defined; take c = 0, then R = R_i(a) R_j(b) and
    // column j of R is (cos a) e_j + s (sin a) e_k.
    a = std::atan2(s * R(k, j), R(j, j));
  }
  const Eigen::Quaterniond rest = (axis_rotation_degrees(order[1], b * kRadToDeg).conjugate() *
                                   axis_rotation_degrees(order[0], a * kRadToDeg).conjugate() * qn);
  const Eigen::Matrix3d M = rest.toRotationMatrix();
  // R_k(c) e_i = cos c e_i + sin c (e_k x e_i), and e_k x e_i = s e_j.
  const double c = std::atan2(s * M(j, i), M(i, i));
  return Eigen::Vector3d(a, b, c) * kRadToDeg;
}

}  // namespace tryon::motion
