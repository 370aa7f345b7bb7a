#pragma once
// Certificates that the faces around a vertex cannot intersect each other
// beyond what they share by index, so that self_intersecting_face_pairs can
// skip every pair of faces that share a certified vertex without a triangle
// test. On a smooth surface those pairs are most of the broad phase's
// overlapping boxes (each face touches about twelve neighbours).
//
// The argument (docs/validate.md, "Self-intersections"): let the star of v be
// the faces that use v, each written (v, a, b) in its own orientation. If
//  1. the link edges a -> b form one cycle (v inside a manifold) or one
//     path (v on a boundary), no index repeated;
//  2. projected along a coordinate axis, every (v, a, b) has the same
//     strict orientation (exact, via the static orient2d filter);
//  3. the projected angles at v sum to 2 pi (a cycle: the real sum is
//     2 pi k for an integer k >= 1, so a float sum below 3 pi means k = 1),
//     or to less than 2 pi (a path),
// then the projected faces lie in angular sectors around v that meet only
// along the projected shared edges, so the projection is injective on the
// star except on those edges. Two faces of the star that met at a 3D point x
// would meet in projection at P(x), which then lies on the projection of
// what they share; P is injective on each face, so x itself lies on the
// shared edge or is v. Any failed step means "not certified": those pairs
// take the exact test, so the certificate can only save work, never change
// an answer.
#include "tryon/core/mesh.h"

#include <vector>

namespace tryon::validate::internal {

/// The topology half of the certificate (step 1), for a face list: per
/// vertex whether its link is one cycle or one path, and its faces with
/// their link edges a -> b. Built once per face list
/// (SelfIntersectionTopology), used for every mesh with those faces.
struct VertexStars {
  enum Kind : unsigned char { kNotCertifiable = 0, kCycle = 1, kPath = 2 };
  MatrixX3iR F;  ///< the face list it was built for
  std::vector<unsigned char> kind;
  /// Star of v: entries start[v] .. start[v + 1] of face, a, b.
  std::vector<int> start, face, a, b;
  /// Neighbours of v, sorted, each once: ring[ring_start[v] .. ring_start[v + 1]).
  std::vector<int> ring_start, ring;
  VertexStars(const MatrixX3iR& faces, int num_vertices);
};

/// True when the star of v is certified (steps 2 and 3 on the positions of
/// `mesh`). `degenerate[f]` marks faces with collinear corners (a star with
/// one is never certified).
bool is_vertex_star_certified(const TriangleMesh& mesh, const VertexStars& stars, const std::vector<char>& degenerate,
                              int v);

/// is_vertex_star_certified for every vertex (parallel).
std::vector<char> certified_vertex_stars(const TriangleMesh& mesh, const VertexStars& stars,
                                         const std::vector<char>& degenerate);

}  // namespace tryon::validate::internal
