#pragma once
// What a run folder holds for one job, read back and checked: the engine
// never trusts a file it did not just write. A result counts only when it
// parses, its checksum holds (job_result_to_json), it agrees with its job
// spec and with itself (result_inconsistencies), and its pictures are on
// disk with the checksums it holds. `batch run` runs again every job whose
// result does not count; `batch report` counts an unreadable result as
// missing and an inconsistent one as failed, with the reason (docs/batch.md,
// "Integrity").
#include "tryon/batch/job.h"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace tryon::batch {

/// Paths inside a run folder.
std::filesystem::path result_path(const std::filesystem::path& run_dir, const std::string& id);
std::filesystem::path timings_path(const std::filesystem::path& run_dir, const std::string& id);

struct StoredResult {
  enum class State {
    Missing,       ///< no results/<id>.json
    Unreadable,    ///< not a result: truncated, empty, not JSON, not the format
    Inconsistent,  ///< a result that does not check: checksum, another job, status against verdicts
    Valid,
  };
  State state = State::Missing;
  /// Valid only.
  std::optional<JobResult> result;
  /// Unreadable or Inconsistent: why, naming the file.
  std::string problem;
  /// Valid: per result->pictures, whether it is on disk with its checksum.
  std::vector<bool> picture_present;
  /// Valid: the first picture missing or changed, in words ("" when none).
  std::string picture_problem;
};

/// Rules 2 and 3 of docs/batch.md "Integrity" for a result parsed from
/// `text`: its checksum (result_checksum_problem) and its agreement with
/// `spec` and itself (result_inconsistencies), one sentence each, each
/// naming `name`; empty when it checks. The reader of a stored result and
/// the worker about to store one both ask this.
std::vector<std::string> result_check_problems(const JobSpec& spec, const std::string& text, const JobResult& parsed,
                                               const std::string& name);

/// Reads and checks results/<id>.json of `spec` and the pictures it names.
/// Throws only for a folder that cannot be read (IoError).
StoredResult read_stored_result(const std::filesystem::path& run_dir, const JobSpec& spec);

/// The identity of results/<id>.json as a file ("<device>:<inode>", "-"
/// when there is none): every write replaces it by a new file (an atomic
/// rename), so a changed identity means a new result was written.
std::string result_file_identity(const std::filesystem::path& run_dir, const std::string& id);

/// Why `batch run` must run the job, in words ("" when its result stands):
/// no result, an unreadable or inconsistent one, a picture missing or
/// changed, or (with `retry_failed`) a Failed result.
std::string reason_to_run(const StoredResult& stored, bool retry_failed);

}  // namespace tryon::batch
