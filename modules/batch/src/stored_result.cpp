#include "tryon/batch/stored_result.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/checksum.h"
#include "tryon/core/errors.h"

#include <sys/stat.h>

namespace tryon::batch {

namespace fs = std::filesystem;

fs::path result_path(const fs::path& run_dir, const std::string& id) { return run_dir / "results" / (id + ".json"); }
fs::path timings_path(const fs::path& run_dir, const std::string& id) { return run_dir / "timings" / (id + ".json"); }

namespace {

// Each picture of a valid result: on disk with the checksum the result holds.
void check_pictures(const fs::path& run_dir, StoredResult& s) {
  for (const JobPicture& p : s.result->pictures) {
    const fs::path path = run_dir / p.file;
    std::error_code ec;
    const bool present = fs::is_regular_file(path, ec);
    bool same = false;
    try {
      same = present && file_sha256(path) == p.sha256;
    } catch (const Error&) {
      // Unreadable: as good as changed.
    }
    s.picture_present.push_back(same);
    if (!same && s.picture_problem.empty())
      s.picture_problem = p.file + (present ? " differs from the picture its result was written with" : " is missing");
  }
}

}  // namespace

std::string result_file_identity(const fs::path& run_dir, const std::string& id) {
  struct stat st {};
  if (::stat(result_path(run_dir, id).c_str(), &st) != 0) return "-";
  return std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
}

std::vector<std::string> result_check_problems(const JobSpec& spec, const std::string& text, const JobResult& parsed,
                                               const std::string& name) {
  std::vector<std::string> problems;
  if (const std::string c = result_checksum_problem(text, name); !c.empty()) problems.push_back(c);
  for (const std::string& p : result_inconsistencies(spec, parsed)) problems.push_back(name + ": " + p);
  return problems;
}

StoredResult read_stored_result(const fs::path& run_dir, const JobSpec& spec) {
  StoredResult s;
  const fs::path path = result_path(run_dir, spec.id);
  std::error_code ec;
  if (!fs::exists(path, ec)) return s;
  const std::string name = "results/" + spec.id + ".json";
  std::string text;
  try {
    text = read_file_to_string(path);
    s.result = job_result_from_json(text, name);
  } catch (const std::exception& e) {  // our errors, and nlohmann's for a member of the wrong type
    s.state = StoredResult::State::Unreadable;
    s.problem = text.empty() ? name + ": empty file" : e.what();
    s.result.reset();
    return s;
  }
  const std::vector<std::string> problems = result_check_problems(spec, text, *s.result, name);
  if (!problems.empty()) {
    s.state = StoredResult::State::Inconsistent;
    s.problem = problems.front();
    for (std::size_t k = 1; k < problems.size(); ++k) s.problem += "; " + problems[k].substr(name.size() + 2);
    s.result.reset();
    return s;
  }
  s.state = StoredResult::State::Valid;
  check_pictures(run_dir, s);
  return s;
}

std::string reason_to_run(const StoredResult& s, bool retry_failed) {
  switch (s.state) {
    case StoredResult::State::Missing: return "no result";
    case StoredResult::State::Unreadable:
    case StoredResult::State::Inconsistent: return s.problem;
    case StoredResult::State::Valid: break;
  }
  if (!s.picture_problem.empty()) return s.picture_problem;
  if (retry_failed && s.result->status == JobStatus::Failed) return "failed before (--retry-failed): " + s.result->error;
  return "";
}

}  // namespace tryon::batch
