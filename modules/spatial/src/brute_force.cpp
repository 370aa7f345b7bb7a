#include "distance.h"
#include "tryon/spatial/nearest_triangles.h"

#include <chrono>

namespace tryon::spatial {

namespace {
class BruteForce final : public NearestTriangles {
 public:
  BruteForce(const TriangleMesh& mesh, const std::vector<char>* excluded) : mesh_(mesh), boxes_(mesh) {
    if (excluded) excluded_ = *excluded;
  }
  void query(const Eigen::Vector3d& p, int m, double max_distance, std::vector<TriangleDistance>& out) const override {
    internal::BestM best(m, max_distance);
    const double slack = internal::distance_slack(p, boxes_.max_abs);
    for (int f = 0; f < mesh_.num_faces(); ++f)
      if (excluded_.empty() || !excluded_[f]) boxes_.offer(mesh_, f, p, best, slack);
    best.take(out);
  }
  Backend backend() const override { return Backend::BruteForce; }

 private:
  const TriangleMesh& mesh_;
  internal::FaceBoxes boxes_;
  std::vector<char> excluded_;
};
}  // namespace

std::unique_ptr<NearestTriangles> make_brute_force(const TriangleMesh& mesh, const std::vector<char>* excluded) {
  return std::make_unique<BruteForce>(mesh, excluded);
}

}  // namespace tryon::spatial
