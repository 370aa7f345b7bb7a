#include "tryon/batch/runner.h"

#include "tryon/batch/manifest.h"
#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/core/file_lock.h"

#include <tbb/global_control.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <thread>

extern char** environ;

namespace tryon::batch {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

// The job's lock (locks/<id>.lock); `wait` blocks until it is free,
// otherwise returns null when it is held.
std::unique_ptr<FileLock> lock_job(const fs::path& run_dir, const std::string& id, bool wait) {
  const fs::path path = run_dir / "locks" / (id + ".lock");
  if (wait) return std::make_unique<FileLock>(path);
  return FileLock::try_lock(path);
}

bool file_exists(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

// One line appended with a single write (O_APPEND): an audit trail of
// completions; not read by the engine.
void append_journal(const fs::path& run_dir, const std::string& line) {
  const fs::path path = run_dir / "journal.log";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return;
  const std::string text = line + "\n";
  [[maybe_unused]] const ssize_t n = ::write(fd, text.data(), text.size());
  ::close(fd);
}

// Temporary files of a job left by a killed worker (names of atomic_file.cpp:
// ".<stem>.tmp-<pid>-<n><ext>"); only called while holding the job's lock.
void remove_stale_temporaries(const fs::path& folder, const std::string& id) {
  std::error_code ec;
  const std::string prefix = "." + id + ".tmp-";
  for (const auto& e : fs::directory_iterator(folder, ec))
    if (e.path().filename().string().rfind(prefix, 0) == 0) fs::remove(e.path(), ec);
}

// The signal that asked run_batch to stop (RunOptions::stop_on_signals). A
// signal handler can reach only static storage; StopSignals sets it to 0
// when it installs the handler and run_batch reads it.
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void note_stop_signal(int signal) { g_stop_signal = signal; }

// SIGTERM, SIGINT and SIGHUP caught and blocked for the scope, so that they
// arrive only inside ppoll (with wait_mask()), never between the check of
// g_stop_signal and the wait: no signal is missed. A signal ignored on entry
// (nohup, a background job of a script) stays ignored, for the runner and
// its workers. Workers start with the mask as it was on entry
// (spawn_mask()). The mask is the calling thread's: run_batch is for a
// single-threaded caller (the CLI).
class StopSignals {
 public:
  explicit StopSignals(bool on) : on_(on) {
    ::sigprocmask(SIG_SETMASK, nullptr, &old_mask_);
    wait_mask_ = old_mask_;
    if (!on) return;
    g_stop_signal = 0;
    struct sigaction a {};
    a.sa_handler = note_stop_signal;
    sigemptyset(&a.sa_mask);
    a.sa_flags = 0;  // no SA_RESTART: ppoll returns EINTR
    sigset_t block;
    sigemptyset(&block);
    for (std::size_t k = 0; k < kSignals.size(); ++k) {
      ::sigaction(kSignals[k], nullptr, &old_actions_[k]);
      if (old_actions_[k].sa_handler == SIG_IGN) continue;
      ::sigaction(kSignals[k], &a, nullptr);
      installed_[k] = true;
      sigaddset(&block, kSignals[k]);
      sigdelset(&wait_mask_, kSignals[k]);  // delivered while waiting, even if blocked on entry
    }
    ::sigprocmask(SIG_BLOCK, &block, nullptr);
  }
  ~StopSignals() {
    ::sigprocmask(SIG_SETMASK, &old_mask_, nullptr);  // a pending one runs note_stop_signal, harmless
    for (std::size_t k = 0; k < kSignals.size(); ++k)
      if (installed_[k]) ::sigaction(kSignals[k], &old_actions_[k], nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  const sigset_t* wait_mask() const { return &wait_mask_; }
  const sigset_t& spawn_mask() const { return old_mask_; }
  int stop_signal() const { return on_ ? static_cast<int>(g_stop_signal) : 0; }

 private:
  static constexpr std::array<int, 3> kSignals = {SIGTERM, SIGINT, SIGHUP};
  bool on_;
  sigset_t old_mask_{}, wait_mask_{};
  std::array<struct sigaction, 3> old_actions_{};
  std::array<bool, 3> installed_{};
};

// "<host>-<pid>", letters, digits, '.', '-' and '_' only.
std::string default_log_name() {
  char host[256] = {0};
  if (::gethostname(host, sizeof host - 1) != 0) host[0] = 0;
  std::string name;
  for (const char* c = host; *c; ++c)
    name += std::isalnum(static_cast<unsigned char>(*c)) || *c == '.' || *c == '-' || *c == '_' ? *c : '_';
  return (name.empty() ? std::string("host") : name) + "-" + std::to_string(::getpid());
}

void write_result(const fs::path& run_dir, const JobResult& r, const JobTimings& t) {
  // Pictures first: a result in place has its pictures in place.
  for (const JobPicture& p : r.pictures) {
    TRYON_ASSERT(p.file.rfind("pictures/", 0) == 0 && !p.png.empty(), "a job picture without bytes or outside pictures/");
    fs::create_directories(run_dir / "pictures");
    write_file_atomically(run_dir / p.file, p.png);
  }
  const std::string timings = job_timings_to_json(r.job_id, t);
  write_file_atomically(timings_path(run_dir, r.job_id), [&](std::ostream& o) { o << timings; });
  // The result last: its presence means done.
  const std::string text = job_result_to_json(r);
  write_file_atomically(result_path(run_dir, r.job_id), [&](std::ostream& o) { o << text; });
}

JobResult failed_result(const JobSpec& spec, const std::string& executor, const std::string& error) {
  JobResult r;
  r.job_id = spec.id;
  r.job_spec_sha256 = job_spec_sha256(spec);
  r.executor = executor;
  r.status = JobStatus::Failed;
  r.error = error;
  return r;
}

bool is_interruption(int signal) { return signal == SIGKILL || signal == SIGTERM || signal == SIGINT || signal == SIGHUP; }

// A worker process: job ids go in on its stdin, one per line; it answers
// "done <id>" on fd 3 when the job's result is in place ("skipped <id>" when
// its result already stood). Its stdout and stderr go to
// logs/<runner's log name>-worker-<n>.log.
struct Worker {
  pid_t pid = -1;
  int to_worker = -1;    // our end of its stdin
  int from_worker = -1;  // our end of its fd 3
  std::string current;   // job in progress, empty when idle
  Clock::time_point start;
  std::string buffer;    // partial line read from it
  fs::path log;          // logs/<log name>-worker-<n>.log: its stdout and stderr
};

void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

fs::path worker_log(const fs::path& run_dir, const std::string& log_name, int index) {
  return run_dir / "logs" / (log_name + "-worker-" + std::to_string(index) + ".log");
}

Worker spawn_worker(const RunOptions& o, const fs::path& run_dir, int threads, const fs::path& log,
                    const sigset_t& mask) {
  std::vector<std::string> args;
  args.push_back(o.worker.string());
  args.insert(args.end(), o.worker_args.begin(), o.worker_args.end());
  args.push_back(run_dir.string());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) {
    const std::string s = *e;
    if (s.rfind("TRYON_BATCH_", 0) == 0) continue;
    env.push_back(s);
  }
  env.push_back("TRYON_BATCH_PARENT_PID=" + std::to_string(::getpid()));
  env.push_back("TRYON_BATCH_THREADS=" + std::to_string(threads));
  if (o.retry_failed) env.push_back("TRYON_BATCH_RETRY_FAILED=1");
  std::vector<char*> envp;
  for (std::string& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);

  int in[2], out[2];
  if (::pipe2(in, O_CLOEXEC) != 0) throw IoError(std::string("pipe failed: ") + std::strerror(errno));
  if (::pipe2(out, O_CLOEXEC) != 0) {
    ::close(in[0]), ::close(in[1]);
    throw IoError(std::string("pipe failed: ") + std::strerror(errno));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in[0], 0);
  posix_spawn_file_actions_adddup2(&actions, out[1], 3);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  // The runner ignores SIGPIPE (a worker may die while we write to it); the
  // worker gets the default back.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGPIPE);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  // The runner blocks its stop signals (StopSignals); the worker must not.
  posix_spawnattr_setsigmask(&attr, &mask);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  Worker w;
  w.log = log;
  const int rc = ::posix_spawn(&w.pid, argv[0], &actions, &attr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(in[0]);
  ::close(out[1]);
  if (rc != 0) {
    ::close(in[1]), ::close(out[0]);
    throw IoError("cannot start " + o.worker.string() + ": " + std::strerror(rc));
  }
  w.to_worker = in[1];
  w.from_worker = out[0];
  return w;
}

bool send_line(int fd, const std::string& line) {
  const std::string text = line + "\n";
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

// Restores SIGPIPE's disposition on scope exit.
struct IgnoreSigpipe {
  struct sigaction old {};
  IgnoreSigpipe() {
    struct sigaction ign {};
    ign.sa_handler = SIG_IGN;
    sigemptyset(&ign.sa_mask);
    ::sigaction(SIGPIPE, &ign, &old);
  }
  ~IgnoreSigpipe() { ::sigaction(SIGPIPE, &old, nullptr); }
};

}  // namespace

int exit_code_of(const RunSummary& s) {
  const bool incomplete = s.failed + s.already_failed + s.interrupted + s.unusable_specs > 0 || s.stop_signal != 0;
  return incomplete ? 4 : 0;
}

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  Shard s;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no /");
    std::size_t used = 0;
    s.index = std::stoi(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("junk");
    const std::string n = text.substr(slash + 1);
    s.count = std::stoi(n, &used);
    if (used != n.size()) throw std::invalid_argument("junk");
  } catch (const std::exception&) {
    throw InvalidInput("--shard " + text + ": expected K/N, e.g. 0/4");
  }
  if (s.count < 1 || s.index < 0 || s.index >= s.count)
    throw InvalidInput("--shard " + text + ": expected 0 <= K < N");
  return s;
}

void die_with_parent(long expected_parent) {
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  // The parent may have died between our fork and the prctl call.
  if (static_cast<long>(::getppid()) != expected_parent) std::_Exit(1);
}

bool run_job(const fs::path& run_dir, const std::string& id, const JobExecutor& executor,
             const std::string& executor_name, int threads, bool retry_failed,
             const std::optional<std::string>& result_seen) {
  const fs::path spec_path = run_dir / "jobs" / (id + ".json");
  if (!file_exists(spec_path)) throw InvalidInput(run_dir.string() + ": no job " + id + " (no " + spec_path.string() + ")");
  // An unusable spec writes no result: once it is restored (`tryon batch
  // plan` again), the job runs.
  const JobSpec spec = read_job_spec(run_dir, id);
  const auto lock = lock_job(run_dir, id, true);
  // Another process wrote a result since the runner looked: it is done (even
  // a failed one, which two runners with --retry-failed would otherwise both redo).
  if (result_seen && result_file_identity(run_dir, id) != *result_seen) return false;
  if (reason_to_run(read_stored_result(run_dir, spec), retry_failed).empty()) return false;
  remove_stale_temporaries(run_dir / "results", id);
  remove_stale_temporaries(run_dir / "timings", id);
  if (file_exists(run_dir / "pictures")) remove_stale_temporaries(run_dir / "pictures", id);
  std::optional<tbb::global_control> limit;
  if (threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  JobTimings timings;
  timings.threads = threads;
  const auto t0 = Clock::now();
  JobResult result;
  try {
    JobContext context;
    context.cache_dir = run_dir / "cache";
    result = executor(spec, timings, context);
    if (result.job_id.empty()) result.job_id = id;
    if (result.executor.empty()) result.executor = executor_name;
    TRYON_ASSERT(result.job_id == id, "the executor returned the result of another job");
    result.job_spec_sha256 = job_spec_sha256(spec);
  } catch (const std::exception& e) {
    // Deterministic inputs give deterministic messages: the failure is part
    // of the result like a verdict.
    result = failed_result(spec, executor_name, *e.what() ? e.what() : "the executor failed without a message");
  }
  // A result that would not read back (a non-finite number is written as
  // null) would be run again forever: the job fails, saying why.
  try {
    const std::string text = job_result_to_json(result);
    const std::string name = "the executor's result";
    const std::vector<std::string> problems = result_check_problems(spec, text, job_result_from_json(text, name), name);
    if (!problems.empty()) throw InvalidInput(problems.front());
  } catch (const std::exception& e) {
    result = failed_result(spec, executor_name, std::string("its result cannot be stored as it is: ") + e.what());
  }
  timings.total_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  write_result(run_dir, result, timings);
  append_journal(run_dir, "done " + id + " " + to_string(result.status) + " pid " + std::to_string(::getpid()));
  return true;
}

void serve_jobs(const fs::path& run_dir, const JobExecutor& executor, const std::string& executor_name, int threads,
                int in_fd, int out_fd, bool retry_failed) {
  std::string buffer;
  char chunk[4096];
  while (true) {
    const auto nl = buffer.find('\n');
    if (nl != std::string::npos) {
      // "<id> <identity of the result file the runner saw>".
      const std::string line = buffer.substr(0, nl);
      buffer.erase(0, nl + 1);
      const auto space = line.find(' ');
      const std::string id = line.substr(0, space);
      if (id.empty()) continue;
      std::optional<std::string> seen;
      if (space != std::string::npos) seen = line.substr(space + 1);
      std::cerr << "job " << id << std::endl;
      const bool ran = run_job(run_dir, id, executor, executor_name, threads, retry_failed, seen);
      if (!send_line(out_fd, (ran ? "done " : "skipped ") + id)) return;  // the runner is gone
      continue;
    }
    const ssize_t n = ::read(in_fd, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // no more jobs
    buffer.append(chunk, static_cast<std::size_t>(n));
  }
}

RunSummary run_batch(const fs::path& run_dir_in, const RunOptions& o) {
  // From the start: a signal while the results are read is a clean stop too.
  const StopSignals stop(o.stop_on_signals);
  const fs::path run_dir = fs::absolute(run_dir_in);
  if (o.jobs < 1) throw InvalidInput("--jobs " + std::to_string(o.jobs) + ": must be >= 1");
  if (o.worker.empty()) throw InvalidInput("run_batch: no worker program");
  const Plan plan = read_plan(run_dir);
  const int hardware = std::max(1u, std::thread::hardware_concurrency());
  const int threads = o.threads_per_job > 0 ? o.threads_per_job : std::max(1, hardware / o.jobs);
  RunSummary summary;
  summary.log_name = o.log_name.empty() ? default_log_name() : o.log_name;
  auto log = [&](const std::string& s) {
    if (o.log) o.log(s);
  };
  std::vector<const JobSpec*> todo;
  std::map<std::string, std::string> seen;  // job id -> result_file_identity when selected
  for (std::size_t k = 0; k < plan.jobs.size() && stop.stop_signal() == 0; ++k) {
    if (static_cast<int>(k % static_cast<std::size_t>(o.shard.count)) != o.shard.index) continue;
    ++summary.selected;
    const JobSpec& spec = plan.jobs[k];
    if (!plan.job_problems[k].empty()) {
      ++summary.unusable_specs;
      log("job " + spec.id + " (" + spec.body.id + ", " + spec.garments.id + ", " + spec.motion.id +
          ") cannot run: " + plan.job_problems[k] + "; `tryon batch plan` of the same manifest into this folder writes it again");
      continue;
    }
    const StoredResult stored = read_stored_result(run_dir, spec);
    const std::string why = reason_to_run(stored, o.retry_failed);
    if (why.empty()) {
      ++summary.already_done;
      summary.already_failed += stored.result->status == JobStatus::Failed;
      continue;
    }
    if (stored.state != StoredResult::State::Missing) log("job " + spec.id + " runs again: " + why);
    todo.push_back(&spec);
    seen[spec.id] = result_file_identity(run_dir, spec.id);
  }
  summary.to_run = static_cast<int>(todo.size());
  log("shard " + std::to_string(o.shard.index) + "/" + std::to_string(o.shard.count) + ": " +
      std::to_string(summary.selected) + " jobs, " + std::to_string(summary.already_done) + " done before, " +
      std::to_string(todo.size()) + " to run, " + std::to_string(o.jobs) + " at a time, " + std::to_string(threads) +
      " threads each; worker logs logs/" + summary.log_name + "-worker-*.log");
  std::map<std::string, const JobSpec*> by_id;
  for (const JobSpec* s : todo) by_id[s->id] = s;
  const IgnoreSigpipe ignore_sigpipe;
  std::vector<Worker> workers;
  int spawned = 0;
  std::size_t next = 0;
  int finished = 0;
  auto describe = [&](const std::string& id) {
    const JobSpec& s = *by_id.at(id);
    ++finished;
    return "[" + std::to_string(finished) + "/" + std::to_string(todo.size()) + "] " + id + " (" + s.body.id + ", " +
           s.garments.id + ", " + s.motion.id + ")";
  };
  auto completed = [&](const std::string& id, double seconds) {
    const StoredResult stored = read_stored_result(run_dir, *by_id.at(id));
    ++summary.ran;
    char buf[32];
    std::snprintf(buf, sizeof buf, " (%.1f s)", seconds);
    if (stored.state != StoredResult::State::Valid) {
      ++summary.failed;
      return log(describe(id) + ": its result does not stand: " + stored.problem);
    }
    const JobResult& r = *stored.result;
    summary.failed += r.status == JobStatus::Failed;
    log(describe(id) + ": " + to_string(r.status) + buf + (r.error.empty() ? "" : ": " + r.error));
  };
  // A worker died with `id` in progress.
  // Whether the job's result file is another than the one seen when the job
  // was selected: a worker wrote it.
  auto replaced = [&](const std::string& id) { return result_file_identity(run_dir, id) != seen.at(id); };
  auto died = [&](const std::string& id, int status, double seconds, pid_t pid, const fs::path& worker_log) {
    if (replaced(id)) return completed(id, seconds);
    if (WIFSIGNALED(status) && is_interruption(WTERMSIG(status))) {
      ++summary.interrupted;
      log(describe(id) + ": interrupted by signal " + std::to_string(WTERMSIG(status)) + ", left for the next run");
      return;
    }
    const std::string why = WIFSIGNALED(status)
                                ? "worker crashed with signal " + std::to_string(WTERMSIG(status)) + " (" +
                                      strsignal(WTERMSIG(status)) + ")"
                                : "worker exited with status " + std::to_string(WEXITSTATUS(status)) + " and no result";
    // Recorded unless another process holds the job (it records it then).
    const auto lock = lock_job(run_dir, id, false);
    if (!lock) {  // another runner's worker has the job now
      ++summary.done_elsewhere;
      return log(describe(id) + ": " + why + "; another runner has the job now");
    }
    if (replaced(id)) return completed(id, seconds);
    JobTimings t;
    t.threads = threads;
    t.total_ms = seconds * 1000;
    write_result(run_dir, failed_result(*by_id.at(id), "", why + " (see " + fs::relative(worker_log, run_dir).string() + ")"), t);
    append_journal(run_dir, "done " + id + " failed (runner) pid " + std::to_string(pid));
    ++summary.ran;
    ++summary.failed;
    log(describe(id) + ": failed: " + why);
  };
  // Reaps worker k (its output is at end of file, or it was stopped).
  auto reap = [&](std::size_t k) {
    Worker& w = workers[k];
    int status = 0;
    while (::waitpid(w.pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (!w.current.empty())
      died(w.current, status, std::chrono::duration<double>(Clock::now() - w.start).count(), w.pid, w.log);
    close_fd(w.to_worker);
    close_fd(w.from_worker);
    workers.erase(workers.begin() + static_cast<std::ptrdiff_t>(k));
  };
  while (true) {
    if (stop.stop_signal() != 0) {
      // Stopped from outside: the jobs in progress are left for the next run.
      summary.stop_signal = stop.stop_signal();
      for (Worker& w : workers) {
        if (!w.current.empty()) ::kill(w.pid, SIGTERM);
        close_fd(w.to_worker);  // an idle worker exits at end of input
      }
      while (!workers.empty()) reap(workers.size() - 1);
      log("stopped by signal " + std::to_string(summary.stop_signal) + " (" + strsignal(summary.stop_signal) + "): " +
          std::to_string(todo.size() - next) + " jobs not started");
      break;
    }
    // Start workers while there are fewer than --jobs and more jobs not
    // started than idle workers.
    std::size_t busy = 0;
    for (const Worker& w : workers) busy += !w.current.empty();
    while (workers.size() < static_cast<std::size_t>(o.jobs) && workers.size() - busy < todo.size() - next)
      workers.push_back(
          spawn_worker(o, run_dir, threads, worker_log(run_dir, summary.log_name, spawned++), stop.spawn_mask()));
    for (Worker& w : workers) {
      if (!w.current.empty() || w.to_worker < 0) continue;
      if (next < todo.size()) {
        w.current = todo[next++]->id;
        w.start = Clock::now();
        if (!send_line(w.to_worker, w.current + " " + seen.at(w.current))) close_fd(w.to_worker);  // died: seen at EOF below
      } else {
        close_fd(w.to_worker);  // nothing left: the worker exits
      }
    }
    if (workers.empty()) break;
    std::vector<pollfd> fds;
    for (const Worker& w : workers) fds.push_back({w.from_worker, POLLIN, 0});
    if (::ppoll(fds.data(), fds.size(), nullptr, stop.wait_mask()) < 0) {
      if (errno == EINTR) continue;
      throw IoError(std::string("poll failed: ") + std::strerror(errno));
    }
    for (std::size_t k = workers.size(); k-- > 0;) {
      if (fds[k].revents == 0) continue;
      Worker& w = workers[k];
      char chunk[4096];
      const ssize_t n = ::read(w.from_worker, chunk, sizeof chunk);
      if (n < 0 && errno == EINTR) continue;
      if (n > 0) {
        w.buffer.append(chunk, static_cast<std::size_t>(n));
        for (auto nl = w.buffer.find('\n'); nl != std::string::npos; nl = w.buffer.find('\n')) {
          const std::string line = w.buffer.substr(0, nl);
          w.buffer.erase(0, nl + 1);
          if (line == "done " + w.current) {
            completed(w.current, std::chrono::duration<double>(Clock::now() - w.start).count());
            w.current.clear();
          } else if (line == "skipped " + w.current) {
            // Another runner on this folder did it between our look and the worker's lock.
            ++summary.done_elsewhere;
            const StoredResult other = read_stored_result(run_dir, *by_id.at(w.current));
            const bool failed = other.result && other.result->status == JobStatus::Failed;
            summary.already_failed += failed;  // a failed job of the shard, whoever ran it
            log(describe(w.current) + ": done by another runner meanwhile" + (failed ? " (failed)" : ""));
            w.current.clear();
          }
        }
        continue;
      }
      reap(k);  // end of file: the worker exited (or died)
    }
  }
  return summary;
}

}  // namespace tryon::batch
