#include "support/test_support.h"
#include "validate/fixtures.h"

#include "tryon/validate/mesh_report.h"

#include <set>

using namespace tryon;
using validate::analyse_mesh;

TEST_CASE("a sphere is closed, manifold, outward, genus 0, and a torus has genus 1", "[validate]") {
  const validate::MeshReport sphere = analyse_mesh(make_icosphere(3));
  REQUIRE(sphere.components.size() == 1);
  REQUIRE(sphere.is_closed());
  REQUIRE(sphere.is_manifold());
  REQUIRE(sphere.is_oriented());
  REQUIRE(sphere.is_outward());
  REQUIRE(sphere.genus() == 0);
  REQUIRE(sphere.num_edges == 3 * sphere.num_faces / 2);
  REQUIRE(sphere.boundary_loops.empty());
  REQUIRE(sphere.self_intersections_checked);
  REQUIRE(sphere.self_intersections.empty());
  REQUIRE(sphere.components[0].signed_volume == Approx(4.0 / 3.0 * M_PI).epsilon(0.02));

  const validate::MeshReport torus = analyse_mesh(test::make_torus(24, 12));
  REQUIRE(torus.is_closed());
  REQUIRE(torus.genus() == 1);
  REQUIRE(torus.is_outward());
}

TEST_CASE("removed faces give the right boundary loops", "[validate]") {
  const TriangleMesh sphere = make_icosphere(3);
  SECTION("one face: one loop of its three vertices") {
    const validate::MeshReport r = analyse_mesh(test::without_faces(sphere, {100}));
    REQUIRE_FALSE(r.is_closed());
    REQUIRE(r.boundary_loops.size() == 1);
    const std::set<int> loop(r.boundary_loops[0].begin(), r.boundary_loops[0].end());
    REQUIRE(loop == std::set<int>{sphere.F(100, 0), sphere.F(100, 1), sphere.F(100, 2)});
    REQUIRE(r.genus() == -1);
  }
  SECTION("two adjacent faces: one loop of four; three far-apart faces: three loops") {
    // Find a neighbour of face 0 through its first edge.
    int neighbour = -1;
    for (int f = 1; f < sphere.num_faces() && neighbour < 0; ++f) {
      int shared = 0;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) shared += sphere.F(0, i) == sphere.F(f, j);
      if (shared == 2) neighbour = f;
    }
    REQUIRE(neighbour > 0);
    const validate::MeshReport two = analyse_mesh(test::without_faces(sphere, {0, neighbour}));
    REQUIRE(two.boundary_loops.size() == 1);
    REQUIRE(two.boundary_loops[0].size() == 4);
    // Faces of an icosphere far apart: the first face of three different
    // original icosahedron faces (subdivision keeps each parent's children together).
    const int per_parent = sphere.num_faces() / 20;
    const validate::MeshReport three =
        analyse_mesh(test::without_faces(sphere, {0, 7 * per_parent, 13 * per_parent}));
    REQUIRE(three.boundary_loops.size() == 3);
    for (const auto& loop : three.boundary_loops) REQUIRE(loop.size() == 3);
    REQUIRE(three.components[0].num_boundary_edges == 9);
  }
}

TEST_CASE("non-manifold edges and vertices are found", "[validate]") {
  TriangleMesh sphere = make_icosphere(1);
  SECTION("a fin on an edge makes it non-manifold") {
    TriangleMesh m = sphere;
    m.V.conservativeResize(m.num_vertices() + 1, 3);
    m.V.row(m.num_vertices() - 1) << 3, 3, 3;
    m.F.conservativeResize(m.num_faces() + 1, 3);
    m.F.row(m.num_faces() - 1) << m.F(0, 0), m.F(0, 1), m.num_vertices() - 1;
    const validate::MeshReport r = analyse_mesh(m);
    REQUIRE(r.non_manifold_edges.size() == 1);
    REQUIRE(r.non_manifold_edges[0] == std::array<int, 2>{std::min(m.F(0, 0), m.F(0, 1)), std::max(m.F(0, 0), m.F(0, 1))});
    REQUIRE_FALSE(r.is_manifold());
    REQUIRE_FALSE(r.is_closed());
  }
  SECTION("two spheres sharing one vertex: a non-manifold vertex") {
    TriangleMesh other = make_icosphere(1);
    other.V.col(0).array() += 2.0;  // touches the first at (1, 0, 0)? share by index below
    TriangleMesh m = test::concatenate(sphere, other);
    // Glue vertex 0 of the second sphere onto vertex 0 of the first.
    const int glued = sphere.num_vertices();
    for (int f = sphere.num_faces(); f < m.num_faces(); ++f)
      for (int k = 0; k < 3; ++k)
        if (m.F(f, k) == glued) m.F(f, k) = 0;
    const validate::MeshReport r = analyse_mesh(m, {false});
    REQUIRE(r.non_manifold_vertices == std::vector<int>{0});
    REQUIRE(r.non_manifold_edges.empty());
    REQUIRE(r.components.size() == 1);
    REQUIRE(r.num_unreferenced_vertices == 1);
  }
}

TEST_CASE("orientation: one flipped face, an inside-out sphere, a Moebius strip", "[validate]") {
  const TriangleMesh sphere = make_icosphere(2);
  SECTION("one flipped face: its three edges are inconsistent") {
    TriangleMesh m = sphere;
    std::swap(m.F(5, 1), m.F(5, 2));
    const validate::MeshReport r = analyse_mesh(m);
    REQUIRE(r.inconsistent_edges.size() == 3);
    REQUIRE(r.is_orientable);
    REQUIRE_FALSE(r.is_oriented());
    REQUIRE(r.genus() == -1);
  }
  SECTION("all faces flipped: consistent but inward") {
    TriangleMesh m = sphere;
    m.F.col(1).swap(m.F.col(2));
    const validate::MeshReport r = analyse_mesh(m);
    REQUIRE(r.is_oriented());
    REQUIRE(r.is_closed());
    REQUIRE_FALSE(r.is_outward());
    REQUIRE(r.components[0].signed_volume < 0);
  }
  SECTION("Moebius strip: not orientable, one boundary loop") {
    const int n = 12;
    TriangleMesh m;
    m.V.resize(2 * n, 3);
    for (int i = 0; i < n; ++i) {
      const double u = 2 * M_PI * i / n, w = 0.3 * std::cos(u / 2), h = 0.3 * std::sin(u / 2);
      m.V.row(2 * i) << (2 + w) * std::cos(u), (2 + w) * std::sin(u), h;
      m.V.row(2 * i + 1) << (2 - w) * std::cos(u), (2 - w) * std::sin(u), -h;
    }
    m.F.resize(2 * n, 3);
    for (int i = 0; i < n; ++i) {
      const int a = 2 * i, b = 2 * i + 1;
      // The last strip joins with a half twist: top meets bottom.
      const int c = i + 1 < n ? 2 * (i + 1) : 1, d = i + 1 < n ? 2 * (i + 1) + 1 : 0;
      m.F.row(2 * i) << a, b, d;
      m.F.row(2 * i + 1) << a, d, c;
    }
    const validate::MeshReport r = analyse_mesh(m);
    REQUIRE_FALSE(r.is_orientable);
    REQUIRE(r.boundary_loops.size() == 1);
    REQUIRE(r.boundary_loops[0].size() == 2 * n);
  }
}

TEST_CASE("degenerate and duplicate faces", "[validate]") {
  TriangleMesh m = make_icosphere(1);
  const int nv = m.num_vertices();
  m.V.conservativeResize(nv + 3, 3);
  m.V.row(nv) << 5, 0, 0;
  m.V.row(nv + 1) << 6, 0, 0;
  m.V.row(nv + 2) << 7, 0, 0;  // exactly collinear
  m.F.conservativeResize(m.num_faces() + 3, 3);
  const int nf = m.num_faces();
  m.F.row(nf - 3) << nv, nv + 1, nv + 2;
  m.F.row(nf - 2) << m.F(3, 0), m.F(3, 2), m.F(3, 1);  // duplicate of face 3, flipped
  m.F.row(nf - 1) << 0, 0, 1;                          // repeated index
  const validate::MeshReport r = analyse_mesh(m);
  REQUIRE(r.degenerate_faces == std::vector<int>{nf - 3, nf - 1});
  REQUIRE(r.duplicate_faces == std::vector<std::array<int, 2>>{{3, nf - 2}});
}

TEST_CASE("MakeHuman body: closed, 2-manifold, genus 0, outward, no self-intersection", "[validate][data]") {
  const auto body = test::makehuman_body();
  if (!body) return;
  REQUIRE(body->num_vertices() == 13380);
  REQUIRE(body->num_faces() == 26756);
  test::require_valid_closed_body(*body);
}
