#include "support/test_support.h"
#include "validate/fixtures.h"

#include "tryon/core/errors.h"
#include "tryon/validate/crossings_made.h"
#include "tryon/validate/intersections.h"
// The certificate itself (internal to validate) is tested directly below.
#include "../../modules/validate/src/vertex_stars.h"

#include <algorithm>
#include <optional>
#include <cmath>
#include <iterator>
#include <random>

using namespace tryon;
using validate::do_faces_intersect;

namespace {
TriangleMesh single(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  TriangleMesh m;
  m.V.resize(3, 3);
  m.V.row(0) = a.transpose();
  m.V.row(1) = b.transpose();
  m.V.row(2) = c.transpose();
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  return m;
}

// Random soup of small triangles in a box: many near misses and crossings.
TriangleMesh random_soup(std::mt19937& rng, int n, double size) {
  std::uniform_real_distribution<double> pos(0, 1), off(-size, size);
  TriangleMesh m;
  m.V.resize(3 * n, 3);
  m.F.resize(n, 3);
  for (int f = 0; f < n; ++f) {
    const Eigen::Vector3d c(pos(rng), pos(rng), pos(rng));
    for (int k = 0; k < 3; ++k) m.V.row(3 * f + k) = (c + Eigen::Vector3d(off(rng), off(rng), off(rng))).transpose();
    m.F.row(f) << 3 * f, 3 * f + 1, 3 * f + 2;
  }
  return m;
}
}  // namespace

TEST_CASE("exact triangle tests: touching counts, a 1e-12 gap does not", "[validate][intersections]") {
  const TriangleMesh base = single({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  // Touching at a vertex, along an edge, coplanar overlapping, crossing.
  REQUIRE(do_faces_intersect(base, 0, single({1, 0, 0}, {2, 0, 1}, {2, 1, -1}), 0));
  REQUIRE(do_faces_intersect(base, 0, single({0.5, 0, 0}, {0.5, 0, 1}, {0.5, -1, 0}), 0));
  REQUIRE(do_faces_intersect(base, 0, single({0.2, 0.2, 0}, {2, 0.2, 0}, {0.2, 2, 0}), 0));
  REQUIRE(do_faces_intersect(base, 0, single({0.2, 0.2, -1}, {0.2, 0.2, 1}, {0.3, 0.4, 1}), 0));
  // Separated by a tiny gap above the plane: exact arithmetic says no.
  REQUIRE_FALSE(do_faces_intersect(base, 0, single({0.2, 0.2, 1e-12}, {2, 0.2, 1}, {0.2, 2, 1}), 0));
  // Vertex exactly on the face interior.
  REQUIRE(do_faces_intersect(base, 0, single({0.25, 0.25, 0}, {0.25, 0.25, 1}, {1, 1, 1}), 0));
  // Degenerate triangles: a segment through the face, a point on it, a point beside it.
  REQUIRE(do_faces_intersect(base, 0, single({0.1, 0.1, -1}, {0.1, 0.1, 0}, {0.1, 0.1, 1}), 0));
  REQUIRE(do_faces_intersect(base, 0, single({0.3, 0.3, 0}, {0.3, 0.3, 0}, {0.3, 0.3, 0}), 0));
  REQUIRE_FALSE(do_faces_intersect(base, 0, single({0.3, 0.3, 1e-9}, {0.3, 0.3, 1e-9}, {0.3, 0.3, 1e-9}), 0));
}

TEST_CASE("box broad phase plus exact test equals the all-pairs reference", "[validate][intersections]") {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 5; ++trial) {
    const TriangleMesh A = random_soup(rng, 300, 0.08), B = random_soup(rng, 300, 0.08);
    std::vector<std::array<int, 2>> reference;
    for (int a = 0; a < A.num_faces(); ++a)
      for (int b = 0; b < B.num_faces(); ++b)
        if (do_faces_intersect(A, a, B, b)) reference.push_back({a, b});
    REQUIRE(validate::intersecting_face_pairs(A, B) == reference);
    REQUIRE_FALSE(reference.empty());  // the fixture really has crossings

    // Self-intersections of one soup: faces share no indices, so the all-pairs
    // reference is the same exact test.
    std::vector<std::array<int, 2>> self_reference;
    for (int f = 0; f < A.num_faces(); ++f)
      for (int g = f + 1; g < A.num_faces(); ++g)
        if (do_faces_intersect(A, f, A, g)) self_reference.push_back({f, g});
    REQUIRE(validate::self_intersecting_face_pairs(A) == self_reference);
  }
}

TEST_CASE("self-intersections ignore shared vertices and edges but find real crossings", "[validate][intersections]") {
  // A closed sphere has none; two overlapping spheres in one mesh have many.
  const TriangleMesh sphere = make_icosphere(2);
  REQUIRE(validate::self_intersecting_face_pairs(sphere).empty());
  TriangleMesh other = sphere;
  other.V.col(0).array() += 0.5;
  const TriangleMesh both = test::concatenate(sphere, other);
  const auto pairs = validate::self_intersecting_face_pairs(both);
  REQUIRE(pairs.size() > 20);
  for (const auto& p : pairs) {
    REQUIRE(p[0] < sphere.num_faces());  // every crossing is between the two spheres
    REQUIRE(p[1] >= sphere.num_faces());
  }
  // Folding one face onto its neighbour (coplanar overlap across a shared edge) is found.
  TriangleMesh fold;
  fold.V.resize(4, 3);
  fold.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0.5, 0.2, 0;
  fold.F.resize(2, 3);
  fold.F << 0, 1, 2, 1, 0, 3;  // shares edge (0,1); vertex 3 on the same side as 2
  REQUIRE(validate::self_intersecting_face_pairs(fold).size() == 1);
  fold.V.row(3) << 0.5, -0.2, 0;  // now on the other side: a flat, valid fan
  REQUIRE(validate::self_intersecting_face_pairs(fold).empty());
  // Two faces sharing only vertex 0: the second's opposite edge pierces the
  // first (found), then passes beside it (not found), then lies off its plane.
  TriangleMesh fan;
  fan.V.resize(5, 3);
  fan.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0.3, 0.3, -0.5, 0.3, 0.3, 0.5;
  fan.F.resize(2, 3);
  fan.F << 0, 1, 2, 0, 3, 4;
  REQUIRE(validate::self_intersecting_face_pairs(fan) == std::vector<std::array<int, 2>>{{0, 1}});
  fan.V.row(3) << -0.5, -0.5, -0.5;
  fan.V.row(4) << -0.5, -0.5, 0.5;  // crosses the plane z = 0 outside the triangle
  REQUIRE(validate::self_intersecting_face_pairs(fan).empty());
  fan.V.row(3) << 0.3, 0.3, 0.2;  // both ends above the plane
  REQUIRE(validate::self_intersecting_face_pairs(fan).empty());
}

TEST_CASE("self-intersections of a subset of faces are the full pairs that involve them", "[validate][intersections]") {
  const TriangleMesh sphere = make_icosphere(2);
  TriangleMesh other = sphere;
  other.V.col(0).array() += 0.5;
  const TriangleMesh both = test::concatenate(sphere, other);
  const auto all = validate::self_intersecting_face_pairs(both);
  REQUIRE(all.size() > 20);
  // Every third face of both spheres, with a repeat: the subset answer is the
  // full list filtered to pairs with a face in the subset.
  std::vector<int> subset;
  for (int f = 0; f < both.num_faces(); f += 3) subset.push_back(f);
  subset.push_back(subset.front());
  std::vector<char> in(both.num_faces(), 0);
  for (int f : subset) in[f] = 1;
  std::vector<std::array<int, 2>> expected;
  for (const auto& p : all)
    if (in[p[0]] || in[p[1]]) expected.push_back(p);
  REQUIRE_FALSE(expected.empty());
  REQUIRE(expected.size() < all.size());
  CHECK(validate::self_intersecting_face_pairs(both, subset) == expected);
  CHECK(validate::self_intersecting_face_pairs(both, std::vector<int>{}).empty());
  CHECK_THROWS_AS(validate::self_intersecting_face_pairs(both, std::vector<int>{both.num_faces()}), InvalidInput);

  // A degenerate (collinear) face among the queries is skipped as the full
  // test skips it, also as the partner of a query of a lower index.
  TriangleMesh flat = both;
  const int d = 7;
  flat.V.row(flat.F(d, 2)) = 0.5 * (flat.V.row(flat.F(d, 0)) + flat.V.row(flat.F(d, 1)));
  const auto flat_all = validate::self_intersecting_face_pairs(flat);
  std::vector<int> queries;
  for (int f = 0; f < flat.num_faces(); f += 2) queries.push_back(f);
  queries.push_back(d);
  std::vector<char> q(flat.num_faces(), 0);
  for (int f : queries) q[f] = 1;
  std::vector<std::array<int, 2>> flat_expected;
  for (const auto& p : flat_all)
    if (q[p[0]] || q[p[1]]) flat_expected.push_back(p);
  CHECK(validate::self_intersecting_face_pairs(flat, queries) == flat_expected);
  for (const auto& p : validate::self_intersecting_face_pairs(flat, queries)) CHECK((p[0] != d && p[1] != d));
}

TEST_CASE("the crossings a move made are those of the full test after it, less those before, kept while moving",
          "[validate][intersections]") {
  // Two spheres side by side, not touching; then moved into each other in
  // steps, with a dent pushed through one of them. At each step the pairs
  // made since the start are the full test's difference: found from the
  // positions alone (asked about the moved faces only), and kept up to date
  // step by step as the moved vertices grow.
  const TriangleMesh sphere = make_icosphere(2);
  TriangleMesh other = sphere;
  other.V.col(0).array() += 2.5;
  const TriangleMesh start = test::concatenate(sphere, other);
  const validate::SelfIntersectionTopology topology(start);
  REQUIRE(validate::self_intersecting_face_pairs(start).empty());
  const auto full_start = validate::self_intersecting_face_pairs(start);
  TriangleMesh now = start;
  std::optional<validate::CrossingsMade> tracked;
  int step = 0;
  for (const double shift : {0.3, 0.6, 1.0, 0.2}) {
    TriangleMesh after = now;
    std::vector<char> moved(static_cast<std::size_t>(after.num_vertices()), 0);
    // The second sphere moves in; the first one's far side dents in, from
    // the second step on (more vertices move as the steps go).
    for (int v = sphere.num_vertices(); v < after.num_vertices(); ++v) after.V(v, 0) -= shift, moved[v] = 1;
    if (step > 0)
      for (int v = 0; v < sphere.num_vertices(); ++v)
        if (after.V(v, 0) < -0.8) after.V(v, 0) += 0.5 * shift, moved[v] = 1;
    const auto full_after = validate::self_intersecting_face_pairs(after);
    std::vector<std::array<int, 2>> expected;
    std::set_difference(full_after.begin(), full_after.end(), full_start.begin(), full_start.end(),
                        std::back_inserter(expected));
    INFO("shift " << shift << ": " << full_after.size() << " pairs after");
    CHECK(validate::CrossingsMade(start.F, topology, start.V, after.V).made() == expected);
    CHECK(validate::CrossingsMade(full_after, full_start, start.num_faces()).made() == expected);
    if (!tracked)
      tracked.emplace(start.F, topology, start.V, after.V);
    else
      tracked->update(after, topology, moved);
    CHECK(tracked->made() == expected);
    now = after;
    ++step;
  }
  // The spheres cross after the first steps: some pairs were made.
  CHECK_FALSE(tracked->made().empty());
  // Nothing moved: nothing made; positions that do not fit: refused.
  CHECK(validate::CrossingsMade(start.F, topology, now.V, now.V).made().empty());
  CHECK_THROWS_AS(validate::CrossingsMade(start.F, topology, now.V, sphere.V), InvalidInput);
  MatrixX3dR not_a_number = now.V;
  not_a_number(3, 1) = std::nan("");
  CHECK_THROWS_AS(validate::CrossingsMade(start.F, topology, now.V, not_a_number), InvalidInput);
}

namespace {
// All pairs of faces tested exactly: the reference for the certified test.
std::vector<std::array<int, 2>> all_pairs_reference(const TriangleMesh& m) {
  std::vector<std::array<int, 2>> pairs;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int g = f + 1; g < m.num_faces(); ++g)
      if (!validate::is_degenerate_face(m, f) && !validate::is_degenerate_face(m, g) &&
          validate::do_mesh_faces_intersect(m, f, g))
        pairs.push_back({f, g});
  return pairs;
}

bool share_a_vertex(const TriangleMesh& m, const std::array<int, 2>& p) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (m.F(p[0], i) == m.F(p[1], j)) return true;
  return false;
}

// A closed fan of n triangles around vertex 0 in the plane z = 0 whose link
// turns `turns` times around it (link vertex j at angle 2 pi turns j / n, at
// radius 1 + j / 10 so that no two coincide).
TriangleMesh planar_fan(int n, int turns) {
  TriangleMesh m;
  m.V.resize(n + 1, 3);
  m.V.row(0) << 0, 0, 0;
  for (int j = 0; j < n; ++j) {
    const double angle = 2 * 3.14159265358979323846 * turns * j / n, r = 1 + 0.1 * j;
    m.V.row(j + 1) << r * std::cos(angle), r * std::sin(angle), 0;
  }
  m.F.resize(n, 3);
  for (int j = 0; j < n; ++j) m.F.row(j) << 0, j + 1, (j + 1) % n + 1;
  return m;
}
}  // namespace

TEST_CASE("vertex-star certificates: one turn of a flat fan is certified, two turns or a fold are not", "[validate][intersections]") {
  using validate::internal::VertexStars;
  const std::vector<char> none(64, 0);
  auto certified = [&](const TriangleMesh& m, int v) {
    const VertexStars stars(m.F, m.num_vertices());
    return validate::internal::is_vertex_star_certified(m, stars, none, v);
  };
  REQUIRE(certified(planar_fan(8, 1), 0));
  REQUIRE(certified(planar_fan(8, -1), 0));  // clockwise: the projection's other side
  REQUIRE_FALSE(certified(planar_fan(8, 2), 0));  // every triangle positive, the link winds twice
  // An open fan (a boundary vertex) of under one turn is certified; one of
  // more than a turn is not.
  TriangleMesh open = planar_fan(8, 1);
  open.F.conservativeResize(7, 3);
  REQUIRE(certified(open, 0));
  TriangleMesh open_over = planar_fan(10, 2);  // nine triangles of 72 degrees: 648 degrees
  open_over.F.conservativeResize(9, 3);
  REQUIRE_FALSE(certified(open_over, 0));
  // A fold: one link vertex pulled across its neighbour flips a triangle.
  TriangleMesh fold = planar_fan(8, 1);
  fold.V.row(2) << 1.5, -0.2, 0.3;
  REQUIRE_FALSE(certified(fold, 0));
  // Every vertex of a clean sphere is certified; a non-manifold vertex (two
  // spheres glued at one vertex index) is not.
  const TriangleMesh sphere = make_icosphere(2);
  const VertexStars stars(sphere.F, sphere.num_vertices());
  const std::vector<char> clean(sphere.num_faces(), 0);
  for (int v = 0; v < sphere.num_vertices(); ++v) REQUIRE(validate::internal::is_vertex_star_certified(sphere, stars, clean, v));
  TriangleMesh glued = test::concatenate(sphere, sphere);
  glued.V.bottomRows(sphere.num_vertices()).col(0).array() += 2.0;
  for (int f = sphere.num_faces(); f < glued.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      if (glued.F(f, k) == sphere.num_vertices()) glued.F(f, k) = 0;
  const std::vector<char> glued_clean(glued.num_faces(), 0);
  REQUIRE_FALSE(validate::internal::is_vertex_star_certified(glued, VertexStars(glued.F, glued.num_vertices()), glued_clean, 0));
}

TEST_CASE("certified self-intersection test equals testing every pair, folds and windings included", "[validate][intersections]") {
  // The winding-two fan: its triangles overlap in the plane, so pairs that
  // share the centre intersect and must be found.
  const TriangleMesh fan2 = planar_fan(8, 2);
  const auto fan2_pairs = all_pairs_reference(fan2);
  REQUIRE_FALSE(fan2_pairs.empty());
  REQUIRE(validate::self_intersecting_face_pairs(fan2) == fan2_pairs);
  REQUIRE(validate::self_intersecting_face_pairs(planar_fan(8, 1)).empty());
  // Spheres with growing noise: folded stars and crossings of every kind.
  std::mt19937 rng(7);
  const TriangleMesh sphere = make_icosphere(2);
  int adjacent_found = 0;
  for (const double noise : {0.0, 0.02, 0.08, 0.2, 0.4}) {
    std::normal_distribution<double> d(0, noise);
    TriangleMesh m = sphere;
    for (int v = 0; v < m.num_vertices(); ++v)
      for (int k = 0; k < 3; ++k) m.V(v, k) += d(rng);
    const auto reference = all_pairs_reference(m);
    const validate::SelfIntersectionTopology topology(m);
    REQUIRE(validate::self_intersecting_face_pairs(m) == reference);
    REQUIRE(validate::self_intersecting_face_pairs(m, topology) == reference);
    for (const auto& p : reference) adjacent_found += share_a_vertex(m, p);
    // The incremental form with the same topology: pairs that involve every
    // fifth face.
    std::vector<int> subset;
    for (int f = 0; f < m.num_faces(); f += 5) subset.push_back(f);
    std::vector<std::array<int, 2>> expected;
    for (const auto& p : reference)
      if (p[0] % 5 == 0 || p[1] % 5 == 0) expected.push_back(p);
    REQUIRE(validate::self_intersecting_face_pairs(m, topology, subset) == expected);
    if (noise == 0.0) REQUIRE(reference.empty());
  }
  REQUIRE(adjacent_found > 0);  // the noise folded some stars: their pairs were tested, not skipped
}

TEST_CASE("a self-intersection topology of other faces is refused", "[validate][intersections]") {
  const TriangleMesh sphere = make_icosphere(2);
  const validate::SelfIntersectionTopology topology(sphere);
  REQUIRE(topology.is_topology_of(sphere));
  TriangleMesh other = sphere;
  std::swap(other.F(0, 1), other.F(0, 2));
  REQUIRE_FALSE(topology.is_topology_of(other));
  CHECK_THROWS_AS(validate::self_intersecting_face_pairs(other, topology), InvalidInput);
  CHECK_THROWS_AS(validate::self_intersecting_face_pairs(other, topology, std::vector<int>{0}), InvalidInput);
  // The ring of a vertex is its neighbours, sorted, once each.
  const int v = sphere.F(0, 0);
  std::vector<int> expected;
  for (int f = 0; f < sphere.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      if (sphere.F(f, k) == v) {
        expected.push_back(sphere.F(f, (k + 1) % 3));
        expected.push_back(sphere.F(f, (k + 2) % 3));
      }
  std::sort(expected.begin(), expected.end());
  expected.erase(std::unique(expected.begin(), expected.end()), expected.end());
  const std::vector<int> ring(topology.ring().begin() + topology.ring_start()[v],
                              topology.ring().begin() + topology.ring_start()[v + 1]);
  REQUIRE(ring == expected);
}
