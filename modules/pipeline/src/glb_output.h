#pragma once
// animation.glb of a run (docs/report.md): the body with its skeleton (ours,
// or the body file's own) and weights, the motion, the body contact as
// sparse morph targets, each garment as baked morph targets, every sampled
// frame posed exactly as it was verified. Internal to the pipeline module.
#include "posing.h"

#include "tryon/io/assimp_reader.h"
#include "tryon/pipeline/animate.h"
#include "tryon/rig/avatar_rig.h"

#include <filesystem>
#include <string>
#include <vector>

namespace tryon::pipeline::internal {

struct GlbInputs {
  const PipelineConfig& config;
  const TriangleMesh& body;
  const std::vector<TriangleMesh>& garments;
  const std::vector<std::string>& garment_names;
  const Rig& rig;
  const Motion& motion;
  const std::vector<FrameVerdict>& frames;  ///< the run's, one per output frame
  const rig::AvatarRig* avatar = nullptr;   ///< the body file's own rig, or null
  const io::MeshSkin* body_skin = nullptr;  ///< with avatar: its skeleton and weights
};

/// Writes `file` at config.output.glb_fps (at most glb_max_frames frames),
/// posing each sampled frame with `poser`; returns report.json's "glb".
json write_glb(const GlbInputs& in, Poser& poser, const std::filesystem::path& file);

}  // namespace tryon::pipeline::internal
