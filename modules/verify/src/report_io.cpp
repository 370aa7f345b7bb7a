#include "tryon/verify/report_io.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/junit.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <ostream>
#include <sstream>

namespace tryon::verify {

namespace {

std::string frame_name(const ReportContext& c, std::size_t i) {
  return i < c.frame_names.size() ? c.frame_names[i] : "frame " + std::to_string(i);
}

nlohmann::json vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

nlohmann::json frame_report_to_json(const FrameReport& r, const std::string& name, int max_listed) {
  using nlohmann::json;
  json pairs = json::array();
  for (std::size_t i = 0; i < r.intersecting_pairs.size() && static_cast<int>(i) < max_listed; ++i)
    pairs.push_back({{"garment_face", r.intersecting_pairs[i][0]},
                     {"body_face", r.intersecting_pairs[i][1]},
                     {"position", vec3(r.pair_positions[i])}});
  std::vector<const InsideVertex*> deepest;
  for (const InsideVertex& v : r.inside_vertices) deepest.push_back(&v);
  std::stable_sort(deepest.begin(), deepest.end(),
                   [](const InsideVertex* a, const InsideVertex* b) { return a->depth > b->depth; });
  json inside = json::array();
  for (std::size_t i = 0; i < deepest.size() && static_cast<int>(i) < max_listed; ++i)
    inside.push_back({{"vertex", deepest[i]->vertex},
                      {"position", vec3(deepest[i]->position)},
                      {"depth", deepest[i]->depth},
                      {"winding_number", deepest[i]->winding_number}});
  json j = {{"frame", name},
            {"status", to_string(r.status)},
            {"reason", r.reason},
            {"body", {{"closed", r.body_closed},
                      {"manifold", r.body_manifold},
                      {"oriented", r.body_oriented},
                      {"outward", r.body_outward},
                      {"self_intersections_checked", r.body_self_intersections_checked},
                      {"self_intersecting_pairs", r.body_self_intersecting_pairs},
                      {"inside_rule", r.inside_rule}}},
            {"garment_components", r.garment_components},
            {"all_vertices_classified", r.all_vertices_classified},
            {"counts", {{"intersecting_pairs", r.intersecting_pairs.size()},
                        {"tolerated_contacts", r.tolerated_contacts},
                        {"inside_vertices", r.inside_vertices.size()},
                        {"touching_vertices", r.touching_vertices.size()},
                        {"too_close_vertices", r.too_close_vertices.size()}}},
            {"intersecting_pairs", pairs},
            {"inside_vertices", inside},
            {"timings_ms", {{"body_check", r.timings.body_check_ms},
                            {"pairs", r.timings.pairs_ms},
                            {"inside", r.timings.inside_ms},
                            {"clearance", r.timings.clearance_ms},
                            {"total", r.timings.total_ms}}}};
  if (r.clearance.is_computed) {
    j["clearance"] = {{"min", r.clearance.min},
                      {"p01", r.clearance.p01},
                      {"mean", r.clearance.mean},
                      {"argmin_vertex", r.clearance.argmin_vertex}};
    if (!r.clearance.per_vertex.empty()) j["clearance"]["per_vertex"] = r.clearance.per_vertex;
  } else {
    j["clearance"] = nullptr;
  }
  if (!r.too_close_vertices.empty()) {
    std::vector<int> listed(r.too_close_vertices.begin(),
                            r.too_close_vertices.begin() +
                                std::min<std::ptrdiff_t>(max_listed, static_cast<std::ptrdiff_t>(r.too_close_vertices.size())));
    j["too_close_vertices"] = listed;
  }
  return j;
}

namespace {

std::string summary(const FrameReport& r) {
  std::ostringstream s;
  s << to_string(r.status);
  if (r.status == FrameStatus::Undecided) s << ": " << r.reason;
  if (r.status == FrameStatus::Penetrating)
    s << ": " << r.intersecting_pairs.size() << " intersecting face pairs, " << r.inside_vertices.size()
      << " garment vertices inside the body";
  if (r.status == FrameStatus::TooClose)
    s << ": " << r.too_close_vertices.size() << " garment vertices closer than the clearance threshold";
  return s.str();
}

std::string interval_summary_line(const IntervalReport& r) {
  std::ostringstream s;
  s << to_string(r.status);
  if (!r.reason.empty()) s << ": " << r.reason;
  if (r.contact)
    s << ": first contact (" << r.contact->kind << ", within " << r.contact->distance_bound << " m) at t in ["
      << r.contact->t_lo << ", " << r.contact->t_hi << "] of the interval";
  return s.str();
}

std::string interval_name(const IntervalRecord& i) { return "interval " + i.from + " to " + i.to; }

}  // namespace

nlohmann::json interval_to_json(const IntervalRecord& interval) {
  const IntervalReport& r = interval.report;
  nlohmann::json j = {{"from", interval.from},
                      {"to", interval.to},
                      {"status", to_string(r.status)},
                      {"candidate_face_pairs", r.candidate_face_pairs},
                      {"separated_face_pairs", r.separated_face_pairs},
                      {"primitive_queries", r.primitive_queries},
                      {"contact_queries", r.contact_queries},
                      {"unresolved_queries", r.unresolved_queries},
                      {"queries_past_first_box", r.queries_past_first_box},
                      {"boxes", r.boxes},
                      {"decided_by_broad_phase", r.decided_by_broad_phase},
                      {"time_ms", {{"broad_phase", r.timings.broad_ms},
                                   {"narrow_phase", r.timings.narrow_ms},
                                   {"total", r.timings.total_ms}}}};
  if (!r.reason.empty()) j["reason"] = r.reason;
  if (r.contact) {
    const IntervalContact& c = *r.contact;
    nlohmann::json cj = {{"kind", c.kind},
                         {"t_lo", c.t_lo},
                         {"t_hi", c.t_hi},
                         {"distance_bound_m", c.distance_bound},
                         {"position", vec3(c.position)}};
    if (c.garment_vertex >= 0) cj["garment_vertex"] = c.garment_vertex;
    if (c.body_face >= 0) cj["body_face"] = c.body_face;
    if (c.body_vertex >= 0) cj["body_vertex"] = c.body_vertex;
    if (c.garment_face >= 0) cj["garment_face"] = c.garment_face;
    if (c.garment_edge[0] >= 0) cj["garment_edge"] = c.garment_edge;
    if (c.body_edge[0] >= 0) cj["body_edge"] = c.body_edge;
    j["contact"] = cj;
  }
  return j;
}

nlohmann::json interval_summary(const std::vector<IntervalRecord>& intervals) {
  int clean = 0, penetrating = 0, undecided = 0;
  for (const IntervalRecord& i : intervals) {
    clean += i.report.status == IntervalStatus::Clean;
    penetrating += i.report.status == IntervalStatus::Penetrating;
    undecided += i.report.status == IntervalStatus::Undecided;
  }
  return {{"checked", intervals.size()}, {"clean", clean}, {"penetrating", penetrating}, {"undecided", undecided}};
}

std::string report_to_json(const std::vector<FrameReport>& frames, const ReportContext& c,
                           const std::vector<IntervalRecord>& intervals) {
  nlohmann::json records = nlohmann::json::array();
  int clean = 0, penetrating = 0, too_close = 0, undecided = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    records.push_back(frame_report_to_json(frames[i], frame_name(c, i), c.max_listed));
    switch (frames[i].status) {
      case FrameStatus::Clean: ++clean; break;
      case FrameStatus::Penetrating: ++penetrating; break;
      case FrameStatus::TooClose: ++too_close; break;
      case FrameStatus::Undecided: ++undecided; break;
    }
  }
  nlohmann::json j = {
      {"format", "tryon-verify-report"},
      {"version", 1},
      {"body", c.body},
      {"garment", c.garment},
      {"options", {{"allow_contact", c.options.allow_contact},
                   {"clearance_threshold", c.options.clearance_threshold},
                   {"compute_clearance", c.options.compute_clearance}}},
      {"summary", {{"frames", frames.size()},
                   {"clean", clean},
                   {"penetrating", penetrating},
                   {"too_close", too_close},
                   {"undecided", undecided}}},
      {"frames", records}};
  if (!intervals.empty()) {
    j["interval_summary"] = interval_summary(intervals);
    nlohmann::json list = nlohmann::json::array();
    for (const IntervalRecord& i : intervals) list.push_back(interval_to_json(i));
    j["intervals"] = std::move(list);
  }
  return j.dump(2) + "\n";
}

std::string report_to_junit(const std::vector<FrameReport>& frames, const ReportContext& c,
                            const std::vector<IntervalRecord>& intervals) {
  junit::TestSuite suite;
  suite.name = "tryon.verify." + c.garment;
  double total_s = 0;
  // One case per frame or interval; a clean one passes, an undecided one is
  // an error, any other a failure of that type.
  auto add = [&](std::string name, double ms, bool clean, bool undecided, std::string type, std::string message) {
    junit::TestCase t;
    t.classname = suite.name;
    t.name = std::move(name);
    t.time_s = ms / 1000.0;
    total_s += *t.time_s;
    if (!clean) {
      t.outcome = undecided ? junit::Outcome::Error : junit::Outcome::Failure;
      t.type = std::move(type);
      t.message = std::move(message);
    }
    suite.cases.push_back(std::move(t));
  };
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const FrameReport& r = frames[i];
    add(frame_name(c, i), r.timings.total_ms, r.status == FrameStatus::Clean, r.status == FrameStatus::Undecided,
        to_string(r.status), r.status == FrameStatus::Clean ? "" : summary(r));
  }
  for (const IntervalRecord& i : intervals) {
    const IntervalReport& r = i.report;
    add(interval_name(i), r.timings.total_ms, r.status == IntervalStatus::Clean,
        r.status == IntervalStatus::Undecided, std::string("interval ") + to_string(r.status),
        r.status == IntervalStatus::Clean ? "" : interval_summary_line(r));
  }
  suite.time_s = total_s;
  return junit::to_xml(suite);
}

void write_text_file(const std::filesystem::path& path, const std::string& text) {
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace tryon::verify
