#pragma once
// Thin adapter between TriangleMesh and CGAL. This header pulls in CGAL's
// kernel and Surface_mesh: include it only from the few .cpp files that run
// CGAL algorithms, never from a public header (builds stay fast).
#include "tryon/core/mesh.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

namespace tryon::cgal {

/// Exact predicates, inexact constructions: every yes/no answer
/// (orientation, intersection) is exact; constructed points are doubles.
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using Segment = Kernel::Segment_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;

inline Point point(const TriangleMesh& mesh, int v) {
  return Point(mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2));
}

inline Triangle triangle(const TriangleMesh& mesh, int f) {
  return Triangle(point(mesh, mesh.F(f, 0)), point(mesh, mesh.F(f, 1)), point(mesh, mesh.F(f, 2)));
}

/// Surface_mesh with the same vertex order (vertex i is SM vertex i) and the
/// same face order. Throws TopologyError if the faces do not form a valid
/// polygon mesh (non-manifold edge or vertex, or inconsistent orientation),
/// naming the first face CGAL refused.
/// @pre check_mesh(mesh) passes
SurfaceMesh to_surface_mesh(const TriangleMesh& mesh);

/// Back to indexed triangles, vertices and faces in Surface_mesh index order,
/// removed elements skipped. @pre sm is a triangle mesh
TriangleMesh from_surface_mesh(const SurfaceMesh& sm);

}  // namespace tryon::cgal
