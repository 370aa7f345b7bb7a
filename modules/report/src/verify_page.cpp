#include "tryon/report/verify_page.h"

#include "generic_page.h"
#include "page_format.h"
#include "tryon/core/errors.h"
#include "tryon/report/html.h"

#include <sstream>

namespace tryon::report {

using nlohmann::json;

namespace {

using namespace internal;

// The deepest inside vertex of a frame record (its list is sorted deepest
// first; NaN without one).
double deepest_inside(const json& frame) {
  const json& inside = member(frame, "inside_vertices");
  return inside.is_array() && !inside.empty() ? number(inside[0], "depth") : std::nan("");
}

// The frames' own statuses, counted (the banner trusts them, not a summary
// that an edit could have left behind).
struct StatusCounts {
  long long frames = 0, clean = 0, penetrating = 0, too_close = 0, undecided = 0;
};

StatusCounts counted_statuses(const json& report) {
  StatusCounts c;
  for (const json& f : member(report, "frames")) {
    ++c.frames;
    const std::string st = text(f, "status");
    if (st == "clean") ++c.clean;
    else if (st == "penetrating") ++c.penetrating;
    else if (st == "too_close") ++c.too_close;
    else ++c.undecided;  // undecided, or a status this page does not know
  }
  return c;
}

std::string banner(const json& report) {
  const json& s = member(report, "summary");
  const json& iv = member(report, "interval_summary");
  const StatusCounts c = counted_statuses(report);
  const long long frames = c.frames, clean = c.clean, undecided = c.undecided;
  const bool summary_agrees = count(s, "frames") == c.frames && count(s, "clean") == c.clean &&
                              count(s, "penetrating") == c.penetrating && count(s, "too_close") == c.too_close &&
                              count(s, "undecided") == c.undecided;
  std::string key, headline;
  if (!summary_agrees) {
    key = "undecided", headline = "Undecided: the report's summary does not match its frames (edited or incomplete)";
  } else if (c.penetrating > 0) {
    key = "penetrating", headline = "Penetrating: " + grouped(c.penetrating) + " of " + grouped(frames) + " frames" +
                                    (c.too_close > 0 ? ", " + grouped(c.too_close) + " more too close" : "");
  } else if (c.too_close > 0) {
    key = "penetrating", headline = "Too close: " + grouped(c.too_close) + " of " + grouped(frames) +
                                    " frames closer than the clearance threshold";
  } else if (count(iv, "penetrating") > 0) {
    key = "penetrating", headline = "Penetrating between frames: " + grouped(count(iv, "penetrating")) + " intervals";
  } else if (undecided > 0 || count(iv, "undecided") > 0 || frames == 0) {
    key = "undecided", headline = "Undecided: no proof either way for " + grouped(undecided) + " frames" +
                                  (count(iv, "undecided") > 0 ? " and " + grouped(count(iv, "undecided")) + " intervals" : "");
  } else {
    key = "clean", headline = "Clean: all " + grouped(frames) + " frames proven free of penetration" +
                              (iv.is_object() ? ", and the intervals between them" : " (intervals between frames not checked)");
  }
  std::ostringstream o;
  o << "<div class=\"banner " << key << "\" id=\"verdict\" data-status=\"" << key << "\">\n<p class=\"verdict\">"
    << html_escape(headline) << "</p>\n<p>Frames: " << field(report, grouped(clean), "/summary/clean") << " clean, "
    << field(report, grouped(count(s, "penetrating")), "/summary/penetrating") << " penetrating, "
    << field(report, grouped(count(s, "too_close")), "/summary/too_close") << " too close, "
    << field(report, grouped(undecided), "/summary/undecided") << " undecided, of "
    << field(report, grouped(frames), "/summary/frames") << ".</p>\n";
  if (iv.is_object())
    o << "<p>Between frames: " << field(report, grouped(count(iv, "clean")), "/interval_summary/clean") << " of "
      << field(report, grouped(count(iv, "checked")), "/interval_summary/checked") << " intervals proven clean, "
      << field(report, grouped(count(iv, "penetrating")), "/interval_summary/penetrating") << " penetrating, "
      << field(report, grouped(count(iv, "undecided")), "/interval_summary/undecided") << " undecided.</p>\n";
  double deepest = 0;
  std::string at;
  for (const json& f : member(report, "frames"))
    if (deepest_inside(f) > deepest) deepest = deepest_inside(f), at = text(f, "frame");
  if (deepest > 0) o << "<p>Deepest garment vertex inside the body: <b>" << mm(deepest) << "</b> at frame "
                     << html_escape(at) << ".</p>\n";
  o << "</div>\n";
  return o.str();
}

std::string frames_section(const json& report) {
  const json& frames = member(report, "frames");
  if (!frames.is_array() || frames.empty()) return "";
  std::vector<std::vector<TableCell>> rows;
  LinePlot inside, crossing, depth, clearance;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const json& f = frames[i];
    const json& c = member(f, "counts");
    const std::string at = "/frames/" + std::to_string(i) + "/";
    const bool clean = text(f, "status") == "clean";
    const double d = deepest_inside(f), gap = number(member(f, "clearance"), "min");
    rows.push_back({cell(report, at + "frame", text(f, "frame"), false),
                    cell(report, at + "status", text(f, "status"), false),
                    cell(report, at + "counts/inside_vertices", grouped(count(c, "inside_vertices"))),
                    cell(report, at + "counts/intersecting_pairs", grouped(count(c, "intersecting_pairs"))),
                    {grouped(count(c, "touching_vertices") + count(c, "too_close_vertices")), "", true},
                    d > 0 ? cell(report, at + "inside_vertices/0/depth", mm(d)) : TableCell{"", "", true},
                    clean && std::isfinite(gap) ? cell(report, at + "clearance/min", mm(gap)) : TableCell{"—", "", true},
                    cell(report, at + "reason", text(f, "reason"), false)});
    for (LinePlot* p : {&inside, &crossing, &depth, &clearance}) p->x.push_back(static_cast<double>(i));
    auto add = [](LinePlot& p, double y) {
      if (p.series.empty()) p.series.push_back({"frames", {}, "#c62828"});
      p.series[0].y.push_back(y);
    };
    add(inside, static_cast<double>(count(c, "inside_vertices")));
    add(crossing, static_cast<double>(count(c, "intersecting_pairs")));
    add(depth, d > 0 ? 1000 * d : 0.0);
    add(clearance, clean ? 1000 * gap : std::nan(""));
  }
  auto finish = [](LinePlot& p, const char* title, const char* y, const char* field) {
    p.title = title;
    p.x_label = "frame (in the report's order)";
    p.y_label = y;
    p.width = 1100;
    p.height = 230;
    p.field = field;
    return svg_line_plot(p);
  };
  std::ostringstream o;
  o << "<section id=\"frames\">\n<h2>Per frame</h2>\n"
    << finish(inside, "Garment vertices inside the body", "vertices", "/frames/*/counts/inside_vertices")
    << finish(crossing, "Crossing face pairs", "face pairs", "/frames/*/counts/intersecting_pairs")
    << finish(depth, "Deepest garment vertex inside the body", "depth (mm)", "/frames/*/inside_vertices")
    << finish(clearance, "Smallest clearance of clean frames", "clearance (mm)", "/frames/*/clearance")
    << html_table({"frame", "status", "inside vertices", "crossing pairs", "touching or too close", "deepest",
                   "clearance (clean frames)", "reason"},
                  rows)
    << "<p class=\"note\">Each frame's full record (the listed pairs and vertices, timings) is in the report "
       "JSON.</p>\n</section>\n";
  return o.str();
}

}  // namespace

bool is_verify_report(const json& report) {
  return text(report, "format") == "tryon-verify-report" && member(report, "frames").is_array();
}

std::string verify_report_html(const json& report, const ImageLoader& files) {
  if (!is_verify_report(report)) throw InvalidInput("verify_report_html: not a report of tryon verify --report");
  const std::string title = "tryon verify: " + text(report, "garment") + " on " + text(report, "body");
  std::ostringstream s;
  s << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" << html_escape(title)
    << "</title>\n<style>" << kPageStyle << "</style>\n</head>\n<body>\n<h1>" << html_escape(title) << "</h1>\n"
    << banner(report) << frames_section(report)
    << "<section id=\"all-fields\">\n<h2>Every field of the report</h2>\n<details><summary>show (the frames' "
       "records are in the table above and in full in the JSON)</summary>\n"
    << generic_sections_html(report, files, {"frames"}, "field-") << "</details>\n</section>\n</body>\n</html>\n";
  return s.str();
}

}  // namespace tryon::report
