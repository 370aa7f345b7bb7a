#pragma once
// Triangle-triangle intersection tests with CGAL's exact predicates (Epick),
// after a uniform-grid box broad phase (docs/validate.md). "Intersect" includes
// touching: a shared point is an intersection, except, within one mesh, the
// vertices and edges that two faces share by index.
#include "tryon/core/mesh.h"

#include <array>
#include <memory>
#include <vector>

namespace tryon::validate {

namespace internal {
struct VertexStars;
}

/// What self_intersecting_face_pairs needs of a face list alone: the star of
/// every vertex and whether its link is one cycle or one path (the topology
/// half of the vertex-star certificate, docs/validate.md). Build it once and
/// pass it for many meshes with the same faces (every reshaped body of a
/// shape model, every step of a repair); copies share it.
class SelfIntersectionTopology {
 public:
  /// For the faces F over num_vertices vertices (no positions needed).
  /// Throws InvalidInput for an index out of range.
  SelfIntersectionTopology(const MatrixX3iR& F, int num_vertices);
  /// For mesh.F over mesh.num_vertices() vertices.
  explicit SelfIntersectionTopology(const TriangleMesh& mesh);
  /// True when `mesh` has exactly these faces and vertex count.
  bool is_topology_of(const TriangleMesh& mesh) const;
  /// The neighbours of vertex v (sorted, each once) are
  /// ring()[ring_start()[v] .. ring_start()[v + 1]).
  const std::vector<int>& ring_start() const;
  const std::vector<int>& ring() const;
  const internal::VertexStars& stars() const { return *stars_; }

 private:
  std::shared_ptr<const internal::VertexStars> stars_;
};

/// Pairs (f, g), f < g, of faces of `mesh` that intersect beyond the
/// vertices or edge they share by index (as CGAL PMP's self_intersections,
/// but on an indexed soup, so non-manifold input is fine). Faces with
/// collinear corners are skipped (they are reported as degenerate instead).
/// Sorted; parallel (TBB), deterministic.
///
/// Pairs of faces that share a vertex whose star is certified (docs/validate.md,
/// "Self-intersections") are known not to intersect and are not tested; the
/// answer is the same as testing every pair.
std::vector<std::array<int, 2>> self_intersecting_face_pairs(const TriangleMesh& mesh);
/// The same with the topology built beforehand (throws InvalidInput if it is
/// not `mesh`'s).
std::vector<std::array<int, 2>> self_intersecting_face_pairs(const TriangleMesh& mesh,
                                                             const SelfIntersectionTopology& topology);

/// The pairs of self_intersecting_face_pairs(mesh) that involve at least
/// one face of `faces` (any order, repeats fine): the same exact test, with
/// only those faces as queries. For incremental checks (after moving some
/// vertices, only the faces using them can have gained or lost a pair).
/// Sorted (f < g in each pair); parallel, deterministic.
std::vector<std::array<int, 2>> self_intersecting_face_pairs(const TriangleMesh& mesh, const std::vector<int>& faces);
/// The same with the topology built beforehand (throws InvalidInput if it is
/// not `mesh`'s). Its cost grows with the number of faces asked about, plus a
/// scan of every face's box.
std::vector<std::array<int, 2>> self_intersecting_face_pairs(const TriangleMesh& mesh,
                                                             const SelfIntersectionTopology& topology,
                                                             const std::vector<int>& faces);

/// The self-intersecting pairs of `mesh` after the vertices flagged in
/// `moved` changed position, from `before` (the pairs of the positions
/// before, sorted): a pair of two faces that use no moved vertex is as it
/// was; the faces that do are tested again against the whole mesh (the
/// incremental test above). Sorted. Its cost grows with the faces using a
/// moved vertex.
std::vector<std::array<int, 2>> self_intersecting_face_pairs_after_moving(const TriangleMesh& mesh,
                                                                          const SelfIntersectionTopology& topology,
                                                                          const std::vector<std::array<int, 2>>& before,
                                                                          const std::vector<char>& moved);

/// Exact test of two faces of one mesh beyond the vertices or edge they share
/// by index: the narrow phase of self_intersecting_face_pairs.
bool do_mesh_faces_intersect(const TriangleMesh& mesh, int f, int g);

/// Pairs (a, b) of a face of `A` and a face of `B` that share at least one
/// point (exact). Sorted by (a, b); parallel, deterministic.
std::vector<std::array<int, 2>> intersecting_face_pairs(const TriangleMesh& A, const TriangleMesh& B);

/// Exact test of one face of `A` against one face of `B` (they share at least
/// one point); degenerate faces count as their edges or their point. This is
/// the narrow phase of intersecting_face_pairs.
bool do_faces_intersect(const TriangleMesh& A, int fa, const TriangleMesh& B, int fb);

/// Exact: the corners of face f are collinear or repeated.
bool is_degenerate_face(const TriangleMesh& mesh, int f);

}  // namespace tryon::validate
