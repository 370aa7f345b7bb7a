#pragma once
// Exact inside/outside classification of points against a closed triangle
// mesh by the winding number along a ray, with CGAL's exact predicates.
//
// For each point p a segment p -> q leaving the mesh's box is cast in a
// fixed pseudo-random direction; every face it crosses adds +1 or -1 by the
// side p is on (exact orientation predicates). A crossing through a face's
// edge or vertex, or a face coplanar with the segment, makes that direction
// degenerate and the next direction is tried. The result is the exact winding
// number, so "inside" is the nonzero rule: correct for self-intersecting
// bodies too (skinned armpits), where ray parity would be wrong.
#include "tryon/core/mesh.h"

#include <functional>
#include <memory>

namespace tryon::verify {

enum class PointSide { Outside, Inside, OnBoundary, Undecided };

struct PointClassification {
  PointSide side = PointSide::Undecided;
  int winding_number = 0;  ///< meaningful for Inside/Outside
};

class PointInMeshClassifier {
 public:
  /// Builds a box hierarchy over `mesh`'s faces. The mesh must stay alive
  /// while the classifier is used, and keep its faces; after its positions
  /// change, refit() before the next classification.
  /// @pre the mesh is closed (every edge shared by two faces); otherwise
  ///      winding numbers are not integers of any meaning
  explicit PointInMeshClassifier(const TriangleMesh& mesh);
  ~PointInMeshClassifier();
  PointInMeshClassifier(const PointInMeshClassifier&) = delete;
  PointInMeshClassifier& operator=(const PointInMeshClassifier&) = delete;

  /// Exact classification; thread-safe. Undecided only if every one of the
  /// fixed directions is degenerate for p (never seen in practice).
  PointClassification classify(const Eigen::Vector3d& p) const;

  /// The mesh's new positions: the hierarchy's boxes refitted (its shape is
  /// kept; the answers are exact whatever the shape). InvalidInput if the
  /// mesh's face count changed.
  void refit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The same classification without a tree: every face is tested (a cheap
/// box test first). Cheaper than building a tree for a handful of points.
PointClassification classify_point_brute_force(const TriangleMesh& mesh, const Eigen::Vector3d& p);

/// The faces a segment a -> b may cross: `faces(a, b, visit)` calls visit(f)
/// for every face f of the mesh whose closed triangle meets the segment (more
/// are fine, each at most once).
using SegmentFaces = std::function<void(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                        const std::function<void(int)>& visit)>;

/// The same classification with the caller's search for the faces along each
/// ray (e.g. a hierarchy the caller keeps up to date): exact whatever the
/// search, as long as it never leaves out a face the segment meets.
PointClassification classify_point(const TriangleMesh& mesh, const Eigen::Vector3d& p, const SegmentFaces& faces);
/// The same with the mesh's bounding box given (`bounding_box(mesh)`, which
/// the rays leave): for many points of one frame, the box is computed once
/// instead of once per point. @pre mesh_box == bounding_box(mesh) (the rays,
/// hence the answers, are then those of the overload above).
PointClassification classify_point(const TriangleMesh& mesh, const Eigen::AlignedBox3d& mesh_box,
                                   const Eigen::Vector3d& p, const SegmentFaces& faces);

}  // namespace tryon::verify
