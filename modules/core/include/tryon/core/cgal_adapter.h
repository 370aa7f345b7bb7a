#pragma once
// Thin adapter between TriangleMesh and CGAL. This header pulls in CGAL's
// kernel and Surface_mesh: include it only from the few .cpp files that run
// CGAL algorithms, never from a public header (builds stay fast). A target
// that includes it links CGAL::CGAL itself (core links CGAL privately), which
// brings CGAL's include paths and the -frounding-math its exact predicates need.
#include "tryon/core/mesh.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <boost/iterator/counting_iterator.hpp>
#include <boost/property_map/property_map.hpp>

#include <memory>
#include <vector>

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
  /// From any iterator over face indices (the tree's insert passes it).
  template <class FaceIterator>
  FacePrimitive(FaceIterator it, const TriangleMesh&) : face_(static_cast<int>(*it)) {}

  Id id() const { return face_; }
  Datum datum(Shared_data mesh) const { return triangle(*mesh, face_); }
  Point reference_point(Shared_data mesh) const { return point(*mesh, mesh->F(face_, 0)); }
  static Shared_data construct_shared_data(const TriangleMesh& mesh) { return &mesh; }

 private:
  int face_ = -1;
};

/// Precomputed face boxes for the tree's traits: CGAL otherwise rebuilds each
/// primitive's triangle to get its box at every level of the build.
struct FaceBoxMap {
  using key_type = int;
  using value_type = CGAL::Bbox_3;
  using reference = const CGAL::Bbox_3&;
  using category = boost::readable_property_map_tag;
  const std::vector<CGAL::Bbox_3>* boxes = nullptr;
  friend reference get(const FaceBoxMap& map, key_type face) { return (*map.boxes)[face]; }
};

using FaceTree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, FacePrimitive>>;
using BoxedFaceTraits = CGAL::AABB_traits<Kernel, FacePrimitive, FaceBoxMap>;
using BoxedFaceTree = CGAL::AABB_tree<BoxedFaceTraits>;

/// Builds a plain tree over every face of `mesh` (which must outlive it).
inline void build_face_tree(FaceTree& tree, const TriangleMesh& mesh) {
  tree.clear();
  tree.insert(boost::counting_iterator<int>(0), boost::counting_iterator<int>(mesh.num_faces()), mesh);
  tree.build();
}

/// An AABB tree over the faces of a mesh (all, or the listed ones), with its
/// box map. The mesh must outlive it and keep its positions.
class IndexedFaceTree {
 public:
  explicit IndexedFaceTree(const TriangleMesh& mesh, const std::vector<int>* faces = nullptr)
      : boxes_(mesh.num_faces()) {
    for (int f = 0; f < mesh.num_faces(); ++f) {
      CGAL::Bbox_3 box;
      for (int k = 0; k < 3; ++k) {
        const auto r = mesh.V.row(mesh.F(f, k));
        box += CGAL::Bbox_3(r(0), r(1), r(2), r(0), r(1), r(2));
      }
      boxes_[f] = box;
    }
    tree_ = std::make_unique<BoxedFaceTree>(BoxedFaceTraits(FaceBoxMap{&boxes_}));
    if (faces)
      tree_->insert(faces->begin(), faces->end(), mesh);
    else
      tree_->insert(boost::counting_iterator<int>(0), boost::counting_iterator<int>(mesh.num_faces()), mesh);
    tree_->build();
  }
  const BoxedFaceTree& tree() const { return *tree_; }

 private:
  std::vector<CGAL::Bbox_3> boxes_;
  std::unique_ptr<BoxedFaceTree> tree_;
};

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
