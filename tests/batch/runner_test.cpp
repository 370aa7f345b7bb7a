#include "batch/batch_test_support.h"

#include "tryon/batch/manifest.h"
#include "tryon/batch/report.h"
#include "tryon/batch/runner.h"
#include "tryon/core/atomic_file.h"
#include "tryon/core/checksum.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <map>
#include <random>
#include <sstream>
#include <thread>

using namespace tryon;
namespace fs = std::filesystem;

TEST_CASE("shards are K/N with 0 <= K < N", "[batch][runner]") {
  REQUIRE(batch::parse_shard("2/5").index == 2);
  REQUIRE(batch::parse_shard("2/5").count == 5);
  for (const char* bad : {"5/5", "-1/3", "1", "a/b", "1/0", "1/2x"})
    REQUIRE_THROWS_AS(batch::parse_shard(bad), InvalidInput);
}

TEST_CASE("run_job records an executor's exception as a failed result and never runs a done job again",
          "[batch][runner]") {
  test::ScratchDir dir;
  const fs::path run = test::planned_spheres(dir, "run");
  const batch::Plan plan = batch::read_plan(run);
  const std::string id = plan.jobs[3].id;
  int calls = 0;
  const batch::JobExecutor throwing = [&](const batch::JobSpec& s, batch::JobTimings&,
                                           const batch::JobContext&) -> batch::JobResult {
    ++calls;
    throw InvalidInput(s.body.file + ": bad mesh");
  };
  REQUIRE(batch::run_job(run, id, throwing, "throwing"));
  const batch::JobResult r = batch::job_result_from_json(read_file_to_string(batch::result_path(run, id)), id);
  REQUIRE(r.status == batch::JobStatus::Failed);
  REQUIRE(r.error == plan.jobs[3].body.file + ": bad mesh");
  REQUIRE(r.executor == "throwing");
  REQUIRE(fs::exists(batch::timings_path(run, id)));
  REQUIRE_FALSE(batch::run_job(run, id, throwing, "throwing"));
  REQUIRE(calls == 1);
  // An executor answering for another job is an error of the executor, recorded as such.
  const batch::JobExecutor wrong = [](const batch::JobSpec&, batch::JobTimings&, const batch::JobContext&) {
    batch::JobResult x;
    x.job_id = "someone-else";
    return x;
  };
  REQUIRE(batch::run_job(run, plan.jobs[4].id, wrong, "wrong"));
  const batch::JobResult w =
      batch::job_result_from_json(read_file_to_string(batch::result_path(run, plan.jobs[4].id)), "w");
  REQUIRE(w.status == batch::JobStatus::Failed);
  REQUIRE_THROWS_AS(batch::run_job(run, "nosuchjob", throwing, "x"), InvalidInput);
  // A result that would not read back (NaN is written as null) or does not
  // check is stored as a failure saying why, never as it is.
  const batch::JobExecutor not_finite = [](const batch::JobSpec& s, batch::JobTimings&, const batch::JobContext&) {
    batch::JobResult x;
    x.job_id = s.id;
    x.status = batch::JobStatus::Clean;
    x.motion_frames = s.motion.frames();
    batch::FrameVerdict v;
    v.garment = s.garments.items.at(0).name;
    v.status = verify::FrameStatus::Clean;
    x.verdicts.push_back(v);
    x.fit.emplace_back("shirt.min_ease", std::nan(""));
    return x;
  };
  REQUIRE(batch::run_job(run, plan.jobs[5].id, not_finite, "nan"));
  const batch::StoredResult n = batch::read_stored_result(run, plan.jobs[5]);
  REQUIRE(n.state == batch::StoredResult::State::Valid);
  REQUIRE(n.result->status == batch::JobStatus::Failed);
  REQUIRE_THAT(n.result->error, Catch::Contains("its result cannot be stored as it is"));
  const batch::JobExecutor lying = [&](const batch::JobSpec& s, batch::JobTimings& t, const batch::JobContext& c) {
    batch::JobResult x = not_finite(s, t, c);
    x.fit.clear();
    x.verdicts[0].inside_vertices = 2;  // a clean verdict with a violation
    return x;
  };
  REQUIRE(batch::run_job(run, plan.jobs[6].id, lying, "lying"));
  const batch::StoredResult l = batch::read_stored_result(run, plan.jobs[6]);
  REQUIRE(l.result->status == batch::JobStatus::Failed);
  REQUIRE_THAT(l.result->error, Catch::Contains("verdict 0 is clean with violations"));
}

TEST_CASE("a crashing worker fails its job, a killed worker leaves it for the next run", "[batch][runner]") {
  test::ScratchDir dir;
  const fs::path run = test::planned_spheres(dir, "run");
  batch::RunOptions o;
  o.jobs = 2;
  o.shard = {0, 8};  // jobs 0 and 8
  o.worker = "/bin/sh";
  o.worker_args = {"-c", "read id; kill -TERM $$", "sh"};
  batch::RunSummary s = batch::run_batch(run, o);
  REQUIRE(s.selected == 2);
  REQUIRE(s.interrupted == 2);
  REQUIRE(test::count_results(run) == 0);
  o.worker_args = {"-c", "read id; kill -SEGV $$", "sh"};
  s = batch::run_batch(run, o);
  REQUIRE(s.ran == 2);
  REQUIRE(s.failed == 2);
  const batch::Plan plan = batch::read_plan(run);
  const batch::JobResult r =
      batch::job_result_from_json(read_file_to_string(batch::result_path(run, plan.jobs[8].id)), "r");
  REQUIRE(r.status == batch::JobStatus::Failed);
  REQUIRE_THAT(r.error, Catch::Contains("worker crashed with signal 11"));
  // Done jobs are not started again.
  s = batch::run_batch(run, o);
  REQUIRE(s.already_done == 2);
  REQUIRE(s.ran == 0);
}

TEST_CASE("killed with SIGKILL three times and resumed, a batch reports exactly what an uninterrupted run does",
          "[batch][runner][kill]") {
  test::ScratchDir dir;
  // Reference: sharded in two, one worker each, 2 TBB threads per job.
  const fs::path ref = test::planned_spheres(dir, "reference");
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < 2; ++k) {
    batch::RunOptions o = test::cli_workers(1);
    o.shard = {k, 2};
    o.threads_per_job = 2;
    const batch::RunSummary s = batch::run_batch(ref, o);
    REQUIRE(s.ran == 8);
    REQUIRE(s.failed == 0);
  }
  const double reference_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const batch::ReportSummary ref_summary = batch::write_batch_report(ref);
  REQUIRE(ref_summary.jobs == 16);
  REQUIRE(ref_summary.penetrating == 2);  // tight inside body_3, both motions
  REQUIRE(ref_summary.clean == 14);

  // The same plan run as one `tryon batch run --jobs 2`, SIGKILLed at seeded
  // random moments: run k is killed a random 0-20 ms after the k-th of three
  // random progress marks (2 to 12 results on disk) is reached, so every kill falls
  // inside a run, usually inside jobs, however fast the machine is.
  const fs::path run = test::planned_spheres(dir, "killed");
  std::mt19937_64 rng(20261213);
  std::vector<int> marks;
  while (marks.size() < 3) {
    const int m = 2 + static_cast<int>(rng() % 11);  // [2, 12]
    if (std::find(marks.begin(), marks.end(), m) == marks.end()) marks.push_back(m);
  }
  std::sort(marks.begin(), marks.end());
  int killed_mid_run = 0;
  for (int kill = 0; kill < 3; ++kill) {
    const pid_t pid = test::spawn_tryon({"batch", "run", run.string(), "--jobs", "2"}, dir / "killed.log");
    int status = 0;
    bool exited = false;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(60 + 10 * reference_s);
    while (!exited && test::count_results(run) < marks[kill] && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      exited = ::waitpid(pid, &status, WNOHANG) == pid;
    }
    if (!exited) std::this_thread::sleep_for(std::chrono::microseconds(rng() % 20000));
    if (!exited && ::waitpid(pid, &status, WNOHANG) == 0) {
      ++killed_mid_run;
      REQUIRE(::kill(pid, SIGKILL) == 0);
      REQUIRE(::waitpid(pid, &status, 0) == pid);
      REQUIRE(WIFSIGNALED(status));
    }
  }
  const int done_before_last = test::count_results(run);
  CAPTURE(marks, done_before_last);
  REQUIRE(killed_mid_run == 3);
  REQUIRE(done_before_last < 16);
  const test::CommandResult last = test::run_tryon({"batch", "run", run.string(), "--jobs", "2"});
  INFO(last.output);
  REQUIRE(last.exit_code == 0);
  REQUIRE(test::count_results(run) == 16);

  // None done twice: each job's completion is journalled at most once (a
  // kill between the result's rename and the journal line leaves none).
  std::map<std::string, int> done;
  std::istringstream journal(read_file_to_string(run / "journal.log"));
  for (std::string line; std::getline(journal, line);)
    if (line.rfind("done ", 0) == 0) ++done[line.substr(5, 16)];
  for (const auto& [id, n] : done) REQUIRE(n == 1);

  const batch::ReportSummary summary = batch::write_batch_report(run);
  REQUIRE(summary.exit_code == 3);
  for (const char* f : {"report.json", "junit.xml"})
    REQUIRE(read_file_to_string(run / f) == read_file_to_string(ref / f));
  REQUIRE(batch::html_without_timings(read_file_to_string(run / "report.html")) ==
          batch::html_without_timings(read_file_to_string(ref / "report.html")));
  for (const batch::JobSpec& s : batch::read_plan(run).jobs)
    REQUIRE(read_file_to_string(batch::result_path(run, s.id)) == read_file_to_string(batch::result_path(ref, s.id)));
  // No temporary left behind in the results.
  for (const auto& e : fs::directory_iterator(run / "results")) REQUIRE(e.path().filename().string()[0] != '.');
  // The penetrating jobs' pictures: in place, as their results say, the same
  // bytes as the uninterrupted run's, and no temporary beside them.
  int pictures = 0;
  for (const batch::JobSpec& s : batch::read_plan(run).jobs) {
    const batch::JobResult r =
        batch::job_result_from_json(read_file_to_string(batch::result_path(run, s.id)), s.id);
    REQUIRE(r.pictures.size() == (r.status == batch::JobStatus::Penetrating ? 1u : 0u));
    for (const batch::JobPicture& p : r.pictures) {
      ++pictures;
      REQUIRE(file_sha256(run / p.file) == p.sha256);
      REQUIRE(read_file_to_string(run / p.file) == read_file_to_string(ref / p.file));
    }
  }
  REQUIRE(pictures == 2);
  for (const auto& e : fs::directory_iterator(run / "pictures")) REQUIRE(e.path().filename().string()[0] != '.');
}
