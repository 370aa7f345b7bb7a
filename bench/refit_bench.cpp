// Garment refitting (issue 8) on MakeHuman data.
//  - BM_refit_makehuman: male_casualsuit01 (8,426 vertices) refitted from
//    the MakeHuman body to a reshaped one (target: <= 1 s).
//  - `refit_bench --sweep`: every garment in makehuman/clothes on every body
//    of the sweep (tests/support/makehuman_sweep.h: tryon::reshape's
//    MakeHuman bodies), refit against MakeHuman's own fitting (the .mhclo
//    placement on the reshaped base): prints the markdown tables of
//    docs/benchmarks.md.
//  - `refit_bench --bodies`: the sweep's bodies (height, floor shift,
//    self-intersecting pairs and where they are).
//  - `refit_bench --feasibility [COUNT]`: which bodies of the sweep the
//    reshape feasibility predictor accepts (model of COUNT bodies, default
//    550), and the most extreme feasible height slider values.
//  - `refit_bench --people [COUNT]`: every garment refitted to COUNT
//    (default 100) adults of the survey law (seed 3) reshaped with the
//    anthropometric MakeHuman model (issue 28's sweep): time, verdict, why it
//    stopped, self-intersection and ease changes, openings.
//  - `refit_bench --untangle-passes N MODE ...`: any mode below with that
//    RefitOptions::untangle_passes (0: without the separating-axis
//    untangling, for comparison).
//  - `refit_bench --diag GARMENT BODY_INDEX [MIN_CLEARANCE]`: one refit of
//    the sweep with its rounds, ease regions and introduced self-intersections;
//    `--people-diag GARMENT INDEX [MIN_CLEARANCE [SMOOTHING_RINGS]]` the same on
//    survey adult INDEX of the --people sweep.
#include "bench_support.h"
#include "support/makehuman_sweep.h"

#include "tryon/body/garment.h"
#include "tryon/body/population.h"
#include "tryon/body/mannequin.h"
#include "tryon/core/embree_scene.h"
#include "tryon/io/mesh_io.h"
#include "tryon/io/mhclo.h"
#include "tryon/refit/refit_garment.h"
#include "tryon/reshape/makehuman.h"
#include "tryon/reshape/shape_model.h"
#include "tryon/validate/intersections.h"
#include "tryon/verify/frame_verifier.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <optional>
#include <string>

namespace {

using namespace tryon;
namespace fs = std::filesystem;

const char* const kGarments[] = {"female_casualsuit01", "female_sportsuit01", "male_casualsuit01", "male_casualsuit03"};

struct Data {
  fs::path dir;
  reshape::MakehumanData mh;   // base.obj and the targets, metres
  MatrixX3dR template_V;       // all base.obj vertices of the template (the default human), metres
  TriangleMesh template_body;  // its body group
};

/// The sweep body's full vertex list (metres, on the floor) and its body group.
struct Body {
  MatrixX3dR V_all;
  TriangleMesh mesh;
};

Body reshaped(const Data& d, const reshape::MakehumanShape& shape) {
  Body b;
  b.V_all = reshape::makehuman_vertices(d.mh, shape);
  b.mesh = reshape::makehuman_body_mesh(d.mh, b.V_all);
  return b;
}

const std::optional<Data>& data() {
  static const std::optional<Data> d = []() -> std::optional<Data> {
    const fs::path dir = bench::data_dir() / "makehuman";
    if (!fs::exists(dir / "base.obj")) return std::nullopt;
    Data x;
    x.dir = dir;
    x.mh = reshape::read_makehuman_data(dir);
    x.template_V = reshape::makehuman_vertices(x.mh, reshape::MakehumanShape{});
    x.template_body = reshape::makehuman_body_mesh(x.mh, x.template_V);
    return x;
  }();
  return d;
}

struct Garment {
  TriangleMesh mesh;  // faces of the OBJ, positions placed on the template, metres
  io::MhcloFitting fit;
};

Garment load_garment(const Data& d, const std::string& name) {
  Garment g;
  const fs::path gd = d.dir / "clothes" / name;
  g.mesh = io::read_mesh(gd / (name + ".obj"));
  g.fit = io::read_mhclo(gd / (name + ".mhclo"));
  // The template's full vertex list in metres: the .mhclo offsets scale with
  // its reference distances (x/y/z_scale), so the result is in metres too.
  g.mesh.V = io::place_mhclo_garment(g.fit, d.template_V);
  g.mesh.face_group.clear();
  g.mesh.group_names.clear();
  return g;
}

void BM_refit_makehuman(benchmark::State& state) {
  const auto& d = data();
  if (!d) return state.SkipWithError("MakeHuman data not found (set TRYON_DATA_DIR)");
  const Garment g = load_garment(*d, "male_casualsuit01");
  const test::MakehumanSweepBody shape = test::makehuman_shape_sweep()[static_cast<std::size_t>(state.range(0))];
  const TriangleMesh body = reshaped(*d, shape.shape).mesh;
  refit::RefitOptions o;
  o.check_self_intersections = state.range(1) == 1;
  refit::RefitResult r;
  for (auto _ : state) r = refit::refit_garment(d->template_body, body, g.mesh, o);
  state.SetLabel(shape.name);
  state.counters["clean"] = r.is_clean ? 1 : 0;
  state.counters["iterations"] = r.iterations;
  state.counters["inside_after_global"] = r.inside_after_global;
  state.counters["bind_ms"] = r.timings.bind_ms;
  state.counters["case_one_ms"] = r.timings.case_one_ms;
  state.counters["case_two_ms"] = r.timings.case_two_ms;
  state.counters["smoothing_ms"] = r.timings.smoothing_ms;
  state.counters["verify_ms"] = r.timings.verify_ms;
  state.counters["template_ease_ms"] = r.timings.template_ease_ms;
  state.counters["self_intersection_ms"] = r.timings.self_intersection_ms;
}
// Args: body of the sweep (3: waist-large, 8: heavy, 0: waist-small, 4: tall), with/without self-intersection checks.
BENCHMARK(BM_refit_makehuman)->Args({3, 0})->Args({3, 1})->Args({8, 0})->Args({8, 1})->Args({0, 0})->Args({4, 1})->Unit(benchmark::kMillisecond);

// ---- The sweep.

struct FitQuality {
  int inside = 0, pairs = 0;
  double min_clearance = 0;
  double ease_abs_median = 0, ease_abs_p95 = 0;
  std::string status;
};

// MakeHuman's own fitting on the reshaped base, judged like the refit.
FitQuality judge(const TriangleMesh& body, const TriangleMesh& garment, const std::vector<double>& ease0, double c_min) {
  verify::VerifyOptions vo;
  vo.clearance_threshold = c_min;
  vo.per_vertex_distances = true;
  vo.check_body_self_intersections = false;
  const verify::FrameReport r = verify::verify_frame(body, garment, vo);
  FitQuality q;
  q.status = verify::to_string(r.status);
  q.inside = static_cast<int>(r.inside_vertices.size());
  q.pairs = static_cast<int>(r.intersecting_pairs.size());
  q.min_clearance = r.clearance.min;
  std::vector<double> e = r.clearance.per_vertex;
  for (const auto& iv : r.inside_vertices) e[iv.vertex] = -e[iv.vertex];
  std::vector<double> ad;
  for (std::size_t v = 0; v < e.size(); ++v) ad.push_back(std::abs(e[v] - ease0[v]));
  std::sort(ad.begin(), ad.end());
  q.ease_abs_median = ad[ad.size() / 2];
  q.ease_abs_p95 = ad[static_cast<std::size_t>(0.95 * static_cast<double>(ad.size() - 1))];
  return q;
}

int run_sweep(const refit::RefitOptions& options) {
  const auto& d = data();
  if (!d) {
    std::cerr << "MakeHuman data not found (set TRYON_DATA_DIR)\n";
    return 1;
  }
  const double c_min = refit::RefitOptions{}.min_clearance;
  std::printf("| body | garment | inside template | inside after global | refit: iterations | refit: verdict | refit: min clearance (mm) | refit: median / p95 ease change (mm) | self-intersections before / after global / after | ms | MakeHuman: inside / pairs | MakeHuman: median / p95 ease change (mm) |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  int clean = 0, total = 0, ease_ok = 0, self_ok = 0, makehuman = 0;
  for (const char* name : kGarments) {
    const Garment g = load_garment(*d, name);
    for (const test::MakehumanSweepBody& shape : test::makehuman_shape_sweep()) {
      const Body b = reshaped(*d, shape.shape);
      const TriangleMesh& body = b.mesh;
      const refit::RefitResult r = refit::refit_garment(d->template_body, body, g.mesh, options);
      TriangleMesh mh = g.mesh;
      mh.V = io::place_mhclo_garment(g.fit, b.V_all);
      const FitQuality q = judge(body, mh, r.template_ease, c_min);
      const refit::EaseRegionStats& all = r.ease_regions.front();
      ++total;
      ++makehuman;
      clean += r.is_clean;
      ease_ok += all.abs_change_median < 0.003;
      self_ok += r.self_intersections_after <= r.self_intersections_before;
      std::printf("| %s | %s | %d | %d | %d | %s | %.2f | %.2f / %.2f | %d / %d / %d | %.0f | %d / %d | %.2f / %.2f |\n",
                  shape.name.c_str(), name, r.inside_template, r.inside_after_global, r.iterations,
                  verify::to_string(r.verdict.status), 1e3 * r.verdict.clearance.min, 1e3 * all.abs_change_median,
                  1e3 * all.abs_change_p95, r.self_intersections_before, r.self_intersections_after_global, r.self_intersections_after,
                  r.timings.total_ms, q.inside, q.pairs, 1e3 * q.ease_abs_median, 1e3 * q.ease_abs_p95);
      std::fflush(stdout);
    }
  }
  // The generated mannequin and its garments: template = default parameters.
  std::printf("\n| mannequin | garment | iterations | verdict | min clearance (mm) | median / p95 ease change (mm) | self-intersections before / after | ms |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- |\n");
  const body::Mannequin tmpl = body::generate_mannequin(body::default_body_parameters());
  struct Named {
    const char* name;
    body::BodyParameters p;
  };
  std::vector<Named> bodies;
  auto add = [&](const char* name, auto edit) {
    body::BodyParameters p = body::default_body_parameters();
    edit(p);
    bodies.push_back({name, p});
  };
  add("slim (waist 0.70, hip 0.92)", [](body::BodyParameters& p) { p.waist_girth = 0.70; p.hip_girth = 0.92; });
  add("wide (waist 0.95, chest 1.06)", [](body::BodyParameters& p) { p.waist_girth = 0.95; p.chest_girth = 1.06; });
  add("chest 1.10", [](body::BodyParameters& p) { p.chest_girth = 1.10; });
  add("tall (1.90 m)", [](body::BodyParameters& p) { p.height = 1.90; p.arm_length = 0.59; p.leg_length = 0.92; });
  add("short (1.55 m)", [](body::BodyParameters& p) { p.height = 1.55; p.arm_length = 0.50; p.leg_length = 0.76; });
  add("hips 1.10", [](body::BodyParameters& p) { p.hip_girth = 1.10; p.waist_girth = 0.86; });
  for (body::GarmentType type : {body::GarmentType::Shirt, body::GarmentType::Trousers, body::GarmentType::Suit}) {
    const body::Garment g = body::generate_garment(tmpl, type);
    for (const Named& b : bodies) {
      const body::Mannequin m = body::generate_mannequin(b.p);
      const refit::RefitResult r = refit::refit_garment(tmpl.mesh, m.mesh, g.mesh, options);
      ++total;
      clean += r.is_clean;
      std::printf("| %s | %s | %d | %s | %.2f | %.2f / %.2f | %d / %d | %.0f |\n", b.name, body::to_string(type),
                  r.iterations, verify::to_string(r.verdict.status), 1e3 * r.verdict.clearance.min,
                  1e3 * r.ease_regions.front().abs_change_median, 1e3 * r.ease_regions.front().abs_change_p95,
                  r.self_intersections_before, r.self_intersections_after, r.timings.total_ms);
      std::fflush(stdout);
    }
  }
  std::printf("\nMakeHuman: %d refits, median ease change < 3 mm on %d, self-intersections at most the input's on %d\n",
              makehuman, ease_ok, self_ok);
  std::printf("%d of %d refits proven clean\n", clean, total);
  return clean == total ? 0 : 3;
}

int run_bodies() {
  const auto& d = data();
  if (!d) {
    std::cerr << "MakeHuman data not found (set TRYON_DATA_DIR)\n";
    return 1;
  }
  auto show = [](const std::string& name, const TriangleMesh& body) {
    const auto pairs = validate::self_intersecting_face_pairs(body);
    const double floor = body.V.col(1).minCoeff();
    double y_max = floor;
    for (const auto& p : pairs)
      for (int f : p)
        for (int k = 0; k < 3; ++k) y_max = std::max(y_max, body.V(body.F(f, k), 1));
    std::printf("| %s | %.3f | %.3f | %zu | %.3f |\n", name.c_str(), body.V.col(1).maxCoeff() - floor, floor,
                pairs.size(), y_max - floor);
  };
  std::printf("| body | height (m) | lowest y (m) | self-intersecting pairs | highest pair vertex above the floor (m) |\n"
              "| --- | --- | --- | --- | --- |\n");
  show("base.obj", reshape::makehuman_body_mesh(d->mh, d->mh.V_base));
  show("default human (template)", d->template_body);
  for (const test::MakehumanSweepBody& s : test::makehuman_shape_sweep()) show(s.name, reshaped(*d, s.shape).mesh);
  return 0;
}

// Which bodies of the sweep the reshape module's feasibility predictor
// accepts (docs/reshape.md, "Feasibility"; the model of reshape_bench:
// `count` MakeHuman bodies of seed 1, default 550), with the reasons, and
// the most extreme feasible height slider values (bisection on the slider).
int run_feasibility(int count) {
  const auto& d = data();
  if (!d) {
    std::cerr << "MakeHuman data not found (set TRYON_DATA_DIR)\n";
    return 1;
  }
  const reshape::ShapeModel model = reshape::fit_shape_model(reshape::makehuman_training_set(d->mh, count, 1));
  auto judge = [&](const reshape::MakehumanShape& s, reshape::ParameterVector* values) {
    const MatrixX3dR V = reshape::makehuman_vertices(d->mh, s);
    const reshape::ParameterVector p = model.measurer->measure_values(reshape::makehuman_body_mesh(d->mh, V).V);
    if (values) *values = p;
    return reshape::check_feasibility(model.feasibility, p);
  };
  const std::string thresholds = reshape::threshold_summary(model.feasibility);
  std::printf("model: %d MakeHuman bodies (seed 1), %s; training height %.3f .. %.3f m (margin included)\n\n",
              count, thresholds.c_str(), model.feasibility.min(0), model.feasibility.max(0));
  std::printf("| body | height (m) | waist (m) | Mahalanobis | feasible | first reason |\n| --- | --- | --- | --- | --- | --- |\n");
  reshape::ParameterVector p;
  for (const test::MakehumanSweepBody& s : test::makehuman_shape_sweep()) {
    const reshape::Feasibility f = judge(s.shape, &p);
    std::printf("| %s | %.3f | %.3f | %.2f | %s | %s |\n", s.name.c_str(), p(0), p(3), f.mahalanobis,
                f.is_feasible ? "yes" : "no", f.reasons.empty() ? "" : f.reasons.front().c_str());
  }
  // The height slider's feasible extremes, alone and with the waist, weight
  // mixes of the sweep (bisection between the default 0.5, feasible, and 0 / 1).
  struct Mix {
    const char* name;
    void (*edit)(reshape::MakehumanShape&);
  };
  const Mix mixes[] = {{"height alone", [](reshape::MakehumanShape&) {}},
                       {"waist-circ +1", [](reshape::MakehumanShape& s) { s.measures["waist-circ"] = 1.0; }},
                       {"waist-circ -1", [](reshape::MakehumanShape& s) { s.measures["waist-circ"] = -1.0; }},
                       {"weight 0.75", [](reshape::MakehumanShape& s) { s.weight = 0.75; }},
                       {"weight 0", [](reshape::MakehumanShape& s) { s.weight = 0.0; }}};
  std::printf("\n| mix | feasible at height 0.5 | tallest feasible height slider (m) | shortest feasible height slider (m) |\n| --- | --- | --- | --- |\n");
  for (const Mix& m : mixes) {
    reshape::MakehumanShape s;
    m.edit(s);
    const bool mid = judge(s, nullptr).is_feasible;
    double ext[2] = {0.5, 0.5}, metres[2] = {0, 0};
    for (int side = 0; side < 2 && mid; ++side) {
      double ok = 0.5, bad = side == 0 ? 1.0 : 0.0;
      s.height = bad;
      if (judge(s, &p).is_feasible) {
        ok = bad;
      } else {
        for (int i = 0; i < 10; ++i) {
          s.height = 0.5 * (ok + bad);
          (judge(s, nullptr).is_feasible ? ok : bad) = s.height;
        }
      }
      s.height = ok;
      judge(s, &p);
      ext[side] = ok;
      metres[side] = p(0);
    }
    std::printf("| %s | %s | %.3f (%.3f) | %.3f (%.3f) |\n", m.name, mid ? "yes" : "no", ext[0], metres[0], ext[1], metres[1]);
  }
  return 0;
}

}  // namespace

int diag_refit(const char* garment, const std::string& body_name, const TriangleMesh& body,
               const refit::RefitOptions& o) {
  const auto& d = data();
  const Garment g = load_garment(*d, garment);
  const refit::RefitResult r = refit::refit_garment(d->template_body, body, g.mesh, o);
  std::printf("%s on %s: clean %d iterations %d moved c1 %d c2 %d smooth %d boost %d\n", garment, body_name.c_str(), r.is_clean, r.iterations, r.moved_case_one, r.moved_case_two, r.moved_by_smoothing, r.moved_by_boost);
  for (const auto& it : r.rounds) std::printf("  round: cand %d inside %d tooclose %d c2 %d pushed %d smoothed %d boosted %d selfpairs %d guarded %d -> %s pairs %d inside %d tooclose %d min %.3f mm\n", it.case_one_candidates, it.case_one_inside, it.too_close, it.case_two_body_vertices, it.pushed_vertices, it.smoothed_vertices, it.boosted_vertices, it.self_intersection_pairs, it.guarded_vertices, verify::to_string(it.status), it.intersecting_pairs, it.inside_vertices, it.too_close_vertices, 1e3*it.min_clearance);
  for (const auto& e : r.ease_regions) std::printf("  %-12s n %5d template %.2f fitted %.2f change %.2f |change| %.2f p95 %.2f max %.2f same %.2f\n", e.name.c_str(), e.vertices, 1e3*e.template_median, 1e3*e.fitted_median, 1e3*e.change_median, 1e3*e.abs_change_median, 1e3*e.abs_change_p95, 1e3*e.abs_change_max, e.same_class_fraction);
  std::printf("  self-int before %d after global %d after repair %d (%d attempts) after %d introduced %zu\n", r.self_intersections_before, r.self_intersections_after_global, r.self_intersections_after_repair, r.global_repair_attempts, r.self_intersections_after, r.introduced_self_intersections.size());
  std::printf("  untangling: %d runs (%d kept), %d passes, %d reverts, crossings %d -> %d, %d vertices moved%s\n",
              r.untangling.runs, r.untangling.kept, r.untangling.passes, r.untangling.reverts, r.untangling.pairs_before,
              r.untangling.pairs_after, r.untangling.moved_vertices,
              !r.untangling.second_way_run    ? ""
              : r.untangling.second_way_kept ? "; second way run and kept"
                                             : "; second way run, first kept");
  int shown = 0;
  for (const auto& pr : r.introduced_self_intersections) {
    if (shown++ > 15) break;
    Eigen::Vector3d c0 = Eigen::Vector3d::Zero(), c1 = c0, t0 = c0, t1 = c0;
    double e0 = 0, e1 = 0;
    for (int k = 0; k < 3; ++k) { c0 += r.garment.V.row(g.mesh.F(pr[0],k)).transpose()/3; c1 += r.garment.V.row(g.mesh.F(pr[1],k)).transpose()/3; t0 += g.mesh.V.row(g.mesh.F(pr[0],k)).transpose()/3; t1 += g.mesh.V.row(g.mesh.F(pr[1],k)).transpose()/3; e0 += r.template_ease[g.mesh.F(pr[0],k)]/3; e1 += r.template_ease[g.mesh.F(pr[1],k)]/3;}
    std::printf("  pair %d %d at (%.3f %.3f %.3f) template gap %.2f mm, ease %.2f / %.2f mm\n", pr[0], pr[1], c0.x(), c0.y(), c0.z(), 1e3*(t0-t1).norm(), 1e3*e0, 1e3*e1);
  }
  return 0;
}

int run_diag(const char* garment, int shape_index, double clearance, const refit::RefitOptions& options) {
  const test::MakehumanSweepBody shape = test::makehuman_shape_sweep()[shape_index];
  refit::RefitOptions o = options;
  o.min_clearance = clearance;
  return diag_refit(garment, shape.name, reshaped(*data(), shape.shape).mesh, o);
}

// ---- Survey adults (issue 28): the reshaped bodies users make.

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

// The first `count` survey adults (seed 3) the 550-body anthropometric model
// accepts, reshaped (sex, result), and how many were drawn.
std::vector<std::pair<bool, reshape::ReshapeResult>> people_bodies(int count, int& drawn) {
  const reshape::ShapeModel model = reshape::fit_shape_model(reshape::makehuman_training_set(data()->mh, 550, 1));
  std::vector<std::pair<bool, reshape::ReshapeResult>> bodies;
  drawn = 0;
  for (const body::SurveyMember& p : body::sample_survey(4 * count, 3)) {
    if (static_cast<int>(bodies.size()) == count) break;
    ++drawn;
    const reshape::ParameterVector v = reshape::to_vector(p.values);
    if (!reshape::check_feasibility(model.feasibility, v).is_feasible) continue;
    bodies.emplace_back(p.is_male, reshape::reshape_body(model, v));
  }
  return bodies;
}

int run_people(int count, const refit::RefitOptions& options) {
  if (count < 1 || count > 10000) {
    std::cerr << "--people COUNT must be in [1, 10000]\n";
    return 1;
  }
  const auto& d = data();
  if (!d) {
    std::cerr << "MakeHuman data not found (set TRYON_DATA_DIR)\n";
    return 1;
  }
  int drawn = 0;
  const auto bodies = people_bodies(count, drawn);
  std::printf("%d survey adults (seed 3) drawn, %zu accepted and reshaped (550-body anthropometric model)\n\n", drawn,
              bodies.size());
  std::printf("| garment | refits | proven clean | time median / p95 / max (s) | self-intersections at most the input's | largest increase | median ease change: median / max over bodies (mm) | opening length ratio min / max | refits with an opening beyond 2%%: inside the skin / not | not worse than the input | stops other than clean |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  std::vector<std::string> failures, crossing;
  for (const char* name : kGarments) {
    const Garment g = load_garment(*d, name);
    int clean = 0, self_ok = 0, worst_increase = 0, opening_inside = 0, opening_outside = 0, not_worse = 0;
    double ratio_min = 1e9, ratio_max = 0;
    std::vector<double> seconds, ease;
    std::map<std::string, int> stops;
    for (std::size_t j = 0; j < bodies.size(); ++j) {
      const refit::RefitResult r = refit::refit_garment(d->template_body, bodies[j].second.body, g.mesh, options);
      seconds.push_back(r.timings.total_ms / 1000);
      clean += r.is_clean;
      self_ok += r.self_intersections_after <= r.self_intersections_before;
      worst_increase = std::max(worst_increase, r.self_intersections_after - r.self_intersections_before);
      ease.push_back(r.ease_regions.front().abs_change_median);
      ratio_min = std::min(ratio_min, r.boundary_length_ratio_min);
      ratio_max = std::max(ratio_max, r.boundary_length_ratio_max);
      bool beyond_inside = false, beyond_outside = false;
      for (const auto& o : r.openings)
        if (std::abs(o.ratio - 1.0) > refit::RefitOptions{}.opening_tolerance)
          (o.inside_after_global > 0 ? beyond_inside : beyond_outside) = true;
      opening_inside += beyond_inside;
      opening_outside += beyond_outside;
      not_worse += r.worse_than_input.empty();
      if (r.is_clean && r.self_intersections_after > r.self_intersections_before) {
        const reshape::ParameterVector& q = bodies[j].second.requested;
        char line[512];
        std::snprintf(line, sizeof line,
                      "| %s | %zu (%s: %.2f %.2f %.2f %.2f %.2f %.2f %.2f) | %d | %d | %d | %d | %zu |", name, j,
                      bodies[j].first ? "man" : "woman", q[0], q[1], q[2], q[3], q[4], q[5], q[6],
                      r.self_intersections_before, r.self_intersections_after_global,
                      r.self_intersections_after_repair, r.self_intersections_after,
                      r.introduced_self_intersections.size());
        crossing.push_back(line);
      }
      if (!r.is_clean) {
        ++stops[r.stop_reason.substr(0, r.stop_reason.find(" in round") < r.stop_reason.find(':')
                                            ? r.stop_reason.find(" in round")
                                            : r.stop_reason.find(':'))];
        const reshape::ParameterVector& q = bodies[j].second.requested;
        char line[512];
        std::snprintf(line, sizeof line,
                      "| %s | %zu (%s: %.2f %.2f %.2f %.2f %.2f %.2f %.2f) | %s | %d -> %d | body pairs %d | %.2f s |",
                      name, j, bodies[j].first ? "man" : "woman", q[0], q[1], q[2], q[3], q[4], q[5], q[6],
                      r.stop_reason.c_str(), r.self_intersections_before, r.self_intersections_after,
                      r.body_self_intersections, r.timings.total_ms / 1000);
        failures.push_back(line);
      }
      std::fprintf(stderr, "\r%s %zu/%zu", name, j + 1, bodies.size());
    }
    std::fprintf(stderr, "\n");
    std::string stop_list;
    for (const auto& [why, n] : stops) stop_list += (stop_list.empty() ? "" : "; ") + why + " " + std::to_string(n);
    std::printf("| %s | %zu | %d | %.2f / %.2f / %.2f | %d | %d | %.2f / %.2f | %.3f / %.3f | %d / %d | %d | %s |\n", name,
                bodies.size(), clean, percentile(seconds, 0.5), percentile(seconds, 0.95), percentile(seconds, 1.0),
                self_ok, worst_increase, 1e3 * percentile(ease, 0.5), 1e3 * percentile(ease, 1.0), ratio_min, ratio_max,
                opening_inside, opening_outside, not_worse, stop_list.empty() ? "none" : stop_list.c_str());
    std::fflush(stdout);
  }
  if (!crossing.empty()) {
    std::printf("\n| garment | clean refit that crosses itself more (body; sex: the seven values, m) | input | after the global adjustment | after its repair (-1: none needed) | returned | introduced pairs |\n| --- | --- | --- | --- | --- | --- | --- |\n");
    for (const std::string& c : crossing) std::printf("%s\n", c.c_str());
  }
  if (!failures.empty()) {
    std::printf("\n| garment | body (sex: the seven values, m) | why it stopped | garment self-intersections | body | time |\n| --- | --- | --- | --- | --- | --- |\n");
    for (const std::string& f : failures) std::printf("%s\n", f.c_str());
  }
  return 0;
}

int main(int argc, char** argv) {
  // `--untangle-passes N` first, for any mode below (0: the refit without
  // the separating-axis untangling, for comparison).
  refit::RefitOptions options;
  if (argc >= 3 && std::strcmp(argv[1], "--untangle-passes") == 0) {
    options.untangle_passes = std::atoi(argv[2]);
    argv[2] = argv[0];
    argc -= 2;
    argv += 2;
  }
  if (argc >= 4 && std::strcmp(argv[1], "--diag") == 0)
    return run_diag(argv[2], std::atoi(argv[3]), argc > 4 ? std::atof(argv[4]) : 0.002, options);
  if (argc >= 4 && std::strcmp(argv[1], "--people-diag") == 0) {
    const int index = std::atoi(argv[3]);
    int drawn = 0;
    const auto bodies = people_bodies(index + 1, drawn);
    refit::RefitOptions o = options;
    if (argc > 4) o.min_clearance = std::atof(argv[4]);
    if (argc > 5) o.smoothing_rings = std::atoi(argv[5]);
    return diag_refit(argv[2], "survey adult " + std::to_string(index), bodies.at(index).second.body, o);
  }
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--sweep") == 0) return run_sweep(options);
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--bodies") == 0) return run_bodies();
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--people") == 0) {
      try {
        return run_people(i + 1 < argc ? std::atoi(argv[i + 1]) : 100, options);
      } catch (const std::exception& e) {
        std::cerr << "refit_bench --people: " << e.what() << "\n";
        return 1;
      }
    }
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--feasibility") == 0) return run_feasibility(i + 1 < argc ? std::atoi(argv[i + 1]) : 550);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
