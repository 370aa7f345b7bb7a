#include "tryon/rig/avatar_rig.h"

#include "tryon/core/errors.h"

#include <algorithm>
#include <limits>
#include <map>
#include <sstream>

namespace tryon::rig {

namespace {

using motion::JointRole;
using motion::Side;

// Our joints that every avatar must give: without them the motion has nothing to drive.
bool is_required(const motion::SkeletonJoint& j) {
  switch (j.role) {
    case JointRole::Pelvis: case JointRole::Neck: case JointRole::Hip: case JointRole::Knee:
    case JointRole::Ankle: case JointRole::Shoulder: case JointRole::Elbow: case JointRole::Wrist:
      return true;
    default:
      return false;
  }
}

void check_required(const motion::Skeleton& ours, const motion::JointMapping& mapping, const io::MeshSkin& skin,
                    const std::string& name) {
  std::vector<std::string> missing;
  for (int j = 0; j < ours.num_joints(); ++j)
    if (mapping.source[j] < 0 && is_required(ours.joints[j])) missing.push_back(ours.joints[j].name);
  if (missing.empty()) return;
  std::ostringstream msg;
  msg << name << ": the avatar's skeleton gives no joint for";
  for (const std::string& m : missing) msg << " " << m;
  msg << " (its joints:";
  for (int a = 0; a < std::min(skin.num_joints(), 40); ++a) msg << " " << skin.joints[a].name;
  if (skin.num_joints() > 40) msg << " ...";
  msg << "); name them in a joint mapping file, {\"mapping\": {\"" << missing.front() << "\": \"<joint name>\"}}";
  throw InvalidInput(msg.str());
}

// The child of j that continues its chain: the one on j's side (centre: centre), else the first.
int chain_child(const motion::Skeleton& ours, int j) {
  const std::vector<int> children = ours.children(j);
  for (int c : children)
    if (ours.joints[c].side == ours.joints[j].side) return c;
  return children.empty() ? -1 : children.front();
}

// An unmapped toe (a rig that ends at the foot): at the ball of the foot,
// 3/4 of the way from the ankle to the front of the vertices that move with
// the ankle, a quarter of the ankle's height above their sole; continuing
// the shin instead would point the foot down and absolute alignment would
// turn it forward by 90 degrees. Without such vertices, forward along +z.
Eigen::Vector3d toe_position(const motion::Skeleton& ours, int ankle, const TriangleMesh& body, const io::MeshSkin& skin,
                             const std::vector<int>& ours_of) {
  const Eigen::Vector3d at = ours.joints[ankle].position;
  double front = -std::numeric_limits<double>::infinity(), sole = std::numeric_limits<double>::infinity();
  int count = 0;
  for (int v = 0; v < body.num_vertices(); ++v)
    if (skin.joint(v, 0) >= 0 && ours_of[skin.joint(v, 0)] == ankle) {
      front = std::max(front, body.V(v, 2));
      sole = std::min(sole, body.V(v, 1));
      ++count;
    }
  if (count >= 10 && front > at.z() && sole < at.y())
    return {at.x(), sole + 0.25 * (at.y() - sole), at.z() + 0.75 * (front - at.z())};
  const int knee = ours.joints[ankle].parent;
  const double shin = knee >= 0 ? (at - ours.joints[knee].position).norm() : 0.4;
  return at + shin * Eigen::Vector3d(0, -0.1, 0.3);
}

// Step 2: bind positions, mapped joints first, then the others along their chains.
void place_joints(motion::Skeleton& ours, const motion::JointMapping& mapping, const io::MeshSkin& skin,
                  const TriangleMesh& body, const std::vector<int>& ours_of) {
  std::vector<char> placed(ours.joints.size(), 0);
  for (int j = 0; j < ours.num_joints(); ++j)
    if (mapping.source[j] >= 0) {
      ours.joints[j].position = skin.joints[mapping.source[j]].bind.translation();
      placed[j] = 1;
    }
  for (int j = 0; j < ours.num_joints(); ++j) {  // parents first: the ancestor is placed
    if (placed[j]) continue;
    int up = 1, a = ours.joints[j].parent;
    for (; a >= 0 && !placed[a]; a = ours.joints[a].parent) ++up;
    int down = 1, d = chain_child(ours, j);
    for (; d >= 0 && mapping.source[d] < 0; d = chain_child(ours, d)) ++down;
    const Eigen::Vector3d from = ours.joints[a].position;  // the root is required: a >= 0
    if (d >= 0) {
      ours.joints[j].position = from + (ours.joints[d].position - from) * up / double(up + down);
    } else if (ours.joints[j].role == JointRole::Toe && up == 1) {
      ours.joints[j].position = toe_position(ours, a, body, skin, ours_of);
    } else {
      const int g = ours.joints[a].parent;
      const Eigen::Vector3d bone = g >= 0 ? Eigen::Vector3d(from - ours.joints[g].position) : Eigen::Vector3d(0, 0.1, 0);
      ours.joints[j].position = from + 0.5 * bone;
    }
    placed[j] = 1;
  }
  ours.has_positions = true;
}

void check_frame(const motion::Skeleton& ours, const std::string& name) {
  auto at = [&](JointRole role, Side side) { return ours.joints[ours.joints_with_role(role, side).front()].position; };
  const Eigen::Vector3d l = at(JointRole::Hip, Side::Left), r = at(JointRole::Hip, Side::Right);
  const Eigen::Vector3d pelvis = at(JointRole::Pelvis, Side::Center), neck = at(JointRole::Neck, Side::Center);
  if (!(l.x() > r.x()))
    throw InvalidInput(name + ": the avatar's left hip is not at larger x than its right (x " + std::to_string(l.x()) +
                       " and " + std::to_string(r.x()) + "): our frame has the character's left at +x, facing +z "
                       "(glTF's); turn the avatar to face +z");
  if (!(neck.y() > pelvis.y()))
    throw InvalidInput(name + ": the avatar's neck is not above its pelvis: our frame is y up; turn the avatar upright");
  for (int j = 1; j < ours.num_joints(); ++j)
    if (motion::bone_length(ours, j) < 1e-4)
      throw InvalidInput(name + ": our joints '" + ours.joints[ours.joints[j].parent].name + "' and '" +
                         ours.joints[j].name + "' fall on one point of the avatar's skeleton; map them to "
                         "different joints in a joint mapping file");
}

// Step 3: per avatar joint, the joint of ours it follows.
std::vector<int> followed_joints(const motion::Skeleton& ours, const motion::JointMapping& mapping,
                                 const io::MeshSkin& skin) {
  std::vector<int> ours_of(skin.joints.size(), -1);
  for (int j = 0; j < ours.num_joints(); ++j)
    if (mapping.source[j] >= 0) ours_of[mapping.source[j]] = j;
  for (std::size_t a = 0; a < skin.joints.size(); ++a) {  // parents first
    if (ours_of[a] >= 0) continue;
    const int p = skin.joints[a].parent;
    ours_of[a] = p >= 0 ? ours_of[p] : 0;
  }
  // A joint above the pelvis's (p < 0 chain) followed the root of ours: the pelvis (joint 0).
  return ours_of;
}

SkinWeights given_weights(const TriangleMesh& body, const io::MeshSkin& skin, const std::vector<int>& ours_of,
                          const motion::Skeleton& ours) {
  const int nv = body.num_vertices();
  std::vector<std::vector<std::pair<int, double>>> rows(static_cast<std::size_t>(nv));
  std::size_t k = 1;
  for (int v = 0; v < nv; ++v) {
    std::map<int, double> sum;
    for (Eigen::Index s = 0; s < skin.joint.cols() && skin.joint(v, s) >= 0; ++s)
      sum[ours_of[skin.joint(v, s)]] += skin.weight(v, s);
    auto& row = rows[v];
    row.assign(sum.begin(), sum.end());
    std::stable_sort(row.begin(), row.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
    k = std::max(k, row.size());
  }
  SkinWeights w;
  w.joint = MatrixXiR::Constant(nv, static_cast<Eigen::Index>(k), -1);
  w.weight = MatrixXdR::Zero(nv, static_cast<Eigen::Index>(k));
  for (int v = 0; v < nv; ++v) {
    double total = 0;
    for (const auto& p : rows[v]) total += p.second;
    for (std::size_t s = 0; s < rows[v].size(); ++s) {
      w.joint(v, static_cast<Eigen::Index>(s)) = rows[v][s].first;
      w.weight(v, static_cast<Eigen::Index>(s)) = rows[v][s].second / total;
    }
  }
  for (const motion::SkeletonJoint& j : ours.joints) w.joint_names.push_back(j.name);
  w.body = body_fingerprint(body);
  return w;
}

}  // namespace

motion::BvhMotion avatar_hierarchy(const io::MeshSkin& skin) {
  motion::BvhMotion h;
  h.frame_time = 1.0;
  for (const io::SkinJoint& j : skin.joints) {
    motion::BvhJoint b;
    b.name = j.name;
    b.parent = j.parent;
    const Eigen::Vector3d parent = j.parent >= 0 ? Eigen::Vector3d(skin.joints[j.parent].bind.translation()) : Eigen::Vector3d::Zero();
    b.offset = j.bind.translation() - parent;
    h.joints.push_back(b);
  }
  return h;
}

AvatarRig avatar_rig(const TriangleMesh& body, const io::MeshSkin& skin, const std::string& name,
                     std::string_view mapping_json, const std::string& mapping_name) {
  if (skin.empty()) throw InvalidInput(name + ": the file has no skeleton with skin weights");
  if (skin.joint.rows() != body.num_vertices())
    throw InvalidInput(name + ": the skin weights cover " + std::to_string(skin.joint.rows()) + " vertices, the body has " +
                       std::to_string(body.num_vertices()));
  AvatarRig rig;
  rig.skeleton = motion::human_skeleton();
  const motion::BvhMotion hierarchy = avatar_hierarchy(skin);
  rig.mapping = motion::automatic_joint_mapping(hierarchy, rig.skeleton);
  try {
    if (!mapping_json.empty())
      motion::apply_mapping_overrides(rig.mapping, hierarchy, rig.skeleton, mapping_json, mapping_name);
    check_required(rig.skeleton, rig.mapping, skin, name);
    motion::check_joint_mapping(rig.mapping, hierarchy, rig.skeleton);
  } catch (const InvalidInput& e) {
    // The mapping's messages speak of a BVH source; here the source is the avatar.
    std::string what = e.what();
    for (const auto& [from, to] : {std::pair<std::string, std::string>{"the BVH file", "the avatar's skeleton"},
                                   {"the BVH hierarchy", "the avatar's skeleton"},
                                   {"a BVH joint", "an avatar joint"},
                                   {"BVH joint", "avatar joint"}})
      for (std::size_t at = what.find(from); at != std::string::npos; at = what.find(from, at + to.size()))
        what.replace(at, from.size(), to);
    throw InvalidInput(what.rfind(name, 0) == 0 ? what : name + ": " + what);
  }
  rig.our_joint = followed_joints(rig.skeleton, rig.mapping, skin);
  place_joints(rig.skeleton, rig.mapping, skin, body, rig.our_joint);
  check_frame(rig.skeleton, name);
  rig.weights = given_weights(body, skin, rig.our_joint, rig.skeleton);
  check_skin_weights(rig.weights, name + ": the avatar's weights");
  for (const io::SkinJoint& j : skin.joints) rig.avatar_joint_names.push_back(j.name);
  return rig;
}

}  // namespace tryon::rig
