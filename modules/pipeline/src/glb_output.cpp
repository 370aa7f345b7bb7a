#include "glb_output.h"

#include "tryon/core/errors.h"
#include "tryon/core/number_text.h"
#include "tryon/render/renderer.h"
#include "tryon/report/gltf_export.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace tryon::pipeline::internal {

namespace {

// The glb's four influences per vertex over the body file's own joints, exact:
// avatar joints that follow the same joint of ours move alike, so their
// weights are merged (on the strongest of them) before the strongest four are
// kept, and the glb skins the body exactly as it was verified (unless a
// vertex moves with more than four of our joints).
void own_skin_influences(const io::MeshSkin& skin, const std::vector<int>& our_joint, report::MatrixX4iR& joints,
                         report::MatrixX4dR& weights) {
  const Eigen::Index nv = skin.joint.rows();
  joints = report::MatrixX4iR::Zero(nv, 4);
  weights = report::MatrixX4dR::Zero(nv, 4);
  for (Eigen::Index v = 0; v < nv; ++v) {
    std::vector<std::pair<double, int>> merged;  // (weight, avatar joint), one per joint of ours
    std::map<int, std::size_t> slot_of;          // joint of ours -> index into merged
    for (Eigen::Index s = 0; s < skin.joint.cols() && skin.joint(v, s) >= 0; ++s) {
      const int a = skin.joint(v, s);
      const auto [it, added] = slot_of.emplace(our_joint[a], merged.size());
      if (added) merged.push_back({0.0, a});  // slots are strongest first: the first is the strongest
      merged[it->second].first += skin.weight(v, s);
    }
    std::stable_sort(merged.begin(), merged.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
    for (std::size_t k = 0; k < std::min<std::size_t>(4, merged.size()); ++k) {
      joints(v, static_cast<Eigen::Index>(k)) = merged[k].second;
      weights(v, static_cast<Eigen::Index>(k)) = merged[k].first;
    }
  }
}

// The body contact's posed-space corrections as the glb's bind-space
// displacements: glTF skins v + d to LBS(v) + A d, A the vertex's blended
// rotation sum_s w_s R_j(s) over the glb's own influences (joint indices of
// ours, or of the body file's own skeleton mapped by `our_joint`), so
// d = A^-1 d_posed puts the vertex where it was verified. A vertex whose A
// is nearly singular (opposed rotations blended) keeps no displacement.
std::vector<std::pair<int, Eigen::Vector3d>> bind_space_displacements(
    const std::vector<std::pair<int, Eigen::Vector3d>>& posed, const report::MatrixX4iR& joints,
    const report::MatrixX4dR& weights, const std::vector<Eigen::Isometry3d>& T, const std::vector<int>& our_joint,
    int& dropped) {
  std::vector<std::pair<int, Eigen::Vector3d>> out;
  for (const auto& [v, d] : posed) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    double sum = 0;
    for (int s = 0; s < 4; ++s) {
      const double w = weights(v, s);
      if (!(w > 0)) continue;
      const int j = our_joint.empty() ? joints(v, s) : our_joint[static_cast<std::size_t>(joints(v, s))];
      A += w * T[static_cast<std::size_t>(j)].linear();
      sum += w;
    }
    if (!(sum > 0) || std::abs((A / sum).determinant()) < 1e-6) {
      ++dropped;
      continue;
    }
    out.emplace_back(v, (A / sum).inverse() * d);
  }
  return out;
}

}  // namespace

json write_glb(const GlbInputs& in, Poser& poser, const std::filesystem::path& file) {
  report::AnimationScene scene;
  scene.body_V = in.body.V;
  scene.body_F = in.body.F;
  scene.body_polygons = in.body.polygons;
  for (const motion::SkeletonJoint& j : in.rig.skeleton.joints) {
    scene.joint_names.push_back(j.name);
    scene.joint_parents.push_back(j.parent);
    scene.joint_positions.push_back(j.position);
  }
  // The body file's own skeleton when it came with one (posed below, each
  // joint as the joint of ours it follows), with its own weights.
  const bool own = in.avatar != nullptr;
  if (own) {
    for (const io::SkinJoint& j : in.body_skin->joints) {
      scene.own_skeleton.names.push_back(j.name);
      scene.own_skeleton.parents.push_back(j.parent);
      scene.own_skeleton.bind.push_back(j.bind);
    }
    own_skin_influences(*in.body_skin, in.avatar->our_joint, scene.skin_joints, scene.skin_weights);
  } else {
    const int nv = in.body.num_vertices();
    scene.skin_joints = report::MatrixX4iR::Zero(nv, 4);
    scene.skin_weights = report::MatrixX4dR::Zero(nv, 4);
    for (int v = 0; v < nv; ++v)
      for (int s = 0; s < std::min(4, in.rig.weights.max_influences()); ++s)
        if (in.rig.weights.joint(v, s) >= 0) {
          scene.skin_joints(v, s) = in.rig.weights.joint(v, s);
          scene.skin_weights(v, s) = in.rig.weights.weight(v, s);
        }
  }
  // Frames at the glb rate, at most glb_max_frames, chosen once by the
  // writer's own rule (report::morph_frame_indices): choosing here too, by
  // another rounding, halved the rate (46 frames at 5 fps for 10).
  report::GlbOptions go;
  go.morph_frames_per_second = in.config.output.glb_fps;
  go.max_morph_frames = in.config.output.glb_max_frames;
  std::vector<double> times;
  for (const FrameVerdict& fv : in.frames) times.push_back(fv.time_s);
  const std::vector<int> ks = report::morph_frame_indices(times, go);
  for (std::size_t g = 0; g < in.garments.size(); ++g) {
    report::AnimatedGarment ag;
    ag.name = in.garment_names[g];
    ag.V_rest = in.garments[g].V;
    ag.F = in.garments[g].F;
    ag.polygons = in.garments[g].polygons;
    ag.colour = render::cloth_colour(static_cast<int>(g));
    scene.garments.push_back(std::move(ag));
  }
  const int nj = in.rig.skeleton.num_joints();
  int displacements_dropped = 0;  // body contact moves the glb cannot carry (see bind_space_displacements)
  for (int k : ks) {
    poser.pose(in.motion.full, in.motion.frames[k]);
    scene.frame_times.push_back(in.frames[k].time_s);
    scene.joint_rotations.emplace_back(in.motion.full.q_local.begin() + static_cast<std::ptrdiff_t>(in.motion.frames[k]) * nj,
                                       in.motion.full.q_local.begin() + static_cast<std::ptrdiff_t>(in.motion.frames[k] + 1) * nj);
    scene.root_translations.push_back(in.motion.full.root_position[in.motion.frames[k]]);
    if (own) {
      std::vector<Eigen::Isometry3d> posed;
      for (std::size_t a = 0; a < in.body_skin->joints.size(); ++a)
        posed.push_back(poser.joint_transforms()[static_cast<std::size_t>(in.avatar->our_joint[a])] *
                        in.body_skin->joints[a].bind);
      scene.own_skeleton.frames.push_back(std::move(posed));
    }
    for (std::size_t g = 0; g < in.garments.size(); ++g) scene.garments[g].V_frames.push_back(poser.garment(g));
    const FrameCorrection* fc = poser.correction(in.motion.frames[k]);
    scene.body_displacements.push_back(
        fc ? bind_space_displacements(fc->body, scene.skin_joints, scene.skin_weights, poser.joint_transforms(),
                                      own ? in.avatar->our_joint : std::vector<int>(), displacements_dropped)
           : std::vector<std::pair<int, Eigen::Vector3d>>());
  }
  const report::GlbSummary s = report::write_animation_glb(file, scene, go);
  // The writer samples the chosen frames again: on these evenly spaced
  // frames it keeps every one (checked, as the report's numbers rest on it).
  TRYON_ASSERT(static_cast<std::size_t>(s.num_morph_frames) == ks.size(),
               "the glb writer dropped frames the pipeline chose");
  // Which part of the motion the file holds, and why not all of it.
  const double motion_s = times.back() - times.front();
  const double held_s = in.frames[ks.back()].time_s - times.front();
  const json fps = ks.size() > 1 ? json((ks.size() - 1) / held_s) : json(nullptr);
  json glb = {{"file", "animation.glb"},
                   {"frames", s.num_frames},
                   {"morph_frames", s.num_morph_frames},
                   {"duration_s", s.duration},
                   {"fps_requested", in.config.output.glb_fps},
                   {"fps", fps},
                   {"motion_duration_s", motion_s},
                   {"covers_s", {0.0, held_s}},
                   {"textures_embedded", s.textures_embedded},
                   {"textures_not_embedded", s.textures_not_embedded},
                   {"bytes", s.bytes},
                   {"body_contact_moves_left_out", displacements_dropped}};
  if (in.config.rig.skinning == "dqs")
    glb["skinning_note"] = "glTF skins by linear blending only: the glb's body differs from the frames as "
                                     "verified, which used dual-quaternion skinning";
  if (static_cast<int>(ks.size()) == in.config.output.glb_max_frames && held_s + 1e-9 < motion_s)
    glb["note"] = "at most output.glb_max_frames = " + std::to_string(in.config.output.glb_max_frames) +
                            " frames at " + short_decimal(in.config.output.glb_fps, 3) + " fps: the file holds " +
                            short_decimal(held_s, 2) + " s of the " + short_decimal(motion_s, 2) + " s motion";
  return glb;
}

}  // namespace tryon::pipeline::internal
