#include "tryon/report/report_html.h"

#include "generic_page.h"
#include "tryon/report/animate_page.h"
#include "tryon/report/verify_page.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/report/html.h"
#include "tryon/core/json_file.h"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <ostream>
#include <set>
#include <sstream>

namespace tryon::report {

using nlohmann::json;

std::string report_value_text(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number()) return format_number(v.get<double>());
  if (v.is_null()) return "n/a";
  return v.dump();
}

ImageLoader image_loader_from_folder(const std::string& folder) {
  return [folder](const std::string& file) -> std::optional<std::string> {
    const std::filesystem::path p = std::filesystem::path(folder) / file;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(p, ec)) return std::nullopt;
    return read_file_to_string(p);
  };
}

namespace {


std::string child(const std::string& ptr, const std::string& key) { return ptr + "/" + json_pointer_token(key); }
std::string child(const std::string& ptr, std::size_t i) { return ptr + "/" + std::to_string(i); }

bool is_scalar(const json& v) { return !v.is_object() && !v.is_array(); }

TableCell value_cell(const json& v, const std::string& ptr) { return {html_escape(report_value_text(v)), ptr}; }

constexpr const char* const kSeriesColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#17becf"};

class PageBuilder {
 public:
  PageBuilder(const json& report, const ImageLoader& images, std::string id_prefix = "")
      : report_(report), images_(images), id_prefix_(std::move(id_prefix)) {}

  // A value of any kind as HTML: scalars as text, objects as key/value
  // tables (nested values inside), arrays of objects as tables with one
  // column per key, arrays of scalars as one row.
  std::string block(const json& v, const std::string& ptr) {
    if (is_scalar(v)) return "<p data-field=\"" + html_escape(ptr) + "\">" + html_escape(report_value_text(v)) + "</p>\n";
    if (v.is_object()) return object_table(v, ptr);
    return array_block(v, ptr);
  }

  std::string object_table(const json& v, const std::string& ptr) {
    std::vector<std::vector<TableCell>> rows;
    for (auto it = v.begin(); it != v.end(); ++it) {
      const std::string p = child(ptr, it.key());
      if (is_scalar(it.value())) rows.push_back({{html_escape(it.key()), ""}, value_cell(it.value(), p)});
      else rows.push_back({{html_escape(it.key()), ""}, {block(it.value(), p), ""}});
    }
    return html_table({}, rows);
  }

  std::string array_block(const json& v, const std::string& ptr) {
    if (v.empty()) return "<p>(none)</p>\n";
    const bool all_objects = std::all_of(v.begin(), v.end(), [](const json& e) { return e.is_object(); });
    if (!all_objects) {
      std::vector<TableCell> row;
      for (std::size_t i = 0; i < v.size(); ++i)
        row.push_back(is_scalar(v[i]) ? value_cell(v[i], child(ptr, i)) : TableCell{block(v[i], child(ptr, i)), ""});
      return html_table({}, {row});
    }
    const bool all_images = std::all_of(v.begin(), v.end(), [](const json& e) {
      return e.contains("image") && e["image"].is_string();
    });
    if (all_images) return gallery(v, ptr);
    // Columns: every key, in order of first appearance.
    std::vector<std::string> keys;
    std::set<std::string> seen;
    for (const json& e : v)
      for (auto it = e.begin(); it != e.end(); ++it)
        if (seen.insert(it.key()).second) keys.push_back(it.key());
    std::vector<std::vector<TableCell>> rows;
    for (std::size_t i = 0; i < v.size(); ++i) {
      std::vector<TableCell> row;
      for (const std::string& k : keys) {
        const std::string p = child(child(ptr, i), k);
        if (!v[i].contains(k)) row.push_back({"", ""});
        else if (is_scalar(v[i][k])) row.push_back(value_cell(v[i][k], p));
        else row.push_back({block(v[i][k], p), ""});
      }
      rows.push_back(row);
    }
    return html_table(keys, rows);
  }

  // Pictures with their other fields as the caption.
  std::string gallery(const json& v, const std::string& ptr) {
    std::ostringstream s;
    s << "<div class=\"gallery\">\n";
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string file = v[i]["image"].get<std::string>();
      const std::string p = child(child(ptr, i), "image");
      std::string src = html_escape(file);
      if (images_)
        if (const auto bytes = images_(file)) src = png_data_uri(*bytes);
      s << "<figure><img src=\"" << src << "\" alt=\"" << html_escape(file) << "\" data-field=\"" << html_escape(p)
        << "\">\n<figcaption>";
      json rest = v[i];
      rest.erase("image");
      if (!rest.empty()) s << object_table(rest, child(ptr, i));
      s << "<span data-field=\"" << html_escape(p) << "\">" << html_escape(file) << "</span>";
      s << "</figcaption></figure>\n";
    }
    s << "</div>\n";
    return s.str();
  }

  // Per-frame records: one plot per numeric field over time (or frame
  // number), then the full table folded away.
  std::string frames(const json& v, const std::string& ptr) {
    if (!v.is_array() || v.empty() || !std::all_of(v.begin(), v.end(), [](const json& e) { return e.is_object(); }))
      return block(v, ptr);
    auto numeric_everywhere = [&](const std::string& key) {
      return std::all_of(v.begin(), v.end(), [&](const json& e) { return e.contains(key) && e[key].is_number(); });
    };
    std::string x_key;
    for (const char* k : {"time", "frame", "index"})
      if (numeric_everywhere(k)) {
        x_key = k;
        break;
      }
    std::vector<double> x;
    for (std::size_t i = 0; i < v.size(); ++i) x.push_back(x_key.empty() ? static_cast<double>(i) : v[i][x_key].get<double>());
    // Numeric (or null where unknown) fields, in order of first appearance.
    std::vector<std::string> keys;
    std::set<std::string> seen;
    for (const json& e : v)
      for (auto it = e.begin(); it != e.end(); ++it)
        if (it.key() != x_key && (it.value().is_number() || it.value().is_null()) && seen.insert(it.key()).second)
          keys.push_back(it.key());
    std::ostringstream s;
    int colour = 0;
    for (const std::string& k : keys) {
      const bool has_number = std::any_of(v.begin(), v.end(), [&](const json& e) { return e.contains(k) && e[k].is_number(); });
      if (!has_number || k == "frame" || k == "index") continue;
      LinePlot plot;
      plot.title = k + " per frame";
      plot.x_label = x_key.empty() ? "frame index" : x_key;
      plot.y_label = k;
      plot.x = x;
      plot.field = ptr + "/*/" + json_pointer_token(k);
      PlotSeries ser;
      ser.name = k;
      ser.colour = kSeriesColours[colour++ % 6];
      for (const json& e : v)
        ser.y.push_back(e.contains(k) && e[k].is_number() ? e[k].get<double>() : std::numeric_limits<double>::quiet_NaN());
      plot.series.push_back(ser);
      s << svg_line_plot(plot);
    }
    s << "<details><summary>all " << v.size() << " frames</summary>\n" << array_block(v, ptr) << "</details>\n";
    return s.str();
  }

  std::string section(const std::string& key, const std::string& heading) {
    const json& v = report_[key];
    const std::string ptr = child("", key);
    std::ostringstream s;
    s << "<section id=\"" << html_escape(id_prefix_ + key) << "\">\n<h2>" << html_escape(heading) << "</h2>\n";
    if (key == "frames") s << frames(v, ptr);
    else s << block(v, ptr);
    s << "</section>\n";
    return s.str();
  }

 private:
  const json& report_;
  const ImageLoader& images_;
  std::string id_prefix_;
};

}  // namespace

namespace internal {

const char* const kPageStyle =
    "*{box-sizing:border-box}"
    "body{font-family:system-ui,sans-serif;margin:0 auto;padding:16px;max-width:1180px;color:#222;line-height:1.4}"
    "h1{font-size:22px;margin:8px 0}h2{font-size:17px;border-bottom:1px solid #ccc;padding-bottom:3px;margin-top:28px}"
    "h3{font-size:15px;margin:16px 0 6px}h1,p,figcaption,summary,li{overflow-wrap:anywhere}"
    ".scroll{overflow-x:auto;max-width:100%}"
    "table{border-collapse:collapse;margin:6px 0;font-size:13px}"
    "td,th{border:1px solid #ddd;padding:3px 8px;text-align:left;vertical-align:top}"
    "td.n,th.n{text-align:right;font-variant-numeric:tabular-nums}"
    "th{background:#f3f3f3}td table{margin:0}tr[data-frame]{cursor:pointer}tr[data-frame]:hover{background:#fff4d6}"
    ".gallery{display:flex;flex-wrap:wrap;gap:12px}figure{margin:0;max-width:100%}"
    "figure img{max-width:min(520px,100%);height:auto;display:block}"
    "figcaption{font-size:12px;max-width:520px}svg.plot{display:block;margin:8px 0;max-width:100%;height:auto}"
    "svg.plot[data-x-lo]{cursor:crosshair}"
    ".banner{border-radius:6px;padding:12px 16px;margin:12px 0;border:2px solid}"
    ".banner.clean{background:#e8f6ea;border-color:#2e7d32}.banner.penetrating{background:#fdecea;border-color:#c62828}"
    ".banner.unresolved{background:#fff3e0;border-color:#e65100}.banner.undecided{background:#eceff1;border-color:#546e7a}"
    ".banner .verdict{font-size:20px;font-weight:bold;margin:0 0 6px}.banner p{margin:3px 0}"
    "#viewer canvas{display:block;width:100%;border:1px solid #ccc;touch-action:none}"
    ".controls{display:flex;flex-wrap:wrap;gap:8px 14px;align-items:center;margin:8px 0}"
    ".controls input[type=range]{flex:1 1 200px;min-width:120px}"
    ".note{font-size:12px;color:#555}details{margin:8px 0}summary{cursor:pointer}";

std::string generic_sections_html(const json& report, const ImageLoader& images, const std::set<std::string>& skip,
                                  const std::string& id_prefix) {
  PageBuilder page(report, images, id_prefix);
  std::ostringstream s;
  // Known sections first, in reading order; then everything else.
  const std::vector<std::pair<std::string, std::string>> known = {
      {"verdict", "Verdict"},         {"summary", "Summary"},      {"inputs", "Inputs"},
      {"parameters", "Parameters"},   {"timings", "Timings"},      {"frames", "Frames"},
      {"intervals", "Intervals between frames"}, {"worst_frames", "Worst frames"}, {"images", "Pictures"},
      {"fit", "Fit"}};
  std::set<std::string> done = skip;
  done.insert("title");
  for (const auto& [key, heading] : known)
    if (report.contains(key) && !done.count(key)) {
      s << page.section(key, heading);
      done.insert(key);
    }
  for (auto it = report.begin(); it != report.end(); ++it)
    if (!done.count(it.key())) s << page.section(it.key(), it.key());
  return s.str();
}

}  // namespace internal

std::string report_html(const json& report, const ImageLoader& images) {
  if (!report.is_object()) throw InvalidInput("report_html: the report is not a JSON object");
  if (is_animate_report(report)) return animate_report_html(report, images);
  if (is_verify_report(report)) return verify_report_html(report, images);
  std::ostringstream s;
  const bool has_title = report.contains("title") && report["title"].is_string();
  const std::string title = has_title ? report["title"].get<std::string>() : "tryon report";
  s << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" << html_escape(title)
    << "</title>\n<style>" << internal::kPageStyle << "</style>\n</head>\n<body>\n";
  s << "<h1";
  if (has_title) s << " data-field=\"/title\"";
  s << ">" << html_escape(title) << "</h1>\n";
  s << internal::generic_sections_html(report, images, {});
  s << "</body>\n</html>\n";
  return s.str();
}

void write_report_files(const std::filesystem::path& folder, const json& report, bool embed_images) {
  const std::string html = report_html(report, embed_images ? image_loader_from_folder(folder.string()) : ImageLoader{});
  const std::string text = report.dump(2) + "\n";
  write_file_atomically(folder / "report.json", [&](std::ostream& s) { s << text; });
  write_file_atomically(folder / "report.html", [&](std::ostream& s) { s << html; });
}

}  // namespace tryon::report
