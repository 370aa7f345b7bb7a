#pragma once
// viewer.bin: the reduced copy of the animation that report.html's 3D
// viewer plays (issue 22; the format is in docs/report.md). Positions are
// quantised to 16 bits over the box of every frame kept (about 0.03 mm on
// a 2 m box), each frame stored as its difference from the previous one,
// the whole zlib-compressed, so that a browser inflates it with
// DecompressionStream("deflate"). Internal to animate.cpp.
#include "tryon/core/mesh.h"

#include <nlohmann/json.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace tryon::pipeline::internal {

struct ViewerMesh {
  std::string name;
  std::string role;  ///< "body" or "garment"
  const MatrixX3iR* F = nullptr;
  int num_vertices = 0;
};

struct ViewerFrame {
  int frame = 0;       ///< output frame index
  double time_s = 0;
  std::string status;  ///< the final verdict in words: clean, penetrating, unresolved, undecided
  /// Per garment (meshes after the body, in order): faces to show red.
  std::vector<std::vector<int>> red_faces;
  /// The frame's worst violation's position, metres, when it has one.
  std::optional<Eigen::Vector3d> violation;
};

/// Fills `positions` (one pointer per mesh, body first) with frame k as verified.
using PoseFrame = std::function<void(int frame, std::vector<const MatrixX3dR*>& positions)>;

struct ViewerTrack {
  nlohmann::json meta;  ///< report.json's "viewer" (file, frames kept, meshes, box, subset in words)
  std::string bytes;    ///< viewer.bin
};

/// The track of `frames` (verified, in order): all of them if viewer.bin
/// stays within max_bytes, else every n-th (n as small as fits) plus each of
/// `must_keep` (events' worst frames). Deterministic.
/// @pre meshes[0] is the body; frames not empty
ViewerTrack build_viewer_track(const std::vector<ViewerMesh>& meshes, const std::vector<ViewerFrame>& frames,
                               const std::vector<int>& must_keep, const PoseFrame& pose, long long max_bytes);

}  // namespace tryon::pipeline::internal
