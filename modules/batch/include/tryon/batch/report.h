#pragma once
// The merged report of a run folder: report.json, junit.xml (one test case
// per job) and report.html (pass/fail matrix bodies x garments per motion,
// worst cases, clearance distribution, timings), written atomically into the
// run folder; timings.json holds the timings. Everything but timings.json and
// the HTML section between <!-- timings:begin --> and <!-- timings:end -->
// depends only on the results, so two runs of one plan give equal bytes
// however they were interrupted, sharded or parallelised. Formats in docs/batch.md.
#include <filesystem>
#include <string>

namespace tryon::batch {

struct ReportSummary {
  int jobs = 0, clean = 0, penetrating = 0, too_close = 0, undecided = 0, failed = 0, missing = 0;
  /// Of `missing`: results that cannot be read (truncated, empty, not JSON).
  int results_unreadable = 0;
  /// Of `failed`: results that do not check (stored_result.h), and jobs
  /// whose jobs/<id>.json cannot be used.
  int results_not_checking = 0, unusable_job_specs = 0;
  /// Jobs whose result stands but a picture of it is missing or changed.
  int pictures_missing_or_changed = 0;
  /// 0 every job clean; 4 any job failed or without result, or a picture
  /// missing or changed; otherwise 3 (some job penetrating or too close);
  /// otherwise 5 (some job undecided).
  int exit_code = 0;
};

/// Reads plan and results, writes report.json, junit.xml, report.html and
/// timings.json into `run_dir`, after removing those of an earlier report
/// (a report that fails leaves none). A result that cannot be read counts as
/// missing, one that does not check (or a job spec that cannot be used) as
/// failed, each with its reason. Throws InvalidInput for a bad run folder.
ReportSummary write_batch_report(const std::filesystem::path& run_dir);

/// The report.html that write_batch_report writes, from the run folder as
/// it is now, without writing anything (`tryon report-html` of a batch
/// report.json). Throws InvalidInput for a bad run folder.
std::string batch_report_html(const std::filesystem::path& run_dir);

/// `html` without its timings section (what compares between runs).
std::string html_without_timings(const std::string& html);

}  // namespace tryon::batch
