// The end-to-end demo at reduced size (issue 9): every output written, the glb
// valid (Khronos validator) and re-read with the right counts, every field
// the HTML shows present in the JSON, and a rerun from the written
// configuration giving the same bytes.
#include "report/report_checks.h"
#include "support/test_support.h"

#include "tryon/core/atomic_file.h"
#include "tryon/io/mesh_io.h"

#include <catch2/catch.hpp>
#include <tiny_gltf.h>

#include <fstream>

using namespace tryon;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// One quick demo per test run (about ten seconds), shared by the cases below.
const fs::path& quick_demo() { return test::quick_demo_output(); }

}  // namespace

TEST_CASE("Demo: the quick demo writes every output and a complete report", "[pipeline][demo][quick_demo]") {
  const fs::path& out = quick_demo();
  for (const char* f : {"config.json", "report.json", "timings.json", "report.html", "animation.glb", "rest.png",
                        "strip.png"})
    CHECK(fs::exists(out / f));
  const json r = test::read_json(out / "report.json");
  // The stages ran: reshaped body, refitted garment proven clean at rest, embedded rig, motion.
  CHECK(r.at("inputs").at("body").at("reshaped") == true);
  REQUIRE(r.at("fit").size() == 1);
  CHECK(r.at("fit")[0].at("clean") == true);
  CHECK(r.at("verdict").at("rest_pose")[0].at("status") == "clean");
  CHECK(r.at("rig").at("skeleton") == "embedded");
  CHECK(r.at("rig").at("joints") == 20);
  const int frames = r.at("motion").at("frames");
  CHECK(frames >= 10);
  // Every frame verified, and the counts add up.
  REQUIRE(static_cast<int>(r.at("frames").size()) == frames);
  int clean = 0;
  for (const json& f : r.at("frames")) {
    CHECK(f.at("verified") == true);
    const bool is_clean = f.at("clean");
    clean += is_clean ? 1 : 0;
    // A clean frame has no violation; a penetrating one has some.
    CHECK(is_clean == (f.at("inside_vertices").get<int>() + f.at("intersecting_pairs").get<int>() == 0));
  }
  CHECK(r.at("verdict").at("frames_verified") == frames);
  CHECK(r.at("verdict").at("frames_clean") == clean);
  // The continuous-time proof (verify.continuous "auto"): one interval per
  // pair of consecutive frames, each record's status the worst over the
  // garments, the counts adding up; an interval that is not clean fails the run.
  const json& iv = r.at("verdict").at("intervals");
  CHECK(iv.at("mode") == "auto");
  CHECK(iv.at("checked").get<int>() + iv.at("unchecked").get<int>() == frames - 1);
  REQUIRE(static_cast<int>(r.at("intervals").size()) == iv.at("checked").get<int>());
  int intervals_clean = 0;
  for (const json& i : r.at("intervals")) {
    CHECK(i.at("to").get<int>() == i.at("from").get<int>() + 1);
    intervals_clean += i.at("status") == "clean";
    for (const json& g : i.at("garments"))
      if (i.at("status") == "clean") CHECK(g.at("status") == "clean");
  }
  CHECK(iv.at("clean") == intervals_clean);
  CHECK(r.at("verdict").at("all_clean") ==
        (clean == frames && intervals_clean == frames - 1 && iv.at("unchecked") == 0));
  // Worst frames are rendered, each the frame it names.
  for (const json& w : r.at("worst_frames")) CHECK(fs::exists(out / w.at("image").get<std::string>()));
  // The timings are in both places.
  CHECK(test::read_json(out / "timings.json") == r.at("timings"));
}

TEST_CASE("Demo: animation.glb is valid glTF 2.0 with the body, skeleton, garment and frames", "[pipeline][demo][validator][quick_demo]") {
  const fs::path& out = quick_demo();
  const json r = test::read_json(out / "report.json");
  const test::GltfValidation v = test::validate_gltf_file(out / "animation.glb");
  if (v.ran) {
    INFO(v.output);
    REQUIRE(v.exit_code == 0);
    CHECK(v.report.at("issues").at("numErrors") == 0);
    CHECK(v.report.at("info").at("hasSkins") == true);
    CHECK(v.report.at("info").at("hasMorphTargets") == true);
  }
  tinygltf::Model m;
  test::load_glb(read_file_to_string(out / "animation.glb"), m);
  const int joints = r.at("rig").at("joints");
  REQUIRE(m.skins.size() == 1);
  CHECK(static_cast<int>(m.skins[0].joints.size()) == joints);
  REQUIRE(m.meshes.size() == 2);  // body and shirt
  CHECK(static_cast<int>(m.nodes.size()) == joints + 2);
  REQUIRE(m.animations.size() == 1);
  // The shirt has one morph target per baked frame, as the report says.
  const int morphs = r.at("glb").at("morph_frames");
  CHECK(morphs >= 2);
  // At the rate asked (the motion's 10 fps, glb_fps 10: every frame), not
  // half of it; and what part of the motion the file holds is said.
  const json& glb = r.at("glb");
  CHECK(glb.at("fps").get<double>() == Approx(glb.at("fps_requested").get<double>()).epsilon(0.02));
  const double covered = glb.at("covers_s")[1].get<double>(), motion = glb.at("motion_duration_s").get<double>();
  CHECK(covered <= motion + 1e-9);
  // A note only when the frame limit cut the motion short (the quick demo's
  // 2 s at 10 fps is 21 frames, its limit 20).
  CHECK(glb.at("morph_frames") == 20);
  CHECK(glb.contains("note"));
  CHECK(covered + 1e-9 < motion);
  bool found = false;
  for (const tinygltf::Mesh& mesh : m.meshes)
    if (!mesh.primitives.empty() && !mesh.primitives[0].targets.empty()) {
      CHECK(static_cast<int>(mesh.primitives[0].targets.size()) == morphs);
      found = true;
    }
  CHECK(found);
  // The body's vertex count is the reshaped body's.
  const int body_vertices = r.at("inputs").at("body").at("vertices");
  bool body_found = false;
  for (const tinygltf::Mesh& mesh : m.meshes)
    if (!mesh.primitives.empty() && mesh.primitives[0].attributes.count("JOINTS_0")) {
      CHECK(m.accessors[mesh.primitives[0].attributes.at("POSITION")].count == static_cast<std::size_t>(body_vertices));
      body_found = true;
    }
  CHECK(body_found);
}

TEST_CASE("Demo: every value report.html shows exists in report.json", "[pipeline][demo][quick_demo]") {
  const fs::path& out = quick_demo();
  const json r = test::read_json(out / "report.json");
  int plots = 0;
  const std::set<std::string> shown = test::check_report_html_fields(r, read_file_to_string(out / "report.html"), &plots);
  // Inside vertices, intersecting pairs and minimum clearance over time.
  CHECK(plots >= 3);
  CHECK(shown.count("/verdict/all_clean") == 1);
  CHECK(shown.count("/timings/total_ms") == 1);
  // And nothing of the JSON is left off the page (pictures are shown as
  // pictures), except the frames' and intervals' full records, which the
  // page sums up in its per-frame table (below) and leaves to report.json.
  const json flat = r.flatten();
  for (auto it = flat.begin(); it != flat.end(); ++it) {
    const std::string& key = it.key();
    if (key.size() > 6 && key.compare(key.size() - 6, 6, "/image") == 0) continue;
    if (key.rfind("/frames/", 0) == 0 || key.rfind("/intervals/", 0) == 0) continue;
    if (r.at(json::json_pointer(key)).is_structured()) continue;  // an empty list or object: nothing to show
    INFO(key);
    CHECK(shown.count(key) == 1);
  }
  // The per-frame table: every frame's counts, final and raw.
  for (std::size_t k = 0; k < r.at("frames").size(); ++k)
    for (const char* field : {"frame", "time", "inside_vertices", "intersecting_pairs", "raw/inside_vertices",
                              "raw/intersecting_pairs"}) {
      const std::string key = "/frames/" + std::to_string(k) + "/" + field;
      INFO(key);
      CHECK(shown.count(key) == 1);
    }
}

TEST_CASE("Demo: rerunning with the written configuration gives the same bytes", "[pipeline][demo][quick_demo]") {
  const fs::path& out = quick_demo();
  test::ScratchDir dir;
  const fs::path again = dir / "again";
  const test::CommandResult r =
      test::run_tryon({"animate", "--config", (out / "config.json").string(), "--out", again.string(), "--no-fail"});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  for (const char* f : {"config.json", "animation.glb", "rest.png", "strip.png"}) {
    INFO(f);
    CHECK(read_file_to_string(out / f) == read_file_to_string(again / f));
  }
  // report.json: the same, timings aside.
  json a = test::read_json(out / "report.json"), b = test::read_json(again / "report.json");
  a.erase("timings");
  b.erase("timings");
  CHECK(a == b);
  // The written configuration is an output of the folder: a run that reads
  // it may not write into that folder (it would overwrite its input).
  const test::CommandResult onto =
      test::run_tryon({"animate", "--config", (again / "config.json").string(), "--out", again.string(), "--no-fail"});
  CHECK(onto.exit_code == 1);
  CHECK_THAT(onto.output, Catch::Contains("is also the input --config"));
  // Once more into the same folder, from a copy of the configuration: the rig
  // now comes from the cache, and nothing but the timings may change.
  fs::copy_file(again / "config.json", dir / "config.json");
  const test::CommandResult cached =
      test::run_tryon({"animate", "--config", (dir / "config.json").string(), "--out", again.string(), "--no-fail"});
  REQUIRE(cached.exit_code == 0);
  json c = test::read_json(again / "report.json");
  CHECK(c.at("timings").at("rig_from_cache") == true);
  // So do the refits and the bindings (one per garment), and the report is still the same.
  REQUIRE(c.at("fit").size() > 0);
  CHECK(c.at("timings").at("refits_from_cache") == c.at("fit").size());
  CHECK(c.at("timings").at("bindings_from_cache") == c.at("bind").size());
  c.erase("timings");
  CHECK(c == a);
}

TEST_CASE("Animate: bad input is refused before anything is written", "[pipeline][animate]") {
  test::ScratchDir dir;
  test::write_text(dir / "params.json", R"({"height": -1.0})");
  const test::CommandResult r = test::run_tryon(
      {"animate", "--reshape", (dir / "params.json").string(), "--out", (dir / "out").string()});
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("height"));
  CHECK_FALSE(fs::exists(dir / "out"));
  test::write_text(dir / "config.json", R"({"motion": {"fsp": 30}})");
  const test::CommandResult c = test::run_tryon({"animate", "--config", (dir / "config.json").string(), "--out", (dir / "out").string()});
  CHECK(c.exit_code == 1);
  CHECK_THAT(c.output, Catch::Contains("/motion/fsp is not a known key"));
  CHECK_FALSE(fs::exists(dir / "out"));
  const test::CommandResult m = test::run_tryon({"animate", "--motion", (dir / "missing.bvh").string(), "--out", (dir / "out").string()});
  CHECK(m.exit_code == 1);
  CHECK_THAT(m.output, Catch::Contains("missing.bvh"));
  // A body read in another unit than metres (a 17 nm or a 175,000 km person).
  REQUIRE(test::run_tryon({"generate", "--body", (dir / "body.obj").string(), "--faces", "2000", "--garment", "shirt",
                           "--garment-out", (dir / "shirt.obj").string()})
              .exit_code == 0);
  for (const char* scale : {"1e-8", "1e8"}) {
    INFO(scale);
    const test::CommandResult u =
        test::run_tryon({"animate", "--body", (dir / "body.obj").string(), "--garment", (dir / "shirt.obj").string(),
                         "--scale", scale, "--garment-scale", scale, "--out", (dir / "out").string()});
    CHECK(u.exit_code == 1);
    CHECK_THAT(u.output, Catch::Contains("body.obj: the body's bounding box is") &&
                             Catch::Contains("not a person in metres"));
    CHECK_FALSE(fs::exists(dir / "out"));
  }
}

TEST_CASE("Animate: a reused output folder keeps no file of an earlier run that this run does not write",
          "[pipeline][animate][quick_demo]") {
  const fs::path& out = quick_demo();
  test::ScratchDir dir;
  const fs::path reused = dir / "reused";
  fs::copy(out, reused, fs::copy_options::recursive);
  // An earlier run that wrote a ninth worst frame, and a file of the user's.
  json earlier = test::read_json(reused / "report.json");
  earlier["outputs"].push_back("worst_9.png");
  test::write_text(reused / "report.json", earlier.dump(2));
  fs::copy_file(reused / "rest.png", reused / "worst_9.png");
  test::write_text(reused / "notes.txt", "mine");
  test::write_text(reused / "worst_case.png", "mine too");  // like ours, but not a name of ours
  fs::copy_file(out / "config.json", dir / "config.json");
  const test::CommandResult r =
      test::run_tryon({"-q", "animate", "--config", (dir / "config.json").string(), "--out", reused.string(), "--no-fail"});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_FALSE(fs::exists(reused / "worst_9.png"));
  CHECK(fs::exists(reused / "notes.txt"));
  CHECK(fs::exists(reused / "worst_case.png"));
  // Every output the report lists exists.
  for (const json& name : test::read_json(reused / "report.json").at("outputs")) {
    INFO(name);
    CHECK(fs::exists(reused / name.get<std::string>()));
  }
}

TEST_CASE("Animate: a refit template of another topology than the body is refused with both counts, before any work",
          "[pipeline][animate][makehuman]") {
  const auto mh_body = test::makehuman_body();
  if (!mh_body) return;
  TRYON_REQUIRE_DATA(mh, "makehuman");
  test::ScratchDir dir;
  io::write_mesh(dir / "template.obj", *mh_body);
  test::place_makehuman_garment("male_casualsuit01", dir / "suit.obj", 0.1);
  // Another mesh (the generated mannequin) as the body: not a reshaped copy of the template.
  REQUIRE(test::run_tryon({"generate", "--body", (dir / "other.obj").string()}).exit_code == 0);
  const auto r = test::run_tryon({"animate", "--body", (dir / "other.obj").string(), "--refit-template",
                                  (dir / "template.obj").string(), "--garment", (dir / "suit.obj").string(), "--out",
                                  (dir / "out").string()});
  INFO(r.output);
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("but the refit template") &&
                           Catch::Contains(std::to_string(mh_body->num_vertices())) &&
                           Catch::Contains("of their template's topology"));
  CHECK_FALSE(fs::exists(dir / "out" / "report.json"));

  // A reshaped copy (girths 4% wider): refitted from the template, both measured in the report.
  TriangleMesh wider = *mh_body;
  wider.V.col(0) *= 1.04;
  wider.V.col(2) *= 1.04;
  io::write_mesh(dir / "wider.obj", wider);
  TRYON_REQUIRE_DATA(pose, "makehuman/poses/standing01.bvh");
  const auto ok = test::run_tryon({"animate", "--body", (dir / "wider.obj").string(), "--refit-template",
                                   (dir / "template.obj").string(), "--garment", (dir / "suit.obj").string(),
                                   "--motion", pose.string(), "--no-video", "--no-glb", "--no-fail", "--out",
                                   (dir / "ok").string()});
  INFO(ok.output);
  REQUIRE(ok.exit_code == 0);
  const json report = test::read_json(dir / "ok" / "report.json");
  const json& p = report["parameters"];
  REQUIRE(p["template"].is_object());
  REQUIRE(p["body"].is_object());
  CHECK(p["body"]["waist_girth"].get<double>() > 1.02 * p["template"]["waist_girth"].get<double>());
  CHECK(std::abs(p["body"]["height"].get<double>() - p["template"]["height"].get<double>()) < 0.01);
  CHECK(report["config"]["refit"]["template"].get<std::string>().find("template.obj") != std::string::npos);
  CHECK(report["fit"].size() == 1);
  // The garment, placed on the template, is inside it in places (MakeHuman hides the skin under clothes).
  CHECK(report["fit"][0]["inside_template"].get<int>() > 0);
  CHECK(report["motion"]["non_root_position_channels"]["reading"] == "relative");
  CHECK(report["motion"]["non_root_position_channels"]["detected"] == true);
  // The body worn is a person's shape: said in the report, no warning.
  CHECK(p["survey_deviation"]["beyond_people"] == false);
  CHECK(p["survey_deviation"]["mahalanobis"].get<double>() < 8.0);
  CHECK_THAT(ok.output, !Catch::Contains("does not have a person's shape"));
}

TEST_CASE("Animate: a body far from every survey adult is said before any work, and position channels are read as configured",
          "[pipeline][animate][makehuman]") {
  const auto mh_body = test::makehuman_body();
  if (!mh_body) return;
  TRYON_REQUIRE_DATA(mh, "makehuman");
  TRYON_REQUIRE_DATA(pose, "makehuman/poses/standing01.bvh");
  test::ScratchDir dir;
  io::write_mesh(dir / "template.obj", *mh_body);
  test::place_makehuman_garment("male_casualsuit01", dir / "suit.obj", 0.1);
  // Girths 1.35 times wider at the same height: no adult of the survey is near
  // (the skeleton still embeds).
  TriangleMesh wide = *mh_body;
  wide.V.col(0) *= 1.35;
  wide.V.col(2) *= 1.35;
  io::write_mesh(dir / "wide.obj", wide);
  // Read as absolute, MakeHuman's pose file puts every joint on its parent
  // (its position channels hold 0): the reading asked for is the one used.
  std::ofstream(dir / "config.json") << R"({"motion": {"position_channels": "absolute"}})";
  const auto r = test::run_tryon({"animate", "--config", (dir / "config.json").string(), "--body",
                                  (dir / "wide.obj").string(), "--refit-template", (dir / "template.obj").string(),
                                  "--garment", (dir / "suit.obj").string(), "--motion", pose.string(), "--no-video",
                                  "--no-glb", "--no-fail", "--out", (dir / "out").string()});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output, Catch::Contains("wide.obj (refitted from ") && Catch::Contains("does not have a person's shape"));
  // Said before the refit's own lines.
  CHECK(r.output.find("does not have a person's shape") < r.output.find("refit: "));
  const json report = test::read_json(dir / "out" / "report.json");
  const json& d = report["parameters"]["survey_deviation"];
  CHECK(d["beyond_people"] == true);
  CHECK(d["mahalanobis"].get<double>() > 8.0);
  CHECK(report["config"]["motion"]["position_channels"] == "absolute");
  CHECK(report["motion"]["non_root_position_channels"]["reading"] == "absolute");
  CHECK(report["motion"]["non_root_position_channels"]["detected"] == false);
}
