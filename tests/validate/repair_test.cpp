#include "support/test_support.h"
#include "validate/fixtures.h"

#include "tryon/validate/mesh_report.h"
#include "tryon/validate/repair.h"

using namespace tryon;

TEST_CASE("hole filling closes a sphere with faces removed", "[validate][repair]") {
  const TriangleMesh sphere = make_icosphere(3);
  const int per_parent = sphere.num_faces() / 20;
  TriangleMesh holed = test::without_faces(sphere, {0, 3, 7 * per_parent});  // 0 and 3 share an edge
  holed.face_group.assign(holed.num_faces(), 0);
  holed.group_names = {"skin"};
  REQUIRE(validate::analyse_mesh(holed).boundary_loops.size() == 2);
  const validate::HoleFillingResult filled = validate::fill_holes(holed);
  REQUIRE(filled.holes_found == 2);
  REQUIRE(filled.holes_filled == 2);
  const validate::MeshReport after = validate::analyse_mesh(holed);
  REQUIRE(after.is_closed());
  REQUIRE(after.is_manifold());
  REQUIRE(after.is_outward());
  REQUIRE(after.genus() == 0);
  REQUIRE(after.self_intersections.empty());
  REQUIRE(holed.face_group.size() == static_cast<std::size_t>(holed.num_faces()));
}

TEST_CASE("MakeHuman body with faces removed: loops reported, then closed by filling", "[validate][repair][data]") {
  const auto body = test::makehuman_body();
  if (!body) return;
  const TriangleMesh holed = test::without_faces(*body, {100, 101, 5000, 20000});
  const validate::MeshReport before = validate::analyse_mesh(holed, {false});
  // Faces 100 and 101 are the two triangles of one quad: one loop of 4.
  REQUIRE(before.boundary_loops.size() == 3);
  std::vector<std::size_t> sizes;
  for (const auto& loop : before.boundary_loops) sizes.push_back(loop.size());
  std::sort(sizes.begin(), sizes.end());
  REQUIRE(sizes == std::vector<std::size_t>{3, 3, 4});
  TriangleMesh repaired = holed;
  const validate::HoleFillingResult filled = validate::fill_holes(repaired);
  REQUIRE(filled.holes_filled == 3);
  const validate::MeshReport after = validate::analyse_mesh(repaired);
  REQUIRE(after.is_closed());
  REQUIRE(after.is_outward());
  REQUIRE(after.genus() == 0);
  REQUIRE(after.self_intersections.empty());
}

TEST_CASE("orient_outward turns an inside-out sphere and repairs a flipped face", "[validate][repair]") {
  TriangleMesh m = make_icosphere(2);
  m.F.col(1).swap(m.F.col(2));
  std::swap(m.F(3, 1), m.F(3, 2));  // and one face disagrees with the rest
  REQUIRE_FALSE(validate::analyse_mesh(m).is_oriented());
  const validate::OrientationResult r = validate::orient_outward(m);
  REQUIRE_FALSE(r.was_consistent);
  REQUIRE(r.vertices_duplicated == 0);
  const validate::MeshReport after = validate::analyse_mesh(m);
  REQUIRE(after.is_oriented());
  REQUIRE(after.is_outward());
}

TEST_CASE("merging duplicate vertices welds a split sphere", "[validate][repair]") {
  // An STL-like soup: every face with its own three vertices.
  const TriangleMesh sphere = make_icosphere(2);
  TriangleMesh soup;
  soup.V.resize(3 * sphere.num_faces(), 3);
  soup.F.resize(sphere.num_faces(), 3);
  for (int f = 0; f < sphere.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      soup.V.row(3 * f + k) = sphere.V.row(sphere.F(f, k));
      soup.F(f, k) = 3 * f + k;
    }
  REQUIRE(validate::analyse_mesh(soup, {false}).components.size() == static_cast<std::size_t>(sphere.num_faces()));
  const int merged = validate::merge_duplicate_vertices(soup);
  REQUIRE(merged == 3 * sphere.num_faces() - sphere.num_vertices());
  const validate::MeshReport r = validate::analyse_mesh(soup);
  REQUIRE(r.is_closed());
  REQUIRE(r.genus() == 0);
  // With a tolerance, vertices moved by less than it still weld.
  TriangleMesh noisy = sphere;
  noisy.V.conservativeResize(noisy.num_vertices() + 1, 3);
  noisy.V.row(noisy.num_vertices() - 1) = sphere.V.row(0) + Eigen::RowVector3d(1e-7, 0, 0);
  REQUIRE(noisy.F(0, 0) == 0);
  noisy.F(0, 0) = noisy.num_vertices() - 1;  // face 0 now uses the nearby copy
  REQUIRE_FALSE(validate::analyse_mesh(noisy, {false}).is_closed());
  REQUIRE(validate::merge_duplicate_vertices(noisy, 1e-6) == 1);
  REQUIRE(validate::analyse_mesh(noisy).is_closed());
}
