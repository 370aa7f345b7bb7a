// tryon batch plan|run|report|slurm: many bodies x garments x motions,
// resumable and crash-safe, on one machine or a Slurm cluster (docs/batch.md).
#include "cli_common.h"

#include "tryon/batch/animate_job.h"
#include "tryon/batch/manifest.h"
#include "tryon/batch/report.h"
#include "tryon/batch/rest_pose_job.h"
#include "tryon/batch/runner.h"
#include "tryon/batch/slurm.h"
#include "tryon/core/errors.h"

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>

namespace tryon::app {

namespace {
namespace fs = std::filesystem;

// The executor of each job: the one its manifest's "pipeline"/"executor"
// names, the animate pipeline by default (batch/animate_job.h).
const batch::JobExecutor& job_executor() {
  static const batch::JobExecutor executor = [](const batch::JobSpec& spec, batch::JobTimings& timings,
                                                 const batch::JobContext& context) {
    return batch::executor_of(spec)(spec, timings, context);
  };
  return executor;
}
const char* job_executor_name() { return "animate"; }

fs::path own_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw IoError("cannot find the tryon program (/proc/self/exe): " + ec.message());
  return p;
}

struct BatchOptions {
  std::string manifest, run_dir, shard = "0/1", job_id;
  int jobs = 1, threads = 0;
  bool retry_failed = false;
  batch::SlurmOptions slurm;
};

int run_plan(const BatchOptions& o, const GlobalOptions& global) {
  PathChecks().input("MANIFEST", o.manifest).output_folder("-o", o.run_dir).check();
  const batch::Plan plan = batch::plan_jobs(o.manifest);
  std::vector<std::string> restored;
  const bool created = batch::write_plan(plan, o.run_dir, &restored);
  log_info(global, std::string(created ? "planned " : "already planned (unchanged): ") + std::to_string(plan.jobs.size()) +
                       " jobs (" + std::to_string(plan.bodies.size()) + " bodies x " +
                       std::to_string(plan.garments.size()) + " garment sets x " + std::to_string(plan.motions.size()) +
                       " motions) in " + o.run_dir);
  if (!restored.empty()) {
    std::string ids;
    for (const std::string& id : restored) ids += (ids.empty() ? "" : ", ") + id;
    log_info(global, "wrote again " + std::to_string(restored.size()) + " job specs that were missing or changed: " + ids);
  }
  return 0;
}

int run_run(const BatchOptions& o, const GlobalOptions& global) {
  batch::RunOptions ro;
  ro.shard = batch::parse_shard(o.shard);
  ro.jobs = o.jobs;
  ro.threads_per_job = o.threads;
  ro.worker = own_executable();
  ro.worker_args = {"batch", "worker"};
  ro.retry_failed = o.retry_failed;
  ro.stop_on_signals = true;
  // A Slurm task logs under its array job and task, so resubmissions and
  // tasks never share a log.
  const char* array_job = std::getenv("SLURM_ARRAY_JOB_ID");
  const char* array_task = std::getenv("SLURM_ARRAY_TASK_ID");
  if (array_job && array_task) ro.log_name = std::string("slurm-") + array_job + "_" + array_task;
  if (!global.quiet) ro.log = [](const std::string& s) { std::cerr << "tryon batch: " << s << std::endl; };
  const batch::RunSummary s = batch::run_batch(o.run_dir, ro);
  // Printed even when quiet: what this runner did, and what is left.
  std::cerr << "tryon batch: " << s.ran << " jobs run by this runner (" << s.failed << " failed), " << s.already_done
            << " done before (" << s.already_failed << " failed), " << s.done_elsewhere << " done by another runner, "
            << s.interrupted << " interrupted, " << s.unusable_specs << " with an unusable job spec" << std::endl;
  if (s.stop_signal != 0)
    std::cerr << "tryon batch: stopped by signal " << s.stop_signal << " (" << strsignal(s.stop_signal)
              << "); rerun `tryon batch run " << o.run_dir << "` to resume" << std::endl;
  else if (s.interrupted > 0)
    std::cerr << "tryon batch: rerun `tryon batch run " << o.run_dir << "` to resume the interrupted jobs" << std::endl;
  if (s.failed + s.already_failed > 0)
    std::cerr << "tryon batch: failed jobs are final; once their cause is fixed, `tryon batch run " << o.run_dir
              << " --retry-failed` runs them again" << std::endl;
  return batch::exit_code_of(s);
}

int run_one_job(const BatchOptions& o) {
  batch::run_job(o.run_dir, o.job_id, job_executor(), job_executor_name(), o.threads, o.retry_failed);
  return 0;
}

int run_worker(const BatchOptions& o) {
  // Started by `tryon batch run`, which passes its pid and the thread budget;
  // job ids come on stdin, answers go to fd 3 (stdout is the log).
  if (const char* parent = std::getenv("TRYON_BATCH_PARENT_PID")) batch::die_with_parent(std::atol(parent));
  int threads = 0;
  if (const char* t = std::getenv("TRYON_BATCH_THREADS")) threads = std::atoi(t);
  const char* retry = std::getenv("TRYON_BATCH_RETRY_FAILED");
  batch::serve_jobs(o.run_dir, job_executor(), job_executor_name(), threads, 0, 3, retry && std::string(retry) == "1");
  return 0;
}

int run_report(const BatchOptions& o, const GlobalOptions& global) {
  const batch::ReportSummary s = batch::write_batch_report(o.run_dir);
  log_info(global, std::to_string(s.jobs) + " jobs: " + std::to_string(s.clean) + " clean, " +
                       std::to_string(s.penetrating) + " penetrating, " + std::to_string(s.too_close) + " too close, " +
                       std::to_string(s.undecided) + " undecided, " + std::to_string(s.failed) + " failed, " +
                       std::to_string(s.missing) + " without result; wrote report.html, report.json, junit.xml in " +
                       o.run_dir);
  return s.exit_code;
}

int run_slurm(const BatchOptions& o, const GlobalOptions& global) {
  const fs::path script = batch::write_slurm_script(own_executable(), o.run_dir, o.slurm);
  std::cout << script.string() << std::endl;
  log_info(global, "wrote " + script.string() + "; submit it with: sbatch " + script.string());
  return 0;
}

}  // namespace

Subcommand register_batch(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<BatchOptions>();
  CLI::App* cmd = app.add_subcommand("batch", "Validate many bodies x garments x motions: plan a run folder from a "
                                              "manifest, run it (resumable, parallel, sharded), report, or write a "
                                              "Slurm job array");
  cmd->require_subcommand(1);

  CLI::App* plan = cmd->add_subcommand("plan", "Check a manifest and expand it into jobs in a new run folder "
                                               "(every problem listed at once; nothing created on error)");
  plan->add_option("manifest", o->manifest, "Manifest (JSON; YAML if named *.yaml or *.yml; see docs/batch.md)")->required();
  plan->add_option("-o,--out", o->run_dir, "Run folder to create")->required();

  CLI::App* run = cmd->add_subcommand("run", "Run the jobs of a run folder without a result that stands (none, "
                                             "unreadable, changed, a picture missing); exit 0 when every job of the "
                                             "shard has one and none failed, 4 if some failed, were interrupted or "
                                             "were stopped by SIGTERM/SIGINT (rerun to resume)");
  run->add_option("run_dir", o->run_dir, "Run folder (from `tryon batch plan`)")->required();
  run->add_option("--shard", o->shard, "K/N: only jobs k with k mod N == K (0 <= K < N)")->capture_default_str();
  run->add_option("-j,--jobs", o->jobs, "Jobs run at the same time (one worker process each)")
      ->check(number_in(1, 1024))
      ->capture_default_str();
  run->add_option("--threads", o->threads, "TBB threads per job (0: hardware threads / jobs)")
      ->check(number_in(0, 1024))
      ->capture_default_str();
  run->add_flag("--retry-failed", o->retry_failed, "Also run the jobs whose result is failed (once the cause is fixed)");

  CLI::App* one = cmd->add_subcommand("run-job", "Run one job of a run folder in this process (debugging; "
                                                "does nothing if its result stands)");
  one->add_option("run_dir", o->run_dir, "Run folder")->required();
  one->add_option("job", o->job_id, "Job id")->required();
  one->add_option("--threads", o->threads, "TBB threads (0: all)")->check(number_in(0, 1024))->capture_default_str();
  one->add_flag("--retry-failed", o->retry_failed, "Run it again if its result is failed");

  CLI::App* worker = cmd->add_subcommand("worker", "Worker process of `tryon batch run` (job ids on stdin)");
  worker->group("");  // hidden from --help
  worker->add_option("run_dir", o->run_dir, "Run folder")->required();

  CLI::App* report = cmd->add_subcommand("report", "Merge the results into report.html, report.json and junit.xml "
                                                   "(exit 0 all clean, 4 any failed or without result, else 3 any "
                                                   "penetrating or too close, else 5 any undecided)");
  report->add_option("run_dir", o->run_dir, "Run folder")->required();

  CLI::App* slurm = cmd->add_subcommand("slurm", "Write RUN_DIR/slurm/batch.sbatch, a Slurm job array whose task i "
                                                 "runs shard i; submitting it again runs only what is missing");
  slurm->add_option("run_dir", o->run_dir, "Run folder")->required();
  slurm->add_option("--partition", o->slurm.partition, "Partition (default: the cluster's default)");
  slurm->add_option("--max-parallel", o->slurm.max_parallel, "Array tasks at once (0: no limit)")
      ->check(number_in(0, 100000))
      ->capture_default_str();
  slurm->add_option("--shards", o->slurm.shards, "Array size (0: one task per job, at most 1000)")
      ->check(number_in(0, 1000))
      ->capture_default_str();
  slurm->add_option("--cpus-per-task", o->slurm.cpus_per_task, "CPUs (and TBB threads) per task")
      ->check(number_in(1, 1024))
      ->capture_default_str();
  slurm->add_option("--time", o->slurm.time_limit, "Time limit per task, e.g. 02:00:00");
  slurm->add_option("--job-name", o->slurm.job_name, "Slurm job name")->capture_default_str();

  return {cmd, [o, &global, plan, run, one, worker, report, slurm]() {
            if (plan->parsed()) return run_plan(*o, global);
            if (run->parsed()) return run_run(*o, global);
            if (one->parsed()) return run_one_job(*o);
            if (worker->parsed()) return run_worker(*o);
            if (report->parsed()) return run_report(*o, global);
            if (slurm->parsed()) return run_slurm(*o, global);
            return 1;
          }};
}

}  // namespace tryon::app
