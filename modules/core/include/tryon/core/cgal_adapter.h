#pragma once
// Thin adapter between TriangleMesh and CGAL. This header pulls in CGAL's
// kernel and Surface_mesh: include it only from the few .cpp files that run
// CGAL algorithms, never from a public header (builds stay fast).
#include "tryon/core/mesh.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <boost/iterator/counting_iterator.hpp>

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

/// AABB tree primitive over the faces of a TriangleMesh: the id is the face
/// index and the mesh is the tree's shared data (no static pointer), after
/// CGAL's custom indexed-triangle-set example. The mesh must outlive the tree
/// and keep its vertex positions while the tree is used.
class FacePrimitive {
 public:
  using Id = int;
  using Point = cgal::Point;
  using Datum = cgal::Triangle;
  using Shared_data = const TriangleMesh*;

  FacePrimitive() = default;
  FacePrimitive(boost::counting_iterator<int> it, const TriangleMesh&) : face_(*it) {}

  Id id() const { return face_; }
  Datum datum(Shared_data mesh) const { return triangle(*mesh, face_); }
  Point reference_point(Shared_data mesh) const { return point(*mesh, mesh->F(face_, 0)); }
  static Shared_data construct_shared_data(const TriangleMesh& mesh) { return &mesh; }

 private:
  int face_ = -1;
};

using FaceTree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, FacePrimitive>>;

/// Builds the tree over every face of `mesh` (which must outlive it).
inline void build_face_tree(FaceTree& tree, const TriangleMesh& mesh) {
  tree.clear();
  tree.insert(boost::counting_iterator<int>(0), boost::counting_iterator<int>(mesh.num_faces()), mesh);
  tree.build();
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
