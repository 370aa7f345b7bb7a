// k-nearest triangles with a CGAL AABB tree: CGAL's traversal with priority
// (closer child first), pruning every box whose distance exceeds the current
// m-th best. The distance itself is the shared double-precision function, so
// answers equal brute force bit for bit.
#include "distance.h"
#include "tryon/core/cgal_adapter.h"
#include "tryon/spatial/nearest_triangles.h"

#include <chrono>
#include <utility>

namespace tryon::spatial {

namespace {

class KNearestTraits {
 public:
  using Priority = double;
  KNearestTraits(const TriangleMesh& mesh, const internal::FaceBoxes& boxes, const std::vector<char>& excluded,
                 const Eigen::Vector3d& p, internal::BestM& best)
      : mesh_(mesh), boxes_(boxes), excluded_(excluded), p_(p), best_(best),
        slack_(internal::distance_slack(p, boxes.max_abs)) {}

  bool go_further() const { return true; }

  template <class Query, class Primitive>
  void intersection(const Query&, const Primitive& primitive) {
    const int f = primitive.id();
    if (!excluded_.empty() && excluded_[f]) return;
    boxes_.offer(mesh_, f, p_, best_, slack_);
  }

  template <class Query, class Node>
  bool do_intersect(const Query&, const Node& node) const {
    return within_bound(node.bbox());
  }

  template <class Query, class Node>
  std::pair<bool, double> do_intersect_with_priority(const Query&, const Node& node) const {
    const CGAL::Bbox_3& b = node.bbox();
    // Priority: closer boxes first (minus the squared distance to the box centre).
    const double cx = 0.5 * (b.xmin() + b.xmax()) - p_.x(), cy = 0.5 * (b.ymin() + b.ymax()) - p_.y(),
                 cz = 0.5 * (b.zmin() + b.zmax()) - p_.z();
    return {within_bound(b), -(cx * cx + cy * cy + cz * cz)};
  }

 private:
  bool within_bound(const CGAL::Bbox_3& b) const {
    const double lo[3] = {b.xmin(), b.ymin(), b.zmin()}, hi[3] = {b.xmax(), b.ymax(), b.zmax()};
    return internal::box_may_be_within(p_, lo, hi, best_.bound(), slack_);
  }
  const TriangleMesh& mesh_;
  const internal::FaceBoxes& boxes_;
  const std::vector<char>& excluded_;
  Eigen::Vector3d p_;
  internal::BestM& best_;
  double slack_;
};

class AabbTree final : public NearestTriangles {
 public:
  AabbTree(const TriangleMesh& mesh, const std::vector<char>* excluded)
      : start_(std::chrono::steady_clock::now()), mesh_(mesh), boxes_(mesh), tree_(mesh) {
    if (excluded) excluded_ = *excluded;
    build_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
  }

  void query(const Eigen::Vector3d& p, int m, double max_distance, std::vector<TriangleDistance>& out) const override {
    internal::BestM best(m, max_distance);
    KNearestTraits traits(mesh_, boxes_, excluded_, p, best);
    tree_.tree().traversal_with_priority(cgal::Point(p.x(), p.y(), p.z()), traits);
    best.take(out);
  }

  Backend backend() const override { return Backend::AabbTree; }

 private:
  std::chrono::steady_clock::time_point start_;  // first member: the build timing covers the others
  const TriangleMesh& mesh_;
  internal::FaceBoxes boxes_;
  std::vector<char> excluded_;
  cgal::IndexedFaceTree tree_;
};

}  // namespace

std::unique_ptr<NearestTriangles> make_aabb_tree(const TriangleMesh& mesh, const std::vector<char>* excluded) {
  return std::make_unique<AabbTree>(mesh, excluded);
}

}  // namespace tryon::spatial
