#include "batch/batch_test_support.h"

#include "tryon/batch/manifest.h"
#include "tryon/batch/report.h"
#include "tryon/batch/runner.h"
#include "tryon/core/atomic_file.h"
#include "tryon/core/checksum.h"
#include "tryon/render/image.h"
#include "tryon/report/html.h"

using namespace tryon;
namespace fs = std::filesystem;

namespace {

// A result as an executor would give it for `spec`: consistent with the spec
// (job id, spec checksum, selected frames, its garment) and with itself.
batch::JobResult result_of(const batch::JobSpec& spec, batch::JobStatus status) {
  batch::JobResult r;
  r.job_id = spec.id;
  r.job_spec_sha256 = batch::job_spec_sha256(spec);
  r.executor = "test";
  r.status = status;
  r.motion_frames = spec.motion.frames();
  if (status == batch::JobStatus::Failed) r.error = "bad <mesh> & co";
  // The rest pose of every garment, clean.
  for (const batch::GarmentItem& g : spec.garments.items)
    if (status != batch::JobStatus::Failed) {
      batch::FrameVerdict rest;
      rest.garment = g.name;
      rest.status = verify::FrameStatus::Clean;
      r.verdicts.push_back(rest);
    }
  if (status == batch::JobStatus::Penetrating) {
    batch::FrameVerdict v;
    v.frame = spec.motion.frames().at(1);
    v.garment = spec.garments.items.at(0).name;
    v.status = verify::FrameStatus::Penetrating;
    v.intersecting_pairs = 4;
    v.inside_vertices = 2;
    v.max_depth = 0.003;
    r.verdicts.push_back(v);
    batch::Violation w;
    w.frame = v.frame;
    w.garment = v.garment;
    w.kind = "inside_vertex";
    w.element = 12;
    w.depth = 0.003;
    r.worst.push_back(w);
  }
  return r;
}

void write_result(const fs::path& run, const batch::JobSpec& spec, batch::JobStatus status) {
  write_file_atomically(batch::result_path(run, spec.id), batch::job_result_to_json(result_of(spec, status)));
}

}  // namespace

TEST_CASE("the report's exit code is 0 all clean, 3 any violation, 4 any failed or missing", "[batch][report]") {
  test::ScratchDir dir;
  const fs::path run = dir / "run";
  batch::write_plan(batch::plan_jobs(test::write_sphere_batch(dir.path())), run);
  const batch::Plan plan = batch::read_plan(run);
  batch::ReportSummary s = batch::write_batch_report(run);
  REQUIRE(s.missing == 16);
  REQUIRE(s.exit_code == 4);
  for (const batch::JobSpec& j : plan.jobs) write_result(run, j, batch::JobStatus::Clean);
  REQUIRE(batch::write_batch_report(run).exit_code == 0);
  write_result(run, plan.jobs[5], batch::JobStatus::Penetrating);
  s = batch::write_batch_report(run);
  REQUIRE(s.exit_code == 3);
  REQUIRE(s.penetrating == 1);
  const nlohmann::json j = test::read_json(run / "report.json");
  REQUIRE(j["worst_cases"].size() == 1);
  REQUIRE(j["worst_cases"][0]["job"] == plan.jobs[5].id);
  REQUIRE(j["jobs"][5]["status"] == "penetrating");
  write_result(run, plan.jobs[6], batch::JobStatus::Failed);
  s = batch::write_batch_report(run);
  REQUIRE(s.exit_code == 4);
  const std::string junit = read_file_to_string(run / "junit.xml");
  REQUIRE_THAT(junit, Catch::Contains("tests=\"16\" failures=\"1\" errors=\"1\""));
  REQUIRE_THAT(junit, Catch::Contains("failed: bad &lt;mesh&gt; &amp; co"));
  // One test case per job.
  std::size_t cases = 0;
  for (auto p = junit.find("<testcase"); p != std::string::npos; p = junit.find("<testcase", p + 1)) ++cases;
  REQUIRE(cases == 16);
  const std::string html = read_file_to_string(run / "report.html");
  REQUIRE_THAT(html, Catch::Contains("<h3>motion wave</h3>"));
  REQUIRE_THAT(html, Catch::Contains(">penetrating</td>"));
  REQUIRE_THAT(html, Catch::Contains("bad &lt;mesh&gt; &amp; co"));
}

TEST_CASE("html_without_timings cuts exactly the timings section", "[batch][report]") {
  REQUIRE(batch::html_without_timings("a<!-- timings:begin -->x\ny<!-- timings:end -->b") == "ab");
  REQUIRE(batch::html_without_timings("no section") == "no section");
}

TEST_CASE("the worst cases show the jobs' pictures, and say when one is missing or changed", "[batch][report]") {
  test::ScratchDir dir;
  const fs::path run = dir / "run";
  batch::write_plan(batch::plan_jobs(test::write_sphere_batch(dir.path())), run);
  const batch::Plan plan = batch::read_plan(run);
  for (std::size_t k = 0; k < plan.jobs.size(); ++k)
    write_result(run, plan.jobs[k], k < 2 ? batch::JobStatus::Penetrating : batch::JobStatus::Clean);
  // Jobs 0 and 1 drew pictures; job 1's file is not where its result says.
  for (int k = 0; k < 2; ++k) {
    batch::JobResult r = batch::job_result_from_json(read_file_to_string(batch::result_path(run, plan.jobs[k].id)), "r");
    // Job 0's picture is a PNG (embedded in the page), job 1's is missing.
    const std::string png = render::encode_png(render::Image(4, 3, 200, 30, 30));
    r.pictures = {{"pictures/" + r.job_id + ".png", "vertex 12 <inside>", sha256_hex(png), ""}};
    if (k == 0) {
      fs::create_directories(run / "pictures");
      write_file_atomically(run / r.pictures[0].file, png);
    }
    write_file_atomically(batch::result_path(run, r.job_id), batch::job_result_to_json(r));
  }
  batch::write_batch_report(run);
  const std::string html = read_file_to_string(run / "report.html");
  const std::string shown = "pictures/" + plan.jobs[0].id + ".png";
  REQUIRE_THAT(html, Catch::Contains("<img src=\"" + report::png_data_uri(read_file_to_string(run / shown)) +
                                     "\" data-file=\"" + shown + "\""));
  REQUIRE_THAT(html, Catch::Contains("alt=\"vertex 12 &lt;inside&gt;\""));
  REQUIRE_THAT(html, Catch::Contains("missing or changed: pictures/" + plan.jobs[1].id + ".png"));
  const nlohmann::json j = test::read_json(run / "report.json");
  REQUIRE(j["jobs"][0]["picture"] == shown);
  REQUIRE(j["jobs"][1]["picture"].is_null());
  REQUIRE(j["jobs"][2]["picture"].is_null());
  // The penetrating jobs' rows give the worst depth, not a clearance, and
  // every matrix cell links to a job row that exists.
  for (int k = 0; k < 2; ++k) {
    const std::string row = html.substr(html.find("<tr id=\"job-" + plan.jobs[k].id + "\""));
    REQUIRE_THAT(row.substr(0, row.find("</tr>")), Catch::Contains(">penetrating</td>") && Catch::Contains("depth "));
  }
  std::size_t links = 0;
  for (auto at = html.find("<a href=\"#job-"); at != std::string::npos; at = html.find("<a href=\"#job-", at + 1), ++links) {
    const std::string id = html.substr(at + 10, html.find('"', at + 10) - at - 10);
    INFO(id);
    REQUIRE_THAT(html, Catch::Contains("<tr id=\"" + id + "\""));
  }
  REQUIRE(links >= plan.jobs.size());  // one per matrix cell, more from the worst cases
  // A picture changed after its job ran is not shown either.
  write_file_atomically(run / shown, std::string("edited"));
  batch::write_batch_report(run);
  REQUIRE_THAT(read_file_to_string(run / "report.html"), Catch::Contains("missing or changed: " + shown));
}
