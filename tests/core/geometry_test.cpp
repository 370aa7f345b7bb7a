#include "support/test_support.h"

#include "tryon/core/cgal_adapter.h"
#include "tryon/core/geometry.h"
#include "tryon/core/orientation_filter.h"

#include <random>

using namespace tryon;
using Eigen::Vector3d;

namespace {
// Dense sampling of the closed triangle: an upper bound on the true distance.
double sampled_distance(const Vector3d& p, const Vector3d& a, const Vector3d& b, const Vector3d& c, int n = 120) {
  double best = 1e300;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      const double u = double(i) / n, v = double(j) / n;
      best = std::min(best, (p - ((1 - u - v) * a + u * b + v * c)).norm());
    }
  return best;
}
}  // namespace

TEST_CASE("closest point on a triangle is the true distance to the closed triangle", "[core][geometry]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 300; ++trial) {
    const Vector3d a(U(rng), U(rng), U(rng)), b(U(rng), U(rng), U(rng)), c(U(rng), U(rng), U(rng));
    const Vector3d p(2 * U(rng), 2 * U(rng), 2 * U(rng));
    const ClosestPointOnTriangle r = closest_point_on_triangle(p, a, b, c);
    const double d = std::sqrt(r.squared_distance);
    const double sampled = sampled_distance(p, a, b, c);
    // Never farther than any sample, and the sampling error is small.
    REQUIRE(d <= sampled + 1e-12);
    REQUIRE(sampled - d < 0.05);
    REQUIRE(r.barycentric.minCoeff() >= -1e-12);
    REQUIRE(std::abs(r.barycentric.sum() - 1) < 1e-12);
    REQUIRE((r.point - (r.barycentric(0) * a + r.barycentric(1) * b + r.barycentric(2) * c)).norm() < 1e-12);
  }
}

TEST_CASE("closest point features", "[core][geometry]") {
  const Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  CHECK(closest_point_on_triangle({0.2, 0.2, 1}, a, b, c).feature == TriangleFeature::Face);
  CHECK(std::abs(closest_point_on_triangle({0.2, 0.2, 1}, a, b, c).squared_distance - 1) < 1e-15);
  CHECK(closest_point_on_triangle({-1, -1, 0}, a, b, c).feature == TriangleFeature::Vertex0);
  CHECK(closest_point_on_triangle({2, -0.1, 0}, a, b, c).feature == TriangleFeature::Vertex1);
  CHECK(closest_point_on_triangle({0.5, -1, 0}, a, b, c).feature == TriangleFeature::Edge01);
  CHECK(closest_point_on_triangle({1, 1, 0}, a, b, c).feature == TriangleFeature::Edge12);
  CHECK(closest_point_on_triangle({-1, 0.5, 0}, a, b, c).feature == TriangleFeature::Edge20);
}

TEST_CASE("degenerate triangles give finite closest points", "[core][geometry]") {
  const Vector3d p(0.3, 0.7, -0.2);
  // Collinear corners, and all three corners coincident.
  const ClosestPointOnTriangle line = closest_point_on_triangle(p, {0, 0, 0}, {1, 0, 0}, {2, 0, 0});
  REQUIRE(std::isfinite(line.squared_distance));
  REQUIRE(std::abs(std::sqrt(line.squared_distance) - std::hypot(0.7, 0.2)) < 1e-12);
  const ClosestPointOnTriangle point = closest_point_on_triangle(p, {1, 1, 1}, {1, 1, 1}, {1, 1, 1});
  REQUIRE(std::abs(point.squared_distance - (p - Vector3d(1, 1, 1)).squaredNorm()) < 1e-12);
  REQUIRE(triangle_normal({0, 0, 0}, {1, 0, 0}, {2, 0, 0}) == Vector3d::Zero());
  REQUIRE(triangle_area({0, 0, 0}, {1, 0, 0}, {2, 0, 0}) == 0.0);
}

TEST_CASE("triangle normal follows the right-hand rule of the paper", "[core][geometry]") {
  // n = (x2 - x1) x (x3 - x2) / |.| for a counter-clockwise triangle in the xy plane is +z.
  REQUIRE((triangle_normal({0, 0, 0}, {1, 0, 0}, {0, 1, 0}) - Vector3d(0, 0, 1)).norm() < 1e-15);
  REQUIRE(std::abs(triangle_area({0, 0, 0}, {2, 0, 0}, {0, 3, 0}) - 3.0) < 1e-15);
}

TEST_CASE("the static orientation filter never disagrees with CGAL's exact predicate", "[core][geometry]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  int certain = 0, uncertain = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    double p[3], q[3], r[3], s[3];
    for (int k = 0; k < 3; ++k) {
      p[k] = U(rng);
      q[k] = U(rng);
      r[k] = U(rng);
    }
    // Half the queries exactly or nearly on the plane (the hard part).
    const double a = U(rng), b = U(rng);
    for (int k = 0; k < 3; ++k) s[k] = p[k] + a * (q[k] - p[k]) + b * (r[k] - p[k]);
    if (trial % 2) s[trial % 3] += U(rng) * (trial % 4 == 1 ? 1e-15 : 1.0);
    const int fast = orientation_if_certain(p, q, r, s);
    const int exact = static_cast<int>(CGAL::orientation(cgal::Point(p[0], p[1], p[2]), cgal::Point(q[0], q[1], q[2]),
                                                         cgal::Point(r[0], r[1], r[2]), cgal::Point(s[0], s[1], s[2])));
    if (fast == 0) {
      ++uncertain;
    } else {
      ++certain;
      REQUIRE(fast == exact);
    }
  }
  REQUIRE(certain > 5000);
  REQUIRE(uncertain > 100);
}
