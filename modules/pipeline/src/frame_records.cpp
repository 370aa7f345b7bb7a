#include "frame_records.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tryon::pipeline::internal {

using nlohmann::json;

namespace {

// A frame's totals over its garments and each garment's counts.
json garment_totals_json(const std::vector<GarmentFrameVerdict>& garments, const std::vector<std::string>& names) {
  int inside = 0, pairs = 0;
  double clearance = std::numeric_limits<double>::infinity(), depth = 0;
  json g = json::array(), where = nullptr;
  for (std::size_t i = 0; i < garments.size(); ++i) {
    const GarmentFrameVerdict& gv = garments[i];
    inside += gv.inside_vertices;
    pairs += gv.intersecting_pairs;
    if (std::isfinite(gv.min_clearance)) clearance = std::min(clearance, gv.min_clearance);
    json record = {{"garment", names[i]},
                   {"status", gv.status},
                   {"inside_vertices", gv.inside_vertices},
                   {"intersecting_pairs", gv.intersecting_pairs},
                   {"touching_or_too_close_vertices", gv.other_violations},
                   {"max_depth_m", gv.max_depth}};
    if (gv.violation_vertex >= 0) {
      record["violation"] = {{"vertex", gv.violation_vertex},
                             {"position", {gv.violation_position.x(), gv.violation_position.y(), gv.violation_position.z()}},
                             {"body_part", gv.violation_body_part}};
      // The frame's violation: the deepest garment's (the first one on ties).
      if (where.is_null() || gv.max_depth > depth) where = record["violation"], where["garment"] = names[i];
    }
    depth = std::max(depth, gv.max_depth);
    g.push_back(record);
  }
  json totals = {{"inside_vertices", inside},
                 {"intersecting_pairs", pairs},
                 {"max_depth_m", depth},
                 {"min_clearance", std::isfinite(clearance) ? json(clearance) : json(nullptr)},
                 {"garments", g}};
  if (!where.is_null()) totals["violation"] = where;
  return totals;
}

}  // namespace

std::string frame_status_text(const FrameVerdict& fv) {
  if (fv.is_clean) return "clean";
  if (!fv.has_violation()) return "undecided";
  return fv.is_unresolved ? "unresolved" : "penetrating";
}

json frame_records_json(const std::vector<FrameVerdict>& frames, const std::vector<std::string>& names, bool contact_on,
                        bool resolve_body) {
  json frames_json = json::array();
  for (const FrameVerdict& fv : frames) {
    json f = {{"frame", fv.frame},
              {"time", fv.time_s},
              {"verified", !fv.garments.empty()},
              {"clean", fv.garments.empty() ? json(nullptr) : json(fv.is_clean)}};
    if (!fv.garments.empty()) {
      f["status"] = frame_status_text(fv);
      f.update(garment_totals_json(fv.garments, names));
      if (contact_on) {
        json raw = garment_totals_json(fv.raw_garments, names);
        raw["clean"] = fv.is_raw_clean;
        f["raw"] = raw;
        f["unresolved"] = fv.is_unresolved;
      }
      if (resolve_body && fv.body_contact.pairs_before > 0)
        f["body_contact"] = {{"pairs_before", fv.body_contact.pairs_before},
                             {"pairs_after", fv.body_contact.pairs_after},
                             {"contact_vertices", fv.body_contact.contact_vertices},
                             {"moved_vertices", fv.body_contact.moved_vertices},
                             {"max_displacement_m", fv.body_contact.max_displacement},
                             {"most_displaced_vertex", fv.body_contact.most_displaced_vertex},
                             {"volume_change", fv.body_contact.volume_change}};
      if (fv.body_contact.first_pair_left[0] >= 0)
        f["body_contact"].update({{"first_pair_left", fv.body_contact.first_pair_left},
                                  {"parts_left", fv.body_contact.parts_left}});
      if (fv.body_contact.gap_widened_vertices > 0)
        f["body_contact"].update({{"gap_widened_vertices", fv.body_contact.gap_widened_vertices},
                                  {"max_gap_widening_m", fv.body_contact.max_gap_widening},
                                  {"max_total_displacement_m", fv.body_contact.max_total_displacement}});
      json responses = json::array();
      for (std::size_t g = 0; g < fv.responses.size(); ++g) {
        const GarmentResponseSummary& r = fv.responses[g];
        if (r.moved_vertices == 0 && r.reason.empty()) continue;
        json j = {{"garment", names[g]},
                  {"rounds", r.rounds},
                  {"pushed_vertices", r.pushed_vertices},
                  {"moved_vertices", r.moved_vertices},
                  {"max_correction_m", r.max_correction},
                  {"mean_correction_m", r.mean_correction},
                  {"max_correction_change_m", r.max_correction_change},
                  {"ease_change_median_m", r.ease_change_median},
                  {"ease_change_max_m", r.ease_change_max},
                  {"garment_self_intersections_made", r.self_intersections_made},
                  {"garment_self_intersections_made_by_pushes", r.self_intersections_made_by_pushes},
                  {"untangled_vertices", r.untangled_vertices}};
        if (!r.untangling.empty()) j["untangling"] = r.untangling;
        if (!r.reason.empty()) j["unresolved_reason"] = r.reason;
        if (r.violation_vertex >= 0) j["violation_vertex"] = r.violation_vertex;
        responses.push_back(j);
      }
      if (!responses.empty()) f["response"] = responses;
    }
    frames_json.push_back(f);
  }
  return frames_json;
}

json frames_verdict_json(const std::vector<FrameVerdict>& frames, bool all_clean, bool contact_on,
                         const PipelineConfig& c) {
  int verified = 0, clean = 0, undecided = 0, raw_clean = 0, raw_undecided = 0, unresolved = 0, body_contact_frames = 0,
      responded_frames = 0, widened_frames = 0, crossing_frames = 0, most_crossings_made = 0,
      untangled_frames = 0;
  double max_correction = 0, max_correction_change = 0, max_body_displacement = 0;
  for (const FrameVerdict& fv : frames)
    if (!fv.garments.empty()) {
      ++verified;
      clean += fv.is_clean ? 1 : 0;
      undecided += !fv.is_clean && fv.is_undecided && !fv.has_violation() ? 1 : 0;
      raw_clean += fv.is_raw_clean ? 1 : 0;
      const bool raw_violation = FrameVerdict::has_violation(fv.raw_garments);
      bool raw_undecided_here = false;
      for (const GarmentFrameVerdict& g : fv.raw_garments)
        raw_undecided_here = raw_undecided_here || g.status == "undecided";
      raw_undecided += !fv.is_raw_clean && raw_undecided_here && !raw_violation ? 1 : 0;
      unresolved += fv.is_unresolved ? 1 : 0;
      body_contact_frames += fv.body_contact.pairs_before > 0 ? 1 : 0;
      widened_frames += fv.body_contact.gap_widened_vertices > 0 ? 1 : 0;
      max_body_displacement = std::max(max_body_displacement, fv.body_contact.max_total_displacement);
      bool responded = false;
      int crossings_made = 0;
      bool untangled = false;
      for (const GarmentResponseSummary& r : fv.responses) {
        untangled = untangled || r.untangled_vertices > 0;
        responded = responded || r.moved_vertices > 0;
        max_correction = std::max(max_correction, r.max_correction);
        max_correction_change = std::max(max_correction_change, r.max_correction_change);
        crossings_made += r.self_intersections_made;
      }
      responded_frames += responded ? 1 : 0;
      crossing_frames += crossings_made > 0 ? 1 : 0;
      untangled_frames += untangled ? 1 : 0;
      most_crossings_made = std::max(most_crossings_made, crossings_made);
    }
  json v = {{"all_clean", all_clean},
            {"frames_verified", verified},
            {"frames_clean", clean},
            {"frames_penetrating", verified - clean - undecided},
            {"frames_undecided", undecided}};
  v["contact"] = {{"body_contact", c.rig.contact}, {"garment_response", c.verify.contact_response}};
  if (contact_on) {
    v["raw"] = {{"frames_clean", raw_clean},
                {"frames_penetrating", verified - raw_clean - raw_undecided},
                {"frames_undecided", raw_undecided}};
    v["frames_unresolved"] = unresolved;
    v["contact"].update({{"frames_with_body_self_contact", body_contact_frames},
                         {"frames_with_garment_response", responded_frames},
                         {"frames_with_gaps_widened", widened_frames},
                         {"max_body_displacement_m", max_body_displacement},
                         {"max_garment_correction_m", max_correction},
                         {"max_garment_correction_change_m", max_correction_change},
                         {"frames_with_garment_self_intersections_made", crossing_frames},
                         {"max_garment_self_intersections_made", most_crossings_made},
                         {"frames_with_garment_untangled", untangled_frames}});
  }
  return v;
}

}  // namespace tryon::pipeline::internal
