#include "motion/motion_test_support.h"

#include "tryon/core/errors.h"
#include "tryon/motion/kinematics.h"
#include "tryon/motion/retarget.h"

#include <tbb/task_arena.h>

// The body module's generated mannequin carries ground-truth joints of our skeleton.
#if __has_include("tryon/body/mannequin.h")
#include "tryon/body/mannequin.h"
#define TRYON_TEST_HAVE_MANNEQUIN 1
#endif

#include <cmath>
#include <random>

using namespace tryon;
using namespace tryon::motion;

namespace {

struct Target {
  std::string label;
  Skeleton skeleton;
};

std::vector<Target> targets() {
  std::vector<Target> t = {{"hand-built T-pose", test::tpose_mannequin()}};
  if (const auto base = test::find_data("makehuman/base.obj"))
    t.push_back({"MakeHuman joints", skeleton_from_makehuman(*base)});
#ifdef TRYON_TEST_HAVE_MANNEQUIN
  body::MannequinOptions o;
  o.target_faces = 1000;
  const body::Mannequin m = body::generate_mannequin(body::default_body_parameters(), o);
  t.push_back({"generated mannequin's ground-truth joints", parse_skeleton_json(body::joints_to_json(m), "mannequin")});
#endif
  return t;
}

RetargetedMotion retarget_auto(const BvhMotion& m, const Skeleton& s, const RetargetOptions& o = {}) {
  return retarget(m, s, automatic_joint_mapping(m, s), o);
}

Eigen::Vector3d bone(const Skeleton& s, int j) { return s.joints[j].position - s.joints[s.joints[j].parent].position; }

// Our joints whose bone (parent -> joint) continues the parent's chain (same side, or the spine).
std::vector<int> chain_bones(const Skeleton& s) {
  std::vector<int> out;
  for (int j = 1; j < s.num_joints(); ++j)
    if (s.joints[s.joints[j].parent].side == s.joints[j].side) out.push_back(j);
  return out;
}

std::vector<std::pair<std::string, BvhMotion>> sources() {
  std::vector<std::pair<std::string, BvhMotion>> out = {{"stick", parse_bvh(test::stick_figure_bvh(), "stick.bvh")}};
  for (const auto& fx : test::bvh_fixtures()) out.emplace_back(fx.label, read_bvh(fx.path));
  return out;
}

}  // namespace

TEST_CASE("Retarget: at the source's rest pose our bones point where our bind pose points",
          "[motion][retarget][data]") {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> angle(-170, 170);
  for (const auto& [label, source] : sources()) {
    for (const Target& target : targets()) {
      INFO(label << " onto " << target.label);
      const Eigen::Vector3d turn(angle(rng), angle(rng), angle(rng));
      const Eigen::Vector3d shift(3, -1, 20);
      const BvhMotion rest = test::rest_pose_motion(source, turn, shift);
      const RetargetedMotion r = retarget_auto(rest, target.skeleton);
      const SkeletonPoses poses = pose_skeleton(r);
      const Skeleton& s = target.skeleton;
      // Frame 0: exactly the bind pose, pelvis included.
      REQUIRE((poses.position(0, 0) - s.joints[0].position).norm() < 1e-9);
      // Frame 1: the whole bind pose turned by the root's rotation (in our axes) and moved.
      const Eigen::Quaterniond Q = r.conventions.to_ours *
                                   quaternion_from_euler_degrees({Axis::Z, Axis::X, Axis::Y}, turn) *
                                   r.conventions.to_ours.conjugate();
      REQUIRE((poses.position(1, 0) - (s.joints[0].position + r.root_scale * (r.conventions.to_ours * shift))).norm() <
              1e-9);
      for (int j = 1; j < s.num_joints(); ++j) {
        INFO("joint " << s.joints[j].name);
        const Eigen::Vector3d b = bone(s, j);
        const Eigen::Vector3d posed0 = poses.position(0, j) - poses.position(0, s.joints[j].parent);
        const Eigen::Vector3d posed1 = poses.position(1, j) - poses.position(1, s.joints[j].parent);
        REQUIRE((posed0.normalized() - b.normalized()).norm() < 1e-6);
        REQUIRE((posed1.normalized() - (Q * b).normalized()).norm() < 1e-6);
        REQUIRE(r.local(0, j).angularDistance(Eigen::Quaterniond::Identity()) < 1e-6);
      }
    }
  }
}

TEST_CASE("Retarget: CMU 01_03 keeps the feet below the knees and the head above the pelvis, bones rigid",
          "[motion][retarget][data]") {
  const auto path = test::find_system_file("/usr/share/assimp/models/BVH/01_03.bvh", "assimp-testmodels");
  if (!path) return;
  const BvhMotion source = read_bvh(*path);
  for (const Target& target : targets()) {
    INFO(target.label);
    const RetargetedMotion r = retarget_auto(source, target.skeleton);
    REQUIRE(r.num_frames == 4511);
    REQUIRE(r.mapping.num_mapped() == 20);
    const SkeletonPoses poses = pose_skeleton(r);
    const Skeleton& s = target.skeleton;
    const int head = s.find("head"), pelvis = s.find("pelvis");
    int violations = 0;
    double worst_length = 0;
    for (int f = 0; f < r.num_frames; ++f) {
      for (const char* side : {"l_", "r_"}) {
        const int knee = s.find(std::string(side) + "knee"), ankle = s.find(std::string(side) + "ankle");
        if (!(poses.position(f, ankle).y() < poses.position(f, knee).y())) ++violations;
      }
      if (!(poses.position(f, head).y() > poses.position(f, pelvis).y())) ++violations;
      for (int j = 1; j < s.num_joints(); ++j) {
        const double length = (poses.position(f, j) - poses.position(f, s.joints[j].parent)).norm();
        worst_length = std::max(worst_length, std::abs(length - bone(s, j).norm()));
      }
    }
    REQUIRE(violations == 0);
    REQUIRE(worst_length < 1e-9);
  }
}

TEST_CASE("Retarget: onto a skeleton made from the source's rest pose, our bones follow the source bones",
          "[motion][retarget][data]") {
  // Unmapped BVH joints in between (CMU's Neck1, LHipJoint) bend the source bone; our
  // bone must still take the direction of the segment between the mapped joints.
  for (const auto& [label, source] : sources()) {
    if (label == "Boxing_Toes") continue;  // spine_2 unmapped there: no skeleton of ours matches it
    INFO(label);
    const JointMapping map = automatic_joint_mapping(source);
    const RestPose rest = rest_pose(source);
    Skeleton s = human_skeleton();
    bool all_mapped = true;
    for (int j = 0; j < s.num_joints(); ++j) {
      if (map.source[j] < 0) {
        all_mapped = false;
        break;
      }
      s.joints[j].position = 0.01 * rest.p_joint[map.source[j]];  // y-up, +z facing sources
    }
    if (!all_mapped) continue;  // the stick figure has no toes
    s.has_positions = true;
    const RetargetedMotion r = retarget(source, s, map);
    const SkeletonPoses poses = pose_skeleton(r);
    const JointTrajectories fk = forward_kinematics(source);
    double worst = 0;
    for (int f = 0; f < source.num_frames; ++f)
      for (int j : chain_bones(s)) {
        const int p = s.joints[j].parent;
        const Eigen::Vector3d ours = poses.position(f, j) - poses.position(f, p);
        const Eigen::Vector3d theirs = fk.position(f, map.source[j]) - fk.position(f, map.source[p]);
        if (theirs.norm() < 1e-9) continue;  // CMU 131's lowerback sits on Hips: no direction
        worst = std::max(worst, (ours.normalized() - theirs.normalized()).norm());
      }
    REQUIRE(worst < 1e-9);
  }
}

TEST_CASE("Retarget: absolute rest alignment takes the source's bone directions, rest pose included",
          "[motion][retarget][data]") {
  RetargetOptions absolute;
  absolute.rest_alignment = RestAlignment::Absolute;
  for (const auto& [label, source] : sources()) {
    for (const Target& target : targets()) {
      INFO(label << " onto " << target.label);
      const JointMapping map = automatic_joint_mapping(source);
      const RetargetedMotion r = retarget(source, target.skeleton, map, absolute);
      const SkeletonPoses poses = pose_skeleton(r);
      const JointTrajectories fk = forward_kinematics(source);
      const Skeleton& s = target.skeleton;
      double worst = 0;
      const int step = std::max(1, source.num_frames / 200);
      const int l_hip = s.find("l_hip"), r_hip = s.find("r_hip");
      const bool hips_mapped = map.source[l_hip] >= 0 && map.source[r_hip] >= 0;
      for (int f = 0; f < source.num_frames; f += step)
        for (int j : chain_bones(s)) {
          const int p = s.joints[j].parent;
          if (map.source[j] < 0 || map.source[p] < 0) continue;
          // The pelvis's bone starts at the hips' midpoint, in ours and in the source.
          const bool from_hips = p == 0 && hips_mapped;
          const Eigen::Vector3d ours_start =
              from_hips ? Eigen::Vector3d(0.5 * (poses.position(f, l_hip) + poses.position(f, r_hip)))
                        : poses.position(f, p);
          const Eigen::Vector3d theirs_start =
              from_hips ? Eigen::Vector3d(0.5 * (fk.position(f, map.source[l_hip]) + fk.position(f, map.source[r_hip])))
                        : fk.position(f, map.source[p]);
          const Eigen::Vector3d ours = poses.position(f, j) - ours_start;
          const Eigen::Vector3d theirs = r.conventions.to_ours * (fk.position(f, map.source[j]) - theirs_start);
          if (theirs.norm() < 1e-9) continue;  // CMU 131's lowerback sits on Hips: no direction
          worst = std::max(worst, (ours.normalized() - theirs.normalized()).norm());
        }
      REQUIRE(worst < 1e-9);
    }
  }
  REQUIRE(parse_rest_alignment("absolute") == RestAlignment::Absolute);
  REQUIRE_THROWS_AS(parse_rest_alignment("tpose"), InvalidInput);
}

TEST_CASE("Retarget: a z-up copy of a motion gives the same result, and the root moves by the leg-length ratio",
          "[motion][retarget]") {
  // Rotations about x only (x is kept by the y-up -> z-up change) and a moving root.
  std::vector<std::vector<double>> frames;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> a(-60, 60);
  for (int f = 0; f < 30; ++f) {
    std::vector<double> row(54, 0.0);
    row[0] = 0.5 * f;
    row[1] = 92 - 0.2 * f;
    row[2] = 3.0 * f;
    for (int j = 0; j < 17; ++j) row[3 + 3 * j + 1] = a(rng);  // Z X Y: the X angle
    frames.push_back(row);
  }
  const BvhMotion y_up = parse_bvh(test::stick_figure_bvh(frames), "stick.bvh");
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  const BvhMotion z_up = test::rotate_axes(y_up, R);
  const Skeleton s = test::tpose_mannequin();
  const RetargetedMotion ry = retarget_auto(y_up, s);
  const RetargetedMotion rz = retarget_auto(z_up, s);
  REQUIRE(axis_name(rz.conventions.up) == "+z");
  for (std::size_t i = 0; i < ry.q_local.size(); ++i) REQUIRE(ry.q_local[i].angularDistance(rz.q_local[i]) < 1e-9);
  for (int f = 0; f < ry.num_frames; ++f) REQUIRE((ry.root_position[f] - rz.root_position[f]).norm() < 1e-12);
  // Forcing the wrong up axis changes the result.
  RetargetOptions wrong;
  wrong.conventions.up = UpAxis::PlusY;
  const RetargetedMotion rw = retarget_auto(z_up, s, wrong);
  REQUIRE((rw.root_position[29] - ry.root_position[29]).norm() > 0.1);

  // Root: bind pelvis + (our leg / source leg) * source displacement.
  const double their_leg = Eigen::Vector3d(0, -42, 1).norm() + Eigen::Vector3d(0, -40, -2).norm();
  const double our_leg = (s.joints[s.find("l_knee")].position - s.joints[s.find("l_hip")].position).norm() +
                         (s.joints[s.find("l_ankle")].position - s.joints[s.find("l_knee")].position).norm();
  REQUIRE(ry.root_scale == Approx(our_leg / their_leg).epsilon(1e-12));
  for (int f = 0; f <= 30; ++f) {
    const Eigen::Vector3d src(y_up.value(f, 0), y_up.value(f, 1), y_up.value(f, 2));
    REQUIRE((ry.root_position[f] - (s.joints[0].position + ry.root_scale * src)).norm() < 1e-12);
  }
  RetargetOptions scaled;
  scaled.root_scale = 0.5;
  REQUIRE(retarget_auto(y_up, s, scaled).root_position[2].z() == Approx(s.joints[0].position.z() + 0.5 * 3.0));
}

TEST_CASE("Retarget: the BVH of our skeleton plays back the same poses, whatever the thread count",
          "[motion][retarget][data]") {
  const auto fixtures = test::bvh_fixtures();
  std::vector<std::pair<std::string, BvhMotion>> inputs = {{"stick", parse_bvh(test::stick_figure_bvh(), "s.bvh")}};
  if (!fixtures.empty()) inputs.emplace_back(fixtures.front().label, read_bvh(fixtures.front().path));
  const Skeleton s = test::tpose_mannequin();
  for (const auto& [label, source] : inputs) {
    INFO(label);
    const RetargetedMotion r = retarget_auto(source, s);
    const SkeletonPoses poses = pose_skeleton(r);
    for (const EulerOrder& order : {EulerOrder{Axis::Z, Axis::X, Axis::Y}, EulerOrder{Axis::X, Axis::Y, Axis::Z}}) {
      const BvhMotion out = parse_bvh(bvh_to_string(retargeted_to_bvh(r, order)), "ours.bvh");
      REQUIRE(out.joints.size() == 20);
      REQUIRE(out.num_frames == source.num_frames);
      REQUIRE(out.frame_time == source.frame_time);
      REQUIRE(out.joints[0].name == "pelvis");
      REQUIRE(out.joints[0].offset == Eigen::Vector3d::Zero());
      int end_sites = 0;
      for (const BvhJoint& j : out.joints) end_sites += j.has_end_site;
      REQUIRE(end_sites == 5);
      const JointTrajectories fk = forward_kinematics(out);
      double worst = 0;
      for (int f = 0; f < out.num_frames; ++f)
        for (int j = 0; j < s.num_joints(); ++j)
          worst = std::max(worst, (fk.position(f, out.find_joint(s.joints[j].name)) - poses.position(f, j)).norm());
      REQUIRE(worst < 1e-9);
    }
    RetargetedMotion one;
    tbb::task_arena arena(1);
    arena.execute([&] { one = retarget_auto(source, s); });
    for (std::size_t i = 0; i < r.q_local.size(); ++i) REQUIRE(one.q_local[i].coeffs() == r.q_local[i].coeffs());
    REQUIRE(one.root_position == r.root_position);
  }
}

TEST_CASE("Retarget: what it refuses", "[motion][retarget]") {
  const BvhMotion m = parse_bvh(test::stick_figure_bvh(), "s.bvh");
  REQUIRE_THROWS_WITH(retarget_auto(m, human_skeleton()), Catch::Contains("no bind positions"));
  const Skeleton s = test::tpose_mannequin();
  JointMapping map = automatic_joint_mapping(m, s);
  map.source[0] = -1;
  REQUIRE_THROWS_WITH(retarget(m, s, map), Catch::Contains("'pelvis' is not mapped"));
  // No legs and no known unit: the root cannot be scaled.
  const BvhMotion legless = parse_bvh(test::tree_bvh({{"Hips", "", 0, 1e6, 0}, {"Spine", "Hips", 0, 1e6, 0},
                                                      {"Neck", "Spine", 0, 1e6, 0}, {"Head", "Neck", 0, 1e6, 0}}),
                                      "legless.bvh");
  REQUIRE_THROWS_WITH(retarget_auto(legless, s), Catch::Contains("cannot scale the root translation"));
  RetargetOptions given;
  given.conventions.unit_m = 1e-6;
  REQUIRE(retarget_auto(legless, s, given).root_scale == 1e-6);
}
