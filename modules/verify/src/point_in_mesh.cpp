#include "tryon/verify/point_in_mesh.h"

#include "tryon/core/cgal_adapter.h"
#include "tryon/core/errors.h"

#include "face_box_tree.h"

#include <array>
#include <random>

namespace tryon::verify {

namespace {

using cgal::Point;

// Fixed directions, the same for every run (deterministic results).
const std::array<Eigen::Vector3d, 24>& ray_directions() {
  static const std::array<Eigen::Vector3d, 24> dirs = [] {
    std::array<Eigen::Vector3d, 24> d;
    std::mt19937_64 rng(0x7279746f6eULL);
    std::normal_distribution<double> n(0.0, 1.0);
    for (auto& v : d) {
      do v = Eigen::Vector3d(n(rng), n(rng), n(rng));
      while (v.norm() < 1e-3);
      v.normalize();
    }
    return d;
  }();
  return dirs;
}

enum class Crossing { None, Positive, Negative, OnFace, Degenerate };

// Exact: how segment p -> q meets triangle (a, b, c). Positive when p is on
// the face's outer (positive) side, Negative when on its inner side.
Crossing segment_crossing(const Point& p, const Point& q, const Point& a, const Point& b, const Point& c) {
  if (CGAL::collinear(a, b, c)) {
    // A zero-area face bounds nothing; it matters only if p lies on it.
    auto on = [&](const Point& u, const Point& v) { return u == v ? p == u : cgal::Segment(u, v).has_on(p); };
    return on(a, b) || on(b, c) || on(c, a) ? Crossing::OnFace : Crossing::None;
  }
  const CGAL::Orientation op = CGAL::orientation(a, b, c, p);
  if (op == CGAL::COPLANAR) {
    if (cgal::Triangle(a, b, c).has_on(p)) return Crossing::OnFace;
    // p in the face's plane but not on it: the segment may run inside the plane.
    return CGAL::orientation(a, b, c, q) == CGAL::COPLANAR ? Crossing::Degenerate : Crossing::None;
  }
  const CGAL::Orientation oq = CGAL::orientation(a, b, c, q);
  if (oq == CGAL::COPLANAR) return Crossing::Degenerate;
  if (oq == op) return Crossing::None;
  const CGAL::Orientation s1 = CGAL::orientation(p, q, a, b);
  const CGAL::Orientation s2 = CGAL::orientation(p, q, b, c);
  const CGAL::Orientation s3 = CGAL::orientation(p, q, c, a);
  if (s1 == CGAL::COPLANAR || s2 == CGAL::COPLANAR || s3 == CGAL::COPLANAR) {
    // Through an edge or a vertex, or a degenerate face: only a problem if
    // the other two signs do not exclude the face.
    const bool all_nonneg = s1 != CGAL::NEGATIVE && s2 != CGAL::NEGATIVE && s3 != CGAL::NEGATIVE;
    const bool all_nonpos = s1 != CGAL::POSITIVE && s2 != CGAL::POSITIVE && s3 != CGAL::POSITIVE;
    return all_nonneg || all_nonpos ? Crossing::Degenerate : Crossing::None;
  }
  if (!(s1 == s2 && s2 == s3)) return Crossing::None;
  return op == CGAL::POSITIVE ? Crossing::Positive : Crossing::Negative;
}

// Accumulates crossings; returns false when the direction is degenerate.
struct WindingAccumulator {
  int winding = 0;
  bool on_boundary = false;
  bool degenerate = false;
  void add(Crossing c) {
    switch (c) {
      case Crossing::None: break;
      case Crossing::Negative: ++winding; break;   // p inside this face's half-space: leaving
      case Crossing::Positive: --winding; break;   // entering
      case Crossing::OnFace: on_boundary = true; break;
      case Crossing::Degenerate: degenerate = true; break;
    }
  }
};

Eigen::Vector3d far_end(const Eigen::Vector3d& p, const Eigen::Vector3d& dir, const Eigen::AlignedBox3d& box) {
  // Long enough to leave the box from any p (inside or outside it).
  const double length = 2.0 * box.diagonal().norm() + (p - box.center()).norm() + 1.0;
  return p + length * dir;
}

template <class Faces>
PointClassification classify_with(const TriangleMesh& mesh, const Eigen::AlignedBox3d& box, const Eigen::Vector3d& x,
                                  const Faces& candidate_faces) {
  const Point p(x.x(), x.y(), x.z());
  for (const Eigen::Vector3d& dir : ray_directions()) {
    const Eigen::Vector3d y = far_end(x, dir, box);
    const Point q(y.x(), y.y(), y.z());
    WindingAccumulator acc;
    candidate_faces(p, q, x, y, [&](int f) {
      if (acc.degenerate || acc.on_boundary) return;
      acc.add(segment_crossing(p, q, cgal::point(mesh, mesh.F(f, 0)), cgal::point(mesh, mesh.F(f, 1)),
                               cgal::point(mesh, mesh.F(f, 2))));
    });
    if (acc.on_boundary) return {PointSide::OnBoundary, 0};
    if (acc.degenerate) continue;
    return {acc.winding != 0 ? PointSide::Inside : PointSide::Outside, acc.winding};
  }
  return {PointSide::Undecided, 0};
}

}  // namespace

struct PointInMeshClassifier::Impl {
  const TriangleMesh& mesh;
  // A box hierarchy over every face (collinear ones too: segment_crossing
  // handles them), built on the first positions and refitted by refit().
  internal::FaceBoxTree tree;
  std::vector<Box3> face_box;
  internal::FaceBoxTree::Boxes<Box3> node_box;
  Eigen::AlignedBox3d box;
  explicit Impl(const TriangleMesh& m) : mesh(m), tree(m.V, m.F) { refit(); }
  void refit() {
    box = bounding_box(mesh);
    face_box.resize(static_cast<std::size_t>(mesh.num_faces()));
    for (int f = 0; f < mesh.num_faces(); ++f) face_box[f] = tryon::face_box(mesh, f);
    node_box = tree.refit([&](int f) -> const Box3& { return face_box[f]; });
  }
};

PointInMeshClassifier::PointInMeshClassifier(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>(mesh)) {}
PointInMeshClassifier::~PointInMeshClassifier() = default;

void PointInMeshClassifier::refit() {
  if (impl_->face_box.size() != static_cast<std::size_t>(impl_->mesh.num_faces()))
    throw InvalidInput("point-in-mesh classifier: the mesh has " + std::to_string(impl_->mesh.num_faces()) +
                       " faces, " + std::to_string(impl_->face_box.size()) + " when the classifier was made");
  impl_->refit();
}

PointClassification PointInMeshClassifier::classify(const Eigen::Vector3d& x) const {
  const Impl& m = *impl_;
  return classify_with(m.mesh, m.box, x,
                       [&](const Point&, const Point&, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           auto&& visit) {
                         m.tree.for_each_face_that_may_meet(
                             [&](const Box3& box) { return internal::segment_may_meet_box(a, b, box); }, m.node_box,
                             [&](int f) -> const Box3& { return m.face_box[f]; }, visit);
                       });
}

PointClassification classify_point_brute_force(const TriangleMesh& mesh, const Eigen::Vector3d& x) {
  const Eigen::AlignedBox3d box = bounding_box(mesh);
  return classify_with(mesh, box, x,
                       [&](const Point&, const Point&, const Eigen::Vector3d& a, const Eigen::Vector3d& b, auto&& visit) {
                         // Box of the segment against the box of each face: a
                         // conservative double filter (face boxes are exact).
                         const Eigen::Vector3d lo = a.cwiseMin(b), hi = a.cwiseMax(b);
                         for (int f = 0; f < mesh.num_faces(); ++f) {
                           bool overlaps = true;
                           for (int k = 0; k < 3 && overlaps; ++k) {
                             const double c0 = mesh.V(mesh.F(f, 0), k), c1 = mesh.V(mesh.F(f, 1), k),
                                          c2 = mesh.V(mesh.F(f, 2), k);
                             overlaps = std::max({c0, c1, c2}) >= lo(k) && std::min({c0, c1, c2}) <= hi(k);
                           }
                           if (overlaps) visit(f);
                         }
                       });
}

PointClassification classify_point(const TriangleMesh& mesh, const Eigen::Vector3d& x, const SegmentFaces& faces) {
  return classify_point(mesh, bounding_box(mesh), x, faces);
}

PointClassification classify_point(const TriangleMesh& mesh, const Eigen::AlignedBox3d& mesh_box,
                                   const Eigen::Vector3d& x, const SegmentFaces& faces) {
  return classify_with(mesh, mesh_box, x,
                       [&](const Point&, const Point&, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           auto&& visit) { faces(a, b, [&](int f) { visit(f); }); });
}

}  // namespace tryon::verify
