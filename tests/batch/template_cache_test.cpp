// Templates built once per run (docs/batch.md, "Templates built once"): the
// workers of a run share RUN_DIR/cache/templates, and a job gives the same
// result whether its templates were built in its process or read back.
#include "batch/batch_test_support.h"

#include "tryon/batch/manifest.h"
#include "tryon/batch/runner.h"
#include "tryon/core/atomic_file.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <map>

using namespace tryon;
namespace fs = std::filesystem;

namespace {

// Two generated bodies in a generated shirt and a generated suit (two
// pieces in one template file), small meshes, rest pose only.
fs::path write_generated_batch(const test::ScratchDir& dir) {
  test::write_text(dir / "w.bvh", test::short_clip_bvh(3, 10));
  test::write_text(dir / "m.json", R"({"name": "generated",
    "bodies": [{"id": "default", "faces": 4000}, {"id": "tall", "parameters": {"height": 1.8}, "faces": 4000}],
    "garments": [{"id": "shirt", "type": "shirt", "faces": 2000}, {"id": "suit", "type": "suit", "faces": 3000}],
    "motions": [{"id": "w", "file": "w.bvh"}], "pipeline": {"executor": "rest-pose"}})");
  return dir / "m.json";
}

std::map<std::string, std::string> results_of(const fs::path& run) {
  std::map<std::string, std::string> out;
  for (const batch::JobSpec& s : batch::read_plan(run).jobs) out[s.id] = read_file_to_string(batch::result_path(run, s.id));
  return out;
}

}  // namespace

TEST_CASE("a run's workers share its template cache, and a template read back gives the same results as one built",
          "[batch][templates]") {
  test::ScratchDir dir;
  const fs::path manifest = write_generated_batch(dir);
  const batch::Plan plan = batch::plan_jobs(manifest);
  for (const char* name : {"built", "read", "repaired"}) batch::write_plan(plan, dir / name);

  REQUIRE(batch::run_batch(dir / "built", test::cli_workers(2)).ran == 4);
  const fs::path templates = dir / "built" / "cache" / "templates";
  const fs::path body = templates / "body-v1-f4000.tpl";
  fs::path shirt;  // garment-v1-shirt-e<the ease's bits>-f2000.tpl
  for (const auto& e : fs::directory_iterator(templates))
    if (e.path().filename().string().rfind("garment-v1-shirt-e", 0) == 0 && e.path().extension() == ".tpl") shirt = e.path();
  CAPTURE(shirt);
  REQUIRE_THAT(shirt.filename().string(), Catch::EndsWith("-f2000.tpl"));
  REQUIRE(fs::is_regular_file(body));
  REQUIRE(fs::is_regular_file(shirt));
  int suits = 0;
  for (const auto& e : fs::directory_iterator(templates))
    suits += e.path().filename().string().rfind("garment-v1-suit-e", 0) == 0 && e.path().extension() == ".tpl";
  REQUIRE(suits == 1);
  const auto built = results_of(dir / "built");
  for (const auto& [id, text] : built) REQUIRE_THAT(text, Catch::Contains("\"status\": \"clean\""));

  // Another run with these templates in its cache reads them (the files are
  // not written again) and gives the same bytes.
  fs::create_directories(dir / "read" / "cache");
  fs::copy(templates, dir / "read" / "cache" / "templates");
  const auto written = fs::last_write_time(dir / "read" / "cache" / "templates" / shirt.filename());
  REQUIRE(batch::run_batch(dir / "read", test::cli_workers(1)).ran == 4);
  REQUIRE(fs::last_write_time(dir / "read" / "cache" / "templates" / shirt.filename()) == written);
  REQUIRE(results_of(dir / "read") == built);

  // A damaged template (a crash of an older writer) is built again and replaced.
  fs::create_directories(dir / "repaired" / "cache");
  fs::copy(templates, dir / "repaired" / "cache" / "templates");
  const fs::path damaged = dir / "repaired" / "cache" / "templates" / shirt.filename();
  const std::string good = read_file_to_string(shirt);
  test::write_text(damaged, good.substr(0, good.size() / 2));
  REQUIRE(batch::run_batch(dir / "repaired", test::cli_workers(1)).ran == 4);
  REQUIRE(read_file_to_string(damaged) == good);
  REQUIRE(results_of(dir / "repaired") == built);

  // The cache is what a job reads: a 5,000-face template put under the
  // 4,000-face name makes the jobs' bodies that template's.
  test::ScratchDir other;
  test::write_text(other / "w.bvh", test::short_clip_bvh(3, 10));
  test::write_text(other / "m.json", R"({"bodies": [{"id": "b", "faces": 5000}],
    "garments": [{"id": "shirt", "type": "shirt", "faces": 2000}], "motions": [{"id": "w", "file": "w.bvh"}],
    "pipeline": {"executor": "rest-pose"}})");
  batch::write_plan(batch::plan_jobs(other / "m.json"), other / "run");
  REQUIRE(batch::run_batch(other / "run", test::cli_workers(1)).ran == 1);
  batch::write_plan(plan, dir / "swapped");
  fs::create_directories(dir / "swapped" / "cache" / "templates");
  fs::copy_file(other / "run" / "cache" / "templates" / "body-v1-f5000.tpl",
                dir / "swapped" / "cache" / "templates" / "body-v1-f4000.tpl");
  REQUIRE(batch::run_batch(dir / "swapped", test::cli_workers(1)).ran == 4);
  const batch::JobSpec first = batch::read_plan(dir / "swapped").jobs[0];
  const nlohmann::json swapped = nlohmann::json::parse(read_file_to_string(batch::result_path(dir / "swapped", first.id)));
  const nlohmann::json original = nlohmann::json::parse(built.at(first.id));
  CAPTURE(swapped["fit"]["body.faces"], original["fit"]["body.faces"]);
  REQUIRE(std::abs(swapped["fit"]["body.faces"].get<double>() - 5000) <= 100);
  REQUIRE(std::abs(original["fit"]["body.faces"].get<double>() - 4000) <= 80);
}
