#pragma once
// What the frame loop and the outputs of run_animation share: the rig used,
// the retargeted motion, each frame's contact corrections, and the Poser
// that makes any verified frame again exactly as it was verified.
// Internal to the pipeline module.
#include "tryon/bind/garment_binding.h"
#include "tryon/core/mesh.h"
#include "tryon/motion/retarget.h"
#include "tryon/motion/skeleton.h"
#include "tryon/rig/skin_weights.h"
#include "tryon/rig/skinning.h"

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <map>
#include <memory>
#include <utility>
#include <vector>

namespace tryon::pipeline::internal {

using json = nlohmann::json;

// The rig of the body (embedded and weighted, read from the cache, or the body file's own).
struct Rig {
  motion::Skeleton skeleton;
  rig::SkinWeights weights;
  bool from_cache = false;
  json info;
};

// The motion retargeted onto the rig's skeleton, and the source frames the run uses.
struct Motion {
  motion::RetargetedMotion full;  // every source frame
  std::vector<int> frames;        // source frames kept, in order
  json info;
};

// A frame's contact corrections as sparse displacements (vertex, offset):
// of the skinned body, and of each garment after its deformation. Kept per
// verified frame so that the pictures, the video and the glb show each
// frame exactly as it was verified (the response carries corrections from
// frame to frame, so a frame cannot be made again on its own).
struct FrameCorrection {
  std::vector<std::pair<int, Eigen::Vector3d>> body;
  std::vector<std::vector<std::pair<int, Eigen::Vector3d>>> garments;
};

inline std::vector<std::pair<int, Eigen::Vector3d>> sparse_difference(const MatrixX3dR& after, const MatrixX3dR& before) {
  std::vector<std::pair<int, Eigen::Vector3d>> d;
  for (int v = 0; v < after.rows(); ++v)
    if (after.row(v) != before.row(v)) d.emplace_back(v, (after.row(v) - before.row(v)).transpose());
  return d;
}

inline void add_sparse(MatrixX3dR& V, const std::vector<std::pair<int, Eigen::Vector3d>>& d) {
  for (const auto& [v, offset] : d) V.row(v) += offset.transpose();
}

// Skins the body and deforms every garment for one source frame, into
// caller-owned buffers (no allocation once they have their size); with a
// frame's corrections stored, applies them as the frame loop made them.
class Poser {
 public:
  Poser(const TriangleMesh& body, const Rig& rig, const std::vector<bind::GarmentBinding>& bindings, bool dqs)
      : body_(body), skeleton_(rig.skeleton) {
    if (dqs)
      dqs_ = std::make_unique<rig::DualQuaternionSkinning>(body.V, rig.weights);
    else
      lbs_ = std::make_unique<rig::LinearBlendSkinning>(body.V, rig.weights);
    for (const bind::GarmentBinding& b : bindings) deformers_.emplace_back(b, body.F);
    V_garments_.resize(bindings.size());
    V_body_.resize(body.V.rows(), 3);
  }

  // The frame as the loop verified it (skinning, then the stored corrections).
  void pose(const motion::RetargetedMotion& m, int source_frame) {
    skin(m, source_frame);
    const auto it = corrections_.find(source_frame);
    if (it != corrections_.end()) add_sparse(V_body_, it->second.body);
    deform();
    if (it != corrections_.end())
      for (std::size_t g = 0; g < V_garments_.size(); ++g) add_sparse(V_garments_[g], it->second.garments[g]);
  }

  void skin(const motion::RetargetedMotion& m, int source_frame) {
    q_.assign(m.q_local.begin() + static_cast<std::ptrdiff_t>(source_frame) * m.num_joints(),
              m.q_local.begin() + static_cast<std::ptrdiff_t>(source_frame + 1) * m.num_joints());
    T_ = rig::skinning_transforms_from_local(skeleton_, q_, m.root_position[source_frame]);
    if (lbs_)
      lbs_->apply(T_, V_body_);
    else
      dqs_->apply(T_, V_body_);
  }
  void deform() {
    for (std::size_t g = 0; g < deformers_.size(); ++g) deformers_[g].deform(V_body_, V_garments_[g]);
  }

  MatrixX3dR& body() { return V_body_; }
  MatrixX3dR& garment(std::size_t g) { return V_garments_[g]; }
  /// The joints' moves from the bind pose the last skin() used (skinning.h's T_j).
  const std::vector<Eigen::Isometry3d>& joint_transforms() const { return T_; }
  void store(int source_frame, FrameCorrection correction) { corrections_[source_frame] = std::move(correction); }
  /// The frame's stored corrections, or null.
  const FrameCorrection* correction(int source_frame) const {
    const auto it = corrections_.find(source_frame);
    return it == corrections_.end() ? nullptr : &it->second;
  }

 private:
  const TriangleMesh& body_;
  const motion::Skeleton& skeleton_;
  std::unique_ptr<rig::LinearBlendSkinning> lbs_;
  std::unique_ptr<rig::DualQuaternionSkinning> dqs_;
  std::vector<bind::GarmentDeformer> deformers_;
  std::vector<Eigen::Quaterniond> q_;
  std::vector<Eigen::Isometry3d> T_;
  MatrixX3dR V_body_;
  std::vector<MatrixX3dR> V_garments_;
  std::map<int, FrameCorrection> corrections_;
};

}  // namespace tryon::pipeline::internal
