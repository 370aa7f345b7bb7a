#pragma once
// A rigged body's own skeleton and skin weights ("bring your own rig"): a glTF
// or FBX avatar read with io::read_assimp, carried onto our skeleton so that
// motion retargeted onto ours (motion/retarget.h) drives the avatar with the
// weights its artist painted, instead of our embedding and bone heat.
//
// Method:
//  1. Which avatar joint is which of ours: the automatic mapping from joint
//     names that BVH files use (motion/joint_mapping.h, with its override file,
//     `{"mapping": {"l_shoulder": "upperarm01.L"}}`), on the avatar's joint
//     tree. The limbs (hips, knees, ankles, shoulders, elbows, wrists), the
//     pelvis and the neck must be mapped; the rest may be left out.
//  2. Our bind pose: each mapped joint of ours at its avatar joint's bind
//     position. A joint of ours left out lies on the line from its nearest
//     mapped ancestor to its nearest mapped descendant along its chain, at the
//     fraction of the joints walked (spine_2 between spine_1 and spine_3); a
//     toe the rig lacks (a rig that ends at the foot) goes to the ball of the
//     foot, 3/4 of the way from the ankle to the front of the vertices that
//     move with the ankle, a quarter of the ankle's height above their sole
//     (continuing the shin would point the foot down, and absolute alignment
//     would turn it forward); another leaf continues its parent's bone by half.
//  3. Weights: an avatar joint mapped to one of ours gives its weights to it;
//     one left out (a clavicle, a finger, a twist bone) gives them to the joint
//     of ours that its nearest mapped ancestor gives to, so it moves rigidly
//     with it (its own rotation is not in the motion, which drives only ours);
//     one above the pelvis's to the pelvis. Per vertex the weights given to the
//     same joint of ours are summed.
//  4. Frame: ours is y up with the character's left at +x (so it faces +z, as
//     glTF's characters do): an avatar whose left hip is not at larger x than
//     its right, or whose neck is not above its pelvis, is refused.
// Posing the avatar's own joints from ours: avatar joint a follows our joint
// our_joint[a]: its posed frame is T_{our_joint[a]} * bind_a (skinning.h's T),
// and skinning with the avatar's joints and weights gives exactly what
// skinning with ours gives, since every weight of a went to our_joint[a].
#include "tryon/core/mesh.h"
#include "tryon/io/assimp_reader.h"
#include "tryon/motion/joint_mapping.h"
#include "tryon/motion/skeleton.h"
#include "tryon/rig/skin_weights.h"

#include <string>
#include <string_view>
#include <vector>

namespace tryon::rig {

struct AvatarRig {
  motion::Skeleton skeleton;  ///< ours, with bind positions at the avatar's joints (metres)
  SkinWeights weights;        ///< the avatar's weights given to our joints, on the body read
  /// Per avatar joint (io::MeshSkin::joints): the joint of ours it follows.
  std::vector<int> our_joint;
  /// Per joint of ours: the avatar joint it stands at, -1 for one placed between others.
  motion::JointMapping mapping;
  std::vector<std::string> avatar_joint_names;
};

/// The avatar's joint tree as a BVH hierarchy without frames (names, parents,
/// offsets = bind position differences): what the name-based mapping reads.
motion::BvhMotion avatar_hierarchy(const io::MeshSkin& skin);

/// Steps 1-4 above. `body` is the mesh read with `skin` (same vertices);
/// `mapping_json` is an override file's text ("" for none, `mapping_name` names it).
/// Throws InvalidInput naming `name`: an empty skin, a vertex count that differs,
/// a required joint not found (listing them, with the avatar's joint names), a
/// mapping that cannot drive our skeleton, two joints of ours at one point, a
/// frame other than ours.
AvatarRig avatar_rig(const TriangleMesh& body, const io::MeshSkin& skin, const std::string& name,
                     std::string_view mapping_json = {}, const std::string& mapping_name = {});

}  // namespace tryon::rig
