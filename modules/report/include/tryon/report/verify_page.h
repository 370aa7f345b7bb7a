#pragma once
// report.html of `tryon verify --report` (issue 22; docs/report.md): the
// verdict banner (clean, penetrating, undecided; frames and, with
// --continuous, intervals), every frame in a table with its counts, deepest
// inside vertex in mm and the clearance of clean frames, the per-frame
// plots, and every other field of the report below.
#include "tryon/report/report_html.h"

#include <nlohmann/json.hpp>

#include <string>

namespace tryon::report {

/// A report of `tryon verify --report` ("format": "tryon-verify-report").
bool is_verify_report(const nlohmann::json& report);

/// The page. @pre is_verify_report(report) (InvalidInput otherwise)
std::string verify_report_html(const nlohmann::json& report, const ImageLoader& files);

}  // namespace tryon::report
