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
