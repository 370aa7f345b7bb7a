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

/// Lower bound of the distance from p to any point of the box [lo, hi],
/// slightly reduced so that rounding can never make it exceed a true distance.
inline double box_distance_lower_bound(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d d = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
  const double scale = p.cwiseAbs().maxCoeff() + lo.cwiseAbs().maxCoeff() + hi.cwiseAbs().maxCoeff();
  return std::max(0.0, d.norm() * (1.0 - 1e-12) - 1e-15 * scale);
}

/// Conservative pruning test: false only if every point of the box [lo, hi]
/// is certainly farther from p than `bound` (squared distances, with a
/// relative margin far above their rounding error).
inline bool box_may_be_within(const Eigen::Vector3d& p, const double* lo, const double* hi, double bound) {
  double d2 = 0;
  for (int k = 0; k < 3; ++k) {
    const double below = lo[k] - p(k), above = p(k) - hi[k];
    const double d = below > 0 ? below : (above > 0 ? above : 0.0);
    d2 += d * d;
  }
  return d2 <= bound * bound * (1.0 + 1e-10);
}

/// Boxes of every face, so a face whose box is already farther than the
/// current m-th best is skipped before its (costlier) exact distance.
struct FaceBoxes {
  std::vector<Eigen::Vector3d> lo, hi;
  explicit FaceBoxes(const TriangleMesh& mesh) : lo(mesh.num_faces()), hi(mesh.num_faces()) {
    for (int f = 0; f < mesh.num_faces(); ++f) {
      const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)).transpose(), b = mesh.V.row(mesh.F(f, 1)).transpose(),
                            c = mesh.V.row(mesh.F(f, 2)).transpose();
      lo[f] = a.cwiseMin(b).cwiseMin(c);
      hi[f] = a.cwiseMax(b).cwiseMax(c);
    }
  }
  /// Offers face f to `best` unless its box rules it out.
  template <class Best>
  void offer(const TriangleMesh& mesh, int f, const Eigen::Vector3d& p, Best& best) const {
    if (!box_may_be_within(p, lo[f].data(), hi[f].data(), best.bound())) return;
    best.offer(f, face_distance(mesh, f, p));
  }
};

}  // namespace tryon::spatial::internal
