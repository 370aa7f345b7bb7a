#pragma once
// Which BVH joint drives each joint of our skeleton.
//
// Automatic mapping from BVH joint names (docs/motion.md has the full table):
//  - a name is normalised: a namespace prefix up to ':' ("mixamorig:") and a
//    "Bip01"/"Bip001" prefix are dropped, the side is read from a prefix
//    ("Left", "Right", "L_", "R.", "L " or a capital L/R before a capital, as in
//    "LHipJoint") or a suffix (".L", "_R", "-L", " R"), and the rest is lower-cased
//    with punctuation removed ("upperleg01.L" -> left, "upperleg01");
//  - limbs by the base name, in priority order (the first pattern that any joint of
//    that side matches wins; then the joint nearest the root), each below the
//    previous one of its chain: hip <- upleg, upperleg, upperleg01, thigh, hip;
//    knee <- leg, lowerleg, lowerleg01, shin, calf, knee; ankle <- foot, ankle;
//    toe <- toebase, toe, toes, toe0, toe31, toe11; shoulder <- arm, upperarm,
//    upperarm01, shoulder; elbow <- forearm, lowerarm, lowerarm01, elbow;
//    wrist <- wrist, hand (so CMU's "LeftShoulder" above "LeftArm" is a clavicle);
//  - neck: the centre joint nearest the root whose base contains "neck"; head: the
//    centre joint nearest the root below the neck whose base is "head" (not "headtop...");
//  - pelvis: the lowest common ancestor of the mapped hips and neck (the root if none);
//  - spine: the joints strictly between pelvis and neck, spread over spine_1..spine_n
//    with first to first and last to last; MakeHuman's default skeleton (spine05 at
//    the pelvis, ..., spine01 below the neck) -> spine03, spine02, spine01, the joints
//    at whose heads our MakeHuman skeleton puts spine_1..3 (makehuman_joints.json).
// BVH joints left out (CMU's LHipJoint, a clavicle, Neck1) are "composed into their
// mapped child": a mapped joint follows its world rotation, which includes them.
//
// Override file (JSON): {"mapping": {"l_shoulder": "LeftArm", "spine_2": null}}
// maps our joint to a BVH joint name, or null to leave it unmapped.
#include "tryon/motion/bvh.h"
#include "tryon/motion/skeleton.h"

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace tryon::motion {

enum class MappingOrigin { None, Automatic, Override };
const char* to_string(MappingOrigin origin);

struct JointMapping {
  /// Per joint of our skeleton: the index of the BVH joint that drives it, -1 if none.
  std::vector<int> source;
  std::vector<MappingOrigin> origin;

  int num_mapped() const;
};

/// A BVH joint name, normalised for matching.
struct NormalisedJointName {
  Side side = Side::Center;
  std::string base;  ///< lower case, letters and digits only
};
NormalisedJointName normalise_joint_name(std::string_view name);

/// The automatic mapping described above (never throws; joints it cannot find stay -1).
JointMapping automatic_joint_mapping(const BvhMotion& motion, const Skeleton& ours = human_skeleton());

/// Applies an override file's text to `mapping`. Throws InvalidInput naming `name`:
/// not JSON, no "mapping" object, an unknown joint of ours, a BVH joint name not in `motion`.
void apply_mapping_overrides(JointMapping& mapping, const BvhMotion& motion, const Skeleton& ours,
                             std::string_view json_text, const std::string& name);
void apply_mapping_overrides(JointMapping& mapping, const BvhMotion& motion, const Skeleton& ours,
                             const std::filesystem::path& path);

/// Throws InvalidInput unless the mapping can drive our skeleton: the pelvis is mapped,
/// no BVH joint drives two of our joints, and each mapped joint's BVH joint lies below
/// the BVH joint of its nearest mapped ancestor.
void check_joint_mapping(const JointMapping& mapping, const BvhMotion& motion, const Skeleton& ours);

}  // namespace tryon::motion
