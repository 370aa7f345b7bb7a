#include "support/test_support.h"
#include "validate/fixtures.h"

#include "tryon/core/errors.h"
#include "tryon/spatial/nearest_triangles.h"

#include <limits>
#include <random>

using namespace tryon;
using spatial::Backend;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

void compare_backends(const TriangleMesh& mesh, int samples, unsigned seed, const std::vector<char>* excluded = nullptr) {
  const auto brute = spatial::make_nearest_triangles(mesh, {Backend::BruteForce}, excluded);
  const auto grid = spatial::make_nearest_triangles(mesh, {Backend::UniformGrid}, excluded);
  const auto tree = spatial::make_nearest_triangles(mesh, {Backend::AabbTree}, excluded);
  spatial::SpatialOptions coarse{Backend::UniformGrid, 0.0};
  coarse.grid_stride = 0.37 * bounding_box(mesh).diagonal().norm();  // a bad stride is slower, never wrong
  const auto coarse_grid = spatial::make_nearest_triangles(mesh, coarse, excluded);
  const Eigen::AlignedBox3d box = bounding_box(mesh);
  const double size = box.diagonal().norm();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.75, 0.75);
  std::vector<spatial::TriangleDistance> expected, got;
  for (int i = 0; i < samples; ++i) {
    // Points around the surface, inside, and far outside (one in ten).
    Eigen::Vector3d p = box.center() + Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(box.sizes());
    if (i % 10 == 0) p *= 4.0;
    if (i % 7 == 0) p = mesh.V.row(i % mesh.num_vertices()).transpose();  // exactly on a vertex: distance 0, ties
    for (int m : {1, 4, 8, 16})
      for (double max : {kInf, 0.02 * size, 0.0}) {
        brute->query(p, m, max, expected);
        INFO("sample " << i << " m " << m << " max " << max);
        grid->query(p, m, max, got);
        REQUIRE(got == expected);
        tree->query(p, m, max, got);
        REQUIRE(got == expected);
        coarse_grid->query(p, m, max, got);
        REQUIRE(got == expected);
        REQUIRE(static_cast<int>(expected.size()) <= m);
        for (std::size_t k = 1; k < expected.size(); ++k) REQUIRE(expected[k - 1].distance <= expected[k].distance);
      }
  }
}
}  // namespace

TEST_CASE("grid and AABB tree answer exactly as brute force: uniform triangles", "[spatial]") {
  compare_backends(make_icosphere(3), 150, 1);
  compare_backends(test::make_torus(48, 16), 150, 2);
}

TEST_CASE("grid and AABB tree answer exactly as brute force: MakeHuman body (non-uniform)", "[spatial][data]") {
  const auto body = test::makehuman_body();
  if (!body) return;
  compare_backends(*body, 120, 3);
}

TEST_CASE("excluded faces are never returned", "[spatial]") {
  const TriangleMesh sphere = make_icosphere(2);
  std::vector<char> excluded(sphere.num_faces(), 0);
  for (int f = 0; f < sphere.num_faces(); f += 3) excluded[f] = 1;
  compare_backends(sphere, 60, 4, &excluded);
  const auto tree = spatial::make_nearest_triangles(sphere, {Backend::AabbTree}, &excluded);
  std::vector<spatial::TriangleDistance> out;
  tree->query(Eigen::Vector3d(0, 0, 2), 16, kInf, out);
  REQUIRE(out.size() == 16);
  for (const auto& t : out) REQUIRE_FALSE(excluded[t.face]);
}

TEST_CASE("spatial backends: names and bad input", "[spatial]") {
  REQUIRE(spatial::parse_backend("grid") == Backend::UniformGrid);
  REQUIRE(spatial::parse_backend("aabb") == Backend::AabbTree);
  REQUIRE(spatial::parse_backend("brute") == Backend::BruteForce);
  REQUIRE_THROWS_AS(spatial::parse_backend("octree"), InvalidInput);
  TriangleMesh empty;
  REQUIRE_THROWS_AS(spatial::make_nearest_triangles(empty), InvalidInput);
}

TEST_CASE("a flat body with a tiny grid stride: the grid coarsens itself instead of exhausting memory", "[spatial]") {
  TriangleMesh square;
  square.V.resize(4, 3);
  square.V << -1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0;
  square.F.resize(2, 3);
  square.F << 0, 1, 2, 0, 2, 3;
  spatial::SpatialOptions tiny{Backend::UniformGrid, 1e-5};
  const auto grid = spatial::make_nearest_triangles(square, tiny);
  const auto brute = spatial::make_nearest_triangles(square, {Backend::BruteForce});
  std::vector<spatial::TriangleDistance> a, b;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.3, 0.2, 0.5), Eigen::Vector3d(5, 5, 5), Eigen::Vector3d(0, 0, 0)}) {
    grid->query(p, 2, kInf, a);
    brute->query(p, 2, kInf, b);
    REQUIRE(a == b);
  }
}
