#include "support/test_support.h"

#include "tryon/body/garment.h"
#include "tryon/body/mannequin.h"
#include "tryon/io/mesh_io.h"

using namespace tryon;

TEST_CASE("tryon refit --help lists its options", "[refit][cli]") {
  const auto r = test::run_tryon({"refit", "--help"});
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("--template-body") && Catch::Contains("--min-clearance") &&
                        Catch::Contains("--report") && Catch::Contains("--scale") &&
                        Catch::Contains("--untangle-passes"));
}

TEST_CASE("tryon refit fits a garment and writes the report", "[refit][cli]") {
  test::ScratchDir dir;
  const body::Mannequin t = body::generate_mannequin(body::default_body_parameters());
  body::BodyParameters p = body::default_body_parameters();
  p.waist_girth = 0.92;
  const body::Mannequin b = body::generate_mannequin(p);
  const body::Garment g = body::generate_garment(t, body::GarmentType::Trousers);
  io::write_mesh(dir / "t.obj", t.mesh);
  io::write_mesh(dir / "b.obj", b.mesh);
  io::write_mesh(dir / "g.obj", g.mesh);
  const auto r = test::run_tryon({"refit", "--template-body", (dir / "t.obj").string(), "--body", (dir / "b.obj").string(),
                                  "--garment", (dir / "g.obj").string(), "-o", (dir / "fit.obj").string(),
                                  "--min-clearance", "0.003", "--report", (dir / "fit.json").string()});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const TriangleMesh fit = io::read_mesh(dir / "fit.obj");
  CHECK(fit.F == g.mesh.F);
  const nlohmann::json j = test::read_json(dir / "fit.json");
  CHECK(j["is_clean"] == true);
  CHECK(j["verdict"]["status"] == "clean");
  CHECK(j["verdict"]["min_clearance"].get<double>() >= 0.003);
  CHECK(j["iterations"].get<int>() >= 0);
  CHECK(j["inside_after"].get<int>() == 0);
  CHECK(j["ease"][0]["region"] == "all");
  CHECK(j.contains("timings_ms"));
  CHECK(j.contains("inside_template"));
  // The trousers cross nothing here, so the untangling had nothing to do.
  CHECK(j["introduced_self_intersections"] == 0);
  CHECK(j["untangling"]["runs"] == 0);
  CHECK(j["untangling"]["moved_vertices"] == 0);
  // A number out of range is refused by name, before any work.
  const auto bad = test::run_tryon({"refit", "--template-body", (dir / "t.obj").string(), "--body",
                                    (dir / "b.obj").string(), "--garment", (dir / "g.obj").string(), "-o",
                                    (dir / "fit2.obj").string(), "--untangle-passes", "-1"});
  CHECK(bad.exit_code == 1);
  CHECK_THAT(bad.output, Catch::Contains("--untangle-passes"));
  CHECK_FALSE(std::filesystem::exists(dir / "fit2.obj"));
}

TEST_CASE("tryon refit refuses bodies in another unit than metres (1e-8, 1e8, decimetres), naming the box, before any work",
          "[refit][cli]") {
  test::ScratchDir dir;
  const body::Mannequin t = body::generate_mannequin(body::default_body_parameters(), {2000, 0, {}});
  const body::Garment g = body::generate_garment(t, body::GarmentType::Shirt);
  io::write_mesh(dir / "t.obj", t.mesh);
  io::write_mesh(dir / "g.obj", g.mesh);
  for (const char* scale : {"1e-8", "1e8", "10"}) {  // "10": a body written in decimetres, read as metres
    INFO(scale);
    const auto r = test::run_tryon({"refit", "--template-body", (dir / "t.obj").string(), "--body",
                                    (dir / "t.obj").string(), "--garment", (dir / "g.obj").string(), "-o",
                                    (dir / "fit.obj").string(), "--scale", scale, "--report", (dir / "fit.json").string()});
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.output, Catch::Contains("not a person in metres") && Catch::Contains("--scale 0.001"));
    CHECK_FALSE(std::filesystem::exists(dir / "fit.obj"));
    CHECK_FALSE(std::filesystem::exists(dir / "fit.json"));
  }
  // Read as metres, the same files refit.
  const auto ok = test::run_tryon({"refit", "--template-body", (dir / "t.obj").string(), "--body",
                                   (dir / "t.obj").string(), "--garment", (dir / "g.obj").string(), "-o",
                                   (dir / "fit.obj").string()});
  INFO(ok.output);
  CHECK(ok.exit_code == 0);
}

TEST_CASE("tryon refit refuses a body of another topology and writes nothing", "[refit][cli]") {
  test::ScratchDir dir;
  const body::Mannequin t = body::generate_mannequin(body::default_body_parameters());
  const body::Mannequin small = body::generate_mannequin(body::default_body_parameters(), {2000, 0, {}});
  const body::Garment g = body::generate_garment(t, body::GarmentType::Shirt);
  io::write_mesh(dir / "t.obj", t.mesh);
  io::write_mesh(dir / "b.obj", small.mesh);
  io::write_mesh(dir / "g.obj", g.mesh);
  const auto r = test::run_tryon({"refit", "--template-body", (dir / "t.obj").string(), "--body", (dir / "b.obj").string(),
                                  "--garment", (dir / "g.obj").string(), "-o", (dir / "fit.obj").string(), "--report",
                                  (dir / "fit.json").string()});
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("topology"));
  CHECK_FALSE(std::filesystem::exists(dir / "fit.obj"));
  CHECK_FALSE(std::filesystem::exists(dir / "fit.json"));
}

TEST_CASE("tryon refit takes an mhclo-place garment on MakeHuman bodies", "[refit][cli][makehuman]") {
  TRYON_REQUIRE_DATA(mh, "makehuman");
  test::ScratchDir dir;
  test::place_makehuman_garment("female_sportsuit01", dir / "placed.obj");
  // Template and target: the MakeHuman body itself (decimetres, --scale 0.1 for all three inputs).
  const auto r = test::run_tryon({"refit", "--template-body", (mh / "base.obj").string(), "--body",
                                  (mh / "base.obj").string(), "--group", "body", "--scale", "0.1", "--garment",
                                  (dir / "placed.obj").string(), "-o", (dir / "fit.obj").string(), "--json"});
  INFO(r.output);
  // Clean. Its sleeve and neck openings sit inside the skin as placed, so they grow
  // by more than 2% to clear it: said, but not "worse than the input" (exit 0).
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  CHECK(j["inside_template"].get<int>() > 0);
  CHECK(j["inside_after"].get<int>() == 0);
  CHECK(j["is_clean"] == true);
  CHECK(j["worse_than_input"] == false);
  CHECK(j["worse_reasons"].empty());
  CHECK(j["self_intersections_after"].get<int>() <= j["self_intersections_before"].get<int>());
  int grown = 0;
  for (const auto& o : j["openings"])
    if (std::abs(o["ratio"].get<double>() - 1.0) > 0.02) {
      ++grown;
      CHECK(o["ratio"].get<double>() > 1.0);
      CHECK(o["inside_after_global"].get<int>() > 0);
    }
  REQUIRE(grown > 0);
  CHECK(grown == static_cast<int>(j["openings_grown_to_clear_skin"].size()));
  // The refitted garment keeps the MakeHuman file's quads, texture coordinates and groups.
  test::require_same_faces(io::read_mesh(dir / "fit.obj"),
                           io::read_mesh(mh / "clothes" / "female_sportsuit01" / "female_sportsuit01.obj"));
  for (const auto& why : j["openings_grown_to_clear_skin"])
    CHECK_THAT(why.get<std::string>(), Catch::Contains("to clear the skin"));
  // With no tolerance, every opening that changed at all is either grown to clear
  // the skin or worse, and the exit code follows.
  const auto strict = test::run_tryon({"refit", "--template-body", (mh / "base.obj").string(), "--body",
                                       (mh / "base.obj").string(), "--group", "body", "--scale", "0.1", "--garment",
                                       (dir / "placed.obj").string(), "-o", (dir / "fit2.obj").string(), "--json",
                                       "--opening-tolerance", "0"});
  const nlohmann::json k = nlohmann::json::parse(strict.out);
  int worse = k["self_intersections_after"].get<int>() > k["self_intersections_before"].get<int>() ? 1 : 0;
  int cleared = 0;
  for (const auto& o : k["openings"]) {
    const double ratio = o["ratio"].get<double>();
    if (ratio == 1.0) continue;
    (ratio > 1.0 && o["inside_after_global"].get<int>() > 0 ? cleared : worse) += 1;
  }
  CHECK(static_cast<int>(k["worse_reasons"].size()) == worse);
  CHECK(static_cast<int>(k["openings_grown_to_clear_skin"].size()) == cleared);
  CHECK(strict.exit_code == (worse == 0 ? 0 : 6));
}

TEST_CASE("tryon refit says before refitting when the body does not have a person's shape",
          "[refit][cli][makehuman]") {
  const auto body = test::makehuman_body();
  if (!body) return;
  TRYON_REQUIRE_DATA(mh, "makehuman");
  test::ScratchDir dir;
  // The MakeHuman body, its girths 1.6 times wider (same vertices and faces, same height).
  TriangleMesh wide = *body;
  wide.V.col(0) *= 1.6;
  wide.V.col(2) *= 1.6;
  io::write_mesh(dir / "template.obj", *body);
  io::write_mesh(dir / "wide.obj", wide);
  test::place_makehuman_garment("male_casualsuit01", dir / "placed.obj", 0.1);
  auto refit = [&](const std::string& target) {
    return test::run_tryon({"refit", "--template-body", (dir / "template.obj").string(), "--body",
                            (dir / target).string(), "--garment", (dir / "placed.obj").string(), "-o",
                            (dir / "fit.obj").string(), "--json", "--max-iterations", "2"});
  };
  const auto far = refit("wide.obj");
  INFO(far.output);
  REQUIRE(far.exit_code != 1);  // refitted all the same: a warning, not a refusal
  CHECK_THAT(far.output, Catch::Contains("wide.obj does not have a person's shape"));
  const nlohmann::json d = nlohmann::json::parse(far.out)["body_survey_deviation"];
  CHECK(d["beyond_people"] == true);
  CHECK(d["mahalanobis"].get<double>() > 8.0);
  // The template itself is a person's shape.
  const auto near = refit("template.obj");
  CHECK_THAT(near.output, !Catch::Contains("does not have a person's shape"));
  CHECK(nlohmann::json::parse(near.out)["body_survey_deviation"]["beyond_people"] == false);
}
