#include "support/test_support.h"
#include "validate/fixtures.h"

#include "tryon/core/cgal_adapter.h"
#include "tryon/core/errors.h"
#include "tryon/verify/point_in_mesh.h"

#include <CGAL/Side_of_triangle_mesh.h>

#include <random>

using namespace tryon;
using verify::PointSide;

namespace {
// CGAL's own exact point-in-mesh test (ray parity), the reference.
PointSide cgal_side(const CGAL::Side_of_triangle_mesh<cgal::SurfaceMesh, cgal::Kernel>& side, const Eigen::Vector3d& p) {
  switch (side(cgal::Point(p.x(), p.y(), p.z()))) {
    case CGAL::ON_BOUNDED_SIDE: return PointSide::Inside;
    case CGAL::ON_UNBOUNDED_SIDE: return PointSide::Outside;
    default: return PointSide::OnBoundary;
  }
}

void compare_with_cgal(const TriangleMesh& mesh, int samples, unsigned seed) {
  const cgal::SurfaceMesh sm = cgal::to_surface_mesh(mesh);
  const CGAL::Side_of_triangle_mesh<cgal::SurfaceMesh, cgal::Kernel> side(sm);
  const verify::PointInMeshClassifier classifier(mesh);
  const Eigen::AlignedBox3d box = bounding_box(mesh);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  int inside = 0;
  for (int i = 0; i < samples; ++i) {
    const Eigen::Vector3d p = box.min() + Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(box.sizes());
    const PointSide expected = cgal_side(side, p);
    INFO("sample " << i << " at " << p.transpose());
    REQUIRE(classifier.classify(p).side == expected);
    if (i < samples / 10) REQUIRE(verify::classify_point_brute_force(mesh, p).side == expected);
    inside += expected == PointSide::Inside;
  }
  REQUIRE(inside > 0);  // the samples really exercise both answers
  REQUIRE(inside < samples);
}
}  // namespace

TEST_CASE("winding-number classification agrees with CGAL's Side_of_triangle_mesh", "[verify][inside]") {
  compare_with_cgal(make_icosphere(3), 2000, 1);
  compare_with_cgal(test::make_torus(32, 16), 2000, 2);
}

TEST_CASE("MakeHuman body: classification agrees with CGAL on random points", "[verify][inside][data]") {
  const auto body = test::makehuman_body();
  if (!body) return;
  compare_with_cgal(*body, 3000, 3);
}

TEST_CASE("vertices and face points of the mesh are on its boundary", "[verify][inside]") {
  const TriangleMesh sphere = make_icosphere(2);
  const verify::PointInMeshClassifier classifier(sphere);
  for (int v = 0; v < sphere.num_vertices(); v += 7)
    REQUIRE(classifier.classify(sphere.V.row(v).transpose()).side == PointSide::OnBoundary);
  // Midpoint of an edge (shared by two faces), exactly representable? Not in
  // general: use a face of an axis-aligned cube instead, where it is.
  TriangleMesh cube;
  cube.V.resize(8, 3);
  cube.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1;
  cube.F.resize(12, 3);
  cube.F << 0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7;
  const verify::PointInMeshClassifier cube_classifier(cube);
  REQUIRE(cube_classifier.classify({0.5, 0.5, 0}).side == PointSide::OnBoundary);    // on a diagonal edge
  REQUIRE(cube_classifier.classify({0.25, 0.5, 1}).side == PointSide::OnBoundary);   // face interior
  REQUIRE(cube_classifier.classify({0.5, 0.5, 0.5}).side == PointSide::Inside);
  REQUIRE(cube_classifier.classify({0.5, 0.5, 0.5}).winding_number == 1);
  REQUIRE(cube_classifier.classify({0.5, 0.5, 1 + 1e-12}).side == PointSide::Outside);
  REQUIRE(cube_classifier.classify({0.5, 0.5, 1 - 1e-12}).side == PointSide::Inside);
}

TEST_CASE("winding number counts overlapping lobes of a self-intersecting body", "[verify][inside]") {
  // Two overlapping spheres in one mesh: a point in both has winding number 2
  // (inside by the nonzero rule) although a ray crosses an even number of faces.
  const TriangleMesh a = make_icosphere(3);
  TriangleMesh b = a;
  b.V.col(0).array() += 1.0;
  const TriangleMesh both = test::concatenate(a, b);
  const verify::PointInMeshClassifier classifier(both);
  const verify::PointClassification c = classifier.classify({0.5, 0, 0});
  REQUIRE(c.side == PointSide::Inside);
  REQUIRE(c.winding_number == 2);
  REQUIRE(classifier.classify({-0.5, 0, 0}).winding_number == 1);
  REQUIRE(classifier.classify({3, 0, 0}).side == PointSide::Outside);
}

TEST_CASE("a classifier refitted to a deformed mesh answers as one built on it", "[verify][inside]") {
  // The torus bent and stretched (a non-rigid map: the hierarchy's boxes
  // move apart from their rest shape), then classified after refit();
  // CGAL's test on the deformed mesh is the reference.
  TriangleMesh mesh = test::make_torus(32, 16);
  verify::PointInMeshClassifier classifier(mesh);
  for (int step = 1; step <= 3; ++step) {
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      const double x = mesh.V(v, 0);
      mesh.V(v, 2) += 0.15 * x * x;  // bend
      mesh.V(v, 0) *= 1.2;           // stretch
    }
    classifier.refit();
    const cgal::SurfaceMesh sm = cgal::to_surface_mesh(mesh);
    const CGAL::Side_of_triangle_mesh<cgal::SurfaceMesh, cgal::Kernel> side(sm);
    const Eigen::AlignedBox3d box = bounding_box(mesh);
    std::mt19937 rng(40 + step);
    std::uniform_real_distribution<double> u(0, 1);
    int inside = 0;
    for (int i = 0; i < 1500; ++i) {
      const Eigen::Vector3d p = box.min() + Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(box.sizes());
      const PointSide expected = cgal_side(side, p);
      INFO("step " << step << ", sample " << i);
      REQUIRE(classifier.classify(p).side == expected);
      inside += expected == PointSide::Inside;
    }
    REQUIRE(inside > 50);
  }
  // Another face count is refused, not answered.
  TriangleMesh other = make_icosphere(2);
  verify::PointInMeshClassifier on_other(other);
  other.F.conservativeResize(other.F.rows() - 1, 3);
  REQUIRE_THROWS_AS(on_other.refit(), InvalidInput);
}
