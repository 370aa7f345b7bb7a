#include "tryon/batch/report.h"

#include "verdict_members_json.h"

#include "tryon/batch/job.h"
#include "tryon/batch/manifest.h"
#include "tryon/batch/stored_result.h"
#include "tryon/core/atomic_file.h"
#include "tryon/core/checksum.h"
#include "tryon/core/errors.h"
#include "tryon/core/exit_codes.h"
#include "tryon/core/junit.h"
#include "tryon/core/number_text.h"
#include "tryon/report/html.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <map>
#include <optional>
#include <sstream>

namespace tryon::batch {

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

namespace {

struct Entry {
  const JobSpec* spec = nullptr;
  /// Why the job's jobs/<id>.json cannot be used (the job counts as failed);
  /// empty otherwise.
  std::string spec_problem;
  /// What the run folder holds for the job (not read when its spec cannot be used).
  StoredResult stored;
  std::optional<nlohmann::json> timings;
  /// The job's result if it stands, else null.
  const JobResult* result() const { return stored.state == StoredResult::State::Valid ? &*stored.result : nullptr; }
  /// A job without a result that stands counts as failed (an unusable spec,
  /// a result that does not check) or as missing (none, unreadable).
  bool problem_is_failure() const { return !spec_problem.empty() || stored.state == StoredResult::State::Inconsistent; }
  /// Why the job has no result that stands although it ran, or cannot run;
  /// empty otherwise.
  std::string problem() const {
    if (!spec_problem.empty()) return spec_problem;
    if (stored.state == StoredResult::State::Inconsistent) return "its result does not check: " + stored.problem;
    return stored.problem;  // why it is unreadable; empty when missing or standing
  }
  std::string status() const {
    if (result()) return to_string(result()->status);
    return problem_is_failure() ? "failed" : "missing";
  }
  /// The error a failed job shows.
  std::string error() const { return result() ? result()->error : problem(); }
};

// "intervals between frames: C of N proven clean, P penetrating, U undecided, K not checked".
std::string intervals_text(const JobResult::IntervalCounts& c) {
  std::string t = "intervals between frames: " + std::to_string(c.clean) + " of " +
                  std::to_string(c.checked + c.unchecked) + " proven clean";
  if (c.penetrating > 0) t += ", " + std::to_string(c.penetrating) + " penetrating";
  if (c.undecided > 0) t += ", " + std::to_string(c.undecided) + " undecided";
  if (c.unchecked > 0) t += ", " + std::to_string(c.unchecked) + " not checked";
  return t;
}


// Bins of the clearance distribution (per job minimum), millimetres.
const std::vector<double> kClearanceEdgesMm = {0, 2, 5, 10, 15, 20, 30, 50};

std::vector<int> clearance_histogram(const std::vector<Entry>& entries) {
  std::vector<int> counts(kClearanceEdgesMm.size(), 0);  // last bin: >= last edge
  for (const Entry& e : entries) {
    if (!e.result() || !e.result()->has_clearance) continue;
    const double mm = e.result()->min_clearance * 1000;
    std::size_t b = 0;
    while (b + 1 < kClearanceEdgesMm.size() && mm >= kClearanceEdgesMm[b + 1]) ++b;
    ++counts[b];
  }
  return counts;
}

std::string bin_label(std::size_t b) {
  const auto edge = [](double v) { return fixed_text(v, 0); };
  if (b + 1 == kClearanceEdgesMm.size()) return ">= " + edge(kClearanceEdgesMm[b]) + " mm";
  return edge(kClearanceEdgesMm[b]) + "-" + edge(kClearanceEdgesMm[b + 1]) + " mm";
}

struct WorstCase {
  const Entry* entry;
  Violation v;
};

std::vector<WorstCase> worst_cases(const std::vector<Entry>& entries, std::size_t n) {
  std::vector<WorstCase> all;
  for (const Entry& e : entries)
    if (e.result() && !e.result()->worst.empty()) all.push_back({&e, e.result()->worst.front()});
  std::stable_sort(all.begin(), all.end(), [](const WorstCase& a, const WorstCase& b) {
    if ((a.v.kind == "inside_vertex") != (b.v.kind == "inside_vertex")) return a.v.kind == "inside_vertex";
    return a.v.depth > b.v.depth;
  });
  if (all.size() > n) all.resize(n);
  return all;
}

// The picture of an entry's worst violation, if its job drew one and it is
// in the run folder as drawn.
const JobPicture* picture_of(const Entry& e) {
  return e.result() && !e.result()->pictures.empty() && e.stored.picture_present.front() ? &e.result()->pictures.front() : nullptr;
}

std::string report_json(const Plan& plan, const std::vector<Entry>& entries, const ReportSummary& s) {
  ojson j;
  j["format"] = "tryon-batch-report";
  j["version"] = 1;
  j["name"] = plan.name;
  j["manifest_sha256"] = plan.manifest_sha256;
  j["summary"] = {{"jobs", s.jobs},
                  {"clean", s.clean},
                  {"penetrating", s.penetrating},
                  {"too_close", s.too_close},
                  {"undecided", s.undecided},
                  {"failed", s.failed},
                  {"missing", s.missing},
                  {"results_unreadable", s.results_unreadable},
                  {"results_not_checking", s.results_not_checking},
                  {"unusable_job_specs", s.unusable_job_specs},
                  {"pictures_missing_or_changed", s.pictures_missing_or_changed},
                  {"exit_code", s.exit_code}};
  j["bodies"] = plan.bodies;
  j["garments"] = plan.garments;
  j["motions"] = plan.motions;
  ojson jobs = ojson::array();
  for (const Entry& e : entries) {
    ojson x;
    x["id"] = e.spec->id;
    x["body"] = e.spec->body.id;
    x["garment"] = e.spec->garments.id;
    x["motion"] = e.spec->motion.id;
    x["status"] = e.status();
    x["problem"] = e.problem().empty() ? ojson(nullptr) : ojson(e.problem());
    if (e.result()) {
      const JobResult& r = *e.result();
      x["executor"] = r.executor;
      x["error"] = r.error;
      x["animated"] = r.is_animated;
      x["frames"] = r.motion_frames.size();
      x["verdicts"] = r.verdicts.size();
      int bad = 0;
      for (const FrameVerdict& v : r.verdicts) bad += v.status != verify::FrameStatus::Clean;
      x["verdicts_not_clean"] = bad;
      if (r.has_clearance)
        x["clearance"] = {{"min", r.min_clearance}, {"p01", r.p01_clearance}, {"mean", r.mean_clearance}};
      else
        x["clearance"] = nullptr;
      if (!r.worst.empty()) {
        const Violation& v = r.worst.front();
        x["worst"] = {{"frame", v.frame}, {"garment", v.garment}, {"kind", v.kind}, {"element", v.element},
                      {"position", {v.x, v.y, v.z}}, {"depth", v.depth}};
      } else {
        x["worst"] = nullptr;
      }
      x["picture"] = picture_of(e) ? ojson(picture_of(e)->file) : ojson(nullptr);
      x["picture_problem"] = e.stored.picture_problem.empty() ? ojson(nullptr) : ojson(e.stored.picture_problem);
      x["raw"] = internal::raw_verdicts_to_json(r);
      x["intervals"] = internal::interval_counts_to_json(r);
    }
    jobs.push_back(x);
  }
  j["jobs"] = jobs;
  ojson worst = ojson::array();
  for (const WorstCase& w : worst_cases(entries, 10))
    worst.push_back({{"job", w.entry->spec->id}, {"body", w.entry->spec->body.id},
                     {"garment", w.entry->spec->garments.id}, {"motion", w.entry->spec->motion.id},
                     {"frame", w.v.frame}, {"item", w.v.garment}, {"kind", w.v.kind}, {"element", w.v.element},
                     {"position", {w.v.x, w.v.y, w.v.z}}, {"depth", w.v.depth},
                     {"picture", picture_of(*w.entry) ? ojson(picture_of(*w.entry)->file) : ojson(nullptr)}});
  j["worst_cases"] = worst;
  const std::vector<int> counts = clearance_histogram(entries);
  ojson hist = ojson::array();
  for (std::size_t b = 0; b < counts.size(); ++b) hist.push_back({{"bin", bin_label(b)}, {"jobs", counts[b]}});
  j["clearance_distribution"] = {{"of", "per-job minimum garment-to-body distance"}, {"bins", hist}};
  return j.dump(2) + "\n";
}

// What the job's JUnit case says: its verdict, the raw one, the intervals
// and the worst violation.
std::string job_message(const JobResult& r) {
  std::string msg = to_string(r.status);
  if (r.status == JobStatus::Failed) msg += ": " + r.error;
  int bad = 0;
  for (const FrameVerdict& v : r.verdicts) bad += v.status != verify::FrameStatus::Clean;
  if (r.status != JobStatus::Failed && bad > 0)
    msg += ": " + std::to_string(bad) + " of " + std::to_string(r.verdicts.size()) + " verdicts not clean";
  if (r.raw)
    msg += "; raw (no contact handling): " + std::to_string(r.raw->frames_clean) + " frames clean, " +
           std::to_string(r.raw->frames_penetrating) + " penetrating; " + std::to_string(r.raw->frames_unresolved) +
           " unresolved";
  if (r.intervals) msg += "; " + intervals_text(*r.intervals);
  if (!r.worst.empty())
    msg += "; worst: " + r.worst.front().kind + " " + std::to_string(r.worst.front().element) + " of " +
           r.worst.front().garment +
           (r.worst.front().depth > 0 ? ", depth " + fixed_text(r.worst.front().depth * 1000, 2) + " mm" : "");
  return msg;
}

// Both verdicts, and the intervals, for every job that has them (a clean job too).
std::string job_output(const JobResult& r) {
  if (!r.raw && !r.intervals) return "";
  std::string out = std::string("final: ") + to_string(r.status);
  if (r.raw)
    out += "; raw (no contact handling): " + std::to_string(r.raw->frames_clean) + " frames clean, " +
           std::to_string(r.raw->frames_penetrating) + " penetrating, " + std::to_string(r.raw->frames_undecided) +
           " undecided; " + std::to_string(r.raw->frames_unresolved) + " unresolved after the contact response";
  if (r.intervals) out += "; " + intervals_text(*r.intervals);
  return out;
}

junit::TestCase job_case(const Entry& e) {
  junit::TestCase t;
  // No time: the file must compare byte for byte (timings.json has them).
  t.classname = "tryon.batch." + e.spec->body.id + "." + e.spec->garments.id;
  t.name = e.spec->motion.id + " [" + e.spec->id + "]";
  if (!e.result()) {
    t.outcome = junit::Outcome::Error;
    t.message = e.problem_is_failure() ? "failed" : "no result";
    t.text = e.problem().empty()         ? "job has no result: run `tryon batch run` again"
             : e.problem_is_failure() ? "failed: " + e.problem()
                                      : "no result that can be read (" + e.problem() + "): run `tryon batch run` again";
    return t;
  }
  const JobResult& r = *e.result();
  if (r.status == JobStatus::Penetrating || r.status == JobStatus::TooClose)
    t.outcome = junit::Outcome::Failure;
  else if (r.status == JobStatus::Failed || r.status == JobStatus::Undecided)
    t.outcome = junit::Outcome::Error;
  if (t.outcome != junit::Outcome::Passed) t.message = t.text = job_message(r);
  t.system_out = job_output(r);
  return t;
}

std::string junit_xml(const Plan& plan, const std::vector<Entry>& entries) {
  junit::TestSuite suite;
  suite.name = "tryon.batch." + plan.name;
  for (const Entry& e : entries) suite.cases.push_back(job_case(e));
  return junit::to_xml(suite);
}

// The job's picture embedded in the page (a data URI: the page stays one
// self-contained file), or a note when it is missing or changed; a file
// that is not a PNG is linked instead.
std::string picture_cell(const Entry& e, const fs::path& run_dir) {
  const JobPicture* p = picture_of(e);
  if (!p && e.result() && !e.result()->pictures.empty())
    return "missing or changed: " + report::html_escape(e.result()->pictures.front().file);
  if (!p) return "";
  std::string src = report::html_escape(p->file);
  try {
    src = report::png_data_uri(read_file_to_string(run_dir / p->file));
  } catch (const Error&) {
    // Not a PNG (or unreadable since it was checked): linked as it is.
  }
  return "<img src=\"" + src + "\" data-file=\"" + report::html_escape(p->file) + "\" alt=\"" + report::html_escape(p->caption) +
         "\" title=\"" + report::html_escape(p->caption) + "\" style=\"max-width:min(400px,100%);height:auto\">";
}

// What a job's row shows beside its status: the depth of its worst
// violation for a penetrating job (a clearance would read as "fine"), the
// smallest clearance otherwise.
std::string clearance_or_depth(const Entry& e) {
  const JobResult* r = e.result();
  if (!r) return "";
  if (r->status == JobStatus::Penetrating && !r->worst.empty()) {
    const Violation& v = r->worst.front();
    return v.kind == "inside_vertex" ? "depth " + fixed_text(v.depth * 1000, 2) : "crossing faces";
  }
  return r->has_clearance ? fixed_text(r->min_clearance * 1000, 2) : "";
}

// Sorting and filtering of the jobs table (plain JavaScript, no library):
// a click on a header sorts by that column (numbers as numbers), the
// status menu and the text box hide the rows that do not match.
constexpr const char* kJobsTableScript = R"js(
(function () {
  const table = document.getElementById('jobs');
  const body = table.tBodies[0];
  const status = document.getElementById('jobs-status');
  const text = document.getElementById('jobs-text');
  const shown = document.getElementById('jobs-shown');
  function filter() {
    const want = status.value, words = text.value.trim().toLowerCase();
    let n = 0;
    for (const row of body.rows) {
      const ok = (!want || row.dataset.status === want) && (!words || row.textContent.toLowerCase().includes(words));
      row.hidden = !ok;
      n += ok ? 1 : 0;
    }
    shown.textContent = n + ' of ' + body.rows.length + ' jobs shown';
  }
  status.addEventListener('change', filter);
  text.addEventListener('input', filter);
  table.tHead.rows[0].querySelectorAll('th').forEach(function (th, column) {
    th.addEventListener('click', function () {
      const up = th.dataset.order !== 'up';
      table.tHead.querySelectorAll('th').forEach(function (h) { delete h.dataset.order; });
      th.dataset.order = up ? 'up' : 'down';
      // A cell is a number only when all of it is one (job ids such as
      // "3fa0..." are text); empty cells stay last in both orders.
      const key = function (row) {
        const cell = row.cells[column];
        const v = (cell.dataset.sort !== undefined ? cell.dataset.sort : cell.textContent).trim();
        return v !== '' && Number.isFinite(Number(v)) ? Number(v) : v;
      };
      const rows = Array.from(body.rows);
      rows.sort(function (a, b) {
        const x = key(a), y = key(b);
        if ((x === '') !== (y === '')) return x === '' ? 1 : -1;
        const c = typeof x === typeof y ? (x < y ? -1 : x > y ? 1 : 0) : (typeof x === 'number' ? -1 : 1);
        return up ? c : -c;
      });
      for (const row of rows) body.appendChild(row);
    });
  });
  // #status=S filters to S; #job-ID shows that row even if a filter hid it.
  function from_hash() {
    if (location.hash.startsWith('#status=')) {
      status.value = location.hash.slice(8);
      filter();
      table.scrollIntoView();
    } else if (location.hash.startsWith('#job-')) {
      const row = document.getElementById(decodeURIComponent(location.hash.slice(1)));
      if (row && row.hidden) { status.value = ''; text.value = ''; filter(); row.scrollIntoView(); }
    }
  }
  window.addEventListener('hashchange', from_hash);
  document.addEventListener('click', function (event) {
    const link = event.target.closest('a[href^="#status="], a[href^="#job-"]');
    if (link && link.getAttribute('href') === location.hash) setTimeout(from_hash, 0);  // the same link again
  });
  filter();
  from_hash();
})();
)js";

const char* status_colour(const std::string& s) {
  if (s == "clean") return "#c8f0c8";
  if (s == "penetrating") return "#f4b0b0";
  if (s == "too_close") return "#f8e0a0";
  if (s == "undecided") return "#e0d0f0";
  if (s == "failed") return "#d0d0d0";
  return "#ffffff";
}

std::string job_anchor(const JobSpec& spec) { return "job-" + report::html_escape(spec.id); }

std::string html_report(const Plan& plan, const std::vector<Entry>& entries, const ReportSummary& s,
                        const fs::path& run_dir) {
  std::map<std::string, const Entry*> cell;  // body|garment|motion
  for (const Entry& e : entries) cell[e.spec->body.id + "|" + e.spec->garments.id + "|" + e.spec->motion.id] = &e;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>tryon batch: " << report::html_escape(plan.name)
    << "</title>\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
       "<style>*{box-sizing:border-box}body{font-family:sans-serif;margin:0 auto;padding:16px;max-width:1180px}"
       "h1,p{overflow-wrap:anywhere}.scroll{overflow-x:auto;max-width:100%}table{border-collapse:collapse;margin:1em 0;"
       "display:block;overflow-x:auto;max-width:100%}"
       "td,th{border:1px solid #999;padding:3px 8px;font-size:90%}th{background:#eee}#jobs th{cursor:pointer}"
       "#jobs th[data-order=up]::after{content:' \\25B2'}#jobs th[data-order=down]::after{content:' \\25BC'}"
       ".num{text-align:right}td a{color:inherit}svg{max-width:100%;height:auto}</style></head><body>\n";
  h << "<h1>tryon batch: " << report::html_escape(plan.name) << "</h1>\n";
  // Each count opens the jobs table filtered to it.
  auto counted = [](int n, const char* status, const char* words) {
    return "<a href=\"#status=" + std::string(status) + "\">" + std::to_string(n) + " " + words + "</a>";
  };
  h << "<p>" << s.jobs << " jobs: " << counted(s.clean, "clean", "clean") << ", "
    << counted(s.penetrating, "penetrating", "penetrating") << ", " << counted(s.too_close, "too_close", "too close")
    << ", " << counted(s.undecided, "undecided", "undecided") << ", " << counted(s.failed, "failed", "failed") << ", "
    << counted(s.missing, "missing", "without result") << ". Exit code " << s.exit_code << ".</p>\n";
  if (s.results_unreadable + s.results_not_checking + s.unusable_job_specs + s.pictures_missing_or_changed > 0)
    h << "<p><b>Run folder problems:</b> " << s.results_unreadable << " results unreadable (counted without result), "
      << s.results_not_checking << " results that do not check and " << s.unusable_job_specs
      << " unusable job specs (counted failed), " << s.pictures_missing_or_changed
      << " pictures missing or changed; `tryon batch run` runs those jobs again (an unusable job spec is written "
         "again by `tryon batch plan` of the same manifest).</p>\n";
  bool any_rest_pose = false;
  for (const Entry& e : entries) any_rest_pose |= e.result() && !e.result()->is_animated && e.result()->status != JobStatus::Failed;
  if (any_rest_pose)
    h << "<p><b>Note:</b> some results come from the rest-pose executor: the rest pose was verified, the motion "
         "frames were selected but not applied.</p>\n";
  h << "<h2>Pass/fail matrix</h2>\n";
  for (const std::string& m : plan.motions) {
    h << "<h3>motion " << report::html_escape(m) << "</h3>\n<div class=\"scroll\"><table><tr><th>body \\ garment</th>";
    for (const std::string& g : plan.garments) h << "<th>" << report::html_escape(g) << "</th>";
    h << "</tr>\n";
    for (const std::string& b : plan.bodies) {
      h << "<tr><th>" << report::html_escape(b) << "</th>";
      for (const std::string& g : plan.garments) {
        const auto it = cell.find(b + "|" + g + "|" + m);
        const std::string st = it == cell.end() ? "-" : it->second->status();
        h << "<td style=\"background:" << status_colour(st) << "\" title=\""
          << (it == cell.end() ? "" : report::html_escape(it->second->spec->id)) << "\">";
        if (it == cell.end())
          h << st;
        else
          h << "<a href=\"#" << job_anchor(*it->second->spec) << "\">" << st << "</a>";
        h << "</td>";
      }
      h << "</tr>\n";
    }
    h << "</table></div>\n";
  }
  h << "<h2>Worst cases</h2>\n";
  const std::vector<WorstCase> worst = worst_cases(entries, 10);
  if (worst.empty()) {
    h << "<p>No violation.</p>\n";
  } else {
    h << "<div class=\"scroll\"><table><tr><th>job</th><th>body</th><th>garment</th><th>motion</th><th>frame</th>"
         "<th>item</th><th>kind</th><th>element</th><th>position (m)</th><th>depth (mm)</th><th>picture</th></tr>\n";
    for (const WorstCase& w : worst)
      h << "<tr><td><a href=\"#" << job_anchor(*w.entry->spec) << "\">" << report::html_escape(w.entry->spec->id) << "</a></td><td>"
        << report::html_escape(w.entry->spec->body.id) << "</td><td>"
        << report::html_escape(w.entry->spec->garments.id) << "</td><td>" << report::html_escape(w.entry->spec->motion.id)
        << "</td><td class=\"num\">" << (w.v.frame < 0 ? std::string("rest") : std::to_string(w.v.frame))
        << "</td><td>" << report::html_escape(w.v.garment) << "</td><td>" << w.v.kind << "</td><td class=\"num\">"
        << w.v.element << "</td><td>" << fixed_text(w.v.x, 4) << ", " << fixed_text(w.v.y, 4) << ", " << fixed_text(w.v.z, 4)
        << "</td><td class=\"num\">" << fixed_text(w.v.depth * 1000, 2) << "</td><td>" << picture_cell(*w.entry, run_dir)
        << "</td></tr>\n";
    h << "</table></div>\n";
    h << "<p>Each picture: the figure in the violation's pose (garment faces of every violation and body faces a "
         "garment crosses in red), and a close-up seen from outside the skin nearest the violation, with a tunnel cut "
         "through whatever lies in front of it (sleeve, arm, skin) so that a garment under the skin or between limbs "
         "shows.</p>\n";
  }
  h << "<h2>Failed jobs</h2>\n";
  bool any_failed = false;
  for (const Entry& e : entries)
    if (e.status() == "failed") {
      if (!any_failed) h << "<table><tr><th>job</th><th>body</th><th>garment</th><th>motion</th><th>error</th></tr>\n";
      any_failed = true;
      h << "<tr><td>" << report::html_escape(e.spec->id) << "</td><td>" << report::html_escape(e.spec->body.id) << "</td><td>"
        << report::html_escape(e.spec->garments.id) << "</td><td>" << report::html_escape(e.spec->motion.id) << "</td><td>"
        << report::html_escape(e.error()) << "</td></tr>\n";
    }
  h << (any_failed ? "</table>\n" : "<p>None.</p>\n");
  h << "<h2>Clearance distribution</h2>\n<p>Per-job minimum garment-to-body distance (approximate).</p>\n";
  const std::vector<int> counts = clearance_histogram(entries);
  const int top = std::max(1, *std::max_element(counts.begin(), counts.end()));
  const int bar_w = 60, height = 120;
  h << "<svg width=\"" << counts.size() * (bar_w + 10) + 10 << "\" height=\"" << height + 40
    << "\" xmlns=\"http://www.w3.org/2000/svg\">\n";
  for (std::size_t b = 0; b < counts.size(); ++b) {
    const int bh = counts[b] * height / top;
    const std::size_t x = 10 + b * (bar_w + 10);
    h << "<rect x=\"" << x << "\" y=\"" << height - bh << "\" width=\"" << bar_w << "\" height=\"" << bh
      << "\" fill=\"#6a9fd4\"/><text x=\"" << x + bar_w / 2 << "\" y=\"" << height - bh - 3
      << "\" font-size=\"11\" text-anchor=\"middle\">" << counts[b] << "</text><text x=\"" << x + bar_w / 2
      << "\" y=\"" << height + 15 << "\" font-size=\"10\" text-anchor=\"middle\">" << bin_label(b) << "</text>\n";
  }
  h << "</svg>\n";
  // Every job, sortable and filterable (a thousand rows stay usable).
  h << "<h2>Jobs</h2>\n<p><label>status <select id=\"jobs-status\"><option value=\"\">any</option>";
  for (const char* st : {"clean", "penetrating", "too_close", "undecided", "failed", "missing"})
    h << "<option value=\"" << st << "\">" << st << "</option>";
  h << "</select></label> <label>text <input id=\"jobs-text\" type=\"search\" placeholder=\"job, body, garment, "
       "motion\"></label> <span id=\"jobs-shown\"></span></p>\n"
       "<div class=\"scroll\"><table id=\"jobs\"><thead><tr><th>job</th><th>body</th><th>garment</th><th>motion</th>"
       "<th>status</th><th>frames</th><th>min clearance or worst depth (mm)</th></tr></thead><tbody>\n";
  for (const Entry& e : entries) {
    const std::string shown = clearance_or_depth(e);
    // Sorted as the signed clearance: a depth counts below every clearance.
    std::string sort_key = shown;
    if (e.result() && e.result()->status == JobStatus::Penetrating) {
      const JobResult& r = *e.result();
      // Below every clearance; crossing faces without a depth below every depth.
      sort_key = !r.worst.empty() && r.worst.front().kind == "inside_vertex" ? fixed_text(-r.worst.front().depth * 1000, 3)
                                                                             : "-1000000";
    }
    h << "<tr id=\"" << job_anchor(*e.spec) << "\" data-status=\"" << e.status() << "\"><td>" << report::html_escape(e.spec->id)
      << "</td><td>" << report::html_escape(e.spec->body.id) << "</td><td>" << report::html_escape(e.spec->garments.id) << "</td><td>"
      << report::html_escape(e.spec->motion.id) << "</td><td style=\"background:" << status_colour(e.status()) << "\">"
      << e.status() << "</td><td class=\"num\">"
      << (e.result() ? std::to_string(e.result()->motion_frames.size()) : std::string("")) << "</td><td class=\"num\""
      << " data-sort=\"" << report::html_escape(sort_key) << "\">" << report::html_escape(shown) << "</td></tr>\n";
  }
  h << "</tbody></table></div>\n<script>" << kJobsTableScript << "</script>\n";
  // Timings: the only part that differs between runs of one plan.
  h << "<!-- timings:begin -->\n<h2>Timings</h2>\n<table><tr><th>job</th><th>total (s)</th><th>stages (ms)</th></tr>\n";
  double sum = 0;
  for (const Entry& e : entries) {
    if (!e.timings) continue;
    const double total = e.timings->value("total_ms", 0.0);
    sum += total;
    std::string stages;
    const nlohmann::json stage_times = e.timings->value("stages_ms", nlohmann::json::object());
    for (const auto& [k, v] : stage_times.items())
      stages += (stages.empty() ? "" : ", ") + k + " " + fixed_text(v.get<double>(), 0);
    h << "<tr><td>" << report::html_escape(e.spec->id) << "</td><td class=\"num\">" << fixed_text(total / 1000, 2) << "</td><td>"
      << report::html_escape(stages) << "</td></tr>\n";
  }
  h << "</table>\n<p>Sum of job times: " << fixed_text(sum / 1000, 1) << " s.</p>\n<!-- timings:end -->\n";
  h << "</body></html>\n";
  return h.str();
}

}  // namespace

std::string html_without_timings(const std::string& html) {
  const std::string begin = "<!-- timings:begin -->", end = "<!-- timings:end -->";
  const auto b = html.find(begin);
  const auto e = html.find(end);
  if (b == std::string::npos || e == std::string::npos || e < b) return html;
  return html.substr(0, b) + html.substr(e + end.size());
}

namespace {

// The outputs of a report, removed before a new one is made, so that a
// report that fails never leaves an older one in place.
const char* const kReportFiles[] = {"report.json", "junit.xml", "timings.json", "report.html"};

Entry read_entry(const fs::path& run_dir, const JobSpec& spec, const std::string& spec_problem) {
  Entry e;
  e.spec = &spec;
  e.spec_problem = spec_problem;
  if (!spec_problem.empty()) return e;
  e.stored = read_stored_result(run_dir, spec);
  std::error_code ec;
  const fs::path tp = timings_path(run_dir, spec.id);
  if (e.result() && fs::exists(tp, ec)) {  // the timings of a result that stands
    try {
      e.timings = nlohmann::json::parse(read_file_to_string(tp));
    } catch (const std::exception&) {
      // Timings are informative only.
    }
  }
  return e;
}

void count(ReportSummary& s, const Entry& e) {
  ++s.jobs;
  s.pictures_missing_or_changed += !e.stored.picture_problem.empty();
  if (!e.result()) {
    s.unusable_job_specs += !e.spec_problem.empty();
    s.results_not_checking += e.stored.state == StoredResult::State::Inconsistent;
    s.results_unreadable += e.stored.state == StoredResult::State::Unreadable;
    (e.problem_is_failure() ? s.failed : s.missing)++;
    return;
  }
  switch (e.result()->status) {
    case JobStatus::Clean: ++s.clean; break;
    case JobStatus::Penetrating: ++s.penetrating; break;
    case JobStatus::TooClose: ++s.too_close; break;
    case JobStatus::Undecided: ++s.undecided; break;
    case JobStatus::Failed: ++s.failed; break;
  }
}

}  // namespace

namespace {

// The plan, what the run folder holds for each job, and the counts.
struct RunFolder {
  Plan plan;
  std::vector<Entry> entries;
  ReportSummary summary;
};

RunFolder read_run_folder(const fs::path& run_dir) {
  RunFolder f{read_plan(run_dir), {}, {}};
  ReportSummary& s = f.summary;
  for (std::size_t k = 0; k < f.plan.jobs.size(); ++k) {
    f.entries.push_back(read_entry(run_dir, f.plan.jobs[k], f.plan.job_problems[k]));
    count(s, f.entries.back());
  }
  s.exit_code = s.failed + s.missing + s.pictures_missing_or_changed > 0 ? exit_code::kFailedJobs
                : s.penetrating + s.too_close > 0 ? exit_code::kViolation
                : s.undecided > 0                 ? exit_code::kUndecided
                                                  : exit_code::kOk;
  return f;
}

}  // namespace

std::string batch_report_html(const fs::path& run_dir) {
  const RunFolder f = read_run_folder(run_dir);
  return html_report(f.plan, f.entries, f.summary, run_dir);
}

ReportSummary write_batch_report(const fs::path& run_dir) {
  std::error_code ec;
  if (fs::is_regular_file(run_dir / "plan.json", ec))
    for (const char* name : kReportFiles) fs::remove(run_dir / name, ec);
  const RunFolder folder = read_run_folder(run_dir);
  const Plan& plan = folder.plan;
  const std::vector<Entry>& entries = folder.entries;
  const ReportSummary& s = folder.summary;
  const std::string json = report_json(plan, entries, s);
  const std::string junit = junit_xml(plan, entries);
  const std::string html = html_report(plan, entries, s, run_dir);
  ojson t;
  t["format"] = "tryon-batch-timings";
  ojson jobs = ojson::object();
  double sum = 0;
  for (const Entry& e : entries)
    if (e.timings) {
      jobs[e.spec->id] = *e.timings;
      sum += e.timings->value("total_ms", 0.0);
    }
  t["sum_of_jobs_ms"] = sum;
  t["jobs"] = jobs;
  const std::string timings = t.dump(2) + "\n";
  // report.json last: present, it comes with the others of its report.
  write_file_atomically(run_dir / "junit.xml", [&](std::ostream& o) { o << junit; });
  write_file_atomically(run_dir / "timings.json", [&](std::ostream& o) { o << timings; });
  write_file_atomically(run_dir / "report.html", [&](std::ostream& o) { o << html; });
  write_file_atomically(run_dir / "report.json", [&](std::ostream& o) { o << json; });
  return s;
}

}  // namespace tryon::batch
