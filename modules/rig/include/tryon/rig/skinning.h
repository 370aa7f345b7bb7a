#pragma once
// Linear blend skinning and dual quaternion skinning: built once from the rest
// body and its weights, applied per frame to the joints' transforms.
//
// Joint transforms (bind pose -> posed), one per skeleton joint: in the bind
// pose every joint frame is the world frame (motion/skeleton.h), so joint j
// with posed world rotation q_world_j and position p_world_j (as
// motion::pose_skeleton gives them) moves a rest point x to
//   T_j(x) = p_world_j + q_world_j (x - bind_j).
//
// LBS:  v' = (sum_k w_k T_{j_k}) v (the blended 3x4 matrix applied once).
// DQS (Kavan, Collins, Zara and O'Sullivan, "Geometric Skinning with
// Approximate Dual Quaternion Blending", ACM TOG 2008): the unit dual
// quaternions of the T_j are blended with weights w_k, each sign-aligned with
// the vertex's strongest influence (antipodality, section 4.1), normalised by
// the real part's norm, and applied as a rigid motion (eq. 4 and 5).
// Normals: LBS applies the blended matrix's 3x3 part then normalises (exact for
// rigid parts, the usual approximation across joints); DQS rotates by the
// blended rotation (exact for its rigid motion).
//
// Both loop over vertex blocks with TBB, each vertex writing its own output
// row: results are independent of the thread count, and apply() allocates
// nothing (outputs are caller-sized).
#include "tryon/core/mesh.h"
#include "tryon/motion/retarget.h"
#include "tryon/motion/skeleton.h"
#include "tryon/rig/skin_weights.h"

#include <Eigen/Geometry>

#include <vector>

namespace tryon::rig {

/// The transforms T_j above from world joint positions and rotations (#joints
/// each, metres). @pre bind.has_positions, sizes match (InvalidInput).
std::vector<Eigen::Isometry3d> skinning_transforms(const motion::Skeleton& bind,
                                                   const std::vector<Eigen::Vector3d>& p_world,
                                                   const std::vector<Eigen::Quaterniond>& q_world);

/// Same for frame `frame` of `poses`, into `out` (resized only when its size is
/// wrong, so a loop over frames allocates once).
void skinning_transforms(const motion::Skeleton& bind, const motion::SkeletonPoses& poses, int frame,
                         std::vector<Eigen::Isometry3d>& out);

/// A joint's local rotation from angles in degrees about its bind axes (= the
/// world's x, y, z, since bind orientations are the identity), applied about x
/// first, then y, then z: q = Rz(z) Ry(y) Rx(x) (`tryon pose --rotate J:X,Y,Z`).
Eigen::Quaterniond local_rotation_degrees(const Eigen::Vector3d& xyz_degrees);

/// One pose from local joint rotations (#joints, relative to the bind pose, as
/// motion::RetargetedMotion::q_local) and the root (pelvis) position, metres:
/// motion::pose_skeleton of a one-frame motion, then the transforms above.
std::vector<Eigen::Isometry3d> skinning_transforms_from_local(const motion::Skeleton& bind,
                                                              const std::vector<Eigen::Quaterniond>& q_local,
                                                              const Eigen::Vector3d& p_root);

class LinearBlendSkinning {
 public:
  /// `V_rest` #V by 3 rest positions (metres), `weights` for that body
  /// (check_skin_weights passes, same #V), `N_rest` empty or #V by 3 unit rest
  /// normals (needed for the normal output). Throws InvalidInput.
  LinearBlendSkinning(const MatrixX3dR& V_rest, const SkinWeights& weights, const MatrixX3dR& N_rest = {});

  /// V_out (#V by 3, sized by the caller) = the skinned positions.
  /// `joint_transforms`: #joints T_j (skinning_transforms). Thread-safe (const).
  void apply(const std::vector<Eigen::Isometry3d>& joint_transforms, Eigen::Ref<MatrixX3dR> V_out) const;
  /// Positions and unit normals. @pre built with N_rest.
  void apply(const std::vector<Eigen::Isometry3d>& joint_transforms, Eigen::Ref<MatrixX3dR> V_out,
             Eigen::Ref<MatrixX3dR> N_out) const;

  int num_vertices() const { return static_cast<int>(V_rest_.rows()); }
  int num_joints() const { return num_joints_; }
  /// Used (joint, weight) pairs: the work of one apply().
  long long num_influences() const { return static_cast<long long>(joint_.size()); }

 private:
  template <bool kNormals>
  void run(const std::vector<Eigen::Isometry3d>& T, Eigen::Ref<MatrixX3dR>* V_out, Eigen::Ref<MatrixX3dR>* N_out) const;
  MatrixX3dR V_rest_, N_rest_;
  std::vector<int> offset_, joint_;  // CSR: influences of vertex v are [offset_[v], offset_[v+1])
  std::vector<double> weight_;
  int num_joints_ = 0;
};

class DualQuaternionSkinning {
 public:
  /// As LinearBlendSkinning.
  DualQuaternionSkinning(const MatrixX3dR& V_rest, const SkinWeights& weights, const MatrixX3dR& N_rest = {});

  /// Converts the transforms into dual quaternions (an internal buffer sized at
  /// construction), then skins. Not reentrant on one object (the buffer); use
  /// one object per thread that skins concurrently. Rotations must be rigid
  /// (Isometry3d; scaling is not represented by a unit dual quaternion).
  void apply(const std::vector<Eigen::Isometry3d>& joint_transforms, Eigen::Ref<MatrixX3dR> V_out);
  void apply(const std::vector<Eigen::Isometry3d>& joint_transforms, Eigen::Ref<MatrixX3dR> V_out,
             Eigen::Ref<MatrixX3dR> N_out);

  int num_vertices() const { return static_cast<int>(V_rest_.rows()); }
  int num_joints() const { return num_joints_; }
  long long num_influences() const { return static_cast<long long>(joint_.size()); }

 private:
  template <bool kNormals>
  void run(const std::vector<Eigen::Isometry3d>& T, Eigen::Ref<MatrixX3dR>* V_out, Eigen::Ref<MatrixX3dR>* N_out);
  MatrixX3dR V_rest_, N_rest_;
  std::vector<int> offset_, joint_;
  std::vector<double> weight_;
  std::vector<double> dq_;  // 8 per joint: real (w x y z), dual (w x y z)
  int num_joints_ = 0;
};

}  // namespace tryon::rig
