#pragma once
// The one distance function every backend uses (bit-equal answers).
#include "tryon/core/geometry.h"
#include "tryon/core/mesh.h"

#include <cmath>
#include <vector>

namespace tryon::spatial::internal {

inline double face_distance(const TriangleMesh& mesh, int f, const Eigen::Vector3d& p) {
  const ClosestPointOnTriangle c = closest_point_on_triangle(p, mesh.V.row(mesh.F(f, 0)).transpose(),
                                                            mesh.V.row(mesh.F(f, 1)).transpose(),
                                                            mesh.V.row(mesh.F(f, 2)).transpose());
  return std::sqrt(c.squared_distance);
}

/// Absolute error allowance for face_distance near p: it rebuilds the closest
/// point from barycentrics, so its error is a few ulps of the coordinates.
/// `max_abs` bounds the mesh's coordinates.
inline double distance_slack(const Eigen::Vector3d& p, double max_abs) {
  return 64.0 * 2.220446049250313e-16 * (p.cwiseAbs().maxCoeff() + max_abs);
}

/// Conservative pruning test: false only if every point of the box [lo, hi]
/// is certainly farther from p than `bound` + `slack` (squared distances, with
/// a relative margin far above their rounding error).
inline bool box_may_be_within(const Eigen::Vector3d& p, const double* lo, const double* hi, double bound, double slack) {
  double d2 = 0;
  for (int k = 0; k < 3; ++k) {
    const double below = lo[k] - p(k), above = p(k) - hi[k];
    const double d = below > 0 ? below : (above > 0 ? above : 0.0);
    d2 += d * d;
  }
  const double b = bound + slack;
  return d2 <= b * b * (1.0 + 1e-10);
}

/// Boxes of every face, so a face whose box is already farther than the
/// current m-th best is skipped before its (costlier) exact distance.
struct FaceBoxes {
  std::vector<Eigen::Vector3d> lo, hi;
  double max_abs = 0;  ///< largest |coordinate| of the mesh
  explicit FaceBoxes(const TriangleMesh& mesh) : lo(mesh.num_faces()), hi(mesh.num_faces()) {
    if (mesh.num_vertices() > 0) max_abs = mesh.V.cwiseAbs().maxCoeff();
    for (int f = 0; f < mesh.num_faces(); ++f) {
      const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)).transpose(), b = mesh.V.row(mesh.F(f, 1)).transpose(),
                            c = mesh.V.row(mesh.F(f, 2)).transpose();
      lo[f] = a.cwiseMin(b).cwiseMin(c);
      hi[f] = a.cwiseMax(b).cwiseMax(c);
    }
  }
  /// Offers face f to `best` unless its box rules it out.
  template <class Best>
  void offer(const TriangleMesh& mesh, int f, const Eigen::Vector3d& p, Best& best, double slack) const {
    if (!box_may_be_within(p, lo[f].data(), hi[f].data(), best.bound(), slack)) return;
    best.offer(f, face_distance(mesh, f, p));
  }
};

}  // namespace tryon::spatial::internal
