#include "tryon/spatial/nearest_triangles.h"

#include "tryon/core/errors.h"
#include "tryon/core/geometry.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace tryon::spatial {

Backend parse_backend(const std::string& name) {
  if (name == "aabb") return Backend::AabbTree;
  if (name == "grid") return Backend::UniformGrid;
  if (name == "brute") return Backend::BruteForce;
  throw InvalidInput("unknown spatial backend '" + name + "' (expected aabb, grid or brute)");
}

const char* to_string(Backend b) {
  switch (b) {
    case Backend::AabbTree: return "aabb";
    case Backend::UniformGrid: return "grid";
    case Backend::BruteForce: return "brute";
  }
  return "?";
}

namespace internal {
void BestM::offer(int face, double distance) {
  if (distance > max_) return;
  const TriangleDistance c{face, distance};
  auto less = [](const TriangleDistance& a, const TriangleDistance& b) {
    return a.distance != b.distance ? a.distance < b.distance : a.face < b.face;
  };
  if (static_cast<int>(best_.size()) == m_) {
    if (!less(c, best_.back())) return;
    best_.pop_back();
  }
  best_.insert(std::upper_bound(best_.begin(), best_.end(), c, less), c);
}
}  // namespace internal

// Declared in the backend files.
std::unique_ptr<NearestTriangles> make_brute_force(const TriangleMesh& mesh, const std::vector<char>* excluded);
std::unique_ptr<NearestTriangles> make_uniform_grid(const TriangleMesh& mesh, double stride, const std::vector<char>* excluded);
std::unique_ptr<NearestTriangles> make_aabb_tree(const TriangleMesh& mesh, const std::vector<char>* excluded);

std::unique_ptr<NearestTriangles> make_nearest_triangles(const TriangleMesh& mesh, const SpatialOptions& options,
                                                         const std::vector<char>* excluded) {
  check_mesh(mesh, "body");
  if (mesh.num_faces() == 0) throw InvalidInput("body has no faces");
  if (excluded && static_cast<int>(excluded->size()) != mesh.num_faces())
    throw InvalidInput("excluded-face flags must have one entry per face");
  if (!(options.grid_stride >= 0) || !std::isfinite(options.grid_stride))
    throw InvalidInput("grid stride must be finite and >= 0");
  switch (options.backend) {
    case Backend::BruteForce: return make_brute_force(mesh, excluded);
    case Backend::UniformGrid: return make_uniform_grid(mesh, options.grid_stride, excluded);
    case Backend::AabbTree: return make_aabb_tree(mesh, excluded);
  }
  TRYON_ASSERT(false, "unknown backend");
}

}  // namespace tryon::spatial
