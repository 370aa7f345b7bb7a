#include "motion/motion_test_support.h"

#include "tryon/motion/rotation.h"

#include <nlohmann/json.hpp>

#include <map>
#include <sstream>

namespace tryon::test {

std::string stick_figure_bvh(const std::vector<std::vector<double>>& frames) {
  std::ostringstream s;
  s << "HIERARCHY\n"
       "ROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
       "  JOINT Spine\n  {\n    OFFSET 0 12 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "    JOINT Spine1\n    {\n      OFFSET 0 14 1\n      CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "      JOINT Neck\n      {\n        OFFSET 0 20 -1\n        CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "        JOINT Head\n        {\n          OFFSET 0 10 1\n          CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "          End Site\n          {\n            OFFSET 0 18 0\n          }\n        }\n      }\n"
       "      JOINT LeftArm\n      {\n        OFFSET 17 16 0\n        CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "        JOINT LeftForeArm\n        {\n          OFFSET 28 0 0\n          CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "          JOINT LeftHand\n          {\n            OFFSET 25 0 0\n            CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "            End Site\n            {\n              OFFSET 8 0 0\n            }\n          }\n        }\n      }\n"
       "      JOINT RightArm\n      {\n        OFFSET -17 16 0\n        CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "        JOINT RightForeArm\n        {\n          OFFSET -28 0 0\n          CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "          JOINT RightHand\n          {\n            OFFSET -25 0 0\n            CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "            End Site\n            {\n              OFFSET -8 0 0\n            }\n          }\n        }\n      }\n"
       "    }\n  }\n"
       "  JOINT LeftUpLeg\n  {\n    OFFSET 10 -5 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "    JOINT LeftLeg\n    {\n      OFFSET 0 -42 1\n      CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "      JOINT LeftFoot\n      {\n        OFFSET 0 -40 -2\n        CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "        End Site\n        {\n          OFFSET 0 -5 14\n        }\n      }\n    }\n  }\n"
       "  JOINT RightUpLeg\n  {\n    OFFSET -10 -5 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "    JOINT RightLeg\n    {\n      OFFSET 0 -42 1\n      CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "      JOINT RightFoot\n      {\n        OFFSET 0 -40 -2\n        CHANNELS 3 Zrotation Xrotation Yrotation\n"
       "        End Site\n        {\n          OFFSET 0 -5 14\n        }\n      }\n    }\n  }\n"
       "}\nMOTION\n";
  s << "Frames: " << 1 + frames.size() << "\nFrame Time: 0.04\n";
  s << "0 92 0";
  for (int k = 0; k < 3 * 17; ++k) s << " 0";
  s << "\n";
  s.precision(17);
  for (const auto& row : frames) {
    for (std::size_t k = 0; k < row.size(); ++k) s << (k ? " " : "") << row[k];
    s << "\n";
  }
  return s.str();
}

std::string tree_bvh(const std::vector<TreeJoint>& joints) {
  std::ostringstream s;
  s.precision(17);
  s << "HIERARCHY\n";
  int channels = 0;
  // Depth-first from the root, children in list order.
  struct Item {
    std::size_t index;
    int depth;
    bool close;
  };
  std::vector<Item> stack = {{0, 0, false}};
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    const TreeJoint& j = joints[it.index];
    const std::string pad(2 * it.depth, ' ');
    if (it.close) {
      s << pad << "}\n";
      continue;
    }
    s << pad << (it.depth == 0 ? "ROOT " : "JOINT ") << j.name << "\n" << pad << "{\n";
    s << pad << "  OFFSET " << j.x << " " << j.y << " " << j.z << "\n";
    if (it.depth == 0) {
      s << pad << "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
      channels += 6;
    } else {
      s << pad << "  CHANNELS 3 Zrotation Xrotation Yrotation\n";
      channels += 3;
    }
    std::vector<std::size_t> children;
    for (std::size_t k = 0; k < joints.size(); ++k)
      if (joints[k].parent == j.name) children.push_back(k);
    if (children.empty()) s << pad << "  End Site\n" << pad << "  {\n" << pad << "    OFFSET 0 1 0\n" << pad << "  }\n";
    stack.push_back({it.index, it.depth, true});
    for (auto c = children.rbegin(); c != children.rend(); ++c) stack.push_back({*c, it.depth + 1, false});
  }
  s << "MOTION\nFrames: 1\nFrame Time: 0.0333\n";
  for (int c = 0; c < channels; ++c) s << (c ? " " : "") << (c < 3 ? (c == 0 ? joints[0].x : c == 1 ? joints[0].y : joints[0].z) : 0.0);
  s << "\n";
  return s.str();
}

motion::Skeleton tpose_mannequin() {
  struct P {
    const char* name;
    double x, y, z;
  };
  const P centre[] = {{"pelvis", 0, 1.0, 0},     {"spine_1", 0, 1.1, -0.01}, {"spine_2", 0, 1.22, 0},
                      {"spine_3", 0, 1.36, 0.01}, {"neck", 0, 1.5, 0},       {"head", 0, 1.6, 0.02}};
  const P side[] = {{"shoulder", 0.18, 1.45, 0}, {"elbow", 0.46, 1.45, -0.01}, {"wrist", 0.72, 1.45, 0},
                    {"hip", 0.1, 0.95, 0},       {"knee", 0.11, 0.52, 0.02},   {"ankle", 0.1, 0.1, -0.02},
                    {"toe", 0.1, 0.03, 0.13}};
  std::map<std::string, Eigen::Vector3d> at;
  for (const P& p : centre) at[p.name] = {p.x, p.y, p.z};
  for (const P& p : side) {
    at[std::string("l_") + p.name] = {p.x, p.y, p.z};
    at[std::string("r_") + p.name] = {-p.x, p.y, p.z};
  }
  const motion::Skeleton& def = motion::human_skeleton();
  nlohmann::json j = {{"joints", nlohmann::json::array()}};
  for (const auto& joint : def.joints)
    j["joints"].push_back({{"name", joint.name},
                           {"parent", joint.parent < 0 ? nlohmann::json(nullptr) : nlohmann::json(def.joints[joint.parent].name)},
                           {"position", {at.at(joint.name).x(), at.at(joint.name).y(), at.at(joint.name).z()}}});
  return motion::parse_skeleton_json(j.dump(), "mannequin.json");
}

motion::BvhMotion rest_pose_motion(const motion::BvhMotion& m, const Eigen::Vector3d& root_rotation_deg,
                                   const Eigen::Vector3d& root_shift) {
  using namespace motion;
  BvhMotion r = m;
  r.num_frames = 2;
  r.values.assign(2 * static_cast<std::size_t>(m.num_channels), 0.0);
  for (const BvhJoint& j : m.joints)
    for (std::size_t k = 0; k < j.channels.size(); ++k)
      if (!is_rotation(j.channels[k])) {
        const double v = j.offset[axis_of(j.channels[k])];
        r.value(0, j.first_channel + static_cast<int>(k)) = v;
        r.value(1, j.first_channel + static_cast<int>(k)) = v;
      }
  // Frame 1: the root turned and moved.
  const BvhJoint& root = m.joints[0];
  int rotation = 0;
  for (std::size_t k = 0; k < root.channels.size(); ++k) {
    const Channel c = root.channels[k];
    const int col = root.first_channel + static_cast<int>(k);
    if (is_rotation(c)) {
      // Put the Z X Y angles into whatever order the root lists by matching the rotation.
      ++rotation;
    } else {
      r.value(1, col) += root_shift[axis_of(c)];
    }
  }
  REQUIRE(rotation == 3);
  EulerOrder order{};
  int n = 0;
  for (Channel c : root.channels)
    if (is_rotation(c)) order[n++] = static_cast<Axis>(axis_of(c));
  const Eigen::Quaterniond q = quaternion_from_euler_degrees({Axis::Z, Axis::X, Axis::Y}, root_rotation_deg);
  const Eigen::Vector3d angles = euler_degrees_from_quaternion(q, order);
  n = 0;
  for (std::size_t k = 0; k < root.channels.size(); ++k)
    if (is_rotation(root.channels[k])) r.value(1, root.first_channel + static_cast<int>(k)) = angles[n++];
  return r;
}

motion::BvhMotion rotate_axes(const motion::BvhMotion& m, const Eigen::Matrix3d& R) {
  using namespace motion;
  BvhMotion r = m;
  for (BvhJoint& j : r.joints) {
    j.offset = R * j.offset;
    j.end_site = R * j.end_site;
  }
  const BvhJoint& root = r.joints[0];
  int col[3] = {-1, -1, -1};
  for (std::size_t k = 0; k < root.channels.size(); ++k)
    if (!is_rotation(root.channels[k])) col[axis_of(root.channels[k])] = root.first_channel + static_cast<int>(k);
  REQUIRE((col[0] >= 0 && col[1] >= 0 && col[2] >= 0));
  for (int f = 0; f < r.num_frames; ++f) {
    const Eigen::Vector3d p(r.value(f, col[0]), r.value(f, col[1]), r.value(f, col[2]));
    const Eigen::Vector3d q = R * p;
    for (int k = 0; k < 3; ++k) r.value(f, col[k]) = q[k];
  }
  return r;
}

}  // namespace tryon::test
