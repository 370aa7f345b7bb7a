#include "tryon/batch/slurm.h"

#include "tryon/batch/manifest.h"
#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <sstream>
#include <vector>

namespace tryon::batch {

namespace fs = std::filesystem;

namespace {

// Single-quoted for sh.
std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Letters, digits, '-', '_' and '.' (a partition or job name on an #SBATCH
// line, which sbatch reads without a shell).
bool is_name(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
  });
}

// One or more decimal digits, at most `max` when max >= 0.
bool is_count(const std::string& s, long max) {
  if (s.empty() || s.size() > 9 || !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return false;
  return max < 0 || std::stol(s) <= max;
}

// Parts of `s` between `sep`s.
std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts(1);
  for (char c : s) {
    if (c == sep) parts.emplace_back();
    else parts.back().push_back(c);
  }
  return parts;
}

}  // namespace

bool is_slurm_time_limit(const std::string& t) {
  if (t == "UNLIMITED" || t == "INFINITE") return true;
  const std::vector<std::string> day = split(t, '-');
  if (day.size() > 2) return false;
  const std::vector<std::string> hms = split(day.back(), ':');
  if (hms.size() > 3) return false;
  if (day.size() == 2) {  // days-hours[:minutes[:seconds]]
    if (!is_count(day[0], -1) || !is_count(hms[0], 23)) return false;
    for (std::size_t k = 1; k < hms.size(); ++k)
      if (!is_count(hms[k], 59)) return false;
    return true;
  }
  // minutes, minutes:seconds or hours:minutes:seconds.
  if (!is_count(hms[0], -1)) return false;
  for (std::size_t k = 1; k < hms.size(); ++k)
    if (!is_count(hms[k], 59)) return false;
  return true;
}

std::string slurm_array_script(const fs::path& tryon, const fs::path& run_dir, int job_count, const SlurmOptions& o) {
  if (job_count < 1) throw InvalidInput(run_dir.string() + ": the plan has no job");
  if (o.max_parallel < 0) throw InvalidInput("--max-parallel must be >= 0");
  if (o.shards < 0) throw InvalidInput("--shards must be >= 0");
  if (o.cpus_per_task < 1) throw InvalidInput("--cpus-per-task must be >= 1");
  if (!o.partition.empty())
    for (const std::string& p : split(o.partition, ','))
      if (!is_name(p))
        throw InvalidInput("--partition " + o.partition + ": not a partition name (letters, digits, '-', '_', '.'; "
                           "several separated by commas)");
  if (!o.time_limit.empty() && !is_slurm_time_limit(o.time_limit))
    throw InvalidInput("--time " + o.time_limit + ": not a Slurm time limit (minutes, minutes:seconds, "
                       "hours:minutes:seconds, days-hours, days-hours:minutes, days-hours:minutes:seconds, "
                       "or UNLIMITED; e.g. 02:00:00)");
  if (!is_name(o.job_name)) throw InvalidInput("--job-name " + o.job_name + ": letters, digits, '-', '_', '.'");
  // sbatch reads "#SBATCH --output=PATH" without a shell: no quoting there.
  const std::string dir = run_dir.string();
  if (std::any_of(dir.begin(), dir.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)) || std::iscntrl(static_cast<unsigned char>(c)); }))
    throw InvalidInput(dir + ": a run folder for Slurm must have no spaces or control characters in its path "
                       "(sbatch's #SBATCH --output line cannot quote them)");
  // Slurm's default MaxArraySize is 1001 (indices 0..1000).
  const int shards = std::min(o.shards > 0 ? o.shards : job_count, std::min(job_count, 1000));
  std::ostringstream s;
  s << "#!/bin/bash\n";
  s << "# Written by `tryon batch slurm`: task i runs shard i of " << shards << ".\n";
  s << "# Submit again after failures: tasks skip the jobs that have a result.\n";
  s << "#SBATCH --job-name=" << o.job_name << "\n";
  s << "#SBATCH --array=0-" << shards - 1;
  if (o.max_parallel > 0) s << "%" << o.max_parallel;
  s << "\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.time_limit.empty()) s << "#SBATCH --time=" << o.time_limit << "\n";
  s << "#SBATCH --ntasks=1\n";
  s << "#SBATCH --cpus-per-task=" << o.cpus_per_task << "\n";
  // sbatch reads #SBATCH lines without a shell, so the path is not quoted;
  // %A is the array job id, %a the task index.
  s << "#SBATCH --output=" << (run_dir / "slurm" / "logs" / "%A_%a.out").string() << "\n";
  s << "set -eu\n";
  s << "exec " << shell_quote(tryon.string()) << " batch run " << shell_quote(run_dir.string())
    << " --shard \"${SLURM_ARRAY_TASK_ID}/" << shards << "\" --jobs 1 --threads " << o.cpus_per_task << "\n";
  return s.str();
}

fs::path write_slurm_script(const fs::path& tryon, const fs::path& run_dir_in, const SlurmOptions& options) {
  const fs::path run_dir = fs::absolute(run_dir_in);
  const Plan plan = read_plan(run_dir);
  const std::string text = slurm_array_script(fs::absolute(tryon), run_dir, static_cast<int>(plan.jobs.size()), options);
  fs::create_directories(run_dir / "slurm" / "logs");
  const fs::path path = run_dir / "slurm" / "batch.sbatch";
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
  ::chmod(path.c_str(), 0755);
  return path;
}

}  // namespace tryon::batch
