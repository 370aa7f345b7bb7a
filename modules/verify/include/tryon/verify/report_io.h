#pragma once
// Verification reports for people and machines: JSON (one record per frame)
// and JUnit XML (one test case per frame, so CI dashboards show failures).
// Formats are documented in docs/verify.md.
#include "tryon/verify/continuous_verifier.h"
#include "tryon/verify/frame_verifier.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace tryon::verify {

struct ReportContext {
  std::string body;      ///< what the body input was (file name)
  std::string garment;   ///< what the garment input was
  std::vector<std::string> frame_names;  ///< one per report; empty: "frame N"
  VerifyOptions options;
  /// At most this many pairs and inside vertices are listed per frame (the
  /// counts are always complete; inside vertices are listed deepest first).
  int max_listed = 200;
};

/// One interval of the continuous-time proof, between two named frames.
struct IntervalRecord {
  std::string from, to;
  IntervalReport report;
};

/// One frame as a JSON record (docs/verify.md; `tryon verify --json`'s
/// "frames" entries), at most `max_listed` pairs and inside vertices listed.
nlohmann::json frame_report_to_json(const FrameReport& report, const std::string& name, int max_listed = 200);

/// One interval as a JSON record (docs/verify.md).
nlohmann::json interval_to_json(const IntervalRecord& interval);

/// Counts of interval statuses: {checked, clean, penetrating, undecided}.
nlohmann::json interval_summary(const std::vector<IntervalRecord>& intervals);

/// The whole report as JSON text (2-space indented); `intervals` (the
/// continuous-time proof, when it ran) add a list and a summary.
std::string report_to_json(const std::vector<FrameReport>& frames, const ReportContext& context,
                           const std::vector<IntervalRecord>& intervals = {});

/// JUnit XML: a testsuite with one testcase per frame and one per interval;
/// penetrating and too-close frames and penetrating intervals are failures,
/// undecided ones errors.
std::string report_to_junit(const std::vector<FrameReport>& frames, const ReportContext& context,
                            const std::vector<IntervalRecord>& intervals = {});

/// Written atomically.
void write_text_file(const std::filesystem::path& path, const std::string& text);

}  // namespace tryon::verify
