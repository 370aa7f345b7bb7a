#pragma once
// Slurm job arrays for a run folder: task i of the array runs
// `tryon batch run RUN_DIR --shard i/N`. Tasks skip jobs that have a result,
// so submitting the same script again after node failures or cancelled
// tasks runs only what is missing; `tryon batch report` then merges.
#include <filesystem>
#include <string>

namespace tryon::batch {

struct SlurmOptions {
  std::string partition;   ///< empty: the cluster's default partition
  int max_parallel = 0;    ///< array tasks running at once (%N); 0: no limit
  int shards = 0;          ///< array size N; 0: one per job (at most 1000)
  int cpus_per_task = 1;   ///< --cpus-per-task, also the TBB threads of each job
  std::string time_limit;  ///< --time (e.g. "02:00:00"); empty: the partition's
  std::string job_name = "tryon-batch";
};

/// Whether `t` is a time limit sbatch accepts: minutes, minutes:seconds,
/// hours:minutes:seconds, days-hours, days-hours:minutes,
/// days-hours:minutes:seconds (minutes and seconds after a colon < 60, hours
/// after a day < 24), UNLIMITED or INFINITE.
bool is_slurm_time_limit(const std::string& t);

/// The sbatch script text. `tryon` is the absolute path of the program the
/// nodes run; `run_dir` absolute. Throws InvalidInput for bad options.
std::string slurm_array_script(const std::filesystem::path& tryon, const std::filesystem::path& run_dir,
                               int job_count, const SlurmOptions& options);

/// Writes RUN_DIR/slurm/batch.sbatch (and creates RUN_DIR/slurm/logs);
/// returns the script's path.
std::filesystem::path write_slurm_script(const std::filesystem::path& tryon, const std::filesystem::path& run_dir,
                                         const SlurmOptions& options);

}  // namespace tryon::batch
