// MakeHuman's own pose files (one frame on its default skeleton, z-up, decimetres,
// position channels on every joint) retargeted onto our skeleton made from its base
// mesh, compared with how MakeHuman itself poses that skeleton.
//
// The reference is written here from MakeHuman's loader, independently of our
// kinematics: MakeHuman reads each BVH joint's rotation channels as a rotation in
// world-aligned axes (its Skeleton::setPose conjugates it by the bone's rest frame,
// so the bone's world deformation is the parent's times this rotation), ignores
// position channels below the root, and applies the rotations to its own skeleton,
// whose joints are means of base-mesh vertices (rigs/default.mhskel), not the file's
// OFFSETs. A bone head h of bone b then goes to h'(b) = h'(parent) + D(parent) (h(b) -
// h(parent)) with D(b) = D(parent) M(b).
#include "motion/motion_test_support.h"

#include "tryon/motion/bvh.h"
#include "tryon/motion/joint_mapping.h"
#include "tryon/motion/kinematics.h"
#include "tryon/motion/retarget.h"
#include "tryon/motion/skeleton.h"

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

using namespace tryon;
using namespace tryon::motion;

namespace {

const char* kPoses[] = {"standing01", "standing02", "standing03", "fight02", "fly01"};

// Our joint -> the MakeHuman bone at whose head our MakeHuman skeleton puts it.
const std::map<std::string, std::string> kHeadOf = {
    {"pelvis", "spine05"},          {"spine_1", "spine03"},         {"spine_2", "spine02"},
    {"spine_3", "spine01"},         {"neck", "neck01"},             {"head", "head"},
    {"l_shoulder", "upperarm01.L"}, {"l_elbow", "lowerarm01.L"},    {"l_wrist", "wrist.L"},
    {"r_shoulder", "upperarm01.R"}, {"r_elbow", "lowerarm01.R"},    {"r_wrist", "wrist.R"},
    {"l_hip", "upperleg01.L"},      {"l_knee", "lowerleg01.L"},     {"l_ankle", "foot.L"},
    {"l_toe", "toe3-1.L"},          {"r_hip", "upperleg01.R"},      {"r_knee", "lowerleg01.R"},
    {"r_ankle", "foot.R"},          {"r_toe", "toe3-1.R"}};

std::vector<Eigen::Vector3d> obj_vertices(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<Eigen::Vector3d> v;
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("v ", 0) == 0) {
      std::istringstream s(line.substr(2));
      Eigen::Vector3d p;
      s >> p.x() >> p.y() >> p.z();
      v.push_back(p);
    }
  return v;
}

struct MakehumanSkeleton {
  std::vector<std::string> bones;  // parents first
  std::map<std::string, std::string> parent;
  std::map<std::string, Eigen::Vector3d> head;  // decimetres, y up
};

MakehumanSkeleton read_mhskel(const std::filesystem::path& path, const std::vector<Eigen::Vector3d>& vertices) {
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in);
  MakehumanSkeleton s;
  auto joint = [&](const std::string& name) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    const auto& indices = j.at("joints").at(name);
    for (int i : indices) sum += vertices.at(static_cast<std::size_t>(i));
    return Eigen::Vector3d(sum / static_cast<double>(indices.size()));
  };
  std::vector<std::string> pending;
  for (const auto& [name, bone] : j.at("bones").items()) {
    s.parent[name] = bone.at("parent").is_null() ? "" : bone.at("parent").get<std::string>();
    s.head[name] = joint(bone.at("head").get<std::string>());
    pending.push_back(name);
  }
  while (!pending.empty()) {  // parents first
    std::vector<std::string> later;
    for (const std::string& b : pending) {
      const std::string& p = s.parent[b];
      if (p.empty() || std::find(s.bones.begin(), s.bones.end(), p) != s.bones.end())
        s.bones.push_back(b);
      else
        later.push_back(b);
    }
    REQUIRE(later.size() < pending.size());
    pending = later;
  }
  return s;
}

Eigen::Matrix3d axis_rotation(int axis, double degrees) {
  return Eigen::AngleAxisd(degrees * M_PI / 180.0, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

// MakeHuman's posed bone heads (y up, decimetres; the root's translation left out).
std::map<std::string, Eigen::Vector3d> makehuman_posed_heads(const BvhMotion& pose, const MakehumanSkeleton& s) {
  Eigen::Matrix3d z_up_to_y_up;  // (x, y, z) -> (x, z, -y), as MakeHuman's convertFromZUp
  z_up_to_y_up << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  std::map<std::string, Eigen::Matrix3d> D;
  std::map<std::string, Eigen::Vector3d> posed;
  for (const std::string& b : s.bones) {
    Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
    const int j = pose.find_joint(b);
    if (j >= 0)
      for (std::size_t k = 0; k < pose.joints[j].channels.size(); ++k) {
        const Channel c = pose.joints[j].channels[k];
        if (is_rotation(c)) M = M * axis_rotation(axis_of(c), pose.value(0, pose.joints[j].first_channel + int(k)));
      }
    M = z_up_to_y_up * M * z_up_to_y_up.transpose();
    const std::string& p = s.parent.at(b);
    if (p.empty()) {
      D[b] = M;
      posed[b] = s.head.at(b);
    } else {
      D[b] = D[p] * M;
      posed[b] = posed[p] + D[p] * (s.head.at(b) - s.head.at(p));
    }
  }
  return posed;
}

double degrees_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

}  // namespace

TEST_CASE("MakeHuman poses: non-root position channels read as offsets added to OFFSET (they are 0)",
          "[motion][bvh][makehuman][data]") {
  TRYON_REQUIRE_DATA(standing, "makehuman/poses/standing01.bvh");
  BvhReadInfo info;
  const BvhMotion m = read_bvh(standing, {}, &info);
  REQUIRE(m.non_root_positions == PositionChannels::Relative);
  REQUIRE(info.non_root_positions_detected);
  REQUIRE(info.non_root_joints_with_positions > 100);
  // Read that way, every bone keeps its rest length; read as absolute, bones collapse.
  BvhReadOptions absolute;
  absolute.non_root_positions = PositionChannels::Absolute;
  const BvhMotion as_absolute = read_bvh(standing, absolute);
  REQUIRE(as_absolute.non_root_positions == PositionChannels::Absolute);
  const JointTrajectories fk = forward_kinematics(m), fk_absolute = forward_kinematics(as_absolute);
  const RestPose rest = rest_pose(m);
  double worst = 0, worst_absolute = 0;
  for (std::size_t j = 1; j < m.joints.size(); ++j) {
    const int p = m.joints[j].parent;
    const double length = (rest.p_joint[j] - rest.p_joint[p]).norm();
    worst = std::max(worst, std::abs((fk.position(0, int(j)) - fk.position(0, p)).norm() - length));
    worst_absolute =
        std::max(worst_absolute, std::abs((fk_absolute.position(0, int(j)) - fk_absolute.position(0, p)).norm() - length));
  }
  REQUIRE(worst < 1e-4);  // decimetres; the file has six decimals
  REQUIRE(worst_absolute > 1.0);  // decimetres: the reading that collapses the skeleton
}

TEST_CASE("MakeHuman poses: retargeted onto our MakeHuman skeleton, each limb and spine bone within 2 degrees "
          "of MakeHuman's own posing",
          "[motion][retarget][makehuman][data]") {
  TRYON_REQUIRE_DATA(base, "makehuman/base.obj");
  TRYON_REQUIRE_DATA(rig, "makehuman/rigs/default.mhskel");
  const Skeleton ours = skeleton_from_makehuman(base);
  const MakehumanSkeleton mh = read_mhskel(rig, obj_vertices(base));
  // Our bind joints are MakeHuman's bone heads (same mesh, metres against decimetres).
  for (const SkeletonJoint& j : ours.joints) REQUIRE((j.position - 0.1 * mh.head.at(kHeadOf.at(j.name))).norm() < 1e-9);

  for (const char* name : kPoses) {
    TRYON_REQUIRE_DATA(path, std::string("makehuman/poses/") + name + ".bvh");
    INFO(name);
    const BvhMotion pose = read_bvh(path);
    const JointMapping map = automatic_joint_mapping(pose, ours);
    REQUIRE(map.num_mapped() == ours.num_joints());
    const SkeletonPoses posed = pose_skeleton(retarget(pose, ours, map));
    const auto reference = makehuman_posed_heads(pose, mh);
    double worst_chain = 0, worst_branch = 0;
    for (int j = 1; j < ours.num_joints(); ++j) {
      const int p = ours.joints[j].parent;
      const Eigen::Vector3d our_bone = posed.position(0, j) - posed.position(0, p);
      const Eigen::Vector3d their_bone =
          reference.at(kHeadOf.at(ours.joints[j].name)) - reference.at(kHeadOf.at(ours.joints[p].name));
      const double angle = degrees_between(our_bone, their_bone);
      INFO(ours.joints[p].name << " -> " << ours.joints[j].name << ": " << angle << " degrees");
      // A bone that leaves its chain (pelvis -> hip, spine_3 -> shoulder) has no joint of
      // its own in our skeleton: MakeHuman turns it by pelvis.L or clavicle and shoulder01.
      if (ours.joints[p].side == ours.joints[j].side)
        worst_chain = std::max(worst_chain, angle);
      else
        worst_branch = std::max(worst_branch, angle);
    }
    INFO("worst limb or spine bone " << worst_chain << ", worst branch " << worst_branch);
    REQUIRE(worst_chain < 2.0);
    REQUIRE(worst_branch < 30.0);
  }
}

TEST_CASE("MakeHuman poses: standing01 stands, legs straight, hands below the shoulders, on our skeleton", "[motion][retarget][makehuman][data]") {
  TRYON_REQUIRE_DATA(base, "makehuman/base.obj");
  TRYON_REQUIRE_DATA(path, "makehuman/poses/standing01.bvh");
  const Skeleton ours = skeleton_from_makehuman(base);
  for (RestAlignment alignment : {RestAlignment::Relative, RestAlignment::Absolute}) {
    INFO(to_string(alignment));
    RetargetOptions o;
    o.rest_alignment = alignment;
    const BvhMotion pose = read_bvh(path);
    const SkeletonPoses posed = pose_skeleton(retarget(pose, ours, automatic_joint_mapping(pose, ours), o));
    auto y = [&](const char* joint) { return posed.position(0, ours.find(joint)).y(); };
    auto at = [&](const char* joint) { return posed.position(0, ours.find(joint)); };
    REQUIRE(y("head") > y("neck"));
    REQUIRE(y("neck") > y("spine_3"));
    REQUIRE(y("spine_3") > y("pelvis"));
    for (const char* side : {"l_", "r_"}) {
      const std::string s(side);
      REQUIRE(y((s + "hip").c_str()) > y((s + "knee").c_str()) + 0.3);
      REQUIRE(y((s + "knee").c_str()) > y((s + "ankle").c_str()) + 0.3);
      REQUIRE(y((s + "shoulder").c_str()) > y((s + "elbow").c_str()) + 0.2);
      REQUIRE(y((s + "shoulder").c_str()) > y((s + "wrist").c_str()) + 0.2);  // one hand rests on the hip
      // Thighs near vertical (the issue's thigh pointed straight forward).
      const Eigen::Vector3d thigh = at((s + "knee").c_str()) - at((s + "hip").c_str());
      REQUIRE(degrees_between(thigh, -Eigen::Vector3d::UnitY()) < 30.0);
    }
    REQUIRE(y("head") - std::min(y("l_ankle"), y("r_ankle")) > 1.3);  // metres: standing height
  }
}
