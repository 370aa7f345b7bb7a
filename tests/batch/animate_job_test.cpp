#include "batch/batch_test_support.h"

#include "tryon/batch/animate_job.h"
#include "tryon/batch/manifest.h"
#include "tryon/core/checksum.h"
#include "tryon/core/errors.h"
#include "tryon/render/image.h"

#include <filesystem>

using namespace tryon;

TEST_CASE("the animate executor runs the pipeline over the planned frames of a job", "[batch][animate]") {
  test::ScratchDir dir;
  std::filesystem::copy_file(std::string(TRYON_SOURCE_DIR) + "/data/examples/wave.bvh", dir / "wave.bvh");
  const batch::Plan plan = batch::plan_jobs_from_text(
      R"({"bodies": [{"id": "b", "parameters": {"height": 1.8, "leg_length": 0.86}, "faces": 4000}],
          "garments": [{"id": "shirt", "type": "shirt", "faces": 2000}],
          "motions": [{"id": "w", "file": "wave.bvh", "first": 0, "last": 16, "step": 8}]})",
      "m.json", dir.path());
  REQUIRE(plan.jobs.size() == 1);
  const batch::JobSpec& spec = plan.jobs[0];
  batch::JobTimings timings;
  const batch::JobResult r = batch::executor_of(spec)(spec, timings, {});
  REQUIRE(r.executor == "animate");
  REQUIRE(r.is_animated);
  REQUIRE(r.motion_frames == std::vector<int>{0, 8, 16});
  // The rest pose (refitted, proven clean) and one verdict per frame.
  REQUIRE(r.verdicts.size() == 4);
  CHECK(r.verdicts[0].frame == -1);
  CHECK(r.verdicts[0].status == verify::FrameStatus::Clean);
  for (std::size_t i = 1; i < r.verdicts.size(); ++i) CHECK(r.verdicts[i].frame == r.motion_frames[i - 1]);
  // The continuous-time proof (verify.continuous auto, the default) between
  // the three frames; a penetrating interval makes the job penetrating.
  REQUIRE(r.intervals.has_value());
  CHECK(r.intervals->checked + r.intervals->unchecked == 2);
  CHECK(r.intervals->clean + r.intervals->penetrating + r.intervals->undecided == r.intervals->checked);
  const batch::JobStatus of_frames = batch::status_of_verdicts(r.verdicts);
  CHECK(r.status == (r.intervals->penetrating > 0 ? batch::JobStatus::Penetrating
                     : r.intervals->undecided > 0 && of_frames == batch::JobStatus::Clean ? batch::JobStatus::Undecided
                                                                                        : of_frames));
  // With the contact response on (the default), the raw verdict beside the final one.
  REQUIRE(r.raw.has_value());
  CHECK(r.raw->frames_clean + r.raw->frames_penetrating + r.raw->frames_undecided == 3);
  int final_not_clean = 0;
  for (std::size_t i = 1; i < r.verdicts.size(); ++i) final_not_clean += r.verdicts[i].status != verify::FrameStatus::Clean;
  CHECK(r.raw->frames_unresolved == final_not_clean);
  // Violations, if any, are the job's own frames.
  for (const batch::Violation& v : r.worst) CHECK((v.frame == -1 || v.frame == 0 || v.frame == 8 || v.frame == 16));
  // Deterministic: the same job gives the same result.
  batch::JobTimings again;
  CHECK(batch::job_result_to_json(batch::run_animate_job(spec, again)) == batch::job_result_to_json(r));
}

TEST_CASE("a penetrating animated job draws its worst violation at its frame", "[batch][animate][pictures]") {
  // Lowering the arms of a T-posed body presses the sleeves into the torso
  // (data/examples/arms_down.bvh): coat-to-mesh does not collide, and with
  // the contact handling off (the paper's method alone) nothing corrects it.
  test::ScratchDir dir;
  std::filesystem::copy_file(std::string(TRYON_SOURCE_DIR) + "/data/examples/arms_down.bvh", dir / "arms_down.bvh");
  const std::string manifest = R"({"bodies": [{"id": "b", "faces": 4000}],
          "garments": [{"id": "shirt", "type": "shirt", "faces": 2000}],
          "motions": [{"id": "a", "file": "arms_down.bvh", "first": 0, "last": 12, "step": 12}])";
  const std::string raw = R"("animate": {"rig": {"contact": "off"}, "verify": {"contact_response": "off"}})";
  const batch::Plan plan = batch::plan_jobs_from_text(manifest + R"(, "pipeline": {)" + raw + "}}", "m.json", dir.path());
  const batch::JobSpec& spec = plan.jobs[0];
  batch::JobTimings timings;
  const batch::JobResult r = batch::run_animate_job(spec, timings);
  REQUIRE(r.status == batch::JobStatus::Penetrating);
  REQUIRE(r.worst.front().frame == 12);
  REQUIRE(r.pictures.size() == 1);
  const batch::JobPicture& p = r.pictures[0];
  CHECK(p.file == "pictures/" + spec.id + ".png");
  CHECK(p.sha256 == sha256_hex(p.png));
  CHECK_THAT(p.caption, Catch::Contains("frame 12"));
  const render::Image image = render::decode_png(p.png);
  CHECK(image.width == 2 * 400 + 3 * 4);  // two 400 x 400 panels
  CHECK(image.height == 400 + 2 * 4);
  // Asked not to, the job draws nothing and its result is otherwise the same.
  const batch::Plan quiet =
      batch::plan_jobs_from_text(manifest + R"(, "pipeline": {"pictures": false, )" + raw + "}}", "m.json", dir.path());
  batch::JobResult q = batch::run_animate_job(quiet.jobs[0], timings);
  CHECK(q.pictures.empty());
  q.job_id = r.job_id;
  q.pictures = r.pictures;
  CHECK(batch::job_result_to_json(q) == batch::job_result_to_json(r));
}

TEST_CASE("the executor is chosen by the manifest and checked at plan time", "[batch][animate]") {
  test::ScratchDir dir;
  test::write_text(dir / "w.bvh", test::short_clip_bvh(4, 10));
  const std::string base = R"({"bodies": [{"id": "b"}], "garments": [{"id": "s", "type": "shirt"}],
                               "motions": [{"id": "w", "file": "w.bvh"}], "pipeline": )";
  CHECK_THROWS_AS(batch::plan_jobs_from_text(base + R"({"executor": "magic"}})", "m.json", dir.path()),
                  batch::ManifestError);
  CHECK_THROWS_WITH(batch::plan_jobs_from_text(base + R"({"animate": {"motion": {"fsp": 3}}}})", "m.json", dir.path()),
                    Catch::Contains("/motion/fsp is not a known key"));
  const batch::Plan p = batch::plan_jobs_from_text(base + R"({"executor": "rest-pose"}})", "m.json", dir.path());
  batch::JobTimings t;
  CHECK(batch::executor_of(p.jobs[0])(p.jobs[0], t, {}).executor == "rest-pose");
}
