#pragma once
// Running a planned batch: crash-safe, resumable, parallel across processes.
//
// A job is done when results/<id>.json holds a result that stands
// (stored_result.h: it parses, its checksum holds, it agrees with its spec,
// its pictures are in place). Up to --jobs worker processes
// (our own program, started with posix_spawn) are fed job ids over a pipe,
// so each builds the body and garment templates once, not once per job. For
// each job a worker takes the job's lock (locks/<id>.lock, flock), skips it
// if its result stands, runs the executor, writes timings/<id>.json and then
// results/<id>.json, each to a temporary file fsync'ed and renamed into place: a result is
// complete or absent, so killing any process at any moment loses at most the
// jobs in progress, which the next run does again from the start (the
// executor is deterministic, so the result is the same). A worker dies with
// its runner (PR_SET_PDEATHSIG), so a killed runner leaves nothing running,
// and the lock keeps a dying worker and a new run off the same job.
//
// A job whose executor throws gets a Failed result with the message. A
// worker that crashes (a signal other than SIGKILL/SIGTERM/SIGINT/SIGHUP, or
// a non-zero exit) gets a Failed result for its job from the runner, which
// starts another worker for the rest. A worker killed by SIGKILL/SIGTERM/
// SIGINT/SIGHUP (a cancelled Slurm task, the OOM killer, Ctrl-C) is
// "interrupted": no result, the next run does the job.
#include "tryon/batch/job.h"
#include "tryon/batch/stored_result.h"

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace tryon::batch {

/// Jobs k with k mod count == index (plan order), 0 <= index < count.
struct Shard {
  int index = 0;
  int count = 1;
};
/// "K/N" with 0 <= K < N; throws InvalidInput naming the text.
Shard parse_shard(const std::string& text);

struct RunOptions {
  Shard shard;
  /// Jobs run at the same time (processes), >= 1.
  int jobs = 1;
  /// TBB threads inside each job; 0: max(1, hardware threads / jobs).
  int threads_per_job = 0;
  /// The worker program and the arguments before RUN_DIR (the CLI passes its
  /// own executable and {"batch", "worker"}); it must call serve_jobs with
  /// stdin and fd 3.
  std::filesystem::path worker;
  std::vector<std::string> worker_args;
  /// Progress lines (none if empty).
  std::function<void(const std::string&)> log;
  /// Also run the jobs whose result is Failed (after their cause is fixed).
  bool retry_failed = false;
  /// SIGTERM (what scancel sends), SIGINT (Ctrl-C) and SIGHUP stop the run:
  /// workers are stopped, the jobs in progress left for the next run, and
  /// run_batch returns the summary (stop_signal set) instead of dying.
  bool stop_on_signals = false;
  /// This runner's name in log file names: its workers write
  /// logs/<log_name>-worker-<n>.log. Empty: "<host>-<pid>", so two runners on
  /// one folder (or two Slurm tasks) never share a log.
  std::string log_name;
};

struct RunSummary {
  int selected = 0;      ///< jobs of the shard
  int already_done = 0;  ///< had a result that stands before this run
  int already_failed = 0;  ///< of those, Failed (run again with retry_failed)
  int to_run = 0;        ///< without a result that stands: run by this runner or another
  int ran = 0;           ///< got a result from this runner (failed included)
  int failed = 0;        ///< of those, Failed
  int done_elsewhere = 0;  ///< sent to a worker, but another runner had done it meanwhile
  int interrupted = 0;   ///< killed from outside, still without result
  int unusable_specs = 0;  ///< jobs whose jobs/<id>.json cannot be used: not run, failed
  int stop_signal = 0;   ///< the signal that stopped the run (stop_on_signals), 0 if none
  std::string log_name;  ///< as RunOptions::log_name, resolved
};

/// `tryon batch run`'s exit code: 4 when a job of the shard failed (in this
/// run or before), was interrupted or stopped by a signal, or has an unusable
/// spec; 0 otherwise (every job of the shard has a result that stands and
/// none failed).
int exit_code_of(const RunSummary& summary);

/// Runs the shard's jobs without a result that stands (reason_to_run: none,
/// unreadable, inconsistent, a picture missing or changed, failed with
/// retry_failed). A job with an unusable spec is not run and counts as failed.
/// Throws InvalidInput for a bad run folder, IoError if a worker cannot be started.
RunSummary run_batch(const std::filesystem::path& run_dir, const RunOptions& options);

/// The worker side: runs job `id` of `run_dir` in this process with
/// `executor` (see the file comment). `threads` > 0 limits TBB. Returns false
/// if its result already stood (nothing done; `retry_failed`: a Failed one
/// does not stand), or, with `result_seen` (the result_file_identity the
/// runner saw when it chose the job), if the result file is another one now
/// (another runner wrote it meanwhile). Throws InvalidInput, writing no
/// result, when the job's spec cannot be used (read_job_spec; restore it
/// with `tryon batch plan` again). An executor's result that does not check
/// or would not read back (result_inconsistencies, a non-finite number) is
/// stored as a Failed result saying why, never as it is.
bool run_job(const std::filesystem::path& run_dir, const std::string& id, const JobExecutor& executor,
             const std::string& executor_name, int threads = 0, bool retry_failed = false,
             const std::optional<std::string>& result_seen = std::nullopt);

/// A worker's loop: reads lines "<job id> <result_file_identity seen>" from
/// `in_fd` until end of file, runs each with run_job and writes "done <id>" to `out_fd` once its
/// result is in place, or "skipped <id>" when its result already stood.
/// Returns when the input ends or the runner is gone.
void serve_jobs(const std::filesystem::path& run_dir, const JobExecutor& executor, const std::string& executor_name,
                int threads, int in_fd, int out_fd, bool retry_failed = false);

/// Makes this process receive SIGKILL when its parent dies; exits at once
/// (status 1) if the parent is no longer `expected_parent` (it died already).
void die_with_parent(long expected_parent);


}  // namespace tryon::batch
