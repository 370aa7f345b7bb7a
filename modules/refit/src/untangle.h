// Internal to the refit: moving apart garment faces that the refit made
// cross each other (docs/refit.md, "Undoing crossings: separating axes").
#pragma once

#include "tryon/core/embree_scene.h"
#include "tryon/core/mesh.h"
#include "tryon/validate/intersections.h"
#include "tryon/verify/frame_verifier.h"

#include <array>
#include <functional>
#include <vector>

namespace tryon::refit::detail {

using Vec3 = Eigen::Vector3d;

/// What the untangling needs of the garment's connectivity, as the refit's
/// garment topology holds it (references: nothing is copied).
struct GarmentLinks {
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
  int pairs_before = 0;      ///< crossings the refit made, at the start
  int pairs_after = 0;       ///< the same at the end (the best pass)
  int moved_vertices = 0;    ///< vertices moved, counted once each
  int sharing_vertices = 0;  ///< crossing pairs of faces with a common vertex, left alone
  int held_by_body = 0;      ///< vertices whose move was shortened or dropped by the body check
};

/// Moves apart the garment face pairs that cross at V but did not cross in
/// the input (`pairs_input`, positions V_input, same faces F). A pair is
/// separated along an axis that separated it in the input (one of the two
/// face normals or one of the nine edge-edge cross products: the separating
/// axis theorem for two triangles), recomputed on the current faces: the
/// faces get back the order along it they had in the input, `gap` apart.
/// Of those axes, the one with the shortest move for which the body leaves
/// room (to first order: how fast each corner would approach the body); the
/// move is split between the two faces, half each unless one has less room.
/// A vertex asked to move by several pairs moves by the mean of their asks.
/// Every vertex move is then checked: its way clear of the body (a ray
/// along it) and its end at least `min_distance` from the body, else halved
/// (four times at most, then not moved). Split-seam copies move as one.
/// Each pass is checked exactly (the faces using a moved vertex, against
/// the whole garment); the pass with the fewest crossings made by the refit
/// is kept (never more than at the start). Pairs of faces with a common
/// vertex cannot be separated by moving whole faces and are left alone.
///
/// Preconditions: `pairs_now` are exactly the self-intersecting face pairs
/// of (V, F) and `pairs_input` those of (V_input, F), both sorted; every
/// vertex of V is outside the body. On return V and pairs_now hold the kept
/// pass; `moved` marks the vertices whose position changed.
UntangleStats untangle_introduced_pairs(const MatrixX3dR& V_input, const MatrixX3iR& F,
                                        const validate::SelfIntersectionTopology& topology,
                                        const std::vector<std::array<int, 2>>& pairs_input,
                                        const GarmentLinks& links, const EmbreeScene& body,
                                        const UntangleOptions& options, MatrixX3dR& V,
                                        std::vector<std::array<int, 2>>& pairs_now, std::vector<char>& moved);

/// The pairs of `now` that `input` does not have (both sorted): the
/// crossings the refit made.
std::vector<std::array<int, 2>> made_crossings(const std::vector<std::array<int, 2>>& now,
                                               const std::vector<std::array<int, 2>>& input);

/// How untangle_keeping_clean went.
struct JudgedUntangle {
  UntangleStats moves;
  int reverts = 0;    ///< times moved vertices went back around the judge's violations
  bool kept = false;  ///< the result was judged clean with fewer crossings made by the refit
  verify::FrameReport report;  ///< the judge's verdict on the kept positions (when kept)
};

/// untangle_introduced_pairs from a clean state, then judged (`judge`: the
/// exact verifier against the body). Its moves are checked per vertex only,
/// so a body edge can come through a moved face: where the judge finds any
/// violation, the moved vertices of the violating faces and vertices, with
/// 1, 2, 3 rings of neighbours, go back to where they were (at most three
/// times; going back everywhere gives the clean start). Kept only when
/// judged clean with fewer crossings made by the refit than at the start;
/// otherwise V and pairs_now are as they came. `moved` marks the vertices
/// whose position changed.
JudgedUntangle untangle_keeping_clean(const MatrixX3dR& V_input, const MatrixX3iR& F,
                                      const validate::SelfIntersectionTopology& topology,
                                      const std::vector<std::array<int, 2>>& pairs_input, const GarmentLinks& links,
                                      const EmbreeScene& body, const UntangleOptions& options,
                                      const std::function<verify::FrameReport(const MatrixX3dR&)>& judge, MatrixX3dR& V,
                                      std::vector<std::array<int, 2>>& pairs_now, std::vector<char>& moved);

}  // namespace tryon::refit::detail
