#pragma once
// Validation of a triangle mesh: the facts every later stage relies on
// (closed? manifold? oriented outward? self-intersecting?), each with the
// elements that break it, so a report can say where the problem is.
#include "tryon/core/mesh.h"

#include <nlohmann/json_fwd.hpp>

#include <array>
#include <vector>

namespace tryon::validate {

/// One connected component (faces connected through shared vertices).
struct ComponentReport {
  int num_faces = 0;
  int num_vertices = 0;
  int num_edges = 0;
  int num_boundary_edges = 0;
  bool is_closed = false;    ///< no boundary edge and no non-manifold edge
  bool is_manifold = false;  ///< no non-manifold edge or vertex
  bool is_oriented = false;  ///< every interior edge used once in each direction
  int euler_characteristic = 0;  ///< V - E + F
  /// Genus from V - E + F = 2 - 2g; -1 unless closed, manifold and oriented.
  int genus = -1;
  /// Signed volume (sum of signed tetrahedra), meaningful only when closed.
  double signed_volume = 0;
  /// Closed and oriented with positive volume: normals point out.
  bool is_outward = false;
  int first_face = -1;  ///< smallest face index in the component
};

struct MeshReport {
  int num_vertices = 0;
  int num_faces = 0;
  int num_edges = 0;
  int num_unreferenced_vertices = 0;

  std::vector<ComponentReport> components;  ///< ordered by first face
  /// #F entries: the component (index into `components`) of each face.
  std::vector<int> face_component;
  /// Each loop as its vertex cycle, following the faces' orientation.
  std::vector<std::vector<int>> boundary_loops;
  /// Edges (v0 < v1) with three or more faces.
  std::vector<std::array<int, 2>> non_manifold_edges;
  /// Vertices whose faces form more than one fan (two cones touching at a tip).
  std::vector<int> non_manifold_vertices;
  /// Interior edges whose two faces run through them in the same direction.
  std::vector<std::array<int, 2>> inconsistent_edges;
  /// False if no choice of face orientations is consistent (a Moebius strip).
  bool is_orientable = true;
  /// Faces with a repeated vertex or collinear corners (exact predicate).
  std::vector<int> degenerate_faces;
  /// Pairs (f, g), f < g, of faces with the same three vertices.
  std::vector<std::array<int, 2>> duplicate_faces;

  bool self_intersections_checked = false;
  /// Pairs (f, g), f < g, of faces that intersect other than in shared
  /// vertices or a shared edge (CGAL exact predicates); sorted.
  std::vector<std::array<int, 2>> self_intersections;

  bool is_closed() const;     ///< every component closed
  bool is_manifold() const;   ///< no non-manifold edge or vertex
  bool is_oriented() const;   ///< no inconsistent edge
  bool is_outward() const;    ///< every component closed, oriented, positive volume
  /// Sum of component genera, -1 if any component has no genus.
  int genus() const;
};

struct MeshAnalysisOptions {
  /// Run the (n log n, exact) self-intersection test; the rest is linear.
  bool check_self_intersections = true;
};

/// Analyses `mesh`. Linear time and memory except the self-intersection test.
/// @pre check_mesh(mesh) passes (indices in range)
MeshReport analyse_mesh(const TriangleMesh& mesh, const MeshAnalysisOptions& options = {});

/// The report as `tryon info --json` prints it (docs/validate.md); the
/// Python package's mesh_report gives the same dictionary.
nlohmann::json mesh_report_to_json(const MeshReport& report);

}  // namespace tryon::validate
