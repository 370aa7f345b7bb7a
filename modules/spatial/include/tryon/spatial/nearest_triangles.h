#pragma once
// "The m nearest triangles to p within distance max": the one spatial query
// coat-to-mesh binding needs (paper, section 4), behind one interface with
// three backends that return identical answers:
//  - UniformGrid: the paper's method; cells of a fixed stride, each triangle
//    registered in every cell its box overlaps, rings of cells searched
//    outward until no unvisited cell can hold a closer triangle.
//  - AabbTree: a CGAL AABB tree (Epick) over the triangles, searched depth
//    first with pruning by box distance against the current m-th distance.
//  - BruteForce: every triangle; the reference for tests.
// Distances are the true Euclidean distance to the closed triangle
// (closest_point_on_triangle), computed by the same function in every
// backend, so equal inputs give bit-equal distances; ties are broken by the
// smaller triangle index.
#include "tryon/core/mesh.h"

#include <memory>
#include <string>
#include <vector>

namespace tryon::spatial {

enum class Backend { AabbTree, UniformGrid, BruteForce };

/// "aabb", "grid", "brute" (as on the command line); throws InvalidInput otherwise.
Backend parse_backend(const std::string& name);
const char* to_string(Backend b);

struct TriangleDistance {
  int face = -1;
  double distance = 0;  ///< metres
  bool operator==(const TriangleDistance& o) const { return face == o.face && distance == o.distance; }
};

struct SpatialOptions {
  Backend backend = Backend::AabbTree;
  /// Grid cell size in metres; 0 = the mean of the triangles' largest box sides.
  double grid_stride = 0.0;
};

class NearestTriangles {
 public:
  virtual ~NearestTriangles() = default;

  /// The (at most) m faces nearest to p whose distance is <= max_distance,
  /// sorted by (distance, face index). `out` is overwritten. Thread-safe.
  /// @pre m >= 1, max_distance >= 0 (may be +infinity)
  virtual void query(const Eigen::Vector3d& p, int m, double max_distance,
                     std::vector<TriangleDistance>& out) const = 0;

  virtual Backend backend() const = 0;
  /// Wall time of the construction (index build), milliseconds.
  double build_ms() const { return build_ms_; }

 protected:
  double build_ms_ = 0;
};

/// Builds the chosen backend over the faces of `mesh` (which must outlive
/// it and keep its positions). Faces flagged in `excluded` (if given, #F
/// entries) are never returned, e.g. zero-area faces that cannot carry a
/// binding. @pre check_mesh(mesh) passes
std::unique_ptr<NearestTriangles> make_nearest_triangles(const TriangleMesh& mesh, const SpatialOptions& options = {},
                                                         const std::vector<char>* excluded = nullptr);

namespace internal {
/// Keeps the best m of (distance, face) pairs: shared by the backends so that
/// ties and ordering are decided identically.
class BestM {
 public:
  BestM(int m, double max_distance) : m_(m), max_(max_distance) {}
  /// Distance a candidate must not exceed to matter (m-th best, or max).
  double bound() const {
    if (best_.empty() || static_cast<int>(best_.size()) < m_) return max_;
    return best_.back().distance;
  }
  void offer(int face, double distance);
  void take(std::vector<TriangleDistance>& out) { out.assign(best_.begin(), best_.end()); }

 private:
  int m_;
  double max_;
  std::vector<TriangleDistance> best_;  // sorted by (distance, face)
};
}  // namespace internal

}  // namespace tryon::spatial
