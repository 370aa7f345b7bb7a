#include "support/test_support.h"

#include "tryon/core/errors.h"
#include "tryon/motion/bvh.h"
#include "tryon/motion/kinematics.h"
#include "tryon/motion/rotation.h"

#include <cmath>
#include <random>
#include <sstream>

using namespace tryon;
using namespace tryon::motion;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Rotation matrices written out entry by entry (right-handed, column vectors).
Eigen::Matrix3d hand_built(Axis axis, double deg) {
  const double c = std::cos(deg * kPi / 180), s = std::sin(deg * kPi / 180);
  Eigen::Matrix3d R;
  switch (axis) {
    case Axis::X: R << 1, 0, 0, 0, c, -s, 0, s, c; break;
    case Axis::Y: R << c, 0, s, 0, 1, 0, -s, 0, c; break;
    case Axis::Z: R << c, -s, 0, s, c, 0, 0, 0, 1; break;
  }
  return R;
}

Eigen::Matrix3d hand_built(const EulerOrder& order, const Eigen::Vector3d& deg) {
  return hand_built(order[0], deg[0]) * hand_built(order[1], deg[1]) * hand_built(order[2], deg[2]);
}

double rotation_distance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return (a.toRotationMatrix() - b.toRotationMatrix()).cwiseAbs().maxCoeff();
}

}  // namespace

TEST_CASE("Rotations: every channel order against hand-built matrices", "[motion][rotation]") {
  REQUIRE(all_euler_orders().size() == 6);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-400, 400);
  for (const EulerOrder& order : all_euler_orders()) {
    INFO(to_string(order));
    for (int trial = 0; trial < 200; ++trial) {
      const Eigen::Vector3d deg(angle(rng), angle(rng), angle(rng));
      const Eigen::Quaterniond q = quaternion_from_euler_degrees(order, deg);
      REQUIRE(q.norm() == Approx(1.0).epsilon(1e-14));
      REQUIRE((q.toRotationMatrix() - hand_built(order, deg)).cwiseAbs().maxCoeff() < 1e-12);
    }
  }
  // The listed order is the order of the product: Z then X is not X then Z.
  // Rz(90) Rx(90) takes y to z; Rx(90) Rz(90) takes y to -x.
  const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
  const Eigen::Quaterniond zx = quaternion_from_euler_degrees({Axis::Z, Axis::X, Axis::Y}, {90, 90, 0});
  const Eigen::Quaterniond xz = quaternion_from_euler_degrees({Axis::X, Axis::Z, Axis::Y}, {90, 90, 0});
  REQUIRE((zx * y - Eigen::Vector3d::UnitZ()).norm() < 1e-15);
  REQUIRE((xz * y + Eigen::Vector3d::UnitX()).norm() < 1e-15);
  // Right-handed: +90 about z takes x to y.
  REQUIRE((axis_rotation_degrees(Axis::Z, 90) * Eigen::Vector3d::UnitX() - y).norm() < 1e-15);
}

TEST_CASE("Rotations: BVH channels are applied in the listed order", "[motion][rotation][bvh]") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-180, 180);
  for (const EulerOrder& order : all_euler_orders()) {
    INFO(to_string(order));
    const Eigen::Vector3d deg(angle(rng), angle(rng), angle(rng));
    std::ostringstream text;
    text.precision(17);
    text << "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3";
    for (Axis a : order) text << " " << static_cast<char>('X' + static_cast<int>(a)) << "rotation";
    text << "\nEnd Site\n{\nOFFSET 1 2 3\n}\n}\nMOTION\nFrames: 1\nFrame Time: 1\n"
         << deg[0] << " " << deg[1] << " " << deg[2] << "\n";
    const BvhMotion m = parse_bvh(text.str(), "order.bvh");
    const Eigen::Matrix3d expected = hand_built(order, deg);
    REQUIRE((local_rotation(m, 0, 0).toRotationMatrix() - expected).cwiseAbs().maxCoeff() < 1e-12);
    const JointTrajectories fk = forward_kinematics(m);
    REQUIRE((end_site_position(m, fk, 0, 0) - expected * Eigen::Vector3d(1, 2, 3)).norm() < 1e-12);
  }
}

TEST_CASE("Rotations: quaternion to Euler angles and back, gimbal lock included", "[motion][rotation]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-180, 180);
  std::uniform_real_distribution<double> middle(-89.9, 89.9);
  for (const EulerOrder& order : all_euler_orders()) {
    INFO(to_string(order));
    for (int trial = 0; trial < 300; ++trial) {
      Eigen::Vector3d deg(angle(rng), middle(rng), angle(rng));
      if (trial % 10 == 0) deg[1] = trial % 20 == 0 ? 90.0 : -90.0;  // gimbal lock
      if (trial % 10 == 1) deg = Eigen::Vector3d::Zero();
      const Eigen::Quaterniond q = quaternion_from_euler_degrees(order, deg);
      const Eigen::Vector3d back = euler_degrees_from_quaternion(q, order);
      REQUIRE(back[1] >= -90.0);
      REQUIRE(back[1] <= 90.0);
      REQUIRE(std::abs(back[0]) <= 180.0);
      REQUIRE(std::abs(back[2]) <= 180.0);
      REQUIRE(rotation_distance(quaternion_from_euler_degrees(order, back), q) < 1e-9);
      // Away from gimbal lock the angles themselves come back.
      if (std::abs(deg[1]) < 89) REQUIRE((back - deg).cwiseAbs().maxCoeff() < 1e-9);
      // -q is the same rotation.
      const Eigen::Quaterniond minus(-q.w(), -q.x(), -q.y(), -q.z());
      REQUIRE((euler_degrees_from_quaternion(minus, order) - back).cwiseAbs().maxCoeff() < 1e-9);
    }
  }
}

TEST_CASE("Rotations: order names", "[motion][rotation]") {
  REQUIRE(to_string(parse_euler_order("zxy")) == "ZXY");
  for (const EulerOrder& order : all_euler_orders()) REQUIRE(parse_euler_order(to_string(order)) == order);
  for (const char* bad : {"", "XY", "XXY", "XYZW", "ABC"})
    REQUIRE_THROWS_AS(parse_euler_order(bad), InvalidInput);
}
