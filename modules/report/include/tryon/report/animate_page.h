#pragma once
// report.html of `tryon animate` and `tryon demo` (issue 22; docs/report.md):
// what a QA engineer reads first. A verdict banner (clean, penetrating,
// unresolved or undecided; raw against final; intervals; the deepest
// violation), the violation events (runs of violating frames, the worst
// frame of each with where on the body and how deep), the 3D viewer of
// viewer.bin, per-frame plots with units that move the viewer when clicked,
// the pictures, the stage timings in pipeline order, and every other field
// of report.json below. Self-contained: pictures, viewer.bin and the
// viewer's script are embedded.
#include "tryon/report/report_html.h"

#include <nlohmann/json.hpp>

#include <string>

namespace tryon::report {

/// A report.json written by the animation pipeline (has config.motion,
/// verdict.frames_verified and frames).
bool is_animate_report(const nlohmann::json& report);

/// The page; `files` gives the pictures and viewer.bin named in the report
/// (without them, pictures are linked and the viewer says it has no data).
/// @pre is_animate_report(report)
std::string animate_report_html(const nlohmann::json& report, const ImageLoader& files);

}  // namespace tryon::report
