#include "support/test_support.h"

#include "tryon/core/errors.h"
#include "tryon/body/mannequin.h"
#include "tryon/pipeline/animate.h"
#include "tryon/pipeline/pipeline_config.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

using namespace tryon;
using namespace tryon::pipeline;
using nlohmann::json;

TEST_CASE("Pipeline config: the written form reads back to the same configuration", "[pipeline][config]") {
  PipelineConfig c;
  c.reshape = body::default_body_parameters();
  c.reshape->waist_girth = 0.9;
  c.garments.push_back(GarmentSource{});
  c.garments.back().generate = "shirt";
  c.garments.back().ease = 0.02;
  c.motion.bvh = "/usr/share/assimp/models/BVH/01_03.bvh";
  c.motion.last_frame = 400;
  c.rig.skinning = "dqs";
  c.output.width = 320;
  const json j = config_to_json(c);
  const PipelineConfig back = parse_pipeline_config(j, "config.json");
  CHECK(config_to_json(back) == j);
  REQUIRE(back.reshape);
  CHECK(back.reshape->waist_girth == 0.9);
  CHECK(back.garments.size() == 2);
  CHECK(back.garments[1].generate == "shirt");
  // Every default is written, so a run can be repeated even if defaults change.
  CHECK(j.at("output").contains("video_fps"));
  CHECK(j.at("motion").at("walk").contains("cycle_s"));
}

TEST_CASE("Pipeline config: an empty object is the default and relative paths follow the file", "[pipeline][config]") {
  const PipelineConfig d = parse_pipeline_config(json::object(), "empty.json");
  CHECK(config_to_json(d) == config_to_json(PipelineConfig{}));
  const PipelineConfig c = parse_pipeline_config(json{{"motion", {{"bvh", "clips/walk.bvh"}}}}, "x.json", "/data/run");
  CHECK(c.motion.bvh == "/data/run/clips/walk.bvh");
  // The configuration a run writes names its files absolutely.
  PipelineConfig r;
  r.motion.bvh = "clips/../walk.bvh";
  r.garments[0].file = "g.obj";
  const PipelineConfig a = with_absolute_paths(r);
  CHECK(a.motion.bvh == (std::filesystem::current_path() / "walk.bvh").string());
  CHECK(a.garments[0].file == (std::filesystem::current_path() / "g.obj").string());
  CHECK(a.body.file.empty());  // empty stays empty: the generated mannequin
}

TEST_CASE("Pipeline config: mistakes are named by their JSON pointer", "[pipeline][config]") {
  auto message = [](const json& j) -> std::string {
    try {
      parse_pipeline_config(j, "run.json");
    } catch (const InvalidInput& e) {
      return e.what();
    }
    return "accepted";
  };
  CHECK_THAT(message({{"motion", {{"fsp", 30}}}}), Catch::Contains("/motion/fsp is not a known key"));
  CHECK_THAT(message({{"output", {{"width", "640"}}}}), Catch::Contains("/output/width must be an integer"));
  CHECK_THAT(message({{"garments", {{{"generate", "suit"}, {"ease", 0.5}}}}}), Catch::Contains("ease"));
  CHECK_THAT(message({{"reshape", {{"height", -1.0}}}}), Catch::Contains("height"));
  CHECK_THAT(message({{"rig", {{"skinning", "spline"}}}}), Catch::Contains("/rig/skinning"));
  CHECK_THAT(message({{"motion", {{"position_channels", "replace"}}}}), Catch::Contains("/motion/position_channels"));
  CHECK(message({{"motion", {{"position_channels", "relative"}}}}) == "accepted");
  CHECK_THAT(message({{"motion", {{"walk", {{"fps", 0}}}}}}), Catch::Contains("fps"));
  CHECK_THAT(message({{"body", {{"file", "b.obj"}}}, {"garments", {{{"generate", "suit"}}}}}),
             Catch::Contains("generated garment needs the generated mannequin"));
  CHECK_THAT(message({{"verify", {{"continuous", "yes"}}}}), Catch::Contains("/verify/continuous must be"));
  CHECK_THAT(message({{"verify", {{"continuous_budget", 0}}}}), Catch::Contains("/verify/continuous_budget"));
  CHECK_THAT(message({{"verify", {{"continuous", "on"}, {"every_frame", false}}}}),
             Catch::Contains("needs /verify/every_frame"));
  CHECK_THAT(message({{"refit", {{"template", "t.obj"}}}}), Catch::Contains("/refit/template needs a body file"));
  CHECK_THAT(message({{"body", {{"file", "b.obj"}}},
                      {"garments", {{{"file", "g.obj"}}}},
                      {"refit", {{"template", "t.obj"}, {"enabled", false}}}}),
             Catch::Contains("/refit/template needs /refit/enabled"));
  CHECK_THAT(message(json::array()), Catch::Contains("must be an object"));
  CHECK(message(json::object()) == "accepted");
}

TEST_CASE("Pipeline config: a mistake in a file is named by its line and JSON pointer", "[pipeline][config]") {
  test::ScratchDir dir;
  auto message = [&](const std::string& text) -> std::string {
    test::write_text(dir / "run.json", text);
    try {
      read_pipeline_config(dir / "run.json");
    } catch (const InvalidInput& e) {
      return e.what();
    }
    return "accepted";
  };
  const std::string file = (dir / "run.json").string();
  CHECK_THAT(message("{\n  \"motion\": {\n    \"fps\": 30,\n    \"fsp\": 30\n  }\n}\n"),
             Catch::StartsWith(file + ":4: /motion/fsp is not a known key"));
  CHECK_THAT(message("{\"output\": {\n\n \"width\": \"640\"}}"),
             Catch::StartsWith(file + ":3: /output/width must be an integer"));
  // A key that is no pointer token as written ("a/b") is named escaped, on its line.
  CHECK_THAT(message("{\n\"body\": {},\n\"a/b\": 1}"), Catch::StartsWith(file + ":3: /a~1b is not a known key (\"a/b\")"));
  // The garments' array: the line of the element.
  CHECK_THAT(message("{\"garments\": [\n  {\"generate\": \"suit\"},\n  {\"generat\": \"suit\"}\n]}"),
             Catch::StartsWith(file + ":3: /garments/1/generat is not a known key"));
  // A syntax error keeps the parser's line.
  CHECK_THAT(message("{\n\n  \"motion\": {,}\n}"), Catch::StartsWith(file + ":3: not valid JSON"));
}

TEST_CASE("Pipeline config: a missing file is named before any rule it breaks", "[pipeline][config]") {
  // The order of tryon animate and run_animation: files, then the rules.
  auto message = [](const PipelineConfig& c) -> std::string {
    try {
      check_pipeline_inputs(c);
      check_pipeline_config(c);
    } catch (const InvalidInput& e) {
      return e.what();
    }
    return "accepted";
  };
  PipelineConfig generated_on_file;  // the default garment is generated
  generated_on_file.body.file = "b.obj";
  CHECK_THAT(message(generated_on_file), Catch::Contains("/body/file b.obj: no such file"));
  PipelineConfig c;
  c.motion.bvh = "nope.bvh";
  CHECK_THAT(message(c), Catch::Contains("/motion/bvh nope.bvh: no such file"));
  c.motion.bvh = TRYON_SOURCE_DIR "/data";
  CHECK_THAT(message(c), Catch::Contains("is a folder, not a file"));
  c.motion.bvh = TRYON_SOURCE_DIR "/data/examples/arms_down.bvh";
  CHECK(message(c) == "accepted");
  c.garments[0].file = "g.obj";
  CHECK_THAT(message(c), Catch::Contains("/garments/0/file g.obj: no such file"));
}

TEST_CASE("Pipeline report: the parameters of a file body are measured, never the generator's defaults",
          "[pipeline][config]") {
  // The generated mannequin: its configured parameters.
  const PipelineConfig generated;
  const json g = pipeline::reported_body_parameters(generated, TriangleMesh{});
  CHECK(g.at("template").at("height") == generated.body.mannequin.height);
  // The same mannequin as a file with other parameters than the defaults:
  // the tape measure's values, not the configuration's.
  body::BodyParameters tall = body::default_body_parameters();
  tall.height = 1.9;
  tall.leg_length = 0.95;
  const TriangleMesh mesh = body::generate_mannequin(tall).mesh;
  PipelineConfig from_file;
  from_file.body.file = "tall.obj";
  const json f = pipeline::reported_body_parameters(from_file, mesh);
  CHECK(f.at("template").at("height").get<double>() == Approx(1.9).margin(0.01));
  CHECK_THAT(f.at("source").get<std::string>(), Catch::Contains("measured on the body file (template mannequin)"));
  // A body of no known template: nothing.
  const json n = pipeline::reported_body_parameters(from_file, make_icosphere(2));
  CHECK(n.at("template").is_null());
  // The template's counts but not a person (centimetres): nothing, with why.
  TriangleMesh cm = mesh;
  cm.V *= 100.0;
  const json c = pipeline::reported_body_parameters(from_file, cm);
  CHECK(c.at("template").is_null());
  CHECK_THAT(c.at("source").get<std::string>(), Catch::Contains("not a person's"));
  // The template's counts, open: the tape measure refuses it, the report says so.
  TriangleMesh open = mesh;
  open.F.row(0) = open.F.row(1);
  const json o = pipeline::reported_body_parameters(from_file, open);
  CHECK(o.at("template").is_null());
}
