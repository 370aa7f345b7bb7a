// tryon refit: fit a garment made for a template body to a reshaped body of
// the same topology (docs/refit.md).
#include "cli_common.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/core/exit_codes.h"
#include "tryon/verify/garment_scale.h"
#include "tryon/pipeline/animate.h"
#include "tryon/refit/refit_garment.h"
#include "tryon/reshape/feasibility.h"
#include "tryon/reshape/measure.h"
#include "tryon/rig/embed_skeleton.h"

#include <iostream>
#include <memory>

namespace tryon::app {

namespace {

struct RefitCliOptions {
  std::string template_body, body, garment, out, report;
  std::vector<std::string> body_groups, garment_groups;
  PairScaleOptions scale;  // --body-scale: both bodies
  double template_scale = 0;  // 0: the bodies' scale
  refit::RefitOptions refit;
  bool json = false;
  bool no_self_check = false;
};

// A body of a known template far from the survey's adults (beyond
// reshape::kNotAPersonMahalanobis) is not a person's shape (a forced reshape,
// a modelling mistake): said before the refit, which may then not become
// clean. Null for an unknown template or a body the tape measure cannot
// measure.
nlohmann::json survey_deviation_of(const TriangleMesh& body, const std::string& name) {
  const auto definition = reshape::recognise_template(body.num_vertices(), body.num_faces());
  if (!definition) return nullptr;
  reshape::SurveyDeviation d;
  try {
    d = reshape::survey_deviation(reshape::measure_body(body, *definition).values);
  } catch (const Error& e) {  // advisory only: the refit's own checks name what is wrong
    return {{"not_measured", e.what()}};
  }
  if (d.beyond_people())
    log_warning(pipeline::not_a_person_warning(name, d.sentence()) + "; the garment may not fit it without penetration");
  return pipeline::survey_deviation_to_json(d);
}

nlohmann::json openings_to_json(const std::vector<refit::RefitResult::Opening>& openings) {
  nlohmann::json out = nlohmann::json::array();
  for (const refit::RefitResult::Opening& o : openings)
    out.push_back({{"vertices", o.vertices},
                   {"length_after_global_m", o.length_global},
                   {"length_after_m", o.length_after},
                   {"ratio", o.ratio},
                   {"inside_after_global", o.inside_after_global},
                   {"centroid", {o.centroid.x(), o.centroid.y(), o.centroid.z()}}});
  return out;
}

nlohmann::json result_to_json(const RefitCliOptions& o, const refit::RefitResult& r) {
  using nlohmann::json;
  json rounds = json::array();
  for (const refit::RefitIteration& it : r.rounds)
    rounds.push_back({{"case_one_candidates", it.case_one_candidates},
                      {"case_one_inside", it.case_one_inside},
                      {"too_close", it.too_close},
                      {"case_two_body_vertices", it.case_two_body_vertices},
                      {"self_intersection_pairs", it.self_intersection_pairs},
                      {"guarded_vertices", it.guarded_vertices},
                      {"guard_passes_cut", it.guard_passes_cut},
                      {"boosted_vertices", it.boosted_vertices},
                      {"pushed_vertices", it.pushed_vertices},
                      {"smoothed_vertices", it.smoothed_vertices},
                      {"status", verify::to_string(it.status)},
                      {"intersecting_pairs", it.intersecting_pairs},
                      {"inside_vertices", it.inside_vertices},
                      {"too_close_vertices", it.too_close_vertices},
                      {"min_clearance", it.min_clearance}});
  json regions = json::array();
  for (const refit::EaseRegionStats& e : r.ease_regions)
    regions.push_back({{"region", e.name},
                       {"vertices", e.vertices},
                       {"template_median", e.template_median},
                       {"fitted_median", e.fitted_median},
                       {"change_median", e.change_median},
                       {"abs_change_median", e.abs_change_median},
                       {"abs_change_p95", e.abs_change_p95},
                       {"abs_change_max", e.abs_change_max},
                       {"same_class_fraction", e.same_class_fraction}});
  const verify::FrameReport& v = r.verdict;
  json remaining_inside = json::array();
  for (const verify::InsideVertex& iv : v.inside_vertices) remaining_inside.push_back(iv.vertex);
  const refit::RefitTimings& t = r.timings;
  return {{"template_body", o.template_body},
          {"body", o.body},
          {"garment", o.garment},
          {"output", o.out},
          {"min_clearance", o.refit.min_clearance},
          {"is_clean", r.is_clean},
          {"stop_reason", r.stop_reason},
          {"diverged", r.diverged},
          {"time_budget_s", o.refit.time_budget_s},
          {"budget_reached", r.budget_reached},
          {"kept_round", r.kept_round},
          {"body_self_intersecting_pairs", r.body_self_intersections},
          {"worse_than_input", !r.worse_than_input.empty()},
          {"worse_reasons", r.worse_than_input},
          {"openings_grown_to_clear_skin", r.openings_grown_to_clear_skin},
          {"opening_tolerance", o.refit.opening_tolerance},
          {"verdict",
           {{"status", verify::to_string(v.status)},
            {"reason", v.reason},
            {"intersecting_pairs", v.intersecting_pairs.size()},
            {"inside_vertices", remaining_inside},
            {"too_close_vertices", v.too_close_vertices},
            {"min_clearance", v.clearance.min}}},
          {"iterations", r.iterations},
          {"rounds", rounds},
          {"inside_template", r.inside_template},
          {"inside_after_global", r.inside_after_global},
          {"inside_after", r.inside_after},
          {"moved",
           {{"case_one", r.moved_case_one},
            {"case_two", r.moved_case_two},
            {"spread", r.moved_by_spread},
            {"smoothing", r.moved_by_smoothing},
            {"boost", r.moved_by_boost}}},
          {"self_intersections_before", r.self_intersections_before},
          {"self_intersections_after_global", r.self_intersections_after_global},
          {"self_intersections_after_repair", r.self_intersections_after_repair},
          {"global_repair_attempts", r.global_repair_attempts},
          {"self_intersections_after", r.self_intersections_after},
          {"introduced_self_intersections", r.introduced_self_intersections.size()},
          {"untangling",
           {{"runs", r.untangling.runs},
            {"kept", r.untangling.kept},
            {"passes", r.untangling.passes},
            {"reverts", r.untangling.reverts},
            {"introduced_at_starts", r.untangling.pairs_before},
            {"introduced_at_ends", r.untangling.pairs_after},
            {"moved_vertices", r.untangling.moved_vertices},
            {"second_way_run", r.untangling.second_way_run},
            {"second_way_kept", r.untangling.second_way_kept}}},
          {"boundary_loops", r.boundary_loops},
          {"boundary_length_ratio", {r.boundary_length_ratio_min, r.boundary_length_ratio_max}},
          {"openings", openings_to_json(r.openings)},
          {"ease", regions},
          {"binding",
           {{"vertices", r.bind_report.vertices},
            {"terms", r.bind_report.terms},
            {"fell_back_to_nearest", r.bind_report.fell_back_to_nearest}}},
          {"timings_ms",
           {{"checks", t.checks_ms},
            {"template_ease", t.template_ease_ms},
            {"bind", t.bind_ms},
            {"global", t.global_ms},
            {"setup", t.setup_ms},
            {"case_one", t.case_one_ms},
            {"case_two", t.case_two_ms},
            {"smoothing", t.smoothing_ms},
            {"verify", t.verify_ms},
            {"self_intersection", t.self_intersection_ms},
            {"ease", t.ease_ms},
            {"total", t.total_ms}}}};
}

int run_refit(const RefitCliOptions& cli, const GlobalOptions& global) {
  RefitCliOptions o = cli;
  if (o.no_self_check) o.refit.check_self_intersections = false;
  refit::check_refit_options(o.refit);
  PathChecks()
      .input("--template-body", o.template_body)
      .input("--body", o.body)
      .input("--garment", o.garment)
      .output("-o", o.out, mesh_output_extensions())
      .output("--report", o.report)
      .check();
  io::MeshReadOptions body_read, garment_read;
  body_read.groups = o.body_groups;
  body_read.scale = o.scale.body();
  garment_read.groups = o.garment_groups;
  garment_read.scale = o.scale.garment();
  log_info(global, "reading " + o.template_body + ", " + o.body + " and " + o.garment);
  io::MeshReadOptions template_read = body_read;
  if (o.template_scale > 0) template_read.scale = o.template_scale;
  const TriangleMesh template_body = io::read_mesh(o.template_body, template_read);
  const TriangleMesh body = io::read_mesh(o.body, body_read);
  const TriangleMesh garment = io::read_mesh(o.garment, garment_read);
  // The clearance, the ease and the binding's reach are metres: a body in
  // another unit is refused before minutes of meaningless work.
  rig::check_body_size_in_metres(template_body, o.template_body);
  rig::check_body_size_in_metres(body, o.body);
  warn_if_implausible_body_height(template_body, o.template_body);
  verify::check_garment_on_body(template_body.V, garment.V, o.template_body, o.garment);
  refit::check_refit_bodies(template_body, body, "the template body " + o.template_body, o.body);
  const nlohmann::json deviation = survey_deviation_of(body, o.body);
  refit::RefitResult r;
  try {
    r = refit::refit_garment(template_body, body, garment, o.refit);
  } catch (const TopologyError& e) {
    throw TopologyError(o.template_body + ": " + e.what());
  }
  if (r.body_self_intersections > 0)
    log_warning(o.body + " intersects itself at " + std::to_string(r.body_self_intersections) +
                " face pairs (where its parts press into each other): a garment between them cannot be outside both");
  // Outputs only once everything is known; each file is written atomically.
  nlohmann::json j = result_to_json(o, r);
  j["body_survey_deviation"] = deviation;
  io::write_mesh(o.out, r.garment);
  if (!o.report.empty()) write_file_atomically(o.report, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
  if (o.json) std::cout << j.dump(2) << "\n";
  else {
    const refit::EaseRegionStats& all = r.ease_regions.front();
    std::cout << (r.is_clean ? "clean" : "NOT clean (" + std::string(verify::to_string(r.verdict.status)) + ")")
              << " after " << r.iterations << " iteration(s): inside vertices " << r.inside_template
              << " on the template, " << r.inside_after_global << " after the global adjustment, " << r.inside_after
              << " now; " << r.verdict.intersecting_pairs.size() << " intersecting face pairs; min clearance "
              << r.verdict.clearance.min * 1e3 << " mm; median ease change " << all.abs_change_median * 1e3
              << " mm; garment self-intersections " << r.self_intersections_before << " -> "
              << r.self_intersections_after << "; " << r.timings.total_ms << " ms\n";
  }
  log_info(global, "wrote " + o.out + (o.report.empty() ? "" : " and " + o.report));
  log_info(global, "stopped: " + r.stop_reason + " (positions of round " + std::to_string(r.kept_round) + ")");
  for (const std::string& why : r.openings_grown_to_clear_skin) log_info(global, why);
  for (const std::string& why : r.worse_than_input)
    log_warning(std::string(r.is_clean ? "clean, but worse than the input: " : "worse than the input: ") + why);
  if (!r.is_clean)
    return r.verdict.status == verify::FrameStatus::Undecided ? exit_code::kUndecided : exit_code::kViolation;
  return r.worse_than_input.empty() ? exit_code::kOk : exit_code::kWorseThanInput;
}

}  // namespace

Subcommand register_refit(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<RefitCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "refit", "Fit a garment made for a template body to a reshaped body of the same topology, with no penetration "
               "(global adjustment by coat-to-mesh binding, then both penetration cases resolved; docs/refit.md)");
  cmd->add_option("--template-body", o->template_body, "The body the garment was made for (closed)")->required();
  cmd->add_option("--body", o->body, "The reshaped body: same vertices and faces as the template")->required();
  cmd->add_option("--garment", o->garment, "The garment on the template body (e.g. tryon mhclo-place output)")
      ->required();
  cmd->add_option("-o,--out", o->out, "The refitted garment (.obj or .ply)")->required();
  cmd->add_option("--report", o->report, "Write the full report (JSON): iterations, moves, ease per region, verdict");
  cmd->add_option("--min-clearance", o->refit.min_clearance, "Minimum garment-to-body distance, metres")
      ->check(number_above_at_most(0, 0.05));
  cmd->add_option("--max-iterations", o->refit.max_iterations, "Iteration limit")->check(number_in(1, 1000));
  cmd->add_option("--max-distance", o->refit.binding.max_distance,
                  "Binding range, metres: a garment farther than this everywhere is refused")
      ->check(number_above_at_most(0, 10));
  cmd->add_option("--smoothing-rings", o->refit.smoothing_rings, "Rings of the Laplacian smoothing (0: none)")
      ->check(number_in(0, 100));
  cmd->add_option("--untangle-passes", o->refit.untangle_passes,
                  "Passes of the separating-axis moves that undo crossings the refit made in the garment (0: none; "
                  "docs/refit.md)")
      ->check(number_in(0, 1000));
  cmd->add_option("--group", o->body_groups, "Keep only these OBJ groups of both bodies (repeatable, or comma-separated)")
      ->delimiter(',');
  cmd->add_option("--garment-group", o->garment_groups, "Keep only these OBJ groups of the garment")->delimiter(',');
  o->scale.add_to(*cmd, "bodies");
  cmd->add_option("--template-scale", o->template_scale,
                  "Scale of the template body alone (e.g. 0.1 for MakeHuman's base.obj beside a reshape --base-out "
                  "body in metres)")
      ->check(number_above(0));
  cmd->add_option("--opening-tolerance", o->refit.opening_tolerance,
                  "An opening whose length changes by more than this fraction after the global adjustment makes the "
                  "result worse than its input (default 0.02)")
      ->check(number_in(0, 1));
  cmd->add_option("--time-budget", o->refit.time_budget_s,
                  "Seconds at most (0: none): then the best state so far is written and the report says so")
      ->check(number_in(0, 86400));
  cmd->add_flag("--json", o->json, "Print the report as JSON on stdout");
  cmd->add_flag("--no-self-intersection-check", o->no_self_check,
                "Skip the exact garment self-intersection tests (and the undoing of crossings the refit introduced)");
  cmd->footer("--group applies to both bodies, --scale to the bodies and the garment (--body-scale, --template-scale, "
              "--garment-scale for one side: e.g. --garment-scale 1 for mhclo-place --scale 0.1 output). Exit code 3: "
              "written (its best round), but a penetration remains (at the iteration limit, or the refit diverged); "
              "5: written, but the verifier could not decide; 6: clean, but worse than the input (the garment crosses itself "
              "more than the input did, or an opening changed length by more than --opening-tolerance, other than one "
              "that grew to clear the skin it was inside); the reasons are printed and in the report's worse_reasons.");
  return {cmd, [o, &global]() { return run_refit(*o, global); }};
}

}  // namespace tryon::app
