#pragma once
// Retargeting a BVH motion onto our skeleton.
//
// Method (docs/motion.md gives the derivation). For our joint j driven by BVH
// joint s (joint_mapping.h), in frame f, all in our axes (conventions.h):
//   D = C q_world_s(f) q_world_s(rest)^-1 C^-1, the world rotation the source
//       joint undergoes from its rest pose (C = to_ours; q_world_s(rest) = 1 in BVH);
//   if j has an aim child k (the child on the same side, e.g. l_knee for l_hip, neck
//   for spine_3; through unmapped joints of ours) driven by BVH joint t, the source
//   bone s->t may bend through unmapped BVH joints, so D is corrected by the smallest
//   rotation A taking D d_rest onto d_now (d = p_t - p_s at rest and in frame f; for
//   the pelvis, when both hips are mapped, d = p_t - the hips' midpoint, since a source
//   root away from the hips, as MakeHuman's behind them, says nothing of the spine's
//   lean): W_j = A D. Without an aim child W_j = D. An unmapped joint of ours keeps its
//   parent's world rotation (W_j = W_parent).
//   Relative alignment (default): our bone keeps its bind direction when the source is
//   at its rest pose: world rotation of j = W_j, so our bone b_j turns by exactly the
//   rotation the source bone undergoes from its own rest direction.
//   Absolute alignment: world rotation of j = W_j R_j, with R_j the smallest rotation
//   from our bind bone direction to the source's rest bone direction (leaf joints take
//   their parent's R), so our bones point where the source bones point in every frame.
//   The pelvis's R instead takes our pelvis frame (the hips' midpoint -> the first spine
//   joint exactly, then right hip -> left hip) onto the source's, when both hips are mapped
//   (MakeHuman's root bone to the spine is horizontal: it would tilt the whole body).
//   Local rotation (what skinning uses, relative to the bind pose, in which every joint
//   frame is the world frame): q_local_j = q_world_parent^-1 q_world_j.
//   Root translation: p_pelvis(f) = bind pelvis + k C (p_s(f) - p_s(rest)) with
//   k = our leg length / source leg length (mean over the mapped sides of
//   hip-knee + knee-ankle); without legs, k = source unit in metres.
#include "tryon/motion/bvh.h"
#include "tryon/motion/conventions.h"
#include "tryon/motion/joint_mapping.h"
#include "tryon/motion/rotation.h"
#include "tryon/motion/skeleton.h"

#include <Eigen/Geometry>

#include <vector>

namespace tryon::motion {

enum class RestAlignment { Relative, Absolute };
/// "relative" / "absolute"; InvalidInput otherwise.
RestAlignment parse_rest_alignment(const std::string& text);
const char* to_string(RestAlignment a);

struct RetargetOptions {
  /// Source axes and units (default: detected).
  ConventionOptions conventions;
  /// Scale of the root translation; 0 (default): our leg length / source leg length.
  double root_scale = 0.0;
  /// Relative (default): a source at its rest pose gives our bind pose.
  /// Absolute: our bones take the source's bone directions, rest pose included.
  RestAlignment rest_alignment = RestAlignment::Relative;
};

/// The motion on our skeleton. Entry f * num_joints + j.
struct RetargetedMotion {
  Skeleton skeleton;  ///< ours, with bind positions (metres)
  int num_frames = 0;
  double frame_time = 0.0;  ///< seconds, as the source
  /// #frames*#joints local rotations relative to the bind pose (unit quaternions).
  std::vector<Eigen::Quaterniond> q_local;
  /// #frames pelvis (root) positions, metres, our world frame.
  std::vector<Eigen::Vector3d> root_position;

  // What was used.
  JointMapping mapping;
  SourceConventions conventions;
  double root_scale = 0.0;
  double source_leg_length = 0.0;  ///< source units; 0 without legs
  double our_leg_length = 0.0;     ///< metres

  int num_joints() const { return skeleton.num_joints(); }
  const Eigen::Quaterniond& local(int f, int j) const {
    return q_local[static_cast<std::size_t>(f) * num_joints() + j];
  }
};

/// Retargets `source` onto `ours` (@pre ours.has_positions) with `mapping`
/// (checked with check_joint_mapping). Frames run in parallel (TBB), each into its
/// own slots: the result does not depend on the thread count. O(#frames * #joints).
RetargetedMotion retarget(const BvhMotion& source, const Skeleton& ours, const JointMapping& mapping,
                          const RetargetOptions& options = {});

/// Our skeleton posed: world positions (metres) and rotations of every joint in every
/// frame, p_j = p_parent + q_world_parent (bind_j - bind_parent).
struct SkeletonPoses {
  int num_frames = 0;
  int num_joints = 0;
  std::vector<Eigen::Vector3d> p_world;
  std::vector<Eigen::Quaterniond> q_world;
  const Eigen::Vector3d& position(int f, int j) const { return p_world[static_cast<std::size_t>(f) * num_joints + j]; }
  const Eigen::Quaterniond& orientation(int f, int j) const {
    return q_world[static_cast<std::size_t>(f) * num_joints + j];
  }
};
SkeletonPoses pose_skeleton(const RetargetedMotion& motion);

/// A BVH of our skeleton (metres): root OFFSET 0 0 0 with position channels holding the
/// pelvis position (so readers that add or replace the root OFFSET agree), every other
/// joint's OFFSET its bind bone, rotation channels in `order` (default Z X Y) holding
/// the local rotations; leaf joints get an End Site at their "end" point, or, without
/// one, continuing their incoming bone by a third of its length.
BvhMotion retargeted_to_bvh(const RetargetedMotion& motion, const EulerOrder& order = {Axis::Z, Axis::X, Axis::Y});

}  // namespace tryon::motion
