#pragma once
// The dressed character in motion as one glTF 2.0 binary file (.glb), written
// with TinyGLTF (Debian's libtinygltf-dev). Layout (docs/report.md):
//   - the body: a skinned mesh (POSITION, NORMAL, JOINTS_0, WEIGHTS_0 of its
//     rest pose) with a skin over the skeleton's joint nodes;
//   - the skeleton: one node per joint, children under their parents, each
//     node's translation its bind offset from the parent (the root's: its bind
//     position), rotation identity at bind; inverse bind matrices are pure
//     translations because every bind orientation is the identity;
//   - or, for a body rigged in its own file (rig/avatar_rig.h), that file's
//     skeleton instead: its joint names, tree and bind frames (inverse bind
//     matrices their inverses), each joint at the posed frames given, with a
//     translation channel wherever its offset from its parent changes;
//   - one animation: per joint a rotation channel (LINEAR, all frames), the
//     root's translation channel (LINEAR), and per garment a "weights"
//     channel (STEP) that shows morph target k during sampled frame k;
//   - each garment: a mesh whose morph targets are its baked positions
//     (POSITION and NORMAL displacements from the rest shape) at frames
//     subsampled to a chosen rate and count;
//   - one material per mesh (metallic 0, roughness 0.8, double-sided for the
//     garments, which are open surfaces), distinct base colours;
//   - a mesh given with its file's polygons and texture coordinates has
//     TEXCOORD_0 (v flipped: glTF's origin is the top left), its vertices
//     split where a vertex has several texture coordinates (a seam), each
//     split vertex with the same position, normal, weights and morphs.
// Everything is in the caller's units (metres) with y up, as glTF wants.
#include "tryon/core/mesh.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <filesystem>
#include <string>
#include <vector>

namespace tryon::report {

using MatrixX4iR = Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor>;
using MatrixX4dR = Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>;

struct AnimatedGarment {
  std::string name;  ///< node and mesh name, e.g. "suit"
  MatrixX3dR V_rest; ///< #V by 3 rest positions (the base shape)
  MatrixX3iR F;      ///< #F by 3 vertex indices
  /// Baked positions, #V by 3 each: one per animation frame (frame_indices
  /// empty), or one per entry of frame_indices. Only the frames that become
  /// morph targets are read, so a long motion need not be baked in full:
  /// bake the frames of morph_frame_indices(frame_times, options).
  std::vector<MatrixX3dR> V_frames;
  /// Empty, or the animation frame of each V_frames entry (strictly increasing).
  std::vector<int> frame_indices;
  Eigen::Vector3d colour{0.2, 0.38, 0.65};  ///< sRGB in [0, 1]
  /// Null, or the polygons F triangulates (TriangleMesh::polygons): with
  /// texture coordinates, written as TEXCOORD_0.
  std::shared_ptr<const PolygonFaces> polygons;
};

/// Everything the file holds, as plain data.
struct AnimationScene {
  // The body, in its rest (bind) pose.
  MatrixX3dR body_V;  ///< #V by 3 positions
  MatrixX3iR body_F;  ///< #F by 3 vertex indices, counter-clockwise seen from outside
  MatrixX3dR body_N;  ///< empty, or #V by 3 unit normals (empty: area-weighted face normals)
  Eigen::Vector3d body_colour{0.87, 0.74, 0.64};  ///< sRGB in [0, 1]
  /// Null, or the polygons body_F triangulates, as AnimatedGarment::polygons.
  std::shared_ptr<const PolygonFaces> body_polygons;

  // The skeleton: parents come before their children; exactly one root (-1).
  std::vector<std::string> joint_names;           ///< #J unique names
  std::vector<int> joint_parents;                 ///< #J parent indices, -1 for the root
  std::vector<Eigen::Vector3d> joint_positions;   ///< #J bind positions, world frame (bind orientations are identity)

  /// Empty, or the skeleton written instead of the one above: the body's own
  /// (rig/avatar_rig.h); skin_joints then index these joints, and the skeleton
  /// above only says nothing (its fields must still be valid). Parents come
  /// before their children; exactly one root, joint 0.
  struct OwnSkeleton {
    std::vector<std::string> names;       ///< #A unique names
    std::vector<int> parents;             ///< #A parent indices, -1 for the root
    std::vector<Eigen::Isometry3d> bind;  ///< #A bind frames, world (rigid)
    /// #frames by #A posed world frames (rigid): skinning by them moves a vertex
    /// by frames[f][a] * bind[a]^-1 (a rigged body's pipeline gives T_j * bind[a],
    /// T_j the move of the joint of ours that a follows, rig::skinning_transforms).
    std::vector<std::vector<Eigen::Isometry3d>> frames;
    bool empty() const { return names.empty(); }
  } own_skeleton;

  // Linear-blend skinning data: the (up to) 4 most influential joints per vertex.
  MatrixX4iR skin_joints;   ///< #V by 4 joint indices (any index where the weight is 0)
  MatrixX4dR skin_weights;  ///< #V by 4 weights >= 0, row sums > 0 (renormalised to 1 on export)

  // The motion.
  std::vector<double> frame_times;  ///< #frames seconds, strictly increasing
  /// #frames by #J local rotations relative to the bind pose: joint j's world
  /// rotation is q_local[f][parent] ... q_local[f][j] (the motion module's q_local).
  std::vector<std::vector<Eigen::Quaterniond>> joint_rotations;
  std::vector<Eigen::Vector3d> root_translations;  ///< #frames world positions of the root joint

  /// Empty, or #frames sparse lists (body vertex, displacement, metres) of
  /// bind-space offsets added to the body before skinning: the body contact's
  /// corrections, which the pipeline takes back to bind space by the inverse
  /// of each vertex's blended skinning rotation, so that glTF's skinning of
  /// the displaced vertex lands where the corrected body was verified. Only
  /// the frames that become morph targets are read; a frame's list may be empty.
  std::vector<std::vector<std::pair<int, Eigen::Vector3d>>> body_displacements;

  std::vector<AnimatedGarment> garments;
};

struct GlbOptions {
  /// Garment morph targets are taken at about this many frames per second of
  /// animation time (the nearest frame to each 1 / rate step), (0, 240].
  double morph_frames_per_second = 10.0;
  /// At most this many morph targets per garment, [1, 1000]; the exported
  /// animation (body included) ends at the last sampled frame, so the body and
  /// its garments stay together.
  int max_morph_frames = 100;
  std::string generator = "tryon";  ///< asset.generator
};

/// What was written (for reports and tests).
struct GlbSummary {
  int num_frames = 0;        ///< body animation keys written
  int num_morph_frames = 0;  ///< morph targets per garment
  double duration = 0;       ///< seconds of animation in the file
  std::vector<int> morph_frame_indices;  ///< which input frames became morph targets
  std::size_t bytes = 0;     ///< file size
  std::vector<std::string> textures_embedded;      ///< image files embedded, once each
  std::vector<std::string> textures_not_embedded;  ///< "path (material m): why" for each left out
};

/// The 4 largest weights of each row of a dense #V by #J weight matrix (ties:
/// lower joint index first), renormalised to sum to 1; unused slots get joint
/// 0 and weight 0. Throws InvalidInput naming the first row with a negative or
/// non-finite weight or without a positive one.
void top4_influences(const Eigen::MatrixXd& W, MatrixX4iR& joints, MatrixX4dR& weights);

/// Checks every array size, index range, finiteness, the skeleton order, the
/// weights and the times (garment frames: see AnimatedGarment; a sampled
/// frame without baked positions is reported by animation_glb). Throws InvalidInput naming the first offending
/// element (e.g. "skin_weights row 812 sums to 0").
void check_animation_scene(const AnimationScene& scene);

/// The frames that become morph targets: the frame nearest to each multiple
/// of 1 / rate from the first frame's time (ties: the earlier), up to half a
/// frame past the last frame, at most max_morph_frames; each frame once.
/// InvalidInput for no frames, a non-finite time or times that go back.
std::vector<int> morph_frame_indices(const std::vector<double>& frame_times, const GlbOptions& options);

/// The .glb file content. Deterministic: same input, same bytes.
/// @pre check_animation_scene(scene) passes (it is called; InvalidInput otherwise)
std::string animation_glb(const AnimationScene& scene, const GlbOptions& options = {}, GlbSummary* summary = nullptr);

/// Writes animation_glb(scene, options) to `path` atomically.
GlbSummary write_animation_glb(const std::filesystem::path& path, const AnimationScene& scene,
                               const GlbOptions& options = {});

}  // namespace tryon::report
