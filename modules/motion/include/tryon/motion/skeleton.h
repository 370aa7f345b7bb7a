#pragma once
// Our built-in human skeleton (data/skeleton/human.json, embedded at build
// time) and skeleton files that give its bind-pose joint positions.
//
// Frame: metres, y up, the character faces +z, its left is +x. In the bind
// pose every joint's orientation is the identity, so a joint's local rotation
// (retarget.h) is directly the rotation to apply to its bind-pose bone.
//
// Skeleton file (JSON):
//   {"joints": [{"name": "pelvis", "parent": null, "position": [x, y, z]},
//               {"name": "l_elbow", "parent": "l_shoulder", "position": [x, y, z],
//                "end": [x, y, z]}, ...]}
// with exactly the joints of the built-in skeleton and the same parents, in
// any order; "position" in metres; "end" (optional, leaf joints) is the tip
// written as the End Site of a BVH. Other keys are ignored.
#include <Eigen/Core>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace tryon::motion {

enum class JointRole { Pelvis, Spine, Neck, Head, Shoulder, Elbow, Wrist, Hip, Knee, Ankle, Toe };
enum class Side { Center, Left, Right };

const char* to_string(JointRole role);
const char* to_string(Side side);

/// The body part a joint's skin weights move, in words a person reads
/// ("left upper arm", "torso"): a joint drives the bone from it to its
/// child, so the shoulder joint's part is the upper arm, the hip's the thigh.
std::string body_part_name(JointRole role, Side side);

struct SkeletonJoint {
  std::string name;
  int parent = -1;  ///< index into Skeleton::joints, -1 for the root; parents come first
  JointRole role = JointRole::Spine;
  Side side = Side::Center;
  /// Bind-pose position, metres, world frame (zero in the definition without positions).
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  /// Tip of a leaf joint (metres), if the skeleton file gives one.
  std::optional<Eigen::Vector3d> end;
};

struct Skeleton {
  std::string name;
  std::vector<SkeletonJoint> joints;  ///< parents before children, root first
  std::vector<std::pair<int, int>> symmetric_pairs;  ///< (left, right) joint indices
  bool has_positions = false;

  int num_joints() const { return static_cast<int>(joints.size()); }
  /// Index of the joint with this name, -1 if none.
  int find(std::string_view name) const;
  std::vector<int> children(int j) const;
  /// Joints of this role and side in hierarchy order (e.g. the spine joints, lowest first).
  std::vector<int> joints_with_role(JointRole role, Side side = Side::Center) const;
};

/// The built-in definition (names, parents, roles, sides, symmetry; no positions).
const Skeleton& human_skeleton();

/// Reads a skeleton file (format above). Throws InvalidInput naming the file and
/// the joint: not JSON, a joint missing or unknown, a parent that differs from
/// the built-in skeleton, a non-finite position, a bone of length < 1e-6 m.
Skeleton parse_skeleton_json(std::string_view text, const std::string& name);
Skeleton read_skeleton(const std::filesystem::path& path);

/// The skeleton file text (joints in hierarchy order, positions in metres, shortest
/// round-trip decimals). @pre skeleton.has_positions
std::string skeleton_to_json(const Skeleton& skeleton);
/// Writes it atomically.
void write_skeleton(const std::filesystem::path& path, const Skeleton& skeleton);

/// Our skeleton with bind positions from MakeHuman's base mesh (hm08 `base.obj`,
/// decimetres): each joint is the mean of the 8 vertices of a `joint-<name>` group,
/// scaled to metres, using the table data/skeleton/makehuman_joints.json (embedded).
/// Throws IoError / InvalidInput if the file cannot be read or lacks a group.
Skeleton skeleton_from_makehuman(const std::filesystem::path& base_obj);

/// Bind-pose length of the bone from joint j's parent to j (metres); 0 for the root.
double bone_length(const Skeleton& skeleton, int j);

/// Leg length: mean over the sides of |hip - knee| + |knee - ankle| (metres), from bind positions.
double leg_length(const Skeleton& skeleton);

namespace internal {
/// The embedded data files (their text, as in data/skeleton/).
std::string_view human_skeleton_json();
std::string_view makehuman_joints_json();
}  // namespace internal

}  // namespace tryon::motion
