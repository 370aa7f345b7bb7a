// What a run folder holds is checked, never trusted (docs/batch.md,
// "Integrity"): results truncated by a crash, edited by hand or copied over
// another job's, job specs lost, pictures deleted; and the run's contract
// under signals and beside another runner.
#include "batch/batch_test_support.h"

#include "tryon/batch/manifest.h"
#include "tryon/batch/report.h"
#include "tryon/batch/runner.h"
#include "tryon/batch/stored_result.h"
#include "tryon/core/atomic_file.h"
#include "tryon/core/checksum.h"

#include <nlohmann/json.hpp>

#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <sstream>
#include <thread>

using namespace tryon;
namespace fs = std::filesystem;

namespace {

// The sphere batch planned and run to the end (2 workers): 14 clean jobs, 2
// penetrating ones with a picture each.
fs::path finished_spheres(const test::ScratchDir& dir, const std::string& name) {
  const fs::path run = test::planned_spheres(dir, name);
  const batch::RunSummary s = batch::run_batch(run, test::cli_workers(2));
  REQUIRE(s.ran == 16);
  REQUIRE(s.failed == 0);
  return run;
}

std::map<std::string, std::string> result_bytes(const fs::path& run) {
  std::map<std::string, std::string> out;
  for (const batch::JobSpec& s : batch::read_plan(run).jobs)
    out[s.id] = read_file_to_string(batch::result_path(run, s.id));
  return out;
}

// The index (plan order) of the first job whose result has this status.
std::size_t first_with_status(const fs::path& run, batch::JobStatus status) {
  const batch::Plan plan = batch::read_plan(run);
  for (std::size_t k = 0; k < plan.jobs.size(); ++k)
    if (batch::read_stored_result(run, plan.jobs[k]).result->status == status) return k;
  FAIL("no job with that status");
  return 0;
}

// Waits (at most a minute) until `done` holds.
template <class F>
bool eventually(F done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

int wait_exit_code(pid_t pid) {
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  REQUIRE(WIFEXITED(status));
  return WEXITSTATUS(status);
}

std::string file_or_empty(const fs::path& p) { return fs::exists(p) ? read_file_to_string(p) : std::string(); }

}  // namespace

TEST_CASE("a result truncated or emptied by a crash is missing for the report and done again by run",
          "[batch][integrity]") {
  test::ScratchDir dir;
  const fs::path run = finished_spheres(dir, "run");
  const auto before = result_bytes(run);
  const batch::ReportSummary reference = batch::write_batch_report(run);
  REQUIRE(reference.exit_code == 3);
  const batch::Plan plan = batch::read_plan(run);
  const std::string truncated = plan.jobs[3].id, emptied = plan.jobs[4].id;
  test::write_text(batch::result_path(run, truncated), before.at(truncated).substr(0, before.at(truncated).size() / 2));
  test::write_text(batch::result_path(run, emptied), "");

  const batch::ReportSummary s = batch::write_batch_report(run);
  REQUIRE(s.missing == 2);
  REQUIRE(s.results_unreadable == 2);
  REQUIRE(s.exit_code == 4);
  const nlohmann::json j = test::read_json(run / "report.json");
  REQUIRE(j["jobs"][3]["status"] == "missing");
  REQUIRE_THAT(j["jobs"][3]["problem"].get<std::string>(), Catch::Contains("results/" + truncated + ".json"));
  REQUIRE_THAT(j["jobs"][4]["problem"].get<std::string>(), Catch::Contains("empty file"));
  REQUIRE(j["jobs"][5]["problem"].is_null());

  const batch::RunSummary again = batch::run_batch(run, test::cli_workers(2));
  REQUIRE(again.to_run == 2);
  REQUIRE(again.ran == 2);
  REQUIRE(again.already_done == 14);
  REQUIRE(result_bytes(run) == before);  // deterministic: the same bytes
  REQUIRE(batch::write_batch_report(run).exit_code == 3);
}

TEST_CASE("a result edited by hand or copied over another job's is a failed job with the reason, and run redoes it",
          "[batch][integrity]") {
  test::ScratchDir dir;
  const fs::path run = finished_spheres(dir, "run");
  const auto before = result_bytes(run);
  const batch::Plan plan = batch::read_plan(run);
  const std::size_t bad = first_with_status(run, batch::JobStatus::Penetrating);
  const std::size_t clean = first_with_status(run, batch::JobStatus::Clean);
  const std::size_t other = clean + 1 == bad ? clean + 2 : clean + 1;
  const std::string bad_id = plan.jobs[bad].id;

  SECTION("the status edited: the checksum no longer holds") {
    std::string text = before.at(bad_id);
    const auto at = text.find("\"status\": \"penetrating\"");
    REQUIRE(at != std::string::npos);
    text.replace(at, 23, "\"status\": \"clean\"");
    test::write_text(batch::result_path(run, bad_id), text);
    const batch::ReportSummary s = batch::write_batch_report(run);
    REQUIRE(s.clean == 14);  // not 15
    REQUIRE(s.failed == 1);
    REQUIRE(s.results_not_checking == 1);
    REQUIRE(s.exit_code == 4);
    const nlohmann::json j = test::read_json(run / "report.json");
    REQUIRE(j["jobs"][bad]["status"] == "failed");
    REQUIRE_THAT(j["jobs"][bad]["problem"].get<std::string>(), Catch::Contains("checksum does not match"));
  }
  SECTION("the status edited and the checksum made again: the verdicts contradict it") {
    batch::JobResult r = batch::read_stored_result(run, plan.jobs[bad]).result.value();
    r.status = batch::JobStatus::Clean;
    test::write_text(batch::result_path(run, bad_id), batch::job_result_to_json(r));
    REQUIRE(batch::write_batch_report(run).failed == 1);
    const nlohmann::json j = test::read_json(run / "report.json");
    REQUIRE_THAT(j["jobs"][bad]["problem"].get<std::string>(),
                 Catch::Contains("its status is clean but its verdicts and intervals say penetrating"));
  }
  SECTION("a clean verdict holding violations") {
    batch::JobResult r = batch::read_stored_result(run, plan.jobs[clean]).result.value();
    REQUIRE_FALSE(r.verdicts.empty());
    r.verdicts[0].inside_vertices = 3;
    test::write_text(batch::result_path(run, plan.jobs[clean].id), batch::job_result_to_json(r));
    REQUIRE(batch::write_batch_report(run).failed == 1);
    const nlohmann::json j = test::read_json(run / "report.json");
    REQUIRE_THAT(j["jobs"][clean]["problem"].get<std::string>(), Catch::Contains("verdict 0 is clean with violations"));
  }
  SECTION("a result without the verdicts of its garment") {
    batch::JobResult r = batch::read_stored_result(run, plan.jobs[clean]).result.value();
    r.verdicts.clear();  // no verdict: "clean" by the verdicts alone
    test::write_text(batch::result_path(run, plan.jobs[clean].id), batch::job_result_to_json(r));
    REQUIRE(batch::write_batch_report(run).failed == 1);
    const nlohmann::json j = test::read_json(run / "report.json");
    REQUIRE_THAT(j["jobs"][clean]["problem"].get<std::string>(), Catch::Contains("has no verdict for garment"));
  }
  SECTION("a clean job's result copied over another job's") {
    fs::copy_file(batch::result_path(run, plan.jobs[clean].id), batch::result_path(run, plan.jobs[other].id),
                  fs::copy_options::overwrite_existing);
    REQUIRE(batch::write_batch_report(run).failed == 1);
    const nlohmann::json j = test::read_json(run / "report.json");
    REQUIRE_THAT(j["jobs"][other]["problem"].get<std::string>(),
                 Catch::Contains("it is the result of job " + plan.jobs[clean].id + ", not of " + plan.jobs[other].id));
  }
  // Whatever was done to it, the next run does the job again, to the same bytes.
  const batch::RunSummary again = batch::run_batch(run, test::cli_workers(1));
  REQUIRE(again.ran == 1);
  REQUIRE(result_bytes(run) == before);
  REQUIRE(batch::write_batch_report(run).exit_code == 3);
}

TEST_CASE("a missing or corrupt job spec fails that job only, and planning again writes it back", "[batch][integrity]") {
  test::ScratchDir dir;
  const fs::path run = test::planned_spheres(dir, "run");
  batch::Plan plan = batch::read_plan(run);
  fs::remove(run / "jobs" / (plan.jobs[2].id + ".json"));
  test::write_text(run / "jobs" / (plan.jobs[9].id + ".json"), "{\"format\": \"tryon-batch-job\", \"id\": 4");
  // Edited by hand, keeping its id: the verifier told to allow contact.
  nlohmann::json edited = test::read_json(run / "jobs" / (plan.jobs[5].id + ".json"));
  edited["pipeline"]["verify"]["allow_contact"] = true;
  test::write_text(run / "jobs" / (plan.jobs[5].id + ".json"), edited.dump(2));
  // A member of the wrong type (not a syntax error).
  nlohmann::json typed = test::read_json(run / "jobs" / (plan.jobs[6].id + ".json"));
  typed["garments"]["items"] = nlohmann::json::object();
  test::write_text(run / "jobs" / (plan.jobs[6].id + ".json"), typed.dump(2));
  plan = batch::read_plan(run);  // does not throw
  REQUIRE(plan.jobs.size() == 16);
  REQUIRE_THAT(plan.job_problems[2], Catch::Contains(plan.jobs[2].id + ".json"));
  REQUIRE_FALSE(plan.job_problems[9].empty());
  REQUIRE(plan.jobs[9].body.id == "b2");  // from plan.json
  REQUIRE_THAT(plan.job_problems[5], Catch::Contains("its content is not that of job " + plan.jobs[5].id));
  REQUIRE_FALSE(plan.job_problems[6].empty());
  REQUIRE(plan.job_problems[3].empty());

  const batch::RunSummary s = batch::run_batch(run, test::cli_workers(2));
  REQUIRE(s.unusable_specs == 4);
  REQUIRE(s.ran == 12);
  REQUIRE(s.failed == 0);
  REQUIRE(batch::exit_code_of(s) == 4);
  const batch::ReportSummary r = batch::write_batch_report(run);
  REQUIRE(r.failed == 4);
  REQUIRE(r.unusable_job_specs == 4);
  REQUIRE(r.exit_code == 4);
  const nlohmann::json j = test::read_json(run / "report.json");
  REQUIRE(j["jobs"][2]["status"] == "failed");
  REQUIRE(j["jobs"][9]["status"] == "failed");
  REQUIRE(j["jobs"][3]["status"] != "failed");
  const std::string junit = read_file_to_string(run / "junit.xml");
  REQUIRE_THAT(junit, Catch::Contains(plan.jobs[2].id + ".json"));

  std::vector<std::string> restored;
  REQUIRE_FALSE(batch::write_plan(batch::plan_jobs(dir / "manifest.json"), run, &restored));
  REQUIRE(restored == std::vector<std::string>{plan.jobs[2].id, plan.jobs[5].id, plan.jobs[6].id, plan.jobs[9].id});
  const batch::RunSummary after = batch::run_batch(run, test::cli_workers(2));
  REQUIRE(after.ran == 4);
  REQUIRE(batch::exit_code_of(after) == 0);
  REQUIRE(batch::write_batch_report(run).exit_code == 3);
}

TEST_CASE("a picture deleted or changed is flagged by the report and drawn again by run", "[batch][integrity]") {
  test::ScratchDir dir;
  const fs::path run = finished_spheres(dir, "run");
  const batch::Plan plan = batch::read_plan(run);
  const std::size_t k = first_with_status(run, batch::JobStatus::Penetrating);
  const batch::JobResult r = batch::read_stored_result(run, plan.jobs[k]).result.value();
  REQUIRE(r.pictures.size() == 1);
  const fs::path picture = run / r.pictures[0].file;
  const std::string png = read_file_to_string(picture);
  for (const bool deleted : {true, false}) {
    if (deleted) fs::remove(picture);
    else test::write_text(picture, png.substr(0, png.size() - 10));
    const batch::ReportSummary s = batch::write_batch_report(run);
    REQUIRE(s.pictures_missing_or_changed == 1);
    REQUIRE(s.exit_code == 4);
    const nlohmann::json j = test::read_json(run / "report.json");
    REQUIRE(j["jobs"][k]["status"] == "penetrating");
    REQUIRE(j["jobs"][k]["picture"].is_null());
    REQUIRE_THAT(j["jobs"][k]["picture_problem"].get<std::string>(),
                 Catch::Contains(deleted ? "is missing" : "differs from the picture"));
    const batch::RunSummary again = batch::run_batch(run, test::cli_workers(1));
    REQUIRE(again.ran == 1);
    REQUIRE(read_file_to_string(picture) == png);
    REQUIRE(batch::write_batch_report(run).exit_code == 3);
  }
}

TEST_CASE("a plan.json that lost a job is refused, not reported one job short", "[batch][integrity]") {
  test::ScratchDir dir;
  const fs::path run = test::planned_spheres(dir, "run");
  nlohmann::json plan = test::read_json(run / "plan.json");
  plan["jobs"].erase(3);
  test::write_text(run / "plan.json", plan.dump(2));
  REQUIRE_THROWS_WITH(batch::read_plan(run), Catch::Contains("lists 15 jobs (15 distinct), not one per body x garment set x motion (16)"));
  plan = test::read_json(run / "plan.json");
  plan["jobs"].push_back(plan["jobs"][0]);  // 16 again, one twice
  test::write_text(run / "plan.json", plan.dump(2));
  REQUIRE_THROWS_WITH(batch::read_plan(run), Catch::Contains("(15 distinct)"));
}

TEST_CASE("a report that fails leaves no older report in place", "[batch][integrity]") {
  test::ScratchDir dir;
  const fs::path run = test::planned_spheres(dir, "run");
  batch::write_batch_report(run);
  for (const char* f : {"report.json", "junit.xml", "report.html", "timings.json"}) REQUIRE(fs::exists(run / f));
  test::write_text(run / "plan.json", "{\"format\": \"tryon-batch-plan\"");
  REQUIRE_THROWS(batch::write_batch_report(run));
  for (const char* f : {"report.json", "junit.xml", "report.html", "timings.json"}) REQUIRE_FALSE(fs::exists(run / f));
  // A folder that is not a run folder is left alone.
  test::write_text(dir / "report.json", "{}");
  REQUIRE_THROWS(batch::write_batch_report(dir.path()));
  REQUIRE(fs::exists(dir / "report.json"));
}

TEST_CASE("SIGTERM or SIGINT stops tryon batch run with its summary and exit 4, and a rerun resumes",
          "[batch][integrity][kill]") {
  test::ScratchDir dir;
  const fs::path run = test::planned_spheres(dir, "run");
  const batch::Plan plan = batch::read_plan(run);
  for (const int sig : {SIGTERM, SIGINT}) {
    CAPTURE(sig);
    // Job 0's lock held: the worker that gets it waits, so the signal
    // surely arrives while the run is in progress, however fast the machine.
    test::HeldJobLock lock(run, plan.jobs[0].id);
    const fs::path log = dir / ("run-" + std::to_string(sig) + ".log");
    const pid_t pid = test::spawn_tryon({"batch", "run", run.string(), "--jobs", "1"}, log);
    // This run's worker log (named in the runner's first line) says it has the job.
    std::string worker_log;
    REQUIRE(eventually([&] {
      const std::string out = file_or_empty(log);
      const auto at = out.find("worker logs logs/");
      if (at == std::string::npos) return false;
      const auto from = at + 17, to = out.find("-worker-*", from);
      worker_log = out.substr(from, to - from) + "-worker-0.log";
      return file_or_empty(run / "logs" / worker_log).find("job " + plan.jobs[0].id) != std::string::npos;
    }));
    REQUIRE(::kill(pid, sig) == 0);
    REQUIRE(wait_exit_code(pid) == 4);
    const std::string out = read_file_to_string(log);
    INFO(out);
    REQUIRE_THAT(out, Catch::Contains("stopped by signal " + std::to_string(sig)));
    REQUIRE_THAT(out, Catch::Contains("0 jobs run by this runner"));
    REQUIRE_THAT(out, Catch::Contains("1 interrupted"));
    REQUIRE_THAT(out, Catch::Contains("rerun `tryon batch run"));
    REQUIRE(test::count_results(run) == 0);
    lock.release();
    // The worker is gone with its runner: nothing holds the job's lock.
    const int fd = ::open((run / "locks" / (plan.jobs[0].id + ".lock")).c_str(), O_RDWR | O_CLOEXEC);
    REQUIRE(eventually([&] { return ::flock(fd, LOCK_EX | LOCK_NB) == 0; }));
    ::close(fd);
  }
  const test::CommandResult rerun = test::run_tryon({"batch", "run", run.string(), "--jobs", "2"});
  INFO(rerun.output);
  REQUIRE(rerun.exit_code == 0);
  REQUIRE(test::count_results(run) == 16);
}

TEST_CASE("a stop signal ignored by the caller (nohup) stays ignored by the runner and its workers",
          "[batch][integrity][kill]") {
  test::ScratchDir dir;
  const fs::path run = test::planned_spheres(dir, "run");
  const batch::Plan plan = batch::read_plan(run);
  test::HeldJobLock lock(run, plan.jobs[0].id);
  // posix_spawn passes an ignored signal on, as nohup does.
  struct sigaction ignore {}, old {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  REQUIRE(::sigaction(SIGHUP, &ignore, &old) == 0);
  const pid_t pid = test::spawn_tryon({"batch", "run", run.string(), "--jobs", "1"}, dir / "run.log");
  REQUIRE(::sigaction(SIGHUP, &old, nullptr) == 0);
  REQUIRE(eventually([&] { return file_or_empty(dir / "run.log").find("worker logs") != std::string::npos; }));
  REQUIRE(::kill(pid, SIGHUP) == 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  int status = 0;
  REQUIRE(::waitpid(pid, &status, WNOHANG) == 0);  // still running
  lock.release();
  REQUIRE(wait_exit_code(pid) == 0);
  REQUIRE(test::count_results(run) == 16);
}

TEST_CASE("two runners on one folder: each counts only the jobs it ran and logs to its own files",
          "[batch][integrity][kill]") {
  test::ScratchDir dir;
  const fs::path run = test::planned_spheres(dir, "run");
  const batch::Plan plan = batch::read_plan(run);
  // Job 0's lock held by the test: both runners' first jobs wait on it, and
  // runner B's second worker does the other 15 meanwhile.
  test::HeldJobLock lock(run, plan.jobs[0].id);
  const pid_t a = test::spawn_tryon({"batch", "run", run.string(), "--jobs", "1"}, dir / "a.log");
  REQUIRE(eventually([&] { return file_or_empty(dir / "a.log").find("worker logs") != std::string::npos; }));
  const pid_t b = test::spawn_tryon({"batch", "run", run.string(), "--jobs", "2"}, dir / "b.log");
  REQUIRE(eventually([&] { return test::count_results(run) == 15; }));
  lock.release();
  REQUIRE(wait_exit_code(a) == 0);
  REQUIRE(wait_exit_code(b) == 0);
  REQUIRE(test::count_results(run) == 16);
  // Each job done once (journal), and each runner's summary counts what it ran.
  std::map<std::string, int> done;
  std::istringstream journal(read_file_to_string(run / "journal.log"));
  for (std::string line; std::getline(journal, line);) ++done[line.substr(5, 16)];
  REQUIRE(done.size() == 16);
  for (const auto& [id, n] : done) REQUIRE(n == 1);
  int ran = 0, elsewhere = 0;
  for (const char* name : {"a.log", "b.log"}) {
    const std::string out = read_file_to_string(dir / name);
    INFO(out);
    const auto at = out.find(" jobs run by this runner");
    REQUIRE(at != std::string::npos);
    ran += std::stoi(out.substr(out.rfind(' ', at - 1) + 1, at));
    const auto e = out.find(" done by another runner,");
    REQUIRE(e != std::string::npos);
    elsewhere += std::stoi(out.substr(out.rfind(' ', e - 1) + 1, e));
  }
  REQUIRE(ran == 16);
  REQUIRE(elsewhere == 16);  // each runner sent all 16 to its workers; the other had done them
  // Logs: one file per worker of each runner (A: 1, B: 2), none shared.
  int logs = 0, of_a = 0, of_b = 0;
  for (const auto& e : fs::directory_iterator(run / "logs")) {
    const std::string name = e.path().filename().string();
    of_a += name.find("-" + std::to_string(a) + "-worker-") != std::string::npos;
    of_b += name.find("-" + std::to_string(b) + "-worker-") != std::string::npos;
    ++logs;
  }
  REQUIRE(logs == 3);
  REQUIRE(of_a == 1);
  REQUIRE(of_b == 2);
}
