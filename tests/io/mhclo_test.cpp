// The .mhclo reader: every number range-checked before it is used, every
// message with the file and line.
#include "support/test_support.h"

#include "tryon/core/errors.h"
#include "tryon/io/mesh_io.h"
#include "tryon/io/mhclo.h"

using namespace tryon;

namespace {

io::MhcloFitting read_text(const test::ScratchDir& dir, const std::string& text) {
  test::write_text(dir / "g.mhclo", text);
  return io::read_mhclo(dir / "g.mhclo");
}

}  // namespace

TEST_CASE("mhclo: rows, scales and placement", "[io][mhclo]") {
  test::ScratchDir dir;
  const io::MhcloFitting fit =
      read_text(dir, "name g\nx_scale 0 1 2.0\nverts 0\n0 1 2 0.5 0.25 0.25 0.1 0 0\n2\ndelete_verts\n1 2 - 4\n7\n");
  REQUIRE(fit.rows.size() == 2);
  REQUIRE(fit.rows[0].line == 4);
  REQUIRE(fit.delete_verts == std::vector<int>{1, 2, 3, 4, 7});
  MatrixX3dR base(3, 3);
  base << 0, 0, 0, 4, 0, 0, 0, 4, 0;
  const MatrixX3dR V = io::place_mhclo_garment(fit, base);
  // x scale |0 - 4| / 2 = 2: the offset 0.1 becomes 0.2.
  REQUIRE(V(0, 0) == Approx(0.25 * 4 + 0.2));
  REQUIRE(V(0, 1) == Approx(0.25 * 4));
  REQUIRE(V.row(1) == base.row(2));
}

TEST_CASE("mhclo: fuzzer findings name the file and line", "[io][mhclo]") {
  test::ScratchDir dir;
  const std::string name = (dir / "g.mhclo").string();
  REQUIRE_THROWS_WITH(read_text(dir, "verts 0\n1.1e46 1 2 1 0 0 0 0 0\n"),
                      Catch::Contains(name + ":2: vertex index 1.1") && Catch::Contains("e+46 is not an integer"));
  REQUIRE_THROWS_WITH(read_text(dir, "verts 0\n0 1 2 1 0 0 0 0 0\n99999999999\n"),
                      Catch::Contains(name + ":3: vertex index 99999999999 is not an integer in [0, 2147483647]"));
  REQUIRE_THROWS_WITH(read_text(dir, "verts 0\n0 1 2 nan 0 0 0 0 0\n"),
                      Catch::Contains(name + ":2: the verts row holds the non-finite number 'nan'"));
  REQUIRE_THROWS_WITH(read_text(dir, "verts 0\n0 1 2 1 0 0 0 inf 0\n"), Catch::Contains(":2: the verts row holds the non-finite"));
  REQUIRE_THROWS_WITH(read_text(dir, "verts 0\nnan\n"), Catch::Contains(":2: the verts row holds the non-finite"));
  REQUIRE_THROWS_WITH(read_text(dir, "verts 0\n0 1 2 1e400 0 0 0 0 0\n"), Catch::Contains(":2: malformed number '1e400'"));
  REQUIRE_THROWS_WITH(read_text(dir, "verts 0\n0 1 -2 1 0 0 0 0 0\n"), Catch::Contains(":2: vertex index -2 is not"));
  REQUIRE_THROWS_WITH(read_text(dir, "y_scale 0 1 nan\nverts 0\n0\n"), Catch::Contains(":1: expected 'y_scale i j reference'"));
  REQUIRE_THROWS_WITH(read_text(dir, "verts 0\n0\ndelete_verts\n5 - 2\n"), Catch::Contains(":4: delete_verts range 5 - 2 is backwards"));
  REQUIRE_THROWS_WITH(read_text(dir, "verts 0\n0\ndelete_verts\n0 - 2147483647\n"), Catch::Contains("more than"));
  // A range that ends at the largest index (the loop counter must not overflow).
  REQUIRE(read_text(dir, "verts 0\n0\ndelete_verts\n2147483646 - 2147483647\n").delete_verts ==
          std::vector<int>{2147483646, 2147483647});
  // A base vertex the base mesh does not have: the .mhclo file and line.
  const io::MhcloFitting fit = read_text(dir, "verts 0\n0 1 2 1 0 0 0 0 0\n0 1 958 0 0 1 0 0 0\n");
  MatrixX3dR base = MatrixX3dR::Zero(3, 3);
  REQUIRE_THROWS_WITH(io::place_mhclo_garment(fit, base),
                      Catch::Contains(name + ":3: verts row 1 uses base vertex 958, but the base mesh has 3 vertices"));
}

TEST_CASE("mhclo: a fitting made for hm08 refuses a base with another vertex count", "[io][mhclo]") {
  test::ScratchDir dir;
  const io::MhcloFitting fit = read_text(dir, "basemesh hm08\nverts 0\n0 1 2 1 0 0 0 0 0\n");
  REQUIRE(fit.basemesh == "hm08");
  const MatrixX3dR proxy = MatrixX3dR::Zero(13652, 3);  // MakeHuman's male_generic proxy
  REQUIRE_THROWS_WITH(io::place_mhclo_garment(fit, proxy),
                      Catch::Contains("was made for MakeHuman's base mesh hm08 (19158 vertices") &&
                          Catch::Contains("has 13652 vertices"));
  REQUIRE_THROWS_WITH(io::check_mhclo_base(fit, 13380, "body.obj"), Catch::Contains("body.obj has 13380 vertices"));
  REQUIRE(io::place_mhclo_garment(fit, MatrixX3dR::Zero(19158, 3)).rows() == 1);
}


TEST_CASE("mhclo: a fitting made for hm08 refuses a base with its vertex count but other faces, and any reshaping passes",
          "[io][mhclo][data]") {
  TRYON_REQUIRE_DATA(base_obj, "makehuman/base.obj");
  test::ScratchDir dir;
  const io::MhcloFitting fit = read_text(dir, "basemesh hm08\nverts 0\n0 1 2 1 0 0 0 0 0\n");
  TriangleMesh base = io::read_mesh(base_obj);
  REQUIRE_NOTHROW(io::check_mhclo_base(fit, base, "base.obj"));
  // Reshaped (every position moved, non-uniformly) and with faces listed in another
  // order and corners rotated: the same faces.
  TriangleMesh reshaped = base;
  for (Eigen::Index v = 0; v < reshaped.V.rows(); ++v)
    reshaped.V.row(v) = Eigen::RowVector3d(1.3 * base.V(v, 0), 0.8 * base.V(v, 1) + 0.01 * v, base.V(v, 2));
  reshaped.F.row(0).swap(reshaped.F.row(reshaped.F.rows() - 1));
  reshaped.F.row(7) = Eigen::RowVector3i(base.F(7, 1), base.F(7, 2), base.F(7, 0));
  REQUIRE_NOTHROW(io::check_mhclo_base(fit, reshaped, "reshaped.obj"));
  // One face changed: another mesh with the same vertex count.
  TriangleMesh other = base;
  other.F.row(100) = Eigen::RowVector3i(0, 1, 2);
  REQUIRE_THROWS_WITH(io::check_mhclo_base(fit, other, "other.obj"),
                      Catch::Contains("other.obj, with its vertex count, has other faces") &&
                          Catch::Contains("hm08's is de64e34e63da7029"));
  // A fitting for a base mesh we do not know is not checked.
  const io::MhcloFitting unknown = read_text(dir, "basemesh other\nverts 0\n0 1 2 1 0 0 0 0 0\n");
  REQUIRE_NOTHROW(io::check_mhclo_base(unknown, other, "other.obj"));
}
