#pragma once
// Thin RAII adapter from TriangleMesh to an Embree 3 scene (after Embree's
// minimal tutorial: device, scene and geometry created, committed and released
// explicitly; errors reported through the device callback become exceptions).
// Embree works in single precision: its answers are fast candidates, never the
// final word on an exact question (inside? intersecting?).
#include "tryon/core/mesh.h"

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace tryon {

struct RayHit {
  bool is_hit = false;
  double t = 0;     ///< ray parameter of the hit: origin + t * direction
  int face = -1;    ///< index into the mesh's F
  double u = 0, v = 0;  ///< Embree's barycentrics: point = (1-u-v) x0 + u x1 + v x2
};

struct ClosestSurfacePoint {
  bool is_found = false;
  int face = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< on the face, double precision
  double distance = 0;                              ///< |p - point|, approximate (see below)
};

class EmbreeScene {
 public:
  /// How the scene will change: `None` builds the best hierarchy for a mesh
  /// that stays put; `Refit` builds one that update_vertices() refits (the
  /// same tree, its boxes moved), for a mesh that deforms frame by frame.
  enum class Updates { None, Refit };

  /// Builds the BVH over `mesh`'s triangles (copied into float buffers), on
  /// the process-wide device (core/embree_device.h).
  /// @pre check_mesh(mesh) passes. Throws SolverError if Embree fails.
  explicit EmbreeScene(const TriangleMesh& mesh, Updates updates = Updates::None);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  /// Nearest hit along origin + t * direction with t in (t_near, t_far).
  /// Thread-safe: may be called from several threads at once.
  RayHit first_hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                   double t_near = 0.0, double t_far = 1e30) const;

  /// Every hit along the ray (t > t_near), sorted by t; hits closer than
  /// `merge_tolerance` in t are reported once (a ray through a shared edge hits
  /// both triangles). Thread-safe.
  std::vector<RayHit> all_hits(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                               double t_near = 0.0, double merge_tolerance = 1e-7) const;

  /// Closest point of the surface to p within `max_distance`, by Embree's
  /// point query (BVH culling in single precision) with the point-triangle
  /// distance itself computed in double on the original mesh. The distance
  /// is accurate to float rounding of the BVH boxes: a label-approximate
  /// clearance, never an inside/outside decision. Thread-safe.
  ClosestSurfacePoint closest_point(const Eigen::Vector3d& p, double max_distance = 1e30) const;

  /// The same answer as closest_point(p), found faster when `face_hint` is
  /// near the answer (the nearest face of a point close to p, e.g. on the
  /// last frame): the hint's distance starts the search as its radius and
  /// its best, so farther faces are culled from the start. Any hint gives
  /// the same answer; one out of range is ignored. Thread-safe.
  ClosestSurfacePoint closest_point_near(const Eigen::Vector3d& p, int face_hint) const;

  /// New positions for the same mesh (same vertex count, else InvalidInput):
  /// the float buffer is rewritten and the hierarchy refitted (rebuilt when
  /// the scene was made with Updates::None). Not thread-safe with queries.
  /// closest_point then answers as any scene on the moved mesh would: its
  /// result never depends on the tree (distances in double on the mesh, ties
  /// broken by face index). Ray hits are Embree's float intersections per
  /// face: the same faces are hit, their t may differ in the last float
  /// bits from those of a scene built with Updates::None (another primitive
  /// layout), and first_hit may pick either of two hits at exactly equal t.
  void update_vertices(const MatrixX3dR& V);

  /// The positions the scene answers for (double, as given), and its faces.
  const MatrixX3dR& vertices() const;
  const MatrixX3iR& faces() const;

  int num_faces() const { return num_faces_; }

 private:
  ClosestSurfacePoint closest_point_from(const Eigen::Vector3d& p, const ClosestSurfacePoint& start,
                                         double max_distance) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int num_faces_ = 0;
};

/// Makes `scene` answer for `mesh` as it is now: built (Updates::Refit) when
/// absent or made for other faces, refitted when the positions moved, left
/// as it is otherwise. True when it was built or refitted. For a mesh that
/// deforms from call to call (a posed body).
bool keep_scene_current(std::unique_ptr<EmbreeScene>& scene, const TriangleMesh& mesh);

}  // namespace tryon
