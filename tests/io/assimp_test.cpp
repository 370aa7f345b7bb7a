// glTF, FBX and Collada through Assimp: Debian's assimp-testmodels read with
// the right counts, sizes and texture coordinates, the broken ones refused.
#include "report/animation_fixture.h"
#include "report/report_checks.h"
#include "support/test_support.h"

#include "tryon/core/errors.h"
#include "tryon/io/mesh_io.h"
#include "tryon/report/gltf_export.h"
#include "tryon/validate/mesh_report.h"

#include <algorithm>
#include <set>

#include <tiny_gltf.h>

using namespace tryon;
namespace fs = std::filesystem;

namespace {

std::optional<fs::path> model(const std::string& relative) {
  return test::find_system_file(fs::path("/usr/share/assimp/models") / relative, "assimp-testmodels");
}

Eigen::Vector3d extent(const TriangleMesh& m) { return (m.V.colwise().maxCoeff() - m.V.colwise().minCoeff()).transpose(); }

}  // namespace

TEST_CASE("Assimp formats: the test models are read with their counts, units and texture coordinates",
          "[io][assimp]") {
  struct Case {
    const char* file;
    int vertices, triangles, polygons, texture_coordinates;
    bool closed;
    double width;  // x extent in metres
  };
  const Case cases[] = {
      // Each corner its own vertex in the file (24), welded to the cube's 8.
      {"glTF2/BoxTexcoords-glTF/boxTexcoords.gltf", 8, 12, 12, 24, true, 2.0},
      {"glTF2/BoxTextured-glTF-Binary/BoxTextured.glb", 8, 12, 12, 24, true, 1.0},
      {"glTF2/simple_skin/simple_skin.gltf", 10, 8, 8, 0, false, 1.0},
      {"FBX/box.fbx", 8, 12, 12, 0, true, 0.5106},  // UnitScaleFactor 100: metres
      // Quads kept as quads; UnitScaleFactor 1: centimetres.
      {"FBX/animation_with_skeleton.fbx", 1058, 2112, 1056, 4224, true, 71.2115},
      {"Collada/duck.dae", 2108, 4212, 2144, 8500, true, 1.6548},          // <unit meter="0.01">
      {"Collada/cube_with_2UVs.DAE", 8, 12, 12, 36, true, 2 * 0.0254},    // <unit name="inch">
  };
  for (const Case& c : cases) {
    INFO(c.file);
    const auto path = model(c.file);
    if (!path) return;
    io::MeshReadInfo info;
    const TriangleMesh m = io::read_mesh(*path, {}, &info);
    REQUIRE(m.num_vertices() == c.vertices);
    REQUIRE(m.num_faces() == c.triangles);
    REQUIRE(m.has_polygons());
    REQUIRE(m.polygons->num_polygons() == c.polygons);
    REQUIRE(m.polygons->UV.rows() == c.texture_coordinates);
    REQUIRE(m.has_groups());
    REQUIRE(extent(m).x() == Approx(c.width).epsilon(1e-4));
    const validate::MeshReport r = validate::analyse_mesh(m, {false});
    REQUIRE(r.is_closed() == c.closed);
    REQUIRE(r.is_manifold());
  }
}

TEST_CASE("Assimp formats: an OBJ written from a glTF keeps its texture coordinates per corner", "[io][assimp]") {
  const auto path = model("glTF2/BoxTexcoords-glTF/boxTexcoords.gltf");
  if (!path) return;
  test::ScratchDir dir;
  const TriangleMesh box = io::read_mesh(*path);
  io::write_mesh(dir / "box.obj", box);
  const TriangleMesh obj = io::read_mesh(dir / "box.obj");
  test::require_same_faces(obj, box);
  REQUIRE(obj.V == box.V);
  // The seams stay: the cube's 8 vertices carry 14 distinct texture coordinates.
  std::vector<std::set<std::pair<double, double>>> at_vertex(8);
  for (int c = 0; c < obj.polygons->num_corners(); ++c) {
    const int t = obj.polygons->uv[c];
    at_vertex[obj.polygons->vertex[c]].emplace(obj.polygons->UV(t, 0), obj.polygons->UV(t, 1));
  }
  std::size_t distinct = 0;
  for (const auto& uvs : at_vertex) distinct += uvs.size();
  REQUIRE(distinct == 14);
}

TEST_CASE("Assimp formats: groups are the placed meshes, selectable by name", "[io][assimp]") {
  const auto path = model("FBX/cubes_with_names.fbx");
  if (!path) return;
  io::MeshReadInfo info;
  const TriangleMesh all = io::read_mesh(*path, {}, &info);
  REQUIRE(info.groups.size() == 4);
  REQUIRE(info.groups[0] == std::pair<std::string, int>("Cube2", 6));
  io::MeshReadOptions one;
  one.groups = {"Cube2"};
  const TriangleMesh cube = io::read_mesh(*path, one);
  REQUIRE(cube.num_vertices() == 8);
  REQUIRE(cube.num_faces() == 12);
  REQUIRE(cube.polygons->num_polygons() == 6);
  one.groups = {"nope"};
  REQUIRE_THROWS_WITH(io::read_mesh(*path, one), Catch::Contains("cubes_with_names.fbx: no group named 'nope'"));
}

TEST_CASE("Assimp formats: broken files are refused with a message naming the file", "[io][assimp]") {
  struct Case {
    const char* file;
    const char* expected;
  };
  const Case cases[] = {
      // Assimp drops these faces and vertices with a warning only; we refuse.
      {"glTF2/IndexOutOfRange/IndexOutOfRange.gltf", "out-of-range indices"},
      {"glTF2/IndexOutOfRange/AllIndicesOutOfRange.gltf", "has no faces"},
      {"glTF2/IncorrectVertexArrays/Cube.gltf", "not compatible with the TRIANGLES mode"},
      {"glTF2/MissingBin/BoxTextured.gltf", "could not open referenced file"},
      {"glTF2/SchemaFailures/sceneWrongType.gltf", "was not of type \"uint\""},
      {"glTF2/wrongTypes/badArray.gltf", "was not of type \"array\""},
      {"glTF2/wrongTypes/badNumber.gltf", "was not of type \"number\""},
      {"glTF2/wrongTypes/badString.gltf", "was not of type \"string\""},
      {"glTF2/BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb", "vertex 0 has a non-finite coordinate"},
      {"glTF2/RecursiveNodes/RecursiveNodes.gltf", "recursive reference"},
  };
  for (const Case& c : cases) {
    INFO(c.file);
    const auto path = model(c.file);
    if (!path) return;
    REQUIRE_THROWS_AS(io::read_mesh(*path), InvalidInput);
    REQUIRE_THROWS_WITH(io::read_mesh(*path), Catch::Contains(path->string() + ":") && Catch::Contains(c.expected));
  }
}

TEST_CASE("tryon convert turns a glTF into an OBJ and refuses a broken one with exit 1", "[io][assimp][cli]") {
  const auto good = model("glTF2/BoxTextured-glTF-Binary/BoxTextured.glb");
  const auto bad = model("glTF2/IndexOutOfRange/IndexOutOfRange.gltf");
  if (!good || !bad) return;
  test::ScratchDir dir;
  auto r = test::run_tryon({"convert", good->string(), (dir / "box.obj").string()});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  REQUIRE(io::read_mesh(dir / "box.obj").polygons->UV.rows() == 24);
  // tryon info says what is kept for output: the glTF's material and its texture file.
  const auto textured = model("glTF2/BoxTextured-glTF/BoxTextured.gltf");
  if (!textured) return;
  r = test::run_tryon({"info", textured->string(), "--json", "--no-self-intersections"});
  REQUIRE(r.exit_code == 0);
  const nlohmann::json kept = nlohmann::json::parse(r.out)["kept"];
  REQUIRE(kept["polygons"] == 12);
  REQUIRE(kept["texture_coordinates"] == 24);
  REQUIRE(kept["materials"] == nlohmann::json::array({"Texture"}));
  REQUIRE(kept["textures"] == nlohmann::json::array({(textured->parent_path() / "CesiumLogoFlat.png").string()}));
  r = test::run_tryon({"convert", bad->string(), (dir / "bad.obj").string()});
  REQUIRE(r.exit_code == 1);
  REQUIRE_FALSE(fs::exists(dir / "bad.obj"));
}

TEST_CASE("Assimp formats: a MakeHuman character exported as zipped Collada reads as hm08's body", "[io][assimp]") {
  const auto path = model("Collada/human.zae");
  if (!path) return;
  io::MeshReadOptions body_only;
  body_only.groups = {"human-baseObject"};
  const TriangleMesh body = io::read_mesh(*path, body_only);
  // hm08's body group: 13,380 vertices and 13,378 quads (tests/io/mesh_io_test.cpp has base.obj's).
  REQUIRE(body.num_vertices() == 13380);
  REQUIRE(body.polygons->num_polygons() == 13378);
  REQUIRE(body.num_faces() == 26756);
  REQUIRE(body.polygons->has_uvs());
  // Every body polygon has the skin material (the table keeps the file's names, the eyes' too).
  const PolygonLabel& material = body.polygons->material;
  REQUIRE(std::all_of(material.of_polygon.begin(), material.of_polygon.end(),
                      [&](int m) { return m >= 0 && material.names[static_cast<std::size_t>(m)] == "DefaultSkin"; }));
  // In metres, y up: a person's height.
  REQUIRE(extent(body).y() == Approx(1.6594).epsilon(1e-3));
  const validate::MeshReport r = validate::analyse_mesh(body, {false});
  REQUIRE(r.is_closed());
  REQUIRE(r.genus() == 0);
}

TEST_CASE("Assimp formats: embedded textures are kept and embedded again in animation.glb", "[io][assimp]") {
  struct Case {
    const char* file;
    std::size_t bytes;  // the image as the file embeds it
  };
  for (const Case& c : {Case{"glTF2/BoxTextured-glTF-Binary/BoxTextured.glb", 2433},
                        Case{"glTF2/BoxTextured-glTF-Embedded/BoxTextured.gltf", 2433},
                        Case{"FBX/embedded_ascii/box.FBX", 439176}}) {
    INFO(c.file);
    const auto path = model(c.file);
    if (!path) return;
    const TriangleMesh box = io::read_mesh(*path);
    REQUIRE(box.has_polygons());
    REQUIRE(box.polygons->material_looks.size() == 1);
    const MaterialLook& look = box.polygons->material_looks[0];
    REQUIRE(look.texture_bytes);
    REQUIRE(look.texture_bytes->size() == c.bytes);
    REQUIRE(look.texture_bytes->compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);
    REQUIRE(look.texture.rfind(path->string(), 0) == 0);  // named after the file that holds it

    // Worn as a garment: the same bytes end up in the glb, once.
    report::AnimationScene s = test::make_sphere_animation();
    report::AnimatedGarment& g = s.garments[0];
    g.V_rest = box.V / extent(box).maxCoeff();
    g.F = box.F;
    g.polygons = box.polygons;
    for (MatrixX3dR& V : g.V_frames) V = g.V_rest;
    report::GlbSummary summary;
    const std::string glb = report::animation_glb(s, {}, &summary);
    REQUIRE(summary.textures_embedded == std::vector<std::string>{look.texture});
    REQUIRE(summary.textures_not_embedded.empty());
    tinygltf::Model m;
    test::load_glb(glb, m);
    REQUIRE(m.images.size() == 1);
    const tinygltf::BufferView& view = m.bufferViews.at(static_cast<std::size_t>(m.images[0].bufferView));
    REQUIRE(m.images[0].mimeType == "image/png");
    REQUIRE(std::string(reinterpret_cast<const char*>(m.buffers[0].data.data()) + view.byteOffset, view.byteLength) ==
            *look.texture_bytes);
  }
}
