#include "batch/batch_test_support.h"

#include "tryon/batch/manifest.h"
#include "tryon/batch/rest_pose_job.h"

using namespace tryon;

TEST_CASE("the rest-pose executor verifies a generated suit on a generated body and records the motion frames",
          "[batch][rest-pose]") {
  test::ScratchDir dir;
  test::write_text(dir / "w.bvh", test::short_clip_bvh(12, 20));
  const batch::Plan plan = batch::plan_jobs_from_text(
      R"({"bodies": [{"id": "b", "parameters": {"height": 1.8, "leg_length": 0.88}, "faces": 2000}],
          "garments": [{"id": "suit", "items": [{"type": "shirt", "faces": 1500}, {"type": "trousers", "faces": 1500,
                                                 "name": "pants"}]}],
          "motions": [{"id": "w", "file": "w.bvh", "first": 2, "step": 4}],
          "pipeline": {"verify": {"clearance_threshold": 0.001}}})",
      "m.json", dir.path());
  REQUIRE(plan.jobs.size() == 1);
  const batch::JobSpec& spec = plan.jobs[0];
  REQUIRE(batch::verify_options_of(spec).clearance_threshold == 0.001);
  batch::JobTimings timings;
  const batch::JobResult r = batch::run_rest_pose_job(spec, timings);
  REQUIRE(r.job_id == spec.id);
  REQUIRE(r.executor == "rest-pose");
  REQUIRE_FALSE(r.is_animated);
  REQUIRE(r.motion_file_frames == 12);
  REQUIRE(r.motion_frames == std::vector<int>{2, 6, 10});
  // One rest-pose verdict per garment of the set; the generated garments sit
  // at their ease (half of it at collar and waist band), outside the body.
  REQUIRE(r.verdicts.size() == 2);
  REQUIRE(r.verdicts[0].garment == "shirt");
  REQUIRE(r.verdicts[1].garment == "pants");
  for (const batch::FrameVerdict& v : r.verdicts) {
    REQUIRE(v.frame == -1);
    REQUIRE(v.status == verify::FrameStatus::Clean);
    REQUIRE(v.has_clearance);
    REQUIRE(v.min_clearance > 0.001);
  }
  REQUIRE(r.status == batch::JobStatus::Clean);
  REQUIRE(r.worst.empty());
  bool has_ease = false;
  for (const auto& [k, v] : r.fit)
    if (k == "pants.min_ease") has_ease = v > 0.005;
  REQUIRE(has_ease);
  REQUIRE(timings.stages_ms.size() == 4);
  // Deterministic: the second run (templates now cached) gives the same bytes.
  batch::JobTimings again;
  REQUIRE(batch::job_result_to_json(batch::run_rest_pose_job(spec, again)) == batch::job_result_to_json(r));
  // A motion file changed since the plan is refused.
  test::write_text(dir / "w.bvh", test::short_clip_bvh(12, 21));
  REQUIRE_THROWS_WITH(batch::run_rest_pose_job(spec, again), Catch::Contains("changed since the plan"));
}

TEST_CASE("a job's status counts the motion between frames: a penetrating interval is a penetration",
          "[batch][continuous]") {
  batch::JobResult r;
  batch::FrameVerdict clean;
  clean.frame = 0;
  clean.status = verify::FrameStatus::Clean;
  r.verdicts = {clean, clean};
  batch::finish_job_result(r);
  CHECK(r.status == batch::JobStatus::Clean);
  // Every frame clean, one interval penetrating (tunnelling between them).
  r.intervals = batch::JobResult::IntervalCounts{1, 0, 1, 0, 0};
  batch::finish_job_result(r);
  CHECK(r.status == batch::JobStatus::Penetrating);
  // An undecided interval: undecided, unless a frame is worse.
  r.intervals = batch::JobResult::IntervalCounts{1, 0, 0, 1, 0};
  batch::finish_job_result(r);
  CHECK(r.status == batch::JobStatus::Undecided);
  r.verdicts[1].status = verify::FrameStatus::TooClose;
  batch::finish_job_result(r);
  CHECK(r.status == batch::JobStatus::TooClose);
  // Unchecked intervals leave the frames' status (they are counted, never called clean).
  r.verdicts[1].status = verify::FrameStatus::Clean;
  r.intervals = batch::JobResult::IntervalCounts{0, 0, 0, 0, 1};
  batch::finish_job_result(r);
  CHECK(r.status == batch::JobStatus::Clean);
}
