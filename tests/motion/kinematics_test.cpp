#include "motion/motion_test_support.h"

#include "tryon/motion/kinematics.h"
#include "tryon/motion/rotation.h"

#include <tbb/task_arena.h>

#include <cmath>

using namespace tryon;
using namespace tryon::motion;

TEST_CASE("Kinematics: a hand-made chain, position channels on a joint, End Site", "[motion][kinematics]") {
  // Root at (1,2,3) turned 90 degrees about z; a child 2 along x whose own Yposition
  // channel replaces its OFFSET's y; a grandchild turned 90 about x; an End Site.
  const std::string text =
      "HIERARCHY\nROOT root\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
      "JOINT a\n{\nOFFSET 2 7 0\nCHANNELS 4 Yposition Zrotation Xrotation Yrotation\n"
      "JOINT b\n{\nOFFSET 0 0 1\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "End Site\n{\nOFFSET 0 1 0\n}\n}\n}\n}\n"
      "MOTION\nFrames: 2\nFrame Time: 0.1\n"
      "1 2 3 90 0 0 0.5 0 0 0 90 0 0\n"
      "0 0 0 0 0 0 7 0 0 0 0 0 0\n";
  const BvhMotion m = parse_bvh(text, "chain.bvh");
  const JointTrajectories fk = forward_kinematics(m);
  REQUIRE(fk.num_frames == 2);
  REQUIRE(fk.num_joints == 3);
  // Frame 0: root at (1,2,3), Rz(90) maps x->y, y->-x.
  REQUIRE((fk.position(0, 0) - Eigen::Vector3d(1, 2, 3)).norm() < 1e-12);
  // a: local translation (2, 0.5, 0) -> world (1,2,3) + Rz(90)(2,0.5,0) = (1-0.5, 2+2, 3).
  REQUIRE((fk.position(0, 1) - Eigen::Vector3d(0.5, 4, 3)).norm() < 1e-12);
  // b: a has no rotation, so b = a + Rz(90)(0,0,1) = a + (0,0,1).
  REQUIRE((fk.position(0, 2) - Eigen::Vector3d(0.5, 4, 4)).norm() < 1e-12);
  // End Site of b: Rz(90) Rx(90) (0,1,0) = Rz(90) (0,0,1) = (0,0,1).
  REQUIRE((end_site_position(m, fk, 0, 2) - Eigen::Vector3d(0.5, 4, 5)).norm() < 1e-12);
  // Frame 1 is the rest pose with a's y channel = its OFFSET's y.
  const RestPose rest = rest_pose(m);
  for (int j = 0; j < 3; ++j) REQUIRE((fk.position(1, j) - rest.p_joint[j]).norm() < 1e-12);
  REQUIRE((rest.p_end_site[2] - Eigen::Vector3d(2, 8, 1)).norm() < 1e-12);
  REQUIRE(std::isnan(rest.p_end_site[0].x()));
  REQUIRE(local_translation(m, 0, 1) == Eigen::Vector3d(2, 0.5, 0));
}

TEST_CASE("Kinematics: bone lengths are the offsets in every frame of the real files", "[motion][kinematics][data]") {
  for (const auto& fx : test::bvh_fixtures()) {
    INFO(fx.label);
    const BvhMotion m = read_bvh(fx.path);
    const JointTrajectories fk = forward_kinematics(m);
    double worst = 0;
    for (int f = 0; f < m.num_frames; ++f)
      for (std::size_t j = 1; j < m.joints.size(); ++j) {
        const double length = (fk.position(f, j) - fk.position(f, m.joints[j].parent)).norm();
        worst = std::max(worst, std::abs(length - m.joints[j].offset.norm()));
        REQUIRE(std::abs(fk.orientation(f, j).norm() - 1.0) < 1e-12);
      }
    REQUIRE(worst < 1e-9);
    // The root follows its position channels.
    for (int f : {0, m.num_frames / 2, m.num_frames - 1})
      REQUIRE((fk.position(f, 0) - Eigen::Vector3d(m.value(f, 0), m.value(f, 1), m.value(f, 2))).norm() == 0);
  }
}

TEST_CASE("Kinematics: one thread and many give the same bits", "[motion][kinematics][data]") {
  const auto fixtures = test::bvh_fixtures();
  if (fixtures.empty()) return;
  const BvhMotion m = read_bvh(fixtures.front().path);
  JointTrajectories one;
  tbb::task_arena arena(1);
  arena.execute([&] { one = forward_kinematics(m); });
  const JointTrajectories many = forward_kinematics(m);
  REQUIRE(one.p_world.size() == many.p_world.size());
  for (std::size_t i = 0; i < one.p_world.size(); ++i) {
    REQUIRE(one.p_world[i] == many.p_world[i]);
    REQUIRE(one.q_world[i].coeffs() == many.q_world[i].coeffs());
  }
}
