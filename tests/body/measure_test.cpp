// The tape measure used to define and check the mannequin's girths, on shapes
// whose cross-sections are known.
#include "support/test_support.h"

#include "tryon/body/measure.h"

#include <cmath>

using namespace tryon;

namespace {

// Axis-aligned box [0, sx] x [0, sy] x [0, sz], 12 outward triangles.
TriangleMesh box(double sx, double sy, double sz, double x0 = 0) {
  TriangleMesh m;
  m.V.resize(8, 3);
  for (int c = 0; c < 8; ++c) m.V.row(c) << x0 + (c & 1) * sx, ((c >> 1) & 1) * sy, ((c >> 2) & 1) * sz;
  m.F.resize(12, 3);
  m.F << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5;
  return m;
}

}  // namespace

TEST_CASE("slice_horizontal: a box's section is its rectangle", "[body]") {
  const TriangleMesh b = box(0.3, 1.0, 0.2);
  const body::HorizontalSlice s = body::slice_horizontal(b, 0.37);
  REQUIRE(s.num_loops == 1);
  REQUIRE(s.hull_perimeter == Approx(2 * (0.3 + 0.2)).epsilon(1e-12));
  REQUIRE(s.min_x == Approx(0.0).margin(1e-12));
  REQUIRE(s.max_x == Approx(0.3));
  REQUIRE(body::horizontal_girth(b, 1.5) == 0.0);
  REQUIRE(body::mesh_height(b) == Approx(1.0));
}

TEST_CASE("slice_horizontal: a sphere's equator and two separate bodies", "[body]") {
  const TriangleMesh sphere = make_icosphere(5, 0.5);
  // The inscribed polygon is shorter than the circle by well under 1%.
  const double g = body::horizontal_girth(sphere, 0.0123);
  const double exact = 2 * M_PI * std::sqrt(0.25 - 0.0123 * 0.0123);
  REQUIRE(g < exact);
  REQUIRE(g > 0.995 * exact);
  // Two boxes side by side: two loops, one hull around both.
  TriangleMesh two = box(0.1, 1, 0.1);
  const TriangleMesh other = box(0.1, 1, 0.1, 0.5);
  two.V.conservativeResize(16, 3);
  two.V.bottomRows(8) = other.V;
  two.F.conservativeResize(24, 3);
  two.F.bottomRows(12) = other.F.array() + 8;
  const body::HorizontalSlice s = body::slice_horizontal(two, 0.5);
  REQUIRE(s.num_loops == 2);
  REQUIRE(s.hull_perimeter == Approx(2 * (0.6 + 0.1)));
}
