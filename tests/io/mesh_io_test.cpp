#include "support/test_support.h"

#include "tryon/core/errors.h"
#include "tryon/io/mesh_io.h"
#include "tryon/io/ply.h"

#include <fstream>

using namespace tryon;
namespace fs = std::filesystem;

TEST_CASE("MakeHuman base mesh: counts of the whole file and of the body group", "[io][data]") {
  TRYON_REQUIRE_DATA(base, "makehuman/base.obj");
  io::MeshReadInfo info;
  const TriangleMesh all = io::read_mesh(base, {}, &info);
  REQUIRE(info.source_vertices == 19158);
  REQUIRE(info.source_faces == 18486);
  REQUIRE(all.num_vertices() == 19158);
  io::MeshReadOptions body_only;
  body_only.groups = {"body"};
  io::MeshReadInfo body_info;
  const TriangleMesh body = io::read_mesh(base, body_only, &body_info);
  REQUIRE(body.num_vertices() == 13380);
  REQUIRE(body.num_faces() == 26756);
  const auto it = std::find_if(body_info.groups.begin(), body_info.groups.end(),
                               [](const auto& g) { return g.first == "body"; });
  REQUIRE(it != body_info.groups.end());
  REQUIRE(it->second == 13378);  // quads
  // The scale applies on load: decimetres to metres.
  body_only.scale = 0.1;
  const TriangleMesh metres = io::read_mesh(base, body_only);
  REQUIRE((metres.V - 0.1 * body.V).cwiseAbs().maxCoeff() < 1e-15);
}

TEST_CASE("OBJ -> PLY -> OBJ keeps positions and connectivity", "[io][ply]") {
  test::ScratchDir dir;
  auto check_round_trip = [&](const TriangleMesh& m) {
    io::write_mesh(dir / "a.ply", m);
    const TriangleMesh ply = io::read_mesh(dir / "a.ply");
    io::write_mesh(dir / "b.obj", ply);
    const TriangleMesh back = io::read_mesh(dir / "b.obj");
    REQUIRE(back.F == m.F);
    REQUIRE(back.num_vertices() == m.num_vertices());
    const double scale = m.V.cwiseAbs().maxCoeff();
    REQUIRE((back.V - m.V).cwiseAbs().maxCoeff() <= 1e-9 * scale);
  };
  SECTION("icosphere with awkward coordinates") {
    TriangleMesh m = make_icosphere(3, 0.123456789);
    m.V.col(1).array() += 3.3;
    check_round_trip(m);
  }
  SECTION("MakeHuman body") {
    const auto body = test::makehuman_body();
    if (!body) return;
    check_round_trip(*body);
  }
}

TEST_CASE("OFF and STL: polygons triangulated, STL corners welded", "[io]") {
  test::ScratchDir dir;
  test::write_text(dir / "quad.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  io::MeshReadInfo info;
  const TriangleMesh off = io::read_mesh(dir / "quad.off", {}, &info);
  REQUIRE(off.num_faces() == 2);
  REQUIRE(info.source_faces == 1);
  REQUIRE(info.polygons_triangulated == 1);

  test::write_text(dir / "tri.stl",
                   "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"
                   "endfacet\nfacet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\n"
                   "endfacet\nendsolid t\n");
  const TriangleMesh stl = io::read_mesh(dir / "tri.stl");
  REQUIRE(stl.num_faces() == 2);
  REQUIRE(stl.num_vertices() == 4);  // STL corners merged into shared vertices
}

TEST_CASE("unsupported, empty, corrupt or oversized files are refused with InvalidInput", "[io]") {
  test::ScratchDir dir;
  test::write_text(dir / "x.3ds", "whatever");
  REQUIRE_THROWS_WITH(io::read_mesh(dir / "x.3ds"), Catch::Contains("unsupported mesh format '.3ds'"));
  test::write_text(dir / "empty.ply", "");
  REQUIRE_THROWS_AS(io::read_mesh(dir / "empty.ply"), InvalidInput);
  test::write_text(dir / "huge.off", "OFF\n999999999999 5 0\n0 0 0\n");
  REQUIRE_THROWS_WITH(io::read_mesh(dir / "huge.off"), Catch::Contains("huge.off:2: the header declares"));
  test::write_text(dir / "huge.ply",
                   "ply\nformat ascii 1.0\nelement vertex 99999999999\nproperty float x\nproperty float y\n"
                   "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n");
  REQUIRE_THROWS_AS(io::read_mesh(dir / "huge.ply"), InvalidInput);
  test::write_text(dir / "notply.ply", "hello\n");
  REQUIRE_THROWS_WITH(io::read_mesh(dir / "notply.ply"), Catch::Contains("notply.ply:1: not a PLY file"));
  REQUIRE_THROWS_AS(io::read_mesh(dir / "missing.obj"), IoError);
  io::MeshReadOptions group;
  group.groups = {"body"};
  test::write_text(dir / "q.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  REQUIRE_THROWS_WITH(io::read_mesh(dir / "q.off", group), Catch::Contains("groups exist only in OBJ"));
}

TEST_CASE("every file of assimp's invalid/ folder is refused, none crashes", "[io][assimp]") {
  const auto folder = test::find_system_file("/usr/share/assimp/models/invalid", "assimp-testmodels");
  if (!folder) return;
  int files = 0;
  for (const auto& entry : fs::directory_iterator(*folder)) {
    if (!entry.is_regular_file()) continue;
    ++files;
    INFO(entry.path());
    REQUIRE_THROWS_AS(io::read_mesh(entry.path()), InvalidInput);
  }
  REQUIRE(files >= 10);
}

TEST_CASE("writing refuses unknown formats and leaves nothing behind", "[io]") {
  test::ScratchDir dir;
  const TriangleMesh m = make_icosphere(1);
  REQUIRE_THROWS_AS(io::write_mesh(dir / "m.xyz", m), InvalidInput);
  REQUIRE(fs::is_empty(dir.path()));
  TriangleMesh bad = m;
  bad.F(0, 0) = 1000;
  REQUIRE_THROWS_AS(io::write_mesh(dir / "m.obj", bad), InvalidInput);
  REQUIRE(fs::is_empty(dir.path()));
}

TEST_CASE("PLY: ASCII, binary of both byte orders, polygons, and errors", "[io][ply]") {
  using io::parse_ply;
  const std::string ascii =
      "ply\r\nformat ascii 1.0\ncomment hi\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nelement face 1\nproperty list uchar int vertex_indices\n"
      "property int flags\nend_header\n0 0 0 255\n1 0 0 0\n1 1 0 0\n0 1 0 0\n4 0 1 2 3 7\n";
  io::MeshReadInfo info;
  const TriangleMesh quad = parse_ply(ascii, "q.ply", {}, &info);
  REQUIRE(quad.num_faces() == 2);
  REQUIRE(info.polygons_triangulated == 1);
  REQUIRE(quad.V(2, 1) == 1.0);

  // Big-endian binary, double coordinates, ushort list count.
  std::string be = "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
                   "property double z\nelement face 1\nproperty list ushort uint vertex_indices\nend_header\n";
  auto put_be = [&](const void* src, int n) {
    const char* bytes = static_cast<const char*>(src);
    for (int i = n - 1; i >= 0; --i) be.push_back(bytes[i]);
  };
  const double coords[9] = {0.1, 0, 0, 1, 0, 0, 0, 1, 1.0 / 3.0};
  for (double c : coords) put_be(&c, 8);
  const uint16_t three = 3;
  put_be(&three, 2);
  for (uint32_t i : {0u, 1u, 2u}) put_be(&i, 4);
  const TriangleMesh tri = parse_ply(be, "be.ply");
  REQUIRE(tri.V(2, 2) == 1.0 / 3.0);
  REQUIRE(tri.V(0, 0) == 0.1);
  REQUIRE(tri.F.row(0) == Eigen::RowVector3i(0, 1, 2));

  // Truncated binary data names the element and byte offset.
  REQUIRE_THROWS_WITH(parse_ply(be.substr(0, be.size() - 3), "be.ply"), Catch::Contains("be.ply: face 0"));
  const std::string header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                             "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  REQUIRE_THROWS_WITH(parse_ply(header + "0 0 0\n1 0 0\n0 1\n3 0 1 2\n", "a.ply"),
                      Catch::Contains("a.ply:12: vertex 2: too few values"));
  REQUIRE_THROWS_WITH(parse_ply(header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n", "a.ply"),
                      Catch::Contains("a.ply:13: face 0: face uses vertex 5"));
  REQUIRE_THROWS_WITH(parse_ply(header + "0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", "a.ply"),
                      Catch::Contains("a.ply:11: vertex 1: coordinate y is not finite"));
  REQUIRE_THROWS_WITH(parse_ply("ply\nformat ascii 1.0\nelement vertex 3\nproperty quad x\n", "a.ply"),
                      Catch::Contains("a.ply:4: unknown property type 'quad'"));
  REQUIRE_THROWS_WITH(parse_ply("ply\nformat ascii 1.0\n", "a.ply"), Catch::Contains("does not end"));
}

TEST_CASE("PLY keeps an OBJ's quads and texture coordinates (per corner), and reads them back", "[io][ply][makehuman]") {
  TRYON_REQUIRE_DATA(garment_path, "makehuman/clothes/male_casualsuit03/male_casualsuit03.obj");
  test::ScratchDir dir;
  const TriangleMesh obj = io::read_mesh(garment_path);
  REQUIRE(obj.polygons->num_polygons() == 2400);
  io::write_mesh(dir / "g.ply", obj);
  const TriangleMesh ply = io::read_mesh(dir / "g.ply");
  REQUIRE(ply.V == obj.V);
  REQUIRE(ply.F == obj.F);
  REQUIRE(ply.has_polygons());
  const PolygonFaces &a = *obj.polygons, &b = *ply.polygons;
  REQUIRE(b.start == a.start);
  REQUIRE(b.vertex == a.vertex);
  // PLY stores a texture coordinate per corner: same values, one row per corner.
  REQUIRE(b.UV.rows() == a.num_corners());
  for (int c = 0; c < a.num_corners(); ++c) REQUIRE(b.UV.row(b.uv[c]) == a.UV.row(a.uv[c]));
  // And back to OBJ: the same polygons, the same texture coordinate per corner.
  io::write_mesh(dir / "back.obj", ply);
  const TriangleMesh back = io::read_mesh(dir / "back.obj");
  REQUIRE(back.polygons->vertex == a.vertex);
  for (int c = 0; c < a.num_corners(); ++c) REQUIRE(back.polygons->UV.row(back.polygons->uv[c]) == a.UV.row(a.uv[c]));
  // A texcoord list of the wrong length names the face.
  const std::string bad =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nproperty list uchar float texcoord\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2 4 0 0 1 0\n";
  REQUIRE_THROWS_WITH(io::parse_ply(bad, "bad.ply"), Catch::Contains("texcoord has 4 values for 3 corners"));
}
