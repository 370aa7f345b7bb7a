#include "support/test_support.h"

#include "tryon/batch/job.h"

using namespace tryon;

TEST_CASE("job specs and results survive their JSON form byte for byte", "[batch][job]") {
  batch::JobSpec s;
  s.id = "0123456789abcdef";
  s.body.id = "g-1";
  s.body.origin = "grid";
  s.body.parameters.height = 1.8123456789012345;
  s.body.seed = 7;
  s.body.faces = 4000;
  batch::GarmentItem shirt;
  shirt.name = "shirt";
  shirt.ease = 0.02;
  batch::GarmentItem file;
  file.name = "coat";
  file.kind = batch::GarmentItem::Kind::File;
  file.file = "/x/coat.obj";
  file.file_sha256 = "ab";
  file.scale = 0.1;
  file.groups = {"coat"};
  s.garments = {"outfit", {shirt, file}};
  s.motion = {"walk", "/x/walk.bvh", "cd", 2, 40, 3, 100};
  s.pipeline_json = R"({"verify":{"allow_contact":true}})";
  const std::string text = batch::job_spec_to_json(s);
  const batch::JobSpec back = batch::job_spec_from_json(text, "spec.json");
  REQUIRE(batch::job_spec_to_json(back) == text);
  REQUIRE(back.body.parameters.height == s.body.parameters.height);
  REQUIRE(back.garments.items[1].groups == std::vector<std::string>{"coat"});
  REQUIRE(back.motion.frames().size() == 13);  // 2, 5, ..., 38
  // The identity leaves paths out (moving inputs keeps the id) but not checksums.
  batch::JobSpec moved = s;
  moved.motion.file = "/elsewhere/walk.bvh";
  REQUIRE(batch::job_identity_text(moved) == batch::job_identity_text(s));
  moved.motion.file_sha256 = "ce";
  REQUIRE(batch::job_identity_text(moved) != batch::job_identity_text(s));

  batch::JobResult r;
  r.job_id = s.id;
  r.executor = "test";
  r.status = batch::JobStatus::Penetrating;
  r.motion_file_frames = 100;
  r.motion_frames = {2, 5};
  batch::FrameVerdict v;
  v.frame = 5;
  v.garment = "shirt";
  v.status = verify::FrameStatus::Penetrating;
  v.inside_vertices = 3;
  v.max_depth = 0.004;
  v.has_clearance = true;
  v.min_clearance = 1.0 / 3.0;
  r.verdicts = {v};
  batch::Violation worst;
  worst.frame = 5;
  worst.garment = "shirt";
  worst.kind = "inside_vertex";
  worst.element = 17;
  worst.y = 1.2;
  worst.depth = 0.004;
  r.worst = {worst};
  r.has_clearance = true;
  r.min_clearance = 1.0 / 3.0;
  r.fit = {{"z.first", 1.0}, {"a.second", 2.0}};  // insertion order, not sorted
  r.notes = {"note"};
  r.pictures = {{"pictures/" + s.id + ".png", "vertex 17", "ff", "PNG bytes"}};
  const std::string rt = batch::job_result_to_json(r);
  const batch::JobResult rb = batch::job_result_from_json(rt, "result.json");
  REQUIRE(batch::job_result_to_json(rb) == rt);
  // The picture's checksum travels with the result, its bytes do not.
  REQUIRE(rb.pictures.size() == 1);
  CHECK(rb.pictures[0].sha256 == "ff");
  CHECK(rb.pictures[0].png.empty());
  CHECK(rt.find("PNG bytes") == std::string::npos);
  // A picture outside the run folder's pictures/ is refused.
  std::string outside = rt;
  outside.replace(outside.find("pictures/" + s.id), 9, "../../etc");
  REQUIRE_THROWS_WITH(batch::job_result_from_json(outside, "result.json"),
                      Catch::Contains("/pictures/0/file: expected a file under pictures/"));
  REQUIRE(rb.fit.front().first == "z.first");
  REQUIRE(rb.verdicts[0].min_clearance == 1.0 / 3.0);
  // The raw verdict (no contact handling) travels too; a result without it reads as without.
  CHECK_FALSE(rb.raw.has_value());
  r.raw = batch::JobResult::RawVerdicts{1, 2, 0, 1};
  const std::string rr = batch::job_result_to_json(r);
  const batch::JobResult rrb = batch::job_result_from_json(rr, "result.json");
  REQUIRE(rrb.raw.has_value());
  CHECK(rrb.raw->frames_penetrating == 2);
  CHECK(rrb.raw->frames_unresolved == 1);
  CHECK(batch::job_result_to_json(rrb) == rr);
  // So do the continuous-time proof's interval counts.
  CHECK_FALSE(rrb.intervals.has_value());
  r.intervals = batch::JobResult::IntervalCounts{5, 3, 1, 1, 2};
  const std::string ri = batch::job_result_to_json(r);
  const batch::JobResult rib = batch::job_result_from_json(ri, "result.json");
  REQUIRE(rib.intervals.has_value());
  CHECK(rib.intervals->checked == 5);
  CHECK(rib.intervals->penetrating == 1);
  CHECK(rib.intervals->unchecked == 2);
  CHECK(batch::job_result_to_json(rib) == ri);
  REQUIRE_THROWS_WITH(batch::job_result_from_json("{\"format\": \"tryon-batch-result\"}", "r.json"),
                      Catch::Contains("r.json: : missing member \"job\""));
}

TEST_CASE("a job's status is its worst verdict", "[batch][job]") {
  using verify::FrameStatus;
  auto verdicts = [](std::initializer_list<FrameStatus> s) {
    std::vector<batch::FrameVerdict> v;
    for (FrameStatus f : s) {
      batch::FrameVerdict x;
      x.status = f;
      v.push_back(x);
    }
    return v;
  };
  REQUIRE(batch::status_of_verdicts({}) == batch::JobStatus::Clean);
  REQUIRE(batch::status_of_verdicts(verdicts({FrameStatus::Clean, FrameStatus::Clean})) == batch::JobStatus::Clean);
  REQUIRE(batch::status_of_verdicts(verdicts({FrameStatus::Undecided, FrameStatus::TooClose})) ==
          batch::JobStatus::TooClose);
  REQUIRE(batch::status_of_verdicts(verdicts({FrameStatus::TooClose, FrameStatus::Penetrating})) ==
          batch::JobStatus::Penetrating);
  REQUIRE(batch::status_of_verdicts(verdicts({FrameStatus::Clean, FrameStatus::Undecided})) ==
          batch::JobStatus::Undecided);
  for (batch::JobStatus j : {batch::JobStatus::Clean, batch::JobStatus::Failed, batch::JobStatus::TooClose})
    REQUIRE(batch::parse_job_status(batch::to_string(j)) == j);
}
