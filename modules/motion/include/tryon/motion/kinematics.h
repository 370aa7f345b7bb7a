#pragma once
// Forward kinematics of a BVH motion: world positions and orientations of every
// joint in every frame.
//
// Per joint j with parent p, in frame f:
//   q_local = product of its rotation channels in channel order (rotation.h),
//   t_local = OFFSET, with each position channel replacing its component
//             (Blender's and three.js's reading), or, on a non-root joint of a
//             motion whose non_root_positions is Relative, added to it (bvh.h);
//   q_world(j) = q_world(p) * q_local,  p_world(j) = p_world(p) + q_world(p) * t_local;
//   the root: q_world = q_local, p_world = t_local.
// Positions are in file units and axes, orientations map joint-frame vectors to world.
// The rest pose is every rotation 0 and every translation its OFFSET.
#include "tryon/motion/bvh.h"

#include <Eigen/Geometry>

#include <vector>

namespace tryon::motion {

/// World poses, frame-major: entry f * num_joints + j.
struct JointTrajectories {
  int num_frames = 0;
  int num_joints = 0;
  std::vector<Eigen::Vector3d> p_world;     ///< #frames*#joints positions, file units
  std::vector<Eigen::Quaterniond> q_world;  ///< #frames*#joints unit quaternions

  const Eigen::Vector3d& position(int f, int j) const { return p_world[static_cast<std::size_t>(f) * num_joints + j]; }
  const Eigen::Quaterniond& orientation(int f, int j) const {
    return q_world[static_cast<std::size_t>(f) * num_joints + j];
  }
};

/// Local rotation of joint j in frame f (identity for a joint without rotation channels).
Eigen::Quaterniond local_rotation(const BvhMotion& motion, int frame, int joint);

/// Local translation of joint j in frame f (OFFSET with its position channels, as above).
Eigen::Vector3d local_translation(const BvhMotion& motion, int frame, int joint);

/// World poses of every joint in every frame. Frames run in parallel (TBB), each
/// written into its own slots, so the result does not depend on the thread count.
/// O(#frames * #joints). @pre check_bvh(motion) would pass (the reader guarantees it).
JointTrajectories forward_kinematics(const BvhMotion& motion);

/// The rest pose: world positions of the joints (rotations all identity) and of
/// the End Sites (NaN for joints without one), file units.
struct RestPose {
  std::vector<Eigen::Vector3d> p_joint;
  std::vector<Eigen::Vector3d> p_end_site;
};
RestPose rest_pose(const BvhMotion& motion);

/// World position of joint j's End Site in frame f of `poses` (@pre has_end_site).
Eigen::Vector3d end_site_position(const BvhMotion& motion, const JointTrajectories& poses, int frame, int joint);

}  // namespace tryon::motion
