#include "batch/batch_test_support.h"

#include "tryon/batch/report.h"
#include "tryon/core/atomic_file.h"
#include "tryon/core/mesh.h"
#include "tryon/io/mesh_io.h"

using namespace tryon;
namespace fs = std::filesystem;

TEST_CASE("tryon batch plan lists every manifest problem and creates nothing", "[batch][cli]") {
  test::ScratchDir dir;
  test::write_text(dir / "w.bvh", test::short_clip_bvh(4, 10));
  test::write_text(dir / "bad.json", R"({
  "bodies": [{"id": "a", "parameters": {"height": 0.5}}, {"id": "a"}],
  "garments": [{"id": "s", "type": "shirt", "colour": "blue"}],
  "motions": [{"id": "w", "file": "w.bvh", "first": 7}]
})");
  const test::CommandResult r = test::run_tryon({"batch", "plan", (dir / "bad.json").string(), "-o", (dir / "run").string()});
  REQUIRE(r.exit_code == 1);
  REQUIRE_THAT(r.output, Catch::Contains("4 problems in the manifest"));
  REQUIRE_THAT(r.output, Catch::Contains("bad.json:2: /bodies/0/parameters: refused: height"));
  REQUIRE_THAT(r.output, Catch::Contains("bad.json:2: /bodies/1: duplicate body id \"a\""));
  REQUIRE_THAT(r.output, Catch::Contains("bad.json:3: /garments/0/colour: unknown key"));
  REQUIRE_THAT(r.output, Catch::Contains("bad.json:4: /motions/0/first: first frame 7 is after the last 3"));
  REQUIRE_FALSE(fs::exists(dir / "run"));
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) entries += !e.path().filename().string().empty();
  REQUIRE(entries == 2);  // bad.json, w.bvh
}

TEST_CASE("tryon batch plan, run, report and slurm on a small batch", "[batch][cli]") {
  test::ScratchDir dir;
  const fs::path manifest = test::write_sphere_batch(dir.path());
  const std::string run = (dir / "run").string();
  REQUIRE(test::run_tryon({"batch", "plan", manifest.string(), "-o", run}).exit_code == 0);
  // Planning again into the same folder is a no-op.
  const test::CommandResult again = test::run_tryon({"batch", "plan", manifest.string(), "-o", run});
  REQUIRE(again.exit_code == 0);
  REQUIRE_THAT(again.output, Catch::Contains("already planned"));
  const test::CommandResult first = test::run_tryon({"batch", "run", run, "--shard", "1/4", "--jobs", "2"});
  INFO(first.output);
  REQUIRE(first.exit_code == 0);
  REQUIRE_THAT(first.output, Catch::Contains("4 jobs run by this runner (0 failed)"));
  REQUIRE(test::run_tryon({"batch", "report", run}).exit_code == 4);  // 12 jobs still missing
  const test::CommandResult all = test::run_tryon({"batch", "run", run, "-j", "2"});
  REQUIRE_THAT(all.output, Catch::Contains("12 jobs run by this runner (0 failed), 4 done before"));
  const test::CommandResult report = test::run_tryon({"batch", "report", run});
  REQUIRE(report.exit_code == 3);  // tight shell inside body_3
  for (const char* f : {"report.html", "report.json", "junit.xml", "timings.json"}) REQUIRE(fs::exists(dir / "run" / f));
  const nlohmann::json j = test::read_json(dir / "run" / "report.json");
  REQUIRE(j["summary"]["penetrating"] == 2);
  REQUIRE(j["jobs"][0]["frames"] == 4);  // wave: 0, 3, 6, 9
  REQUIRE(j["jobs"][0]["animated"] == false);
  // tryon report-html knows a batch report.json: the same page, built from the run folder.
  const fs::path page = dir / "again.html";
  const test::CommandResult html = test::run_tryon({"report-html", (dir / "run" / "report.json").string(), "-o", page.string()});
  INFO(html.output);
  REQUIRE(html.exit_code == 0);
  REQUIRE(batch::html_without_timings(read_file_to_string(page)) ==
          batch::html_without_timings(read_file_to_string(dir / "run" / "report.html")));
  // A batch report of another plan is refused: the page would come from the folder, not from it.
  nlohmann::json other = j;
  other["manifest_sha256"] = std::string(64, '0');
  write_file_atomically(dir / "run" / "other.json", other.dump(2));
  const test::CommandResult refused =
      test::run_tryon({"report-html", (dir / "run" / "other.json").string(), "-o", (dir / "other.html").string()});
  REQUIRE(refused.exit_code == 1);
  REQUIRE_THAT(refused.output, Catch::Contains("another plan"));
  REQUIRE_FALSE(fs::exists(dir / "other.html"));
  const test::CommandResult slurm = test::run_tryon({"batch", "slurm", run, "--partition", "debug", "--max-parallel", "2"});
  REQUIRE(slurm.exit_code == 0);
  const std::string script = read_file_to_string(dir / "run" / "slurm" / "batch.sbatch");
  REQUIRE_THAT(script, Catch::Contains("#SBATCH --array=0-15%2"));
  REQUIRE_THAT(script, Catch::Contains(" batch run '" + fs::absolute(run).string() + "' --shard"));
  REQUIRE(test::run_tryon({"batch", "--help"}).exit_code == 0);
  REQUIRE(test::run_tryon({"batch", "run", (dir / "nope").string()}).exit_code == 1);
}

TEST_CASE("a job whose input changed after the plan fails with its error and does not stop the others",
          "[batch][cli]") {
  test::ScratchDir dir;
  io::write_mesh(dir / "body.obj", make_icosphere(3));
  io::write_mesh(dir / "other.obj", make_icosphere(3, 0.9));
  io::write_mesh(dir / "shell.obj", make_icosphere(2, 1.2));
  test::write_text(dir / "w.bvh", test::short_clip_bvh(3, 10));
  test::write_text(dir / "m.json", R"({"bodies": [{"id": "a", "file": "body.obj"}, {"id": "b", "file": "other.obj"}],
    "garments": [{"id": "shell", "file": "shell.obj"}], "motions": [{"id": "w", "file": "w.bvh"}], "pipeline": {"executor": "rest-pose"}})");
  const std::string run = (dir / "run").string();
  REQUIRE(test::run_tryon({"batch", "plan", (dir / "m.json").string(), "-o", run}).exit_code == 0);
  const std::string planned_body = read_file_to_string(dir / "body.obj");
  test::write_text(dir / "body.obj", "v 0 0 0\n");
  // `run` exits 4 when a job failed, and says how to run it again.
  const test::CommandResult ran = test::run_tryon({"batch", "run", run});
  INFO(ran.output);
  REQUIRE(ran.exit_code == 4);
  REQUIRE_THAT(ran.output, Catch::Contains("2 jobs run by this runner (1 failed)"));
  REQUIRE_THAT(ran.output, Catch::Contains("--retry-failed"));
  const test::CommandResult report = test::run_tryon({"batch", "report", run});
  REQUIRE(report.exit_code == 4);
  nlohmann::json j = test::read_json(dir / "run" / "report.json");
  REQUIRE(j["jobs"][0]["status"] == "failed");
  REQUIRE_THAT(j["jobs"][0]["error"].get<std::string>(), Catch::Contains("body.obj: changed since the plan"));
  REQUIRE_THAT(j["jobs"][0]["error"].get<std::string>(), Catch::Contains("--retry-failed"));
  REQUIRE(j["jobs"][1]["status"] == "clean");
  // A failed job is final: running again does not redo it, and still exits 4.
  const test::CommandResult again = test::run_tryon({"batch", "run", run});
  REQUIRE(again.exit_code == 4);
  REQUIRE_THAT(again.output, Catch::Contains("0 jobs run by this runner (0 failed), 2 done before (1 failed)"));
  // The cause fixed, --retry-failed runs it again, and only it.
  test::write_text(dir / "body.obj", planned_body);
  const test::CommandResult retried = test::run_tryon({"batch", "run", run, "--retry-failed"});
  INFO(retried.output);
  REQUIRE(retried.exit_code == 0);
  REQUIRE_THAT(retried.output, Catch::Contains("1 jobs run by this runner (0 failed), 1 done before (0 failed)"));
  REQUIRE(test::run_tryon({"batch", "report", run}).exit_code == 0);
  j = test::read_json(dir / "run" / "report.json");
  REQUIRE(j["jobs"][0]["status"] == "clean");
}

TEST_CASE("the example manifest plans on the embedded default", "[batch][cli]") {
  test::ScratchDir dir;
  const test::CommandResult r = test::run_tryon(
      {"batch", "plan", std::string(TRYON_SOURCE_DIR) + "/data/examples/batch.json", "-o", (dir / "run").string()});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  REQUIRE_THAT(r.output, Catch::Contains("planned 48 jobs (8 bodies x 2 garment sets x 3 motions)"));
}
