#include "support/test_support.h"

#include "tryon/core/errors.h"
#include "tryon/io/obj.h"

#include <sstream>

using namespace tryon;
using io::parse_obj;

TEST_CASE("OBJ: quads and n-gons are fan-triangulated, groups kept", "[io][obj]") {
  const std::string text =
      "# a square and a pentagon\r\n"
      "v 0 0 0\r\nv 1 0 0\r\nv 1 1 0\r\nv 0 1 0\r\nv 2 0 0\r\nv 3 0 0\r\nv 3 1 0\r\nv 2.5 2 0\r\nv 2 1 0\r\n"
      "vt 0 0\nvn 0 0 1\n"
      "g top\n"
      "f 1/1/1 2/1/1 3/1/1 4/1/1\n"
      "g side part\n"
      "f -5//1 -4//1 -3//1 -2//1 -1//1\n"
      "s off\nusemtl skin\no thing\n\n";
  io::MeshReadInfo info;
  const TriangleMesh m = parse_obj(text, "t.obj", {}, &info);
  REQUIRE(m.num_vertices() == 9);
  REQUIRE(m.num_faces() == 2 + 3);
  REQUIRE(info.source_faces == 2);
  REQUIRE(info.polygons_triangulated == 2);
  REQUIRE(m.F.row(0) == Eigen::RowVector3i(0, 1, 2));
  REQUIRE(m.F.row(1) == Eigen::RowVector3i(0, 2, 3));
  // Negative indices are relative to the vertices defined so far.
  REQUIRE(m.F.row(2) == Eigen::RowVector3i(4, 5, 6));
  REQUIRE(m.F.row(4) == Eigen::RowVector3i(4, 7, 8));
  REQUIRE(m.group_names == std::vector<std::string>{"top", "side part"});
  REQUIRE(m.face_group == std::vector<int>{0, 0, 1, 1, 1});
}

TEST_CASE("OBJ: group selection and scale", "[io][obj]") {
  const std::string text = "v 0 0 0\nv 10 0 0\nv 0 10 0\nv 10 10 0\nf 1 2 3\ng b\nf 2 4 3\n";
  io::MeshReadOptions options;
  options.groups = {"b"};
  options.scale = 0.1;
  const TriangleMesh m = parse_obj(text, "t.obj", options);
  REQUIRE(m.num_faces() == 1);
  REQUIRE(m.num_vertices() == 3);
  REQUIRE(m.V(0, 0) == Approx(1.0));  // vertex 2 of the file, scaled
  REQUIRE(m.group_names == std::vector<std::string>{"b"});
  // Faces before the first g are in "default".
  options.groups = {"default"};
  REQUIRE(parse_obj(text, "t.obj", options).num_faces() == 1);
  options.groups = {"nope"};
  REQUIRE_THROWS_WITH(parse_obj(text, "t.obj", options), Catch::Contains("t.obj: no group named 'nope'"));
}

TEST_CASE("OBJ: malformed input names the file and line", "[io][obj]") {
  struct Case {
    const char* text;
    const char* expected;
  };
  const Case cases[] = {
      {"", "bad.obj: file is empty"},
      {"# only a comment\n", "no vertices"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no faces"},
      {"v 0 0 0\nv 1 0\n", "bad.obj:2: vertex has no z coordinate"},
      {"v 0 0 0\nv 1 nan 0\n", "bad.obj:2: vertex y coordinate 'nan' is not finite"},
      {"v 0 0 0\nv 1 1e999 0\n", "bad.obj:2:"},
      {"v 0 0 0\nv 1 0x 0\n", "bad.obj:2: vertex y coordinate '0x' is not a number"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "bad.obj:4: face corner 3 uses vertex 4, but only 3 vertices"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", "bad.obj:4: face corner 3 uses relative vertex -4"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "bad.obj:4: face corner 1 uses vertex index 0"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "bad.obj:4: face has 2 corners, needs at least 3"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf\n", "bad.obj:4: face has 0 corners"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", "bad.obj:4: face corner 3 'x' is not a vertex index"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/a 2 3\n", "bad.obj:4: face corner '1/a' has a malformed texture/normal index"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1/1/1 2 3\n", "bad.obj:4: face corner '1/1/1/1' has too many '/' parts"},
      {"v 0 0 0\nbogus 1 2\n", "bad.obj:2: unknown statement 'bogus'"},
      {"v 0 0 0\nv 1 0 0\x01\x02\n", "bad.obj:2:"},
  };
  for (const Case& c : cases) {
    INFO("input: " << c.text);
    REQUIRE_THROWS_AS(parse_obj(c.text, "bad.obj"), InvalidInput);
    REQUIRE_THROWS_WITH(parse_obj(c.text, "bad.obj"), Catch::Contains(c.expected));
  }
  // A NUL byte means binary data: refused with its line.
  const std::string binary = std::string("v 0 0 0\nv 1 0 0\n\x7f\x45\x4c\x46") + '\0' + "garbage";
  REQUIRE_THROWS_WITH(parse_obj(binary, "bad.obj"), Catch::Contains("bad.obj:3: binary data"));
  io::MeshReadOptions bad_scale;
  bad_scale.scale = -1;
  REQUIRE_THROWS_AS(parse_obj("v 0 0 0\n", "x.obj", bad_scale), InvalidInput);
}

TEST_CASE("OBJ: write then read gives the same mesh exactly", "[io][obj]") {
  TriangleMesh m = make_icosphere(2, 1.0 / 3.0);  // coordinates with no short decimal form
  m.V.col(0).array() += 1e4;                       // large offsets keep full precision too
  m.face_group.assign(m.num_faces(), 0);
  for (int f = m.num_faces() / 2; f < m.num_faces(); ++f) m.face_group[f] = 1;
  m.group_names = {"front", "back"};
  std::ostringstream out;
  io::write_obj(out, m);
  const TriangleMesh back = parse_obj(out.str(), "round.obj");
  REQUIRE(back.V == m.V);
  REQUIRE(back.F == m.F);
  REQUIRE(back.face_group == m.face_group);
  REQUIRE(back.group_names == m.group_names);
}

namespace {

// A unit cube as an artist writes it: six quads, a texture seam (14 texture
// coordinates, the usual cross layout), one normal per side (hard edges),
// two materials, a smoothing statement and an object.
const char* const kTexturedCube =
    "mtllib cube.mtl\n"
    "o cube\n"
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
    "vt 0.25 0\nvt 0.5 0\nvt 0 0.25\nvt 0.25 0.25\nvt 0.5 0.25\nvt 0.75 0.25\nvt 1 0.25\n"
    "vt 0 0.5\nvt 0.25 0.5\nvt 0.5 0.5\nvt 0.75 0.5\nvt 1 0.5\nvt 0.25 0.75\nvt 0.5 0.75\n"
    "vn 0 0 -1\nvn 0 0 1\nvn 0 -1 0\nvn 0 1 0\nvn -1 0 0\nvn 1 0 0\n"
    "g box\nusemtl red\ns off\n"
    "f 1/1/1 4/4/1 3/5/1 2/2/1\n"
    "f 5/9/2 6/10/2 7/14/2 8/13/2\n"
    "f 1/4/3 2/5/3 6/10/3 5/9/3\n"
    "usemtl blue\ns 1\n"
    "f 4/3/4 8/8/4 7/9/4 3/4/4\n"
    "f 1/5/5 5/10/5 8/11/5 4/6/5\n"
    "g lid\n"
    "f 2/6/6 3/7/6 7/12/6 6/11/6\n";

}  // namespace

TEST_CASE("OBJ: polygons, texture coordinates, normal slots and materials are kept", "[io][obj]") {
  const TriangleMesh m = parse_obj(kTexturedCube, "cube.obj");
  REQUIRE(m.num_faces() == 12);
  REQUIRE(m.has_polygons());
  const PolygonFaces& P = *m.polygons;
  REQUIRE(P.num_polygons() == 6);
  REQUIRE(P.num_corners() == 24);
  REQUIRE(m.F == fan_triangulation(P));
  REQUIRE(P.UV.rows() == 14);
  REQUIRE(P.UV(13, 0) == 0.5);
  REQUIRE(P.UV(13, 1) == 0.75);
  REQUIRE(P.uv[4] == 8);       // second polygon's first corner: vt 9
  REQUIRE(P.normal_slots == 6);
  REQUIRE(P.normal[23] == 5);  // last corner: vn 6
  REQUIRE(P.material.names == std::vector<std::string>{"red", "blue"});
  REQUIRE(P.material.of_polygon == std::vector<int>{0, 0, 0, 1, 1, 1});
  REQUIRE(P.smoothing.names == std::vector<std::string>{"off", "1"});
  REQUIRE(P.object.of_polygon == std::vector<int>(6, 0));
  REQUIRE(P.material_libraries == std::vector<std::string>{"cube.mtl"});  // not found beside it: as written
  REQUIRE(m.group_names == std::vector<std::string>{"box", "lid"});
  REQUIRE(m.face_group == std::vector<int>{0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1});

  // A plain triangle file keeps nothing more than F and its groups.
  REQUIRE_FALSE(parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\ng a\nf 1 2 3\n", "t.obj").has_polygons());
}

TEST_CASE("OBJ: a textured quad mesh written and read again is the same mesh, its text the same", "[io][obj]") {
  TriangleMesh m = parse_obj(kTexturedCube, "cube.obj");
  m.V *= 1.0 / 3.0;  // positions with no short decimal form
  std::ostringstream first;
  io::write_obj(first, m);
  const TriangleMesh back = parse_obj(first.str(), "round.obj");
  REQUIRE(back.V == m.V);
  test::require_same_faces(back, m);
  std::ostringstream second;
  io::write_obj(second, back);
  REQUIRE(second.str() == first.str());
  // The quads are written as quads, with their texture and normal references.
  REQUIRE(first.str().find("\nf 1/1/1 4/4/1 3/5/1 2/2/1\n") != std::string::npos);
}

TEST_CASE("OBJ: normals are recomputed per slot from the positions, hard edges kept", "[io][obj]") {
  TriangleMesh m = parse_obj(kTexturedCube, "cube.obj");
  // Shear the cube: the bottom's slot must follow the moved geometry, and
  // the six slots stay six (one per side) instead of being averaged.
  for (int v = 0; v < m.num_vertices(); ++v) m.V(v, 2) += 0.5 * m.V(v, 0);
  const MatrixX3dR N = slot_normals(*m.polygons, m.V);
  REQUIRE(N.rows() == 6);
  const Eigen::RowVector3d bottom = Eigen::RowVector3d(0.5, 0, -1).normalized();
  REQUIRE((N.row(0) - bottom).norm() < 1e-12);
  REQUIRE((N.row(4) - Eigen::RowVector3d(-1, 0, 0)).norm() < 1e-12);  // x = 0 side: unchanged
  std::ostringstream out;
  io::write_obj(out, m);
  const std::string text = out.str();
  std::size_t written = 0;
  for (std::size_t at = text.find("\nvn "); at != std::string::npos; at = text.find("\nvn ", at + 1)) ++written;
  REQUIRE(written == 6);
}

TEST_CASE("OBJ: selecting a group keeps its polygons and the texture coordinates they use", "[io][obj]") {
  io::MeshReadOptions lid;
  lid.groups = {"lid"};
  const TriangleMesh m = parse_obj(kTexturedCube, "cube.obj", lid);
  REQUIRE(m.num_vertices() == 4);
  REQUIRE(m.num_faces() == 2);
  const PolygonFaces& P = *m.polygons;
  REQUIRE(P.num_polygons() == 1);
  REQUIRE(P.vertex == std::vector<int>{0, 1, 3, 2});  // file vertices 2 3 7 6, compacted in file order
  REQUIRE(P.UV.rows() == 4);
  REQUIRE(P.uv == std::vector<int>{0, 1, 2, 3});
  REQUIRE(P.UV.row(2) == Eigen::RowVector2d(1, 0.5));  // vt 12
  REQUIRE(P.normal_slots == 1);
  REQUIRE(P.material.of_polygon == std::vector<int>{1});
  REQUIRE_NOTHROW(check_mesh(m));
}

TEST_CASE("OBJ: bad texture and normal references name the line", "[io][obj]") {
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n";
  REQUIRE_THROWS_WITH(parse_obj(tri + "f 1/2 2/1 3/1\n", "bad.obj"),
                      Catch::Contains("bad.obj:6: face corner 1 uses texture coordinate 2, but only 1 texture "
                                      "coordinates are defined"));
  REQUIRE_THROWS_WITH(parse_obj(tri + "f 1//1 2//1 3//-2\n", "bad.obj"),
                      Catch::Contains("bad.obj:6: face corner 3 uses relative normal -2"));
  REQUIRE_THROWS_WITH(parse_obj(tri + "f 1/0 2/1 3/1\n", "bad.obj"), Catch::Contains("texture coordinate index 0"));
  REQUIRE_THROWS_WITH(parse_obj(tri + "vt 0 nan\nf 1 2 3\n", "bad.obj"),
                      Catch::Contains("bad.obj:6: texture coordinate 'nan' is not finite"));
  REQUIRE_THROWS_WITH(parse_obj(tri + "vn 0 1\nf 1 2 3\n", "bad.obj"),
                      Catch::Contains("bad.obj:6: normal has 2 numbers, needs at least 3"));
  REQUIRE_THROWS_WITH(parse_obj(tri + "mtllib\nf 1 2 3\n", "bad.obj"), Catch::Contains("bad.obj:6: mtllib names no file"));
}
