// Our OFF and STL readers: every face kept (also non-manifold ones), and every
// malformed file refused with the file and line instead of dropped faces or a
// hang (OpenMesh's readers did both).
#include "support/test_support.h"

#include "tryon/core/errors.h"
#include "tryon/io/mesh_io.h"
#include "tryon/io/off.h"
#include "tryon/io/ply.h"
#include "tryon/io/stl.h"
#include "tryon/validate/mesh_report.h"

#include <cstring>

using namespace tryon;
namespace fs = std::filesystem;

namespace {

std::string binary_stl(const std::string& header, const std::vector<std::array<float, 9>>& facets) {
  std::string data = header;
  data.resize(80, '\0');
  const auto n = static_cast<std::uint32_t>(facets.size());
  data.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& f : facets) {
    const float normal[3] = {0, 0, 1};
    data.append(reinterpret_cast<const char*>(normal), 12);
    data.append(reinterpret_cast<const char*>(f.data()), 36);
    data.append(2, '\0');
  }
  return data;
}

// Three triangles on the edge (0,0,0)-(1,0,0): a non-manifold edge.
const char* kFin =
    "solid fin\n"
    " facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n endfacet\n"
    " facet normal 0 0 1\n  outer loop\n   vertex 1 0 0\n   vertex 0 0 0\n   vertex 0 -1 0\n  endloop\n endfacet\n"
    " facet normal 0 1 0\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 0 1\n  endloop\n endfacet\n"
    "endsolid fin\n";

}  // namespace

TEST_CASE("STL: assimp's spider keeps all 1,368 facets, ASCII and binary alike", "[io][stl][assimp]") {
  const auto ascii = test::find_system_file("/usr/share/assimp/models/STL/Spider_ascii.stl", "assimp-testmodels");
  const auto binary = test::find_system_file("/usr/share/assimp/models/STL/Spider_binary.stl", "assimp-testmodels");
  if (!ascii || !binary) return;
  io::MeshReadInfo ai, bi;
  const TriangleMesh a = io::read_mesh(*ascii, {}, &ai);
  const TriangleMesh b = io::read_mesh(*binary, {}, &bi);
  REQUIRE(ai.source_faces == 1368);
  REQUIRE(bi.source_faces == 1368);
  REQUIRE(a.num_faces() == 1368);
  REQUIRE(b.num_faces() == 1368);
  // The same welded topology from both encodings.
  REQUIRE(a.num_vertices() == b.num_vertices());
  REQUIRE(a.F == b.F);
  REQUIRE((a.V - b.V).cwiseAbs().maxCoeff() < 1e-4 * a.V.cwiseAbs().maxCoeff());
  // What OpenMesh dropped is now reported by the validation instead.
  const validate::MeshReport report = validate::analyse_mesh(a, {false});
  REQUIRE(report.num_faces == 1368);
}

TEST_CASE("STL: non-manifold facets are kept and reported, several solids read", "[io][stl]") {
  const TriangleMesh fin = io::parse_stl(kFin, "fin.stl");
  REQUIRE(fin.num_faces() == 3);
  REQUIRE(fin.num_vertices() == 5);
  const validate::MeshReport report = validate::analyse_mesh(fin, {false});
  REQUIRE(report.non_manifold_edges.size() == 1);

  const std::string two = std::string(kFin) + kFin;
  REQUIRE(io::parse_stl(two, "two.stl").num_faces() == 6);

  // -0.0 and 0.0 are one position; a binary header may begin with "solid".
  const std::string bin = binary_stl("solid but binary", {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {-0.0f, 0, 0, 0, 1, 0, 0, 0, 1}});
  const TriangleMesh b = io::parse_stl(bin, "b.stl");
  REQUIRE(b.num_faces() == 2);
  REQUIRE(b.num_vertices() == 4);
}

TEST_CASE("STL: malformed files name the line or the facet", "[io][stl]") {
  using io::parse_stl;
  const std::string facet = " facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n";
  REQUIRE_THROWS_WITH(parse_stl("solid x\n" + facet + "   vertex 0 1 0\n   vertex 1 1 0\n  endloop\n endfacet\nendsolid\n", "q.stl"),
                      Catch::Contains("q.stl:7: facet 0 has more than three vertices"));
  REQUIRE_THROWS_WITH(parse_stl("solid x\n" + facet + "   vertex 0 nan 0\n  endloop\n endfacet\nendsolid\n", "n.stl"),
                      Catch::Contains("n.stl:6: facet 0 vertex 3: coordinate 'nan' is not finite"));
  REQUIRE_THROWS_WITH(parse_stl("solid x\n" + facet + "   vertex 0 1\n", "s.stl"),
                      Catch::Contains("s.stl:6: facet 0 vertex 3: expected three numbers"));
  REQUIRE_THROWS_WITH(parse_stl("solid x\n" + facet + "   vertex 0 1 0\n  endloop\n endfacet\n", "e.stl"),
                      Catch::Contains("no 'endsolid'"));
  REQUIRE_THROWS_WITH(parse_stl("solid x\nendsolid x\n", "empty.stl"), Catch::Contains("no facets"));
  const std::string bin = binary_stl("bin", {{0, 0, 0, 1, 0, 0, 0, 1, 0}});
  REQUIRE_THROWS_WITH(parse_stl(bin.substr(0, bin.size() - 1), "t.stl"),
                      Catch::Contains("the header declares 1 facets, which need 134 bytes, but the file has 133"));
  std::string inf = bin;
  const float infinity = std::numeric_limits<float>::infinity();
  std::memcpy(inf.data() + 84 + 12 + 4, &infinity, 4);
  REQUIRE_THROWS_WITH(parse_stl(inf, "i.stl"), Catch::Contains("i.stl: facet 0 (byte 84): corner 1 has a non-finite"));
}

TEST_CASE("OFF: variants, comments and polygons", "[io][off]") {
  io::MeshReadInfo info;
  const TriangleMesh m = io::parse_off(
      "# a comment\nCOFF\n4 2 0\n0 0 0 255 0 0 255\n1 0 0 255 0 0 255\n1 1 0 0 0 0 255 # corner\n"
      "0 1 0 0 0 0 255\n\n4 0 1 2 3 1 0 0\n3 0 2 3\n",
      "c.off", {}, &info);
  REQUIRE(m.num_faces() == 3);
  REQUIRE(info.source_faces == 2);
  REQUIRE(info.polygons_triangulated == 1);
  REQUIRE(io::parse_off("OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "one_line.off").num_faces() == 1);
}

TEST_CASE("OFF: what OpenMesh dropped or hung on is refused with the line", "[io][off]") {
  using io::parse_off;
  const std::string head = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n";
  REQUIRE_THROWS_WITH(parse_off(head + "3 0 1 3\n", "r.off"), Catch::Contains("r.off:6: face 0 uses vertex 3, the file has 3"));
  REQUIRE_THROWS_WITH(parse_off(head + "3 0 1 -1\n", "r.off"), Catch::Contains("face 0 uses vertex -1"));
  REQUIRE_THROWS_WITH(parse_off(head + "100000000 0 1 2\n", "v.off"), Catch::Contains("v.off:6: face 0 declares 100000000 corners"));
  REQUIRE_THROWS_WITH(parse_off(head + "-2147483649 0 1 2\n", "v.off"), Catch::Contains("face 0 has -2147483649 corners"));
  REQUIRE_THROWS_WITH(parse_off(head + "3 0 \x01 2\n", "g.off"), Catch::Contains("g.off:6: face 0: vertex index '?' is not"));
  REQUIRE_THROWS_WITH(parse_off(head + "3 0 1 2\n3 0 1 2\n", "x.off"), Catch::Contains("x.off:7: unexpected data after the 1 faces"));
  REQUIRE_THROWS_WITH(parse_off("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "s.off"),
                      Catch::Contains("the file ends after 1 of the 2 faces"));
  REQUIRE_THROWS_WITH(parse_off("OFF\n3 1 0\n0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n", "i.off"),
                      Catch::Contains("i.off:4: vertex 1: coordinate 'inf' is not finite"));
  REQUIRE_THROWS_WITH(parse_off("4OFF\n3 1 0\n", "4.off"), Catch::Contains("only three-dimensional"));
  REQUIRE_THROWS_WITH(parse_off("OFF BINARY\n", "b.off"), Catch::Contains("binary OFF files are not read"));
  REQUIRE_THROWS_WITH(parse_off("OFF\n999999999999 5 0\n0 0 0\n", "huge.off"), Catch::Contains("huge.off:2: the header declares"));
}

TEST_CASE("PLY: fuzzer findings are refused, Blender's banner accepted", "[io][ply]") {
  using io::parse_ply;
  // A header that ends at the end of the data without a newline.
  REQUIRE_THROWS_WITH(parse_ply("ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float x\n"
                                "property float y\nproperty float z\nelement face 1\n"
                                "property list uchar int vertex_indices\nend_header",
                                "h.ply"),
                      Catch::Contains("h.ply:9: the header declares more elements than the 177-byte file can hold"));
  // An element without properties and a huge count (looped for ever).
  REQUIRE_THROWS_WITH(parse_ply("ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                                "property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                "element junk 999999999999\nend_header\n",
                                "j.ply"),
                      Catch::Contains("element 'junk' declares 999999999999 records but no properties"));
  // A face index of 1e300 (an undefined cast to an integer).
  const std::string header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                             "property float z\nelement face 1\nproperty list uchar double vertex_indices\nend_header\n";
  REQUIRE_THROWS_WITH(parse_ply(header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 1e300\n", "i.ply"),
                      Catch::Contains("i.ply:13: face 0: face uses vertex 1e+300, the file has 3 vertices"));
  const auto wuson = test::find_system_file("/usr/share/assimp/models/PLY/Wuson.ply", "assimp-testmodels");
  if (!wuson) return;
  REQUIRE(io::read_mesh(*wuson).num_faces() > 0);
}
