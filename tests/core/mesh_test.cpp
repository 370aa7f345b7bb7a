#include "support/test_support.h"

#include "tryon/core/errors.h"
#include "tryon/core/mesh.h"

#include <cmath>
#include <limits>

using namespace tryon;

namespace {
TriangleMesh two_groups() {
  // Two triangles in group "a", one in "b"; vertex 5 unused.
  TriangleMesh m;
  m.V.resize(6, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 2, 2, 2, 9, 9, 9;
  m.F.resize(3, 3);
  m.F << 0, 1, 2, 1, 3, 2, 3, 4, 2;
  m.face_group = {0, 0, 1};
  m.group_names = {"a", "b"};
  return m;
}
}  // namespace

TEST_CASE("check_mesh names the element that breaks an invariant", "[core][mesh]") {
  TriangleMesh m = two_groups();
  REQUIRE_NOTHROW(check_mesh(m));
  SECTION("index out of range") {
    m.F(2, 1) = 6;
    REQUIRE_THROWS_WITH(check_mesh(m, "garment"), Catch::Contains("garment: face 2 uses vertex 6"));
  }
  SECTION("NaN coordinate") {
    m.V(3, 1) = std::numeric_limits<double>::quiet_NaN();
    REQUIRE_THROWS_AS(check_mesh(m), InvalidInput);
    REQUIRE_THROWS_WITH(check_mesh(m), Catch::Contains("vertex 3"));
  }
  SECTION("group array of the wrong size") {
    m.face_group.pop_back();
    REQUIRE_THROWS_AS(check_mesh(m), InvalidInput);
  }
}

TEST_CASE("select_groups keeps the group's faces and compacts vertices in order", "[core][mesh]") {
  const TriangleMesh m = two_groups();
  const TriangleMesh a = select_groups(m, {"a"});
  REQUIRE(a.num_faces() == 2);
  REQUIRE(a.num_vertices() == 4);
  // Vertex order is kept: the first four vertices survive unchanged.
  REQUIRE(a.V == m.V.topRows(4));
  REQUIRE(a.F == m.F.topRows(2));
  REQUIRE(a.group_names == std::vector<std::string>{"a"});
  const TriangleMesh b = select_groups(m, {"b"});
  REQUIRE(b.num_vertices() == 3);
  REQUIRE(b.V.row(b.F(0, 1)) == m.V.row(4));
  REQUIRE_THROWS_WITH(select_groups(m, {"c"}), Catch::Contains("no group named 'c'") && Catch::Contains("a b"));
}

TEST_CASE("remove_unreferenced_vertices maps old to new indices", "[core][mesh]") {
  TriangleMesh m = two_groups();
  const auto map = remove_unreferenced_vertices(m);
  REQUIRE(m.num_vertices() == 5);
  REQUIRE(map[5] == -1);
  REQUIRE(map[4] == 4);
}

TEST_CASE("icosphere has the analytic counts and radius", "[core][mesh]") {
  for (int s = 0; s <= 4; ++s) {
    const TriangleMesh m = make_icosphere(s, 2.0);
    const int faces = 20 * (1 << (2 * s));
    REQUIRE(m.num_faces() == faces);
    REQUIRE(m.num_vertices() == faces / 2 + 2);  // closed genus 0: F = 2V - 4
    for (int v = 0; v < m.num_vertices(); ++v) REQUIRE(std::abs(m.V.row(v).norm() - 2.0) < 1e-12);
  }
  REQUIRE_THROWS_AS(make_icosphere(-1), InvalidInput);
}
