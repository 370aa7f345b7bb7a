#pragma once
// Verification reports for people and machines: JSON (one record per frame)
// and JUnit XML (one test case per frame, so CI dashboards show failures).
// Formats are documented in docs/verify.md.
#include "tryon/verify/frame_verifier.h"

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

/// The whole report as JSON text (2-space indented).
std::string report_to_json(const std::vector<FrameReport>& frames, const ReportContext& context);

/// JUnit XML: a testsuite with one testcase per frame; penetrating and
/// too-close frames are failures, undecided frames errors.
std::string report_to_junit(const std::vector<FrameReport>& frames, const ReportContext& context);

/// Written atomically.
void write_text_file(const std::filesystem::path& path, const std::string& text);

}  // namespace tryon::verify
