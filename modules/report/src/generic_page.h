#pragma once
// The generic part of report pages: any JSON value as tables, pictures and
// plots, each shown value with its JSON pointer (report_html.h). Internal to
// the report module: report_html.cpp's generic page and the animate page's
// "every field" section share it.
#include "tryon/report/report_html.h"

#include <nlohmann/json.hpp>

#include <set>
#include <string>

namespace tryon::report::internal {

/// The page's style sheet (fits a 1,280 px window, readable at 400 px).
extern const char* const kPageStyle;

/// One <section> per top-level field of `report` not in `skip`, known
/// sections first in reading order; each section's id is `id_prefix` and
/// the field's name.
std::string generic_sections_html(const nlohmann::json& report, const ImageLoader& images,
                                  const std::set<std::string>& skip, const std::string& id_prefix = "");

}  // namespace tryon::report::internal
