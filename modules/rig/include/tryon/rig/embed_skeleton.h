#pragma once
// Automatic embedding of the built-in human skeleton (motion::human_skeleton())
// in a closed body surface, after Baran and Popovic, "Automatic Rigging and
// Animation of 3D Characters", SIGGRAPH 2007 (Pinocchio), section 3:
//
//   1. an adaptive signed distance field of the body (an octree of exact
//      samples refined where the medial surface passes; distances from
//      Embree's BVH point query, sign from the angle-weighted pseudonormal of
//      the closest feature);
//   2. an approximate medial surface (octree samples where the closest-point
//      direction jumps), packed with spheres, largest first;
//   3. a graph between sphere centres whose edges stay inside the body;
//   4. a discrete embedding of a reduced skeleton into the graph minimising the
//      penalty of docs/rig.md (bone lengths, orientation, straightness, feet at
//      the bottom, extremities, symmetry), exact dynamic programming over the
//      skeleton tree plus branch and bound for the left/right symmetry terms;
//   5. refinement: every joint of the full 20-joint skeleton placed on its
//      chain from surface landmarks (narrowest wrist section, armpit, crotch,
//      floor, head top) and centred in the body's section (docs/rig.md; our
//      own stage, replacing Pinocchio's continuous optimisation).
//
// Frame: the result is in the input's frame and units (metres). The embedding
// itself runs in the project frame (y up, faces +z, left is +x); a body lying
// down or facing backwards (rotated by a multiple of 90 degrees about the
// coordinate axes) is detected from its shape and rotated, with a message.
#include "tryon/core/mesh.h"
#include "tryon/motion/skeleton.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace tryon::rig {

struct EmbedOptions {
  /// Smallest octree cell of the distance field, as a fraction of the body
  /// height (default 1/256: 6.6 mm for a 1.7 m body). Smaller is slower.
  double min_cell_fraction = 1.0 / 256.0;
  /// Every octree cell that is not entirely outside is split at least to this
  /// edge, as a fraction of the height (default 1/32: 5.3 cm for 1.7 m), so
  /// that no limb is missed.
  double coarse_cell_fraction = 1.0 / 32.0;
  /// Cells the medial surface crosses are split until their edge is at most
  /// this times their distance to the surface (thin limbs get small cells).
  double medial_cell_ratio = 0.5;
  /// Medial spheres smaller than this fraction of the height are dropped
  /// (fingers and toes carry no joint of the skeleton). Default 0.8%.
  double min_sphere_fraction = 0.008;
  /// Accepted body height (metres, along the detected up axis). Outside the
  /// range the body is refused with InvalidInput naming the height and
  /// suggesting --scale (a body in millimetres is 1000 times too tall).
  double min_height = 0.5;
  double max_height = 2.6;
  /// Rotate a body that is not y-up / facing +z into that frame (true, with a
  /// message; the joints come back in the input's frame) or refuse it with
  /// InvalidInput (false).
  bool is_reorienting = true;
  /// Check the result (left side at +x, legs not crossed, joints inside the
  /// body, limbs in order) and throw SolverError if a check fails.
  bool is_checking_result = true;
};

/// Time of one stage of the embedding (seconds, wall clock).
struct StageTime {
  std::string stage;
  double seconds = 0;
};

struct EmbedResult {
  /// The joints, names and parents of motion::human_skeleton(), positions in
  /// metres in the input's frame; has_positions = true. The leaves carry
  /// their tips in `end`: head -> top of the head, wrist -> hand tip,
  /// toe -> front of the foot.
  motion::Skeleton skeleton;
  /// Penalty of the chosen discrete embedding (docs/rig.md, dimensionless).
  double penalty = 0;
  /// Notes on automatic fixes (faces flipped, body rotated), in order.
  std::vector<std::string> messages;
  std::vector<StageTime> timings;
  /// Rotation from the input frame to the project frame used for the
  /// embedding (p_project = rotation * p_input); identity if none was needed.
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  bool is_reoriented = false;   ///< rotation is not the identity
  bool are_faces_flipped = false;  ///< the input pointed inward; faces were flipped
  double height = 0;             ///< body height along the up axis, metres
  int num_octree_cells = 0;      ///< cells of the distance-field octree
  int num_distance_samples = 0;  ///< exact distance evaluations (octree corners and centres)
  int num_medial_points = 0;
  int num_spheres = 0;           ///< graph nodes
  int num_graph_edges = 0;
};

/// Embeds the built-in skeleton in `body`.
///
/// @param body  a closed 2-manifold surface with one component, triangles,
///              metres; T-pose or A-pose (arms between horizontal and about
///              60 degrees down, legs straight or apart), upright or rotated by
///              multiples of 90 degrees. Faces may point inward (they are
///              flipped for the embedding, with a message).
/// @pre check_mesh(body) passes (else InvalidInput).
/// Throws TopologyError when the surface is not closed, not manifold, not
///   consistently oriented or has several components (naming the counts and
///   suggesting `tryon info --repair`); InvalidInput for a height outside
///   [min_height, max_height] or an orientation that cannot be detected (or a
///   rotated body with is_reorienting = false); SolverError when the result
///   fails its checks (never a silently wrong skeleton where a check can see it).
/// Deterministic: the same input gives the same joints whatever the thread count.
/// Cost: O(F log F) for the tree, then about (area / cell^2) distance queries.
EmbedResult embed_skeleton(const TriangleMesh& body, const EmbedOptions& options = {});

/// The unit check of embed_skeleton's height range, made before any work and
/// without knowing the up axis: refuses (InvalidInput naming `name`, the
/// box and the --scale to use) a body whose every bounding-box side exceeds
/// max_height, whose longest side exceeds twice max_height, or whose longest
/// side is below min_height. A person in metres always passes; one in
/// millimetres, centimetres, decimetres, or scaled by 1e-8 or 1e8, does not.
/// Anything it passes embed_skeleton may still refuse.
void check_body_size_in_metres(const TriangleMesh& body, const std::string& name, const EmbedOptions& options = {});

}  // namespace tryon::rig
