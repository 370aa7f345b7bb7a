#pragma once
// The batch manifest (JSON, schema in docs/batch.md) and its expansion into
// jobs: one per (body, garment set, motion), in manifest order (bodies
// outermost, motions innermost), each with a stable id.
//
// Checking collects every problem before reporting: unknown keys, wrong
// types, missing files, unreadable motions and frame ranges outside them,
// duplicate ids, parameter sets the feasibility predictor refuses
// (feasibility.h), generated garments on a body that is a file. Each problem
// names the manifest line and the member as a JSON pointer
// ("batch.json:14: /bodies/2/parameters/height: ...").
#include "tryon/batch/job.h"
#include "tryon/core/errors.h"

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace tryon::batch {

/// Thrown by plan_jobs: every problem found, one per line in what().
class ManifestError : public InvalidInput {
 public:
  explicit ManifestError(std::vector<std::string> problems);
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
};

struct Plan {
  std::string manifest;         ///< absolute path of the manifest
  std::string manifest_sha256;
  std::string name;             ///< the manifest's "name" (default: the file stem)
  /// Row/column labels of the report matrix, in manifest order (expanded ids).
  std::vector<std::string> bodies, garments, motions;
  std::vector<JobSpec> jobs;
  /// read_plan only, per job in the order of `jobs`: why its jobs/<id>.json
  /// cannot be used (missing, not a job spec, another job's), or empty. Such
  /// a job holds only its id and its body, garment set and motion ids (from
  /// plan.json); it fails alone (docs/batch.md, "Integrity").
  std::vector<std::string> job_problems;
};

/// Longest manifest accepted (16 MiB: a manifest lists files and parameters;
/// one of a million bodies would still fit). Nesting is limited to
/// kMaxJsonDepth levels (core/json_file.h), in JSON and YAML alike.
inline constexpr std::size_t kMaxManifestBytes = std::size_t{16} << 20;

/// Reads, checks and expands a manifest; relative paths in it are relative to
/// its folder. Throws ManifestError listing every problem, IoError if the
/// manifest itself cannot be read.
Plan plan_jobs(const std::filesystem::path& manifest);

/// Same from text (`name` in messages, relative paths against `base_folder`).
Plan plan_jobs_from_text(const std::string& text, const std::string& name, const std::filesystem::path& base_folder);

/// Creates the run folder: plan.json, jobs/<id>.json and the empty results/,
/// timings/, logs/ and locks/ folders. The folder is built beside `run_dir`
/// and renamed into place, so it exists complete or not at all. An existing
/// run folder with the same plan is left as it is (returns false), except
/// that its job specs that are missing or differ from the plan's are written
/// again (their ids appended to `restored_job_specs` when given); one with
/// another plan, or any other non-empty folder, is an InvalidInput.
/// Returns true when the folder was created.
bool write_plan(const Plan& plan, const std::filesystem::path& run_dir,
                std::vector<std::string>* restored_job_specs = nullptr);

/// plan.json's text for `plan` (what write_plan writes).
std::string plan_to_json(const Plan& plan);

/// Reads a run folder's plan (jobs from jobs/<id>.json with read_job_spec; a
/// job whose spec cannot be used is kept with its problem in job_problems).
/// Throws InvalidInput / IoError naming the file for a plan.json that does
/// not read or does not list one job per body x garment set x motion.
Plan read_plan(const std::filesystem::path& run_dir);

/// jobs/<id>.json of a run folder, checked: a job spec, of job `id`, whose
/// content is the one `id` stands for (job_id_of: a hand edit that keeps the
/// id is caught). Throws InvalidInput naming the file otherwise.
JobSpec read_job_spec(const std::filesystem::path& run_dir, const std::string& id);

}  // namespace tryon::batch
