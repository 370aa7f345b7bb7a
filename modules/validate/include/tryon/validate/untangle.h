#pragma once
// Moving apart the faces of a mesh that a correction made cross each other,
// the mesh kept outside a body: the refit's pushes (docs/refit.md, step 6)
// and the contact response on every frame (docs/contact.md) both make the
// sleeve and the side panel cross at the armpits.
#include "tryon/core/embree_scene.h"
#include "tryon/core/mesh.h"
#include "tryon/validate/crossings_made.h"
#include "tryon/validate/intersections.h"

#include <array>
#include <functional>
#include <vector>

namespace tryon::validate {

using Vec3 = Eigen::Vector3d;

/// Distinct vertices at exactly one position (split seams, e.g. where a
/// texture seam split the file's vertices): they must move as one.
struct SplitSeams {
  std::vector<std::vector<int>> clusters;  ///< each group of two or more, sorted; groups by position
  std::vector<int> cluster_of;             ///< per vertex: its group, -1 for none
};
SplitSeams split_seams(const MatrixX3dR& V);

/// What the untangling needs of the mesh's connectivity (references:
/// nothing is copied).
struct MeshLinks {
  /// The vertices that must move as one (split seams: distinct vertices at
  /// one position), and each vertex's cluster (-1: none).
  const std::vector<std::vector<int>>& clusters;
  const std::vector<int>& cluster_of;
  /// Vertex-vertex adjacency (CSR).
  const std::vector<int>& adj_offsets;
  const std::vector<int>& adj;
};

struct UntangleOptions {
  double min_distance = 0;  ///< no moved vertex comes closer to the body than this (m)
  double gap = 0;           ///< the separation left between two faces moved apart (m)
  double max_step = 0.01;   ///< the longest move of a vertex in one pass (m)
  int max_passes = 24;
};

struct UntangleStats {
  int passes = 0;
  int pairs_before = 0;      ///< crossings made (against the input), at the start
  int pairs_after = 0;       ///< the same at the end (the best pass)
  int moved_vertices = 0;    ///< vertices moved, counted once each
  int sharing_vertices = 0;  ///< crossing pairs of faces with a common vertex, left alone
  int held_by_body = 0;      ///< vertices whose move was shortened or dropped by the body check
};

/// Moves apart the face pairs that cross at V but did not cross in the input
/// (`crossings`: V against V_input, same faces F). A pair is separated along
/// an axis that separated it in the input (one of the two face normals or
/// one of the nine edge-edge cross products: the separating axis theorem for
/// two triangles), recomputed on the current faces: the faces get back the
/// order along it they had in the input, `gap` apart. Of those axes, the one
/// with the shortest move for which the body leaves room (to first order:
/// how fast each corner would approach the body); the move is split between
/// the two faces, half each unless one has less room. A vertex asked to move
/// by several pairs moves by the mean of their asks. Every vertex move is
/// then checked: its way clear of the body (a ray along it) and its end at
/// least `min_distance` from the body, else halved (four times at most, then
/// not moved). Split-seam copies move as one. Each pass is checked exactly
/// (the faces using a moved vertex, against the whole mesh); the pass with
/// the fewest crossings made is kept (never more than at the start). Pairs
/// of faces with a common vertex cannot be separated by moving whole faces
/// and are left alone.
///
/// Preconditions: `crossings` is of (V_input, V) and `topology` of F (the
/// one `crossings` was built with); every vertex of V is outside the body.
/// On return V and crossings hold the kept pass; `moved` marks the vertices
/// whose position changed.
UntangleStats untangle_crossings_made(const MatrixX3dR& V_input, const MatrixX3iR& F,
                                      const SelfIntersectionTopology& topology, const MeshLinks& links,
                                      const EmbreeScene& body, const UntangleOptions& options, MatrixX3dR& V,
                                      CrossingsMade& crossings, std::vector<char>& moved);

/// What a judge (the exact verifier against the body) says of positions.
struct Judgement {
  bool is_clean = false;
  /// The vertices at the violations: inside, touching or too close, and the
  /// corners of the mesh's faces that cross the body.
  std::vector<int> violation_vertices;
};

/// How untangle_keeping_clean went.
struct JudgedUntangle {
  UntangleStats moves;
  int reverts = 0;    ///< times moved vertices went back around the judge's violations
  bool kept = false;  ///< the result was judged clean with fewer crossings made than at the start
};

/// untangle_crossings_made from a clean state, then judged. Its moves are
/// checked per vertex only, so a body edge can come through a moved face:
/// where the judge finds any violation, the moved vertices there, with 1, 2,
/// 3 rings of neighbours, go back to where they were (at most three times;
/// going back everywhere gives the clean start). Kept only when judged
/// clean with fewer crossings made than at the start: then the judge's last
/// call was on the positions kept. Otherwise V and crossings are as they
/// came. `moved` marks the vertices whose position changed.
JudgedUntangle untangle_keeping_clean(const MatrixX3dR& V_input, const MatrixX3iR& F,
                                      const SelfIntersectionTopology& topology, const MeshLinks& links,
                                      const EmbreeScene& body, const UntangleOptions& options,
                                      const std::function<Judgement(const MatrixX3dR&)>& judge, MatrixX3dR& V,
                                      CrossingsMade& crossings, std::vector<char>& moved);

}  // namespace tryon::validate
