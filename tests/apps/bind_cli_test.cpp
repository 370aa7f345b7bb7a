#include "support/test_support.h"

#include "tryon/io/mesh_io.h"

#include <nlohmann/json.hpp>

using namespace tryon;
namespace fs = std::filesystem;
using test::run_tryon;

TEST_CASE("tryon bind then tryon deform: rest round trip, a sequence, a config file", "[cli][bind]") {
  test::ScratchDir dir;
  const TriangleMesh body = make_icosphere(3);
  TriangleMesh garment = make_icosphere(2, 1.03);
  io::write_mesh(dir / "body.obj", body);
  io::write_mesh(dir / "garment.obj", garment);
  test::write_text(dir / "bind.json", R"({"m": 4, "max": 0.2, "backend": "grid"})");
  const auto b = run_tryon({"-q", "bind", "--body", (dir / "body.obj").string(), "--garment",
                            (dir / "garment.obj").string(), "-o", (dir / "g.binding").string(), "--config",
                            (dir / "bind.json").string(), "--max", "0.1", "--json"});
  INFO(b.output);
  REQUIRE(b.exit_code == 0);
  const nlohmann::json j = nlohmann::json::parse(b.out);
  REQUIRE(j["m"] == 4);           // from the config file
  REQUIRE(j["max"] == 0.1);       // the flag overrides it
  REQUIRE(j["backend"] == "grid");
  REQUIRE(j["terms"].get<int>() <= 4 * garment.num_vertices());

  const auto d = run_tryon({"-q", "deform", "--binding", (dir / "g.binding").string(), "--body",
                            (dir / "body.obj").string(), "-o", (dir / "back.obj").string()});
  REQUIRE(d.exit_code == 0);
  const TriangleMesh back = io::read_mesh(dir / "back.obj");
  REQUIRE(back.F == garment.F);
  REQUIRE((back.V - garment.V).cwiseAbs().maxCoeff() < 1e-9);

  // A sequence: a folder of scaled bodies, one garment per frame.
  fs::create_directory(dir / "frames");
  fs::create_directory(dir / "out");
  for (int k = 1; k <= 3; ++k) {
    TriangleMesh scaled = body;
    scaled.V *= 1.0 + 0.1 * k;
    io::write_mesh(dir / "frames" / ("frame" + std::to_string(k) + ".obj"), scaled);
  }
  const auto seq = run_tryon({"-q", "deform", "--binding", (dir / "g.binding").string(), "--body",
                              (dir / "frames").string(), "-o", (dir / "out").string()});
  INFO(seq.output);
  REQUIRE(seq.exit_code == 0);
  for (int k = 1; k <= 3; ++k) {
    const TriangleMesh g = io::read_mesh(dir / "out" / ("frame" + std::to_string(k) + "_garment.obj"));
    REQUIRE((g.V - (1.0 + 0.1 * k) * garment.V).cwiseAbs().maxCoeff() < 1e-9);  // offsets scale with the body
  }
}

TEST_CASE("tryon bind and deform refuse bad input with exit 1", "[cli][bind]") {
  test::ScratchDir dir;
  io::write_mesh(dir / "body.obj", make_icosphere(3));
  io::write_mesh(dir / "other.obj", make_icosphere(2));
  io::write_mesh(dir / "garment.obj", make_icosphere(2, 1.03));
  const std::string body = (dir / "body.obj").string(), garment = (dir / "garment.obj").string();
  REQUIRE(run_tryon({"bind", "--body", body, "--garment", garment, "-o", (dir / "a.binding").string(), "--m", "0"})
              .exit_code == 1);
  const auto minmax = run_tryon({"bind", "--body", body, "--garment", garment, "-o", (dir / "a.binding").string(),
                                 "--min", "0.2", "--max", "0.1"});
  REQUIRE(minmax.exit_code == 1);
  REQUIRE(minmax.output.find("larger than max") != std::string::npos);
  test::write_text(dir / "bad.json", R"({"m": 4, "nearest": 3})");
  const auto cfg = run_tryon({"bind", "--body", body, "--garment", garment, "-o", (dir / "a.binding").string(),
                              "--config", (dir / "bad.json").string()});
  REQUIRE(cfg.exit_code == 1);
  REQUIRE(cfg.output.find("unknown key 'nearest'") != std::string::npos);
  REQUIRE_FALSE(fs::exists(dir / "a.binding"));

  REQUIRE(run_tryon({"-q", "bind", "--body", body, "--garment", garment, "-o", (dir / "g.binding").string()})
              .exit_code == 0);
  const auto mismatch = run_tryon({"deform", "--binding", (dir / "g.binding").string(), "--body",
                                   (dir / "other.obj").string(), "-o", (dir / "x.obj").string()});
  REQUIRE(mismatch.exit_code == 1);
  REQUIRE(mismatch.output.find("the binding was made on a body with") != std::string::npos);
  REQUIRE_FALSE(fs::exists(dir / "x.obj"));
  test::write_text(dir / "junk.binding", "not a binding");
  REQUIRE(run_tryon({"deform", "--binding", (dir / "junk.binding").string(), "--body", body, "-o",
                     (dir / "x.obj").string()})
              .exit_code == 1);
}

TEST_CASE("tryon deform --garment writes the bound garment's quads, texture coordinates and groups",
          "[cli][bind][makehuman]") {
  TRYON_REQUIRE_DATA(mh, "makehuman");
  test::ScratchDir dir;
  test::place_makehuman_garment("male_casualsuit03", dir / "placed.obj", 0.1);
  const std::optional<TriangleMesh> body = test::makehuman_body();
  REQUIRE(body);
  io::write_mesh(dir / "body.obj", *body);
  TriangleMesh wider = *body;
  wider.V.col(0) *= 1.05;
  io::write_mesh(dir / "wider.obj", wider);
  const std::string binding = (dir / "g.binding").string();
  auto r = run_tryon({"-q", "bind", "--body", (dir / "body.obj").string(), "--garment", (dir / "placed.obj").string(),
                      "-o", binding});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  r = run_tryon({"-q", "deform", "--binding", binding, "--body", (dir / "wider.obj").string(), "--garment",
                 (dir / "placed.obj").string(), "-o", (dir / "out.obj").string()});
  REQUIRE(r.exit_code == 0);
  const TriangleMesh out = io::read_mesh(dir / "out.obj");
  test::require_same_faces(out, io::read_mesh(mh / "clothes" / "male_casualsuit03" / "male_casualsuit03.obj"));
  REQUIRE(out.V.col(0).cwiseAbs().maxCoeff() > io::read_mesh(dir / "placed.obj").V.col(0).cwiseAbs().maxCoeff());
  // Without --garment: the binding's triangles, said.
  r = run_tryon({"deform", "--binding", binding, "--body", (dir / "wider.obj").string(), "-o",
                 (dir / "tri.obj").string()});
  REQUIRE(r.exit_code == 0);
  REQUIRE_THAT(r.output, Catch::Contains("--garment FILE keeps the garment's polygons"));
  REQUIRE_FALSE(io::read_mesh(dir / "tri.obj").has_polygons());
  // Another garment than the bound one: exit 1, nothing written.
  test::place_makehuman_garment("female_sportsuit01", dir / "other.obj", 0.1);
  r = run_tryon({"deform", "--binding", binding, "--body", (dir / "wider.obj").string(), "--garment",
                 (dir / "other.obj").string(), "-o", (dir / "bad.obj").string()});
  REQUIRE(r.exit_code == 1);
  REQUIRE_THAT(r.output, Catch::Contains("other.obj: not the garment of"));
  REQUIRE_FALSE(fs::exists(dir / "bad.obj"));
}
