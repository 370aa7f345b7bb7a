#include "tryon/motion/skeleton.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/core/json_file.h"
#include "tryon/io/mesh_io.h"

#include <nlohmann/json.hpp>

#include <charconv>
#include <cmath>
#include <ostream>
#include <set>
#include <unordered_map>

namespace tryon::motion {

namespace {

using nlohmann::json;

JointRole parse_role(const std::string& s, const std::string& where) {
  static const std::pair<const char*, JointRole> roles[] = {
      {"pelvis", JointRole::Pelvis}, {"spine", JointRole::Spine},       {"neck", JointRole::Neck},
      {"head", JointRole::Head},     {"shoulder", JointRole::Shoulder}, {"elbow", JointRole::Elbow},
      {"wrist", JointRole::Wrist},   {"hip", JointRole::Hip},           {"knee", JointRole::Knee},
      {"ankle", JointRole::Ankle},   {"toe", JointRole::Toe}};
  for (const auto& [n, r] : roles)
    if (s == n) return r;
  throw InvalidInput(where + ": unknown role '" + s + "'");
}

Side parse_side(const std::string& s, const std::string& where) {
  if (s == "center") return Side::Center;
  if (s == "left") return Side::Left;
  if (s == "right") return Side::Right;
  throw InvalidInput(where + ": unknown side '" + s + "' (center, left or right)");
}

Skeleton parse_definition(std::string_view text, const std::string& name) {
  const json j = parse_json_text(text, name);
  Skeleton s;
  s.name = j.value("name", "skeleton");
  for (const json& jj : j.at("joints")) {
    SkeletonJoint joint;
    joint.name = jj.at("name").get<std::string>();
    const std::string where = name + ": joint '" + joint.name + "'";
    if (!jj.at("parent").is_null()) {
      joint.parent = s.find(jj.at("parent").get<std::string>());
      if (joint.parent < 0) throw InvalidInput(where + ": its parent must be listed before it");
    } else if (!s.joints.empty()) {
      throw InvalidInput(where + ": only the first joint may be the root");
    }
    joint.role = parse_role(jj.at("role").get<std::string>(), where);
    joint.side = parse_side(jj.at("side").get<std::string>(), where);
    if (s.find(joint.name) >= 0) throw InvalidInput(where + ": listed twice");
    s.joints.push_back(joint);
  }
  for (const json& pair : j.at("symmetry")) {
    const int l = s.find(pair.at(0).get<std::string>());
    const int r = s.find(pair.at(1).get<std::string>());
    if (l < 0 || r < 0) throw InvalidInput(name + ": symmetry pair names an unknown joint");
    s.symmetric_pairs.emplace_back(l, r);
  }
  return s;
}

Eigen::Vector3d read_vector(const json& v, const std::string& where) {
  if (!v.is_array() || v.size() != 3) throw InvalidInput(where + " must be an array of 3 numbers");
  Eigen::Vector3d p;
  for (int k = 0; k < 3; ++k) {
    if (!v[k].is_number()) throw InvalidInput(where + " must be an array of 3 numbers");
    p[k] = v[k].get<double>();
  }
  if (!p.allFinite()) throw InvalidInput(where + " is not finite");
  return p;
}

void append_double(std::string& out, double value) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  TRYON_ASSERT(ec == std::errc(), "to_chars failed");
  out.append(buffer, end);
}

void append_vector(std::string& out, const Eigen::Vector3d& v) {
  out += '[';
  for (int k = 0; k < 3; ++k) {
    if (k) out += ", ";
    append_double(out, v[k]);
  }
  out += ']';
}

void check_bones(const Skeleton& s, const std::string& name) {
  for (int j = 1; j < s.num_joints(); ++j)
    if (bone_length(s, j) < 1e-6)
      throw InvalidInput(name + ": joint '" + s.joints[j].name + "' is at the position of its parent '" +
                         s.joints[s.joints[j].parent].name + "' (bone shorter than 1e-6 m)");
}

}  // namespace

const char* to_string(JointRole role) {
  switch (role) {
    case JointRole::Pelvis: return "pelvis";
    case JointRole::Spine: return "spine";
    case JointRole::Neck: return "neck";
    case JointRole::Head: return "head";
    case JointRole::Shoulder: return "shoulder";
    case JointRole::Elbow: return "elbow";
    case JointRole::Wrist: return "wrist";
    case JointRole::Hip: return "hip";
    case JointRole::Knee: return "knee";
    case JointRole::Ankle: return "ankle";
    case JointRole::Toe: return "toe";
  }
  return "?";
}

const char* to_string(Side side) {
  switch (side) {
    case Side::Center: return "center";
    case Side::Left: return "left";
    case Side::Right: return "right";
  }
  return "?";
}

std::string body_part_name(JointRole role, Side side) {
  const char* part = "?";
  switch (role) {
    case JointRole::Pelvis: part = "hips"; break;
    case JointRole::Spine: part = "torso"; break;
    case JointRole::Neck: part = "neck"; break;
    case JointRole::Head: part = "head"; break;
    case JointRole::Shoulder: part = "upper arm"; break;
    case JointRole::Elbow: part = "forearm"; break;
    case JointRole::Wrist: part = "hand"; break;
    case JointRole::Hip: part = "thigh"; break;
    case JointRole::Knee: part = "lower leg"; break;
    case JointRole::Ankle: part = "foot"; break;
    case JointRole::Toe: part = "toes"; break;
  }
  if (side == Side::Center) return part;
  return std::string(side == Side::Left ? "left " : "right ") + part;
}

int Skeleton::find(std::string_view name) const {
  for (std::size_t j = 0; j < joints.size(); ++j)
    if (joints[j].name == name) return static_cast<int>(j);
  return -1;
}

std::vector<int> Skeleton::children(int j) const {
  std::vector<int> c;
  for (std::size_t k = 0; k < joints.size(); ++k)
    if (joints[k].parent == j) c.push_back(static_cast<int>(k));
  return c;
}

std::vector<int> Skeleton::joints_with_role(JointRole role, Side side) const {
  std::vector<int> r;
  for (std::size_t k = 0; k < joints.size(); ++k)
    if (joints[k].role == role && joints[k].side == side) r.push_back(static_cast<int>(k));
  return r;
}

const Skeleton& human_skeleton() {
  static const Skeleton s = parse_definition(internal::human_skeleton_json(), "data/skeleton/human.json");
  return s;
}

Skeleton parse_skeleton_json(std::string_view text, const std::string& name) {
  const json j = parse_json_text(text, name);
  if (!j.is_object() || !j.contains("joints") || !j["joints"].is_array())
    throw InvalidInput(name + ": expected an object with a \"joints\" array");
  Skeleton s = human_skeleton();
  s.has_positions = true;
  std::vector<bool> seen(s.joints.size(), false);
  int index = 0;
  for (const json& jj : j["joints"]) {
    const std::string where = name + ": joints[" + std::to_string(index++) + "]";
    if (!jj.is_object() || !jj.contains("name") || !jj["name"].is_string())
      throw InvalidInput(where + ": expected an object with a \"name\" string");
    const std::string joint_name = jj["name"].get<std::string>();
    const std::string wj = where + " ('" + joint_name + "')";
    const int k = s.find(joint_name);
    if (k < 0) {
      std::string names;
      for (const SkeletonJoint& sj : s.joints) names += (names.empty() ? "" : ", ") + sj.name;
      throw InvalidInput(wj + ": not a joint of our skeleton (" + names + ")");
    }
    if (seen[k]) throw InvalidInput(wj + ": listed twice");
    seen[k] = true;
    const int p = s.joints[k].parent;
    const json parent = jj.contains("parent") ? jj["parent"] : json();
    const bool parent_ok = p < 0 ? parent.is_null() : (parent.is_string() && parent.get<std::string>() == s.joints[p].name);
    if (!parent_ok)
      throw InvalidInput(wj + ": parent must be " + (p < 0 ? std::string("null") : "\"" + s.joints[p].name + "\"") +
                         ", as in our skeleton, found " + parent.dump());
    if (!jj.contains("position")) throw InvalidInput(wj + ": no \"position\"");
    s.joints[k].position = read_vector(jj["position"], wj + ": \"position\"");
    if (jj.contains("end")) {
      if (!s.children(k).empty()) throw InvalidInput(wj + ": \"end\" is only for leaf joints");
      s.joints[k].end = read_vector(jj["end"], wj + ": \"end\"");
    }
  }
  for (std::size_t k = 0; k < seen.size(); ++k)
    if (!seen[k]) throw InvalidInput(name + ": joint '" + s.joints[k].name + "' is missing");
  check_bones(s, name);
  return s;
}

Skeleton read_skeleton(const std::filesystem::path& path) {
  return parse_skeleton_json(read_file_to_string(path), path.string());
}

std::string skeleton_to_json(const Skeleton& s) {
  TRYON_ASSERT(s.has_positions, "skeleton_to_json: the skeleton has no positions");
  std::string out = "{\n  \"name\": " + json(s.name).dump() +
                    ",\n  \"frame\": \"metres; y up; the character faces +z, its left is +x\",\n  \"joints\": [\n";
  for (int j = 0; j < s.num_joints(); ++j) {
    const SkeletonJoint& joint = s.joints[j];
    out += "    {\"name\": " + json(joint.name).dump() + ", \"parent\": " +
           (joint.parent < 0 ? std::string("null") : json(s.joints[joint.parent].name).dump()) + ", \"position\": ";
    append_vector(out, joint.position);
    if (joint.end) {
      out += ", \"end\": ";
      append_vector(out, *joint.end);
    }
    out += j + 1 < s.num_joints() ? "},\n" : "}\n";
  }
  out += "  ]\n}\n";
  return out;
}

void write_skeleton(const std::filesystem::path& path, const Skeleton& skeleton) {
  const std::string text = skeleton_to_json(skeleton);
  write_file_atomically(path, [&text](std::ostream& out) { out.write(text.data(), static_cast<std::streamsize>(text.size())); });
}

Skeleton skeleton_from_makehuman(const std::filesystem::path& base_obj) {
  const json table = parse_json_text(internal::makehuman_joints_json(), "data/skeleton/makehuman_joints.json");
  Skeleton s = human_skeleton();
  s.name = "tryon-human (MakeHuman hm08 joint-* groups)";
  std::vector<std::string> groups;
  std::unordered_map<std::string, int> joint_of_group;
  auto want = [&](const std::string& group) {
    if (std::find(groups.begin(), groups.end(), group) == groups.end()) groups.push_back(group);
  };
  for (const SkeletonJoint& j : s.joints) want(table.at("joints").at(j.name).get<std::string>());
  for (const auto& [joint, group] : table.at("ends").items()) want(group.get<std::string>());
  io::MeshReadOptions options;
  options.groups = groups;
  options.scale = table.at("scale").get<double>();
  const TriangleMesh mesh = io::read_mesh(base_obj, options);
  // The mean of the distinct vertices of each group's faces.
  std::unordered_map<std::string, Eigen::Vector3d> centre;
  for (std::size_t g = 0; g < mesh.group_names.size(); ++g) {
    std::set<int> vertices;
    for (int f = 0; f < mesh.num_faces(); ++f)
      if (mesh.face_group[f] == static_cast<int>(g))
        for (int c = 0; c < 3; ++c) vertices.insert(mesh.F(f, c));
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int v : vertices) sum += mesh.V.row(v).transpose();
    if (!vertices.empty()) centre[mesh.group_names[g]] = sum / static_cast<double>(vertices.size());
  }
  auto position_of = [&](const std::string& group) {
    const auto it = centre.find(group);
    if (it == centre.end()) throw InvalidInput(base_obj.string() + ": group '" + group + "' has no faces");
    return it->second;
  };
  for (SkeletonJoint& j : s.joints) j.position = position_of(table.at("joints").at(j.name).get<std::string>());
  for (const auto& [joint, group] : table.at("ends").items()) {
    const int k = s.find(joint);
    TRYON_ASSERT(k >= 0, "makehuman_joints.json names an unknown joint");
    s.joints[k].end = position_of(group.get<std::string>());
  }
  s.has_positions = true;
  check_bones(s, base_obj.string());
  return s;
}

double bone_length(const Skeleton& s, int j) {
  const int p = s.joints[j].parent;
  return p < 0 ? 0.0 : (s.joints[j].position - s.joints[p].position).norm();
}

double leg_length(const Skeleton& s) {
  double total = 0;
  int sides = 0;
  for (Side side : {Side::Left, Side::Right}) {
    const auto knee = s.joints_with_role(JointRole::Knee, side);
    const auto ankle = s.joints_with_role(JointRole::Ankle, side);
    if (knee.empty() || ankle.empty()) continue;
    total += bone_length(s, knee[0]) + bone_length(s, ankle[0]);
    ++sides;
  }
  TRYON_ASSERT(sides > 0, "leg_length: the skeleton has no legs");
  return total / sides;
}

}  // namespace tryon::motion
