#pragma once
// Internal: meshing of an implicit surface (marching tetrahedra on a grid),
// cutting by a plane, and remeshing to a face count (CGAL isotropic remeshing).
#include "tryon/core/mesh.h"

#include <Eigen/Geometry>

#include <functional>
#include <vector>

namespace tryon::body::internal {

using ScalarField = std::function<double(const Eigen::Vector3d&)>;

/// The zero set of `field` inside `box`, by marching tetrahedra on a grid of
/// spacing `h` (6 Kuhn tetrahedra per cube). The result is a closed, oriented
/// (normals toward positive values), 2-manifold mesh whenever the field is
/// positive on the box boundary: every grid value is nudged away from zero
/// (to at least 1e-3 h, keeping its sign, zero counting as positive), so the
/// piecewise-linear zero set crosses each tetrahedron edge at most once and
/// never at a grid point. Grid values are computed in parallel into
/// pre-sized slots; the extraction is serial, so the output is deterministic.
TriangleMesh marching_tetrahedra(const ScalarField& field, const Eigen::AlignedBox3d& box, double h);

/// Keeps the part of `mesh` where a.dot(p) + b < 0, cutting the triangles the
/// plane crosses (new vertices on the edges, shared between faces). The plane
/// offset is nudged by up to 1e-6 if a vertex lies within 1e-9 of it.
/// @pre mesh is a 2-manifold; the result is a 2-manifold with boundary.
TriangleMesh cut_by_plane(const TriangleMesh& mesh, const Eigen::Vector3d& a, double b);

/// The largest connected component (by face count), vertices compacted.
TriangleMesh largest_component(const TriangleMesh& mesh);

/// Total triangle area.
double surface_area(const TriangleMesh& mesh);

/// True for the vertices on a boundary edge (an edge used by one face).
std::vector<bool> boundary_vertices(const TriangleMesh& mesh);

/// Remeshes `mesh` (CGAL isotropic remeshing; boundary edges are split and
/// collapsed along the boundary, boundary vertices not relaxed) to a little
/// below `target_faces` (another pass with longer edges while above), with
/// `project` moving the vertices back onto the intended surface after each
/// pass (it is given the boundary flags); then splits the longest edges at
/// their midpoints (which leaves the surface as it is) up to the target: the
/// result has target_faces faces, or one more when a closed mesh needs an
/// even count. Deterministic.
TriangleMesh remesh_to_face_count(const TriangleMesh& mesh, int target_faces,
                                  const std::function<void(TriangleMesh&, const std::vector<bool>&)>& project);

}  // namespace tryon::body::internal
