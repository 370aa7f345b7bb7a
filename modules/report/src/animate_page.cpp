#include "tryon/report/animate_page.h"

#include "generic_page.h"
#include "page_format.h"
#include "tryon/core/errors.h"
#include "tryon/report/html.h"
#include "tryon/core/json_file.h"
#include "tryon/report/viewer_script.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <set>
#include <sstream>

namespace tryon::report {

using nlohmann::json;

namespace {

using namespace internal;

// A violation's depth. Without a vertex inside there is none to give: the
// record has crossing faces, or vertices touching or too close, or neither
// (an undecided frame).
std::string depth_text(const json& record) {
  const double metres = number(record, "max_depth_m");
  if (!std::isfinite(metres)) return "";
  if (metres > 0) return mm(metres);
  if (count(record, "intersecting_pairs") > 0) return "crossing only";
  long long close = 0;
  for (const json& g : member(record, "garments")) close += count(g, "touching_or_too_close_vertices");
  return close > 0 ? "touching or too close" : "";
}

std::string frame_attribute(long long frame) { return "data-frame=\"" + std::to_string(frame) + "\""; }

// ---------------------------------------------------------------- verdict

struct Deepest {
  double depth = 0;
  long long frame = -1;
  std::string where;
};

std::string where_text(const json& violation) {
  std::string part = text(violation, "body_part"), garment = text(violation, "garment");
  if (part.empty()) return garment;
  return garment.empty() ? part : garment + " at the " + part;
}

// A frame's where: its worst garment violation, and the body parts that
// still intersect each other when the body contact left a pair.
std::string where_of_frame(const json& f) {
  std::string where = where_text(member(f, "violation"));
  const std::string parts = text(member(f, "body_contact"), "parts_left");
  if (!parts.empty()) where += (where.empty() ? "" : "; ") + std::string("body: ") + parts;
  return where;
}

Deepest deepest(const json& frames, bool raw) {
  Deepest d;
  for (const json& f : frames) {
    const json& record = raw ? member(f, "raw") : f;
    const double depth = number(record, "max_depth_m");
    if (std::isfinite(depth) && depth > d.depth) {
      d.depth = depth;
      d.frame = count(f, "frame");
      d.where = where_text(member(record, "violation"));
    }
  }
  return d;
}

struct Status {
  std::string key, headline;
};

Status run_status(const json& report) {
  const json& v = member(report, "verdict");
  const json& iv = member(v, "intervals");
  const long long verified = count(v, "frames_verified"), penetrating = count(v, "frames_penetrating"),
                  unresolved = count(v, "frames_unresolved"), undecided = count(v, "frames_undecided"),
                  frames = static_cast<long long>(member(report, "frames").size()),
                  intervals_bad = count(iv, "penetrating"), intervals_undecided = count(iv, "undecided"),
                  intervals_unproven = count(iv, "unchecked") + intervals_undecided;
  std::string rest_worst = "clean";
  for (const json& r : member(v, "rest_pose"))
    if (text(r, "status") != "clean" && rest_worst != "penetrating")
      rest_worst = text(r, "status") == "undecided" ? "undecided" : "penetrating";
  const bool body_bad = count(member(report, "rest_body"), "self_intersecting_pairs") > 0;
  if (member(v, "all_clean") == true) {
    // Clean, and what the proof does not cover said in the headline.
    std::string headline = "Clean: all " + grouped(verified) + " verified frames proven free of penetration";
    if (verified < frames)
      return {"undecided", "Clean on the " + grouped(verified) + " verified frames only: " + grouped(frames - verified) +
                               " of " + grouped(frames) + " frames were not verified (verify.every_frame off)"};
    if (text(iv, "mode") == "off") headline += "; between frames not checked";
    else if (intervals_unproven > 0) headline += "; " + grouped(intervals_unproven) + " intervals between frames not proven";
    return {"clean", headline};
  }
  if (body_bad) return {"undecided", "Undecided: the body intersects itself at rest, so no frame is called clean"};
  if (unresolved > 0 && penetrating > 0)
    return {"unresolved", "Unresolved: " + grouped(unresolved) + " of " + grouped(verified) +
                              " frames could not be made clean by the contact response"};
  if (penetrating > 0) return {"penetrating", "Penetrating: " + grouped(penetrating) + " of " + grouped(verified) + " frames"};
  if (intervals_bad > 0)
    return {"penetrating", "Penetrating between frames: " + grouped(intervals_bad) + " intervals, every frame clean"};
  if (rest_worst == "penetrating") return {"penetrating", "Penetrating at rest"};
  if (rest_worst == "undecided") return {"undecided", "Undecided at rest: no proof either way for the rest pose"};
  if (undecided > 0) return {"undecided", "Undecided: " + grouped(undecided) + " frames without a proof either way"};
  if (intervals_undecided > 0)
    return {"undecided", "Undecided between frames: " + grouped(intervals_undecided) + " intervals without a proof"};
  return {"undecided", "Not clean, without a violation found: see the fields below"};
}

std::string banner(const json& report) {
  const json& v = member(report, "verdict");
  const json& frames = member(report, "frames");
  const Status status = run_status(report);
  std::ostringstream s;
  s << "<div class=\"banner " << status.key << "\" id=\"verdict\" data-status=\"" << status.key << "\">\n"
    << "<p class=\"verdict\">" << html_escape(status.headline) << "</p>\n";
  s << "<p>Frames: " << field(report, grouped(count(v, "frames_clean")), "/verdict/frames_clean") << " clean, "
    << field(report, grouped(count(v, "frames_penetrating")), "/verdict/frames_penetrating") << " penetrating";
  if (v.contains("frames_unresolved"))
    s << " (" << field(report, grouped(count(v, "frames_unresolved")), "/verdict/frames_unresolved") << " unresolved)";
  s << ", " << field(report, grouped(count(v, "frames_undecided")), "/verdict/frames_undecided") << " undecided, of "
    << field(report, grouped(count(v, "frames_verified")), "/verdict/frames_verified") << " verified.</p>\n";
  if (const json& raw = member(v, "raw"); raw.is_object())
    s << "<p>Without contact handling (skin, deform, verify: the paper's method): "
      << field(report, grouped(count(raw, "frames_clean")), "/verdict/raw/frames_clean") << " clean, "
      << field(report, grouped(count(raw, "frames_penetrating")), "/verdict/raw/frames_penetrating") << " penetrating.</p>\n";
  const json& iv = member(v, "intervals");
  if (iv.is_object()) {
    if (text(iv, "mode") == "off" || (count(iv, "checked") == 0 && count(iv, "unchecked") == 0))
      s << "<p>Between frames: not checked (verify.continuous " << html_escape(text(iv, "mode")) << ").</p>\n";
    else
      s << "<p>Between frames: " << field(report, grouped(count(iv, "clean")), "/verdict/intervals/clean") << " of "
        << field(report, grouped(count(iv, "checked")), "/verdict/intervals/checked") << " intervals proven clean, "
        << field(report, grouped(count(iv, "penetrating")), "/verdict/intervals/penetrating") << " penetrating, "
        << grouped(count(iv, "undecided")) << " undecided, " << grouped(count(iv, "unchecked"))
        << " not checked (the proof's budget).</p>\n";
  }
  const Deepest d = deepest(frames, false);
  const bool has_depths = std::any_of(frames.begin(), frames.end(), [](const json& f) { return f.contains("max_depth_m"); });
  if (!has_depths && count(v, "frames_penetrating") > 0)
    s << "<p>No depths: this report.json was written by a tryon that did not record them.";
  else if (d.frame >= 0)
    s << "<p>Deepest violation: <b>" << mm(d.depth) << "</b> at frame " << d.frame
      << (d.where.empty() ? "" : " (" + html_escape(d.where) + ")") << ".";
  else if (count(v, "frames_penetrating") > 0)
    s << "<p>No garment vertex is inside the body in any frame: the violations are crossing faces (shallower than "
         "one edge) or vertices touching or too close.";
  else
    s << "<p>No violation in the frames as written.";
  if (member(v, "raw").is_object()) {
    const Deepest r = deepest(frames, true);
    s << " Before contact handling: " << (r.frame >= 0 ? mm(r.depth) + " at frame " + std::to_string(r.frame) : "none")
      << ".";
  }
  s << "</p>\n";
  for (const json& r : member(v, "rest_pose"))
    if (text(r, "status") != "clean")
      s << "<p>At rest, garment " << html_escape(text(r, "garment")) << " is " << html_escape(text(r, "status"))
        << ": " << html_escape(text(r, "problem")) << ".</p>\n";
  if (const json& rb = member(report, "rest_body"); count(rb, "self_intersecting_pairs") > 0)
    s << "<p>The body intersects itself at rest at " << grouped(count(rb, "self_intersecting_pairs"))
      << " face pairs.</p>\n";
  s << "</div>\n";
  return s.str();
}

// ---------------------------------------------------------------- events

std::string events_table(const json& report, const std::string& key, bool with_pictures) {
  const json& events = report[key];
  std::vector<std::vector<TableCell>> rows;
  std::vector<std::string> attributes;
  for (std::size_t i = 0; i < events.size(); ++i) {
    const json& e = events[i];
    const std::string at = "/" + key + "/" + std::to_string(i) + "/";
    const long long first = count(e, "first_frame"), last = count(e, "last_frame");
    // Every field of the event is on the page, each with its pointer.
    auto span = [&](const char* key, const std::string& shown) { return field(report, shown, at + key); };
    const TableCell frames{span("first_frame", std::to_string(first)) + "–" + span("last_frame", std::to_string(last)),
                           "", true};
    const TableCell time{span("start_s", fixed(number(e, "start_s"), 2)) + "–" + span("end_s", fixed(number(e, "end_s"), 2)),
                         "", true};
    std::string where;
    if (e.contains("garment")) where = span("garment", text(e, "garment"));
    if (e.contains("body_part")) where += (where.empty() ? "" : " at the ") + span("body_part", text(e, "body_part"));
    std::vector<TableCell> row = {{std::to_string(i + 1), "", true},
                                  frames,
                                  time,
                                  cell(report, at + "violating_frames", grouped(count(e, "violating_frames"))),
                                  cell(report, at + "worst_frame", std::to_string(count(e, "worst_frame"))),
                                  cell(report, at + "max_depth_m", number(e, "max_depth_m") > 0 ? mm(number(e, "max_depth_m")) : "none inside"),
                                  cell(report, at + "violations", grouped(count(e, "violations"))),
                                  {where, ""}};
    if (with_pictures) {
      const std::string image = text(e, "image");
      row.push_back({image.empty() ? "" : "<a href=\"#picture-" + html_escape(image) + "\">close-up</a>", ""});
    }
    rows.push_back(row);
    attributes.push_back(frame_attribute(count(e, "worst_frame")));
  }
  std::vector<std::string> header = {"event", "frames", "time (s)", "violating frames", "worst frame",
                                     "deepest (worst frame)", "violations (worst frame)", "where (worst frame)"};
  if (with_pictures) header.push_back("picture");
  return html_table(header, rows, attributes);
}

std::string intervals_table(const json& intervals) {
  std::vector<std::vector<TableCell>> rows;
  std::vector<std::string> attributes;
  for (const json& iv : intervals) {
    if (text(iv, "status") == "clean") continue;
    for (const json& g : member(iv, "garments")) {
      if (text(g, "status") == "clean") continue;
      const json& c = member(g, "contact");
      rows.push_back({{std::to_string(count(iv, "from")) + "–" + std::to_string(count(iv, "to")), "", true},
                      {html_escape(text(g, "garment")), ""},
                      {html_escape(text(g, "status")), ""},
                      {c.is_object() ? fixed(number(c, "t_lo"), 3) + "–" + fixed(number(c, "t_hi"), 3) : "", "", true},
                      {html_escape(text(c, "kind")), ""}});
      attributes.push_back(frame_attribute(count(iv, "from")));
    }
  }
  if (rows.empty()) return "";
  return "<h3>Intervals between frames that are not proven clean</h3>\n" +
         html_table({"frames", "garment", "status", "first contact (fraction of the interval)", "contact"}, rows,
                    attributes);
}

std::string events_section(const json& report) {
  std::ostringstream s;
  s << "<section id=\"events\">\n<h2>Where it fails: violation events</h2>\n";
  s << "<p class=\"note\">An event is a run of consecutive frames with a violation; each row shows its worst frame "
       "(deepest garment vertex inside the body, then most violations). Click a row to see it in the 3D view.</p>\n";
  const json& events = member(report, "events");
  if (events.is_array() && !events.empty())
    s << events_table(report, "events", true);
  else if (!events.is_array())
    s << "<p>No events: this report.json was written by a tryon that did not group violations into events.</p>\n";
  else
    s << "<p>No violation in the frames as written.</p>\n";
  if (const json& raw = member(report, "raw_events"); raw.is_array() && !raw.empty())
    s << "<details><summary>Before contact handling: " << grouped(static_cast<long long>(raw.size()))
      << (raw.size() == 1 ? " event" : " events") << "</summary>\n" << events_table(report, "raw_events", false)
      << "</details>\n";
  s << intervals_table(member(report, "intervals"));
  s << "</section>\n";
  return s.str();
}

// ---------------------------------------------------------------- viewer

// JSON inside <script>: every '<' as \u003c (JSON's own escape), so that no
// "</script" or "<!--" in a name can end or change the script element.
std::string script_json(const json& j) {
  std::string out;
  for (char c : j.dump()) out += c == '<' ? std::string("\\u003c") : std::string(1, c);
  return out;
}

// The bundled script inside <script>: "</script" in any case cannot occur in
// code outside strings and regular expressions, where "<\/" means the same.
std::string script_code(std::string_view script) {
  std::string code(script);
  for (std::size_t at = 0; (at = code.find("</", at)) != std::string::npos; at += 3) {
    std::string next = code.substr(at + 2, 6);
    for (char& c : next) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (next == "script") code.replace(at, 2, "<\\/");
  }
  return code;
}

std::string viewer_section(const json& report, const ImageLoader& files) {
  const json& meta = member(report, "viewer");
  std::ostringstream s;
  s << "<section id=\"viewer\">\n<h2>3D view</h2>\n";
  std::string missing;
  std::optional<std::string> bytes;
  const std::string_view script = viewer_script();
  if (!report.contains("viewer"))
    missing = "No 3D view: this report.json was written by a tryon without the viewer.";
  else if (!meta.is_object())
    missing = "No 3D view: output.viewer was off, or no frame was verified.";
  else if (meta.contains("omitted"))
    missing = "No 3D view: " + text(meta, "omitted") + ".";
  else if (script.empty())
    missing = "No 3D view: this tryon was built without its viewer (esbuild and three.js were not found; "
              "bash .ci/deps installs them).";
  else if (!files || !(bytes = files(text(meta, "file"))))
    missing = "No 3D view: " + text(meta, "file") + " is not embedded (not found beside report.json, or --no-embed).";
  if (!missing.empty()) {
    s << "<p id=\"tryon-viewer-status\">" << html_escape(missing) << "</p>\n</section>\n";
    return s.str();
  }
  s << "<div class=\"controls\"><button id=\"tryon-play\" type=\"button\">Play</button>"
    << "<input id=\"tryon-scrub\" type=\"range\" min=\"0\" max=\"0\" value=\"0\" aria-label=\"frame\">"
    << "<span id=\"tryon-frame-label\"></span></div>\n"
    << "<div class=\"controls\"><label><input id=\"tryon-show-body\" type=\"checkbox\" checked> body</label>"
    << "<label><input id=\"tryon-show-garments\" type=\"checkbox\" checked> garments</label>"
    << "<button id=\"tryon-reset-view\" type=\"button\">Reset view</button>"
    << "<span class=\"note\">drag to turn, wheel or pinch to zoom; violating garment faces in red, the worst "
       "violation marked</span></div>\n"
    << "<div><canvas id=\"tryon-canvas\"></canvas></div>\n"
    << "<p id=\"tryon-viewer-status\">Loading the 3D view…</p>\n"
    << "<p class=\"note\">Frames in the view: " << html_escape(text(meta, "subset")) << "; "
    << fixed(number(meta, "bytes") / 1e6, 1) << " MB of positions (16-bit, compressed).</p>\n"
    << "<script type=\"application/json\" id=\"tryon-viewer-meta\">" << script_json(meta) << "</script>\n"
    << "<script type=\"application/octet-stream\" id=\"tryon-viewer-data\">" << base64_encode(*bytes) << "</script>\n";
  s << "<script>" << script_code(script) << "</script>\n</section>\n";
  return s.str();
}

// ---------------------------------------------------------------- frames

// The frame's own `status` (the pipeline's words, as on its video labels);
// a report.json written before frames had one gets the same rule here.
std::string frame_status(const json& f) {
  if (member(f, "verified") != true) return "not verified";
  if (member(f, "status").is_string()) return member(f, "status").get<std::string>();
  if (member(f, "clean") == true) return "clean";
  bool violation = false;
  for (const json& g : member(f, "garments"))
    violation = violation || text(g, "status") == "penetrating" || text(g, "status") == "too_close";
  if (!violation) return "undecided";
  return member(f, "unresolved") == true ? "unresolved" : "penetrating";
}

std::string frame_plots(const json& frames) {
  std::vector<double> x;
  for (const json& f : frames) x.push_back(static_cast<double>(count(f, "frame")));
  const bool with_raw = std::any_of(frames.begin(), frames.end(), [](const json& f) { return member(f, "raw").is_object(); });
  auto series = [&](const std::string& name, const std::string& colour, bool raw, auto value) {
    PlotSeries p;
    p.name = name;
    p.colour = colour;
    for (const json& f : frames) {
      const json& r = raw ? member(f, "raw") : f;
      p.y.push_back(member(f, "verified") == true && r.is_object() ? value(f, r) : std::nan(""));
    }
    return p;
  };
  auto plot = [&](const std::string& title, const std::string& y_label, const std::string& key, auto value,
                  bool raw_too) {
    LinePlot p;
    p.field = "/frames/*/" + key;
    p.title = title;
    p.x_label = "frame";
    p.y_label = y_label;
    p.x = x;
    p.width = 1100;
    p.height = 230;
    p.x_is_frame = true;
    p.series.push_back(series(with_raw ? "final (as written)" : "verified", "#c62828", false, value));
    if (with_raw && raw_too) p.series.push_back(series("raw (no contact handling)", "#9e9e9e", true, value));
    return svg_line_plot(p);
  };
  std::ostringstream s;
  s << plot("Garment vertices inside the body", "vertices", "inside_vertices",
            [](const json&, const json& r) { return number(r, "inside_vertices"); }, true);
  s << plot("Crossing face pairs (garment face through body face)", "face pairs", "intersecting_pairs",
            [](const json&, const json& r) { return number(r, "intersecting_pairs"); }, true);
  s << plot("Deepest garment vertex inside the body", "depth (mm)", "max_depth_m",
            [](const json&, const json& r) { return 1000 * number(r, "max_depth_m"); }, true);
  s << plot("Smallest clearance of clean frames", "clearance (mm)", "min_clearance",
            [](const json& f, const json& r) {
              return member(f, "clean") == true ? 1000 * number(r, "min_clearance") : std::nan("");
            },
            false);
  return s.str();
}

std::string frames_table(const json& report) {
  const json& frames = report["frames"];
  std::vector<std::vector<TableCell>> rows;
  std::vector<std::string> attributes;
  const bool any_raw = std::any_of(frames.begin(), frames.end(), [](const json& f) { return member(f, "raw").is_object(); });
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const json& f = frames[i];
    const std::string at = "/frames/" + std::to_string(i) + "/";
    const bool clean = member(f, "clean") == true, violating = frame_status(f) != "clean";
    std::vector<TableCell> row = {cell(report, at + "frame", std::to_string(count(f, "frame"))),
                                  cell(report, at + "time", fixed(number(f, "time"), 2)),
                                  cell(report, at + "status", frame_status(f), false),
                                  cell(report, at + "inside_vertices", grouped(count(f, "inside_vertices"))),
                                  cell(report, at + "intersecting_pairs", grouped(count(f, "intersecting_pairs"))),
                                  violating ? cell(report, at + "max_depth_m", depth_text(f)) : TableCell{"", "", true},
                                  clean ? cell(report, at + "min_clearance", mm(number(f, "min_clearance")))
                                        : TableCell{"—", "", true},
                                  {html_escape(where_of_frame(f)), ""}};
    if (any_raw) {
      const json& raw = member(f, "raw");
      const bool raw_violating = raw.is_object() && member(raw, "clean") != true;
      row.push_back({raw.is_object() ? (raw_violating ? "not clean" : "clean") : "", ""});
      row.push_back(cell(report, at + "raw/inside_vertices", grouped(count(raw, "inside_vertices"))));
      row.push_back(cell(report, at + "raw/intersecting_pairs", grouped(count(raw, "intersecting_pairs"))));
      row.push_back(raw_violating ? cell(report, at + "raw/max_depth_m", depth_text(raw)) : TableCell{"", "", true});
    }
    rows.push_back(row);
    attributes.push_back(frame_attribute(count(f, "frame")));
  }
  std::vector<std::string> header = {"frame", "time (s)", "verdict", "inside vertices", "crossing pairs",
                                     "deepest", "clearance (clean frames)", "where"};
  if (any_raw) header.insert(header.end(), {"raw verdict", "raw inside", "raw crossing", "raw deepest"});
  return html_table(header, rows, attributes);
}

std::string frames_section(const json& report) {
  const json& frames = member(report, "frames");
  std::ostringstream s;
  s << "<section id=\"frames\">\n<h2>Per frame</h2>\n";
  if (!frames.is_array() || frames.empty()) {
    s << "<p>No frames.</p>\n</section>\n";
    return s.str();
  }
  s << "<p class=\"note\">Click a plot to see that frame in the 3D view.</p>\n" << frame_plots(frames);
  s << "<details><summary>Every frame (" << grouped(static_cast<long long>(frames.size())) << ")</summary>\n"
    << frames_table(report) << "</details>\n<p class=\"note\">Each frame's full record (per garment, body "
       "contact, contact response) is in report.json.</p>\n</section>\n";
  return s.str();
}

// ---------------------------------------------------------------- pictures, inputs, timings

std::string pictures_section(const json& report, const ImageLoader& files) {
  const json& images = member(report, "images");
  if (!images.is_array() || images.empty()) return "";
  std::ostringstream s;
  s << "<section id=\"pictures\">\n<h2>Pictures</h2>\n<div class=\"gallery\">\n";
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::string file = text(images[i], "image");
    std::string src = html_escape(file);
    if (files)
      if (const auto bytes = files(file)) src = png_data_uri(*bytes);
    s << "<figure id=\"picture-" << html_escape(file) << "\"><img src=\"" << src << "\" alt=\"" << html_escape(file)
      << "\" data-field=\"/images/" << i << "/image\"><figcaption>"
      << field(report, text(images[i], "caption"), "/images/" + std::to_string(i) + "/caption");
    // A worst frame's picture: which frame and event it shows.
    const json& worst = member(report, "worst_frames");
    for (std::size_t w = 0; worst.is_array() && w < worst.size(); ++w)
      if (text(worst[w], "image") == file) {
        const std::string at = "/worst_frames/" + std::to_string(w) + "/";
        s << " (frame " << field(report, std::to_string(count(worst[w], "frame")), at + "frame") << ", source frame "
          << field(report, std::to_string(count(worst[w], "source_frame")), at + "source_frame") << ", event "
          << field(report, std::to_string(count(worst[w], "event") + 1), at + "event") << ")";
      }
    s << "</figcaption></figure>\n";
  }
  s << "</div>\n</section>\n";
  return s.str();
}

std::string inputs_section(const json& report) {
  std::ostringstream s;
  s << "<section id=\"inputs\">\n<h2>Body, garments and motion</h2>\n";
  const json& in = member(report, "inputs");
  const json& body = member(in, "body");
  std::vector<std::vector<TableCell>> rows;
  rows.push_back({{"body", ""},
                  {html_escape(text(body, "source")) + (member(body, "reshaped") == true ? ", reshaped" : ""), ""},
                  {grouped(count(body, "vertices")), "", true},
                  {grouped(count(body, "faces")), "", true}});
  for (const json& g : member(in, "garments"))
    rows.push_back({{"garment", ""},
                    {html_escape(text(g, "name")), ""},
                    {grouped(count(g, "vertices")), "", true},
                    {grouped(count(g, "faces")), "", true}});
  s << html_table({"", "what", "vertices", "faces"}, rows);
  const json& mo = member(report, "motion");
  if (mo.is_object())
    s << "<p>Motion: " << html_escape(text(mo, "source")) << ", " << grouped(count(mo, "frames")) << " frames at "
      << fixed(number(mo, "fps"), 1) << " fps (every " << count(mo, "step") << " of " << grouped(count(mo, "source_frames"))
      << " source frames at " << fixed(number(mo, "source_fps"), 1) << " fps).</p>\n";
  // What the glb holds of the motion, and why when it is cut short.
  if (const json& glb = member(report, "glb"); glb.is_object()) {
    const json& covers = member(glb, "covers_s");
    s << "<p>animation.glb: " << grouped(count(glb, "frames")) << " frames at " << fixed(number(glb, "fps"), 1)
      << " fps";
    if (covers.is_array() && covers.size() == 2)
      s << ", covering " << fixed(covers[0].get<double>(), 1) << "–" << fixed(covers[1].get<double>(), 1) << " s of the "
        << fixed(number(glb, "motion_duration_s"), 1) << " s motion";
    s << (glb.contains("note") ? " (" + html_escape(text(glb, "note")) + ")" : std::string()) << ".</p>\n";
  }
  const json& params = member(report, "parameters");
  const json& values = member(params, "body");
  if (values.is_object()) {
    static const std::vector<std::pair<const char*, const char*>> labels = {
        {"height", "Height"},           {"shoulder_width", "Shoulder width"}, {"chest_girth", "Chest girth"},
        {"waist_girth", "Waist girth"}, {"hip_girth", "Hip girth"},           {"arm_length", "Arm length"},
        {"leg_length", "Leg length"}};
    std::vector<std::vector<TableCell>> prow;
    for (const auto& [key, label] : labels)
      prow.push_back({{label, ""},
                      cell(report, "/parameters/body/" + std::string(key), fixed(number(values, key), 3) + " m"),
                      {fixed(number(member(params, "template"), key), 3) + " m", "", true}});
    s << "<h3>Body measurements (" << html_escape(text(params, "source")) << ")</h3>\n"
      << html_table({"measurement", "body", "template"}, prow);
  }
  s << "</section>\n";
  return s.str();
}

std::string timings_section(const json& report) {
  const json& t = member(report, "timings");
  if (!t.is_object()) return "";
  // Pipeline order; a stage without a time is left out, unknown ones follow.
  static const std::vector<std::pair<const char*, const char*>> stages = {
      {"inputs_ms", "read the inputs"},
      {"refit_ms", "refit the garments"},
      {"rig_ms", "rig: embed the skeleton and compute weights"},
      {"embed_ms", "  of which: skeleton embedding"},
      {"weights_ms", "  of which: bone-heat weights"},
      {"bind_ms", "bind the garments (coat-to-mesh)"},
      {"motion_ms", "read and retarget the motion"},
      {"skinning_ms", "skinning"},
      {"deformation_ms", "garment deformation"},
      {"verification_ms", "exact verification (raw and final)"},
      {"body_contact_ms", "body self-contact"},
      {"contact_response_ms", "garment contact response"},
      {"continuous_proof_ms", "continuous proof between frames"},
      {"pictures_ms", "pictures"},
      {"video_ms", "video"},
      {"glb_ms", "animation.glb"},
      {"viewer_ms", "3D viewer data"},
      {"total_ms", "total"}};
  std::vector<std::vector<TableCell>> rows;
  std::set<std::string> shown;
  for (const auto& [key, label] : stages)
    if (t.contains(key) && t[key].is_number()) {
      rows.push_back({{html_escape(label), ""}, cell(report, "/timings/" + std::string(key), duration(t[key].get<double>()))});
      shown.insert(key);
    }
  for (auto it = t.begin(); it != t.end(); ++it) {
    const std::string& k = it.key();
    if (!shown.count(k) && it->is_number() && k.size() > 3 && k.compare(k.size() - 3, 3, "_ms") == 0)
      rows.push_back({{html_escape(k), ""}, cell(report, "/timings/" + json_pointer_token(k), duration(it->get<double>()))});
  }
  std::ostringstream s;
  s << "<section id=\"timings\">\n<h2>Time per stage</h2>\n" << html_table({"stage", "time"}, rows);
  std::vector<std::string> cached;
  for (const char* k : {"rig_from_cache", "bindings_from_cache", "refits_from_cache"})
    if (t.contains(k) && (t[k] == true || (t[k].is_number() && t[k].get<double>() > 0))) cached.push_back(k);
  if (!cached.empty()) {
    s << "<p class=\"note\">Read from the cache:";
    for (const std::string& k : cached) s << " " << html_escape(k.substr(0, k.find("_from_cache")));
    s << ".</p>\n";
  }
  s << "</section>\n";
  return s.str();
}

}  // namespace

bool is_animate_report(const json& report) {
  return member(member(report, "config"), "motion").is_object() &&
         member(member(report, "verdict"), "frames_verified").is_number() && member(report, "frames").is_array();
}

std::string animate_report_html(const json& report, const ImageLoader& files) {
  if (!is_animate_report(report)) throw InvalidInput("animate_report_html: not a report of tryon animate");
  const std::string title =
      report.contains("title") && report["title"].is_string() ? report["title"].get<std::string>() : "tryon animate: report";
  std::ostringstream s;
  s << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" << html_escape(title)
    << "</title>\n<style>" << internal::kPageStyle << "</style>\n</head>\n<body>\n<h1"
    << (report.contains("title") ? " data-field=\"/title\"" : "") << ">" << html_escape(title) << "</h1>\n";
  s << banner(report) << events_section(report) << viewer_section(report, files) << frames_section(report)
    << pictures_section(report, files) << inputs_section(report) << timings_section(report);
  s << "<section id=\"all-fields\">\n<h2>Every field of report.json</h2>\n<details><summary>show</summary>\n"
    << internal::generic_sections_html(report, files,
                                       {"frames", "intervals", "events", "raw_events", "images", "worst_frames"}, "field-")
    << "</details>\n</section>\n</body>\n</html>\n";
  return s.str();
}

}  // namespace tryon::report
