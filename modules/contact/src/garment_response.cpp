#include "tryon/contact/garment_response.h"

#include "displacement_field.h"
#include "tryon/core/embree_scene.h"
#include "tryon/core/errors.h"
#include "tryon/core/geometry.h"
#include "tryon/core/timing.h"
#include "tryon/rig/skinning.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>

namespace tryon::contact {

namespace {

using internal::Vec3;

double median(std::vector<double> x) {
  if (x.empty()) return 0;
  const std::size_t k = x.size() / 2;
  std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(k), x.end());
  return x[k];
}

// What a round pushes, read off the verifier's report: 1 inside, 2 touching
// or too close (and not inside).
std::vector<char> push_kinds(int num_vertices, const verify::FrameReport& r) {
  std::vector<char> kind(num_vertices, 0);
  for (int v : r.touching_vertices) kind[v] = 2;
  for (int v : r.too_close_vertices) kind[v] = 2;
  for (const verify::InsideVertex& iv : r.inside_vertices) kind[iv.vertex] = 1;
  return kind;
}

// A garment face g crossing a body face b with its corners outside (a body
// ridge through a coarse panel): with n_b the body face's normal, g lies
// beyond b's plane once min_k n_b . g_k >= n_b . b_0 + clearance, and then
// n_b separates them. Each corner of g moves along n_b by what that takes;
// a corner in several such pairs takes the largest move.
void separate_crossing_faces(const TriangleMesh& body, const TriangleMesh& garment, const MatrixX3dR& X,
                             const verify::FrameReport& r, const std::vector<char>& kind, double clearance,
                             std::vector<Vec3>& D, std::vector<char>& is_pushed) {
  for (const auto& [g, b] : r.intersecting_pairs) {
    const Vec3 b0 = body.V.row(body.F(b, 0)).transpose();
    const Vec3 nb = triangle_normal(b0, body.V.row(body.F(b, 1)).transpose(), body.V.row(body.F(b, 2)).transpose());
    if (nb.squaredNorm() == 0) continue;
    double lowest = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) lowest = std::min(lowest, nb.dot(X.row(garment.F(g, k)).transpose()));
    const double h = nb.dot(b0) + clearance - lowest;
    if (!(h > 0)) continue;
    for (int k = 0; k < 3; ++k) {
      const int v = garment.F(g, k);
      if (kind[v] == 1) continue;  // inside: its own push takes it out
      if (h > D[v].norm()) D[v] = h * nb;
      is_pushed[v] = 1;
    }
  }
}

// The body as the response sees it on one frame, made ready on first use:
// the responder's scene, refitted to the frame (rebuilt for another body).
struct BodyQueries {
  const TriangleMesh& body;
  std::unique_ptr<EmbreeScene>& kept;
  const EmbreeScene* scene = nullptr;
  MatrixX3dR N;
  void build() {
    if (scene) return;
    keep_scene_current(kept, body);
    scene = kept.get();
    N = vertex_normals(body.V, body.F);
  }
};

}  // namespace

void check_garment_response_options(const GarmentResponseOptions& o) {
  auto bad = [](const std::string& what) { throw InvalidInput("garment contact response: " + what); };
  if (!(o.clearance > 0 && std::isfinite(o.clearance))) bad("clearance must be a finite number > 0 (metres)");
  if (o.max_rounds < 1) bad("max_rounds must be >= 1");
  if (o.smoothing_rings < 0 || o.smoothing_steps < 0) bad("smoothing_rings and smoothing_steps must be >= 0");
  if (o.relax_rings < 0 || o.relax_steps < 0) bad("relax_rings and relax_steps must be >= 0");
  if (!(o.gap_search >= 0 && std::isfinite(o.gap_search))) bad("gap_search must be a finite number >= 0");
  if (!(o.correction_limit > 0 && std::isfinite(o.correction_limit))) bad("correction_limit must be a finite number > 0");
  if (!(o.smoothing_lambda > 0 && o.smoothing_lambda <= 1)) bad("smoothing_lambda must lie in (0, 1]");
  if (!(o.decay >= 0 && o.decay < 1)) bad("decay must lie in [0, 1)");
  if (!(o.forget_below >= 0 && std::isfinite(o.forget_below))) bad("forget_below must be a finite number >= 0");
  if (o.untangle_passes < 0) bad("untangle_passes must be >= 0");
}

GarmentContactResponder::GarmentContactResponder(const TriangleMesh& garment, const GarmentResponseOptions& options)
    : garment_(garment), options_(options), topology_(garment), seams_(validate::split_seams(garment.V)),
      carried_{std::vector<Vec3>(static_cast<std::size_t>(garment.num_vertices()), Vec3::Zero()),
               std::vector<Vec3>(static_cast<std::size_t>(garment.num_vertices()), Vec3::Zero())} {
  check_mesh(garment, "garment");
  check_garment_response_options(options);
}

void GarmentContactResponder::reset() {
  std::fill(carried_.pushes.begin(), carried_.pushes.end(), Vec3::Zero());
  std::fill(carried_.returned.begin(), carried_.returned.end(), Vec3::Zero());
}

void GarmentContactResponder::restore_carried_correction(Carried carried) {
  for (const std::vector<Vec3>* c : {&carried.pushes, &carried.returned})
    if (c->size() != carried_.pushes.size())
      throw InvalidInput("garment contact response: a carried correction of " + std::to_string(c->size()) +
                         " vertices, " + std::to_string(carried_.pushes.size()) + " expected");
  carried_ = std::move(carried);
}

bool GarmentContactResponder::untangle(const TriangleMesh& body, const EmbreeScene& body_scene,
                                       const MatrixX3dR& V_deformed, verify::SequenceVerifier& final_verifier,
                                       const std::function<bool(const MatrixX3dR&)>& motion_is_clean,
                                       const MatrixX3dR& X_pushed, MatrixX3dR& X, verify::FrameReport& report,
                                       GarmentResponseResult& r) const {
  validate::CrossingsMade crossings(garment_.F, topology_, V_deformed, X);
  r.untangling.pairs_before = r.untangling.pairs_after = static_cast<int>(crossings.made_count());
  if (r.untangling.pairs_before == 0) return false;
  r.untangling.ran = true;
  validate::UntangleOptions uo;
  uo.min_distance = options_.clearance;
  uo.gap = 0.5 * options_.clearance;
  uo.max_passes = options_.untangle_passes;
  const validate::MeshLinks links{seams_.clusters, seams_.cluster_of, topology_.ring_start(), topology_.ring()};
  verify::FrameReport judged;
  auto judge = [&](const MatrixX3dR& Y) {
    judged = final_verifier.verify(body.V, Y);
    return validate::Judgement{judged.status == verify::FrameStatus::Clean,
                               verify::violation_vertices(judged, garment_.F)};
  };
  std::vector<char> moved;
  const validate::JudgedUntangle ju = validate::untangle_keeping_clean(V_deformed, garment_.F, topology_, links,
                                                                       body_scene, uo, judge, X, crossings, moved);
  r.untangling.passes = ju.moves.passes;
  r.untangling.reverts = ju.reverts;
  if (!ju.kept) return false;
  // Its moves are the frame's own: between two frames they can carry the
  // garment through the skin where the positions before them do not.
  if (motion_is_clean && !motion_is_clean(X) && motion_is_clean(X_pushed)) {
    X = X_pushed;
    r.untangling.dropped_for_motion = true;
    return false;
  }
  r.untangling.kept = true;
  r.untangling.pairs_after = static_cast<int>(crossings.made_count());
  r.untangling.moved_vertices = ju.moves.moved_vertices;
  report = std::move(judged);
  return true;
}

GarmentResponseResult GarmentContactResponder::respond(const TriangleMesh& body, const MatrixX3dR& V_deformed,
                                                       const verify::FrameReport& deformed_report,
                                                       verify::SequenceVerifier& round_verifier,
                                                       verify::SequenceVerifier& final_verifier, MatrixX3dR& V_out,
                                                       const std::function<bool(const MatrixX3dR&)>& motion_is_clean) {
  const auto t0 = Clock::now();
  const GarmentResponseOptions& o = options_;
  const int n = garment_.num_vertices();
  if (V_deformed.rows() != n)
    throw InvalidInput("garment contact response: the garment has " + std::to_string(V_deformed.rows()) +
                       " vertices, " + std::to_string(n) + " expected");
  GarmentResponseResult r;
  // The carried correction (temporal coherence).
  std::vector<Vec3> C(carried_.pushes.size());
  bool carried = false;
  for (int v = 0; v < n; ++v) {
    C[v] = o.decay * carried_.pushes[v];
    if (C[v].norm() < o.forget_below) C[v].setZero();
    carried = carried || C[v].squaredNorm() > 0;
  }
  MatrixX3dR X = V_deformed;
  verify::FrameReport report = deformed_report;
  if (carried) {
    for (int v = 0; v < n; ++v) X.row(v) += C[v].transpose();
    report = final_verifier.verify(body.V, X);
  }
  BodyQueries q{body, body_scene_};
  MatrixX3dR best_X = X;
  verify::FrameReport best_report = report;
  // Whether best_report is final_verifier's: a carried correction's is;
  // deformed_report may be another verifier's (the caller's), and stands
  // only for V_deformed itself.
  bool best_is_final = carried;
  std::vector<char> ever_pushed(n, 0);
  auto relax_around = [&](const verify::FrameReport& rep, BodyQueries& bq, MatrixX3dR& P, std::vector<char>& kinds) {
    std::vector<int> seeds;
    for (int v = 0; v < n; ++v)
      if (kinds[v]) seeds.push_back(v);
    for (const auto& pr : rep.intersecting_pairs)
      for (int k = 0; k < 3; ++k) seeds.push_back(garment_.F(pr[0], k));
    std::sort(seeds.begin(), seeds.end());
    seeds.erase(std::unique(seeds.begin(), seeds.end()), seeds.end());
    std::vector<int> region = internal::ring_neighbourhood(topology_, seeds, o.relax_rings);
    region.insert(region.end(), seeds.begin(), seeds.end());
    std::sort(region.begin(), region.end());
    std::vector<Vec3> positions(n);
    for (int v = 0; v < n; ++v) positions[v] = P.row(v).transpose();
    internal::smooth_displacement(topology_, region, o.relax_steps, o.smoothing_lambda, positions);
    std::vector<char> next(n, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, region.size(), 64), [&](const auto& range) {
      for (std::size_t i = range.begin(); i != range.end(); ++i) {
        const int v = region[i];
        P.row(v) = positions[v].transpose();
        const ClosestSurfacePoint c = bq.scene->closest_point(positions[v]);
        if (!c.is_found) continue;
        const Vec3 normal = internal::smooth_normal_at(bq.body, bq.N, c.face, c.point);
        if ((positions[v] - c.point).dot(normal) < o.clearance) next[v] = 1;
      }
    });
    kinds = std::move(next);
  };
  while (report.status != verify::FrameStatus::Clean && r.rounds < o.max_rounds) {
    if (report.status == verify::FrameStatus::Undecided) break;  // nothing to push: no proof either way
    ++r.rounds;
    q.build();
    std::vector<char> kind = push_kinds(n, report);
    // From the second round on, a violation the pushes alone did not clear
    // is a garment caught in a crease (an armpit after the arm came down):
    // the region around it is relaxed first, so that it bridges the crease
    // instead of following it in, and its vertices on the inner side of the
    // body surface (by the smooth normal there) are pushed out.
    if (r.rounds >= 2) relax_around(report, q, X, kind);
    std::vector<int> pushed;
    for (int v = 0; v < n; ++v)
      if (kind[v]) pushed.push_back(v);
    std::vector<Vec3> D(n, Vec3::Zero());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pushed.size(), 32), [&](const auto& range) {
      for (std::size_t i = range.begin(); i != range.end(); ++i) {
        const int v = pushed[i];
        const Vec3 x = X.row(v).transpose();
        const ClosestSurfacePoint c = q.scene->closest_point(x);
        if (!c.is_found) continue;
        const Vec3 normal = internal::smooth_normal_at(body, q.N, c.face, c.point);
        Vec3 dir = normal;
        double distance = o.clearance;
        if (kind[v] != 1) {  // outside: away from the body, at least the clearance
          if (c.distance > 1e-9) dir = (x - c.point) / c.distance;
          distance = std::max(c.distance, o.clearance);
        }
        D[v] = c.point + distance * dir - x;
      }
    });
    std::vector<char> is_pushed(kind.begin(), kind.end());
    // Later rounds a little further: a face still crossing after a round
    // was moved to the plane's clearance and rounding or a neighbour held it.
    separate_crossing_faces(body, garment_, X, report, kind, o.clearance * r.rounds, D, is_pushed);
    pushed.clear();
    for (int v = 0; v < n; ++v)
      if (is_pushed[v]) pushed.push_back(v);
    // In a narrow gap between two body parts (an arm against the torso,
    // after the body contact), a pushed vertex goes to the middle of the
    // gap: pushed to clearance from one wall, two neighbours pushed from
    // opposite walls would span the gap diagonally and cut a wall.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pushed.size(), 32), [&](const auto& range) {
      for (std::size_t i = range.begin(); i != range.end(); ++i) {
        const int v = pushed[i];
        const Vec3 y = X.row(v).transpose() + D[v];
        const ClosestSurfacePoint c = q.scene->closest_point(y);
        if (!c.is_found) continue;
        const Vec3 normal = internal::smooth_normal_at(body, q.N, c.face, c.point);
        const double s = internal::first_facing_hit(*q.scene, body, -1, c.point, normal, normal, 1e-7, o.gap_search);
        if (s > 0) D[v] = c.point + 0.5 * s * normal - X.row(v).transpose();
      }
    });
    for (int v : pushed) ever_pushed[v] = 1;
    const std::vector<int> falloff = internal::ring_neighbourhood(topology_, pushed, o.smoothing_rings);
    internal::smooth_displacement(topology_, falloff, o.smoothing_steps, o.smoothing_lambda, D);
    // No vertex ends further than correction_limit from where coat-to-mesh
    // put it: a frame that would need more is left unresolved, not shredded.
    for (int v = 0; v < n; ++v) {
      const Vec3 total = (X.row(v) - V_deformed.row(v)).transpose() + D[v];
      const double len = total.norm();
      X.row(v) = V_deformed.row(v) + (len > o.correction_limit ? (o.correction_limit / len) * total : total).transpose();
    }
    report = round_verifier.verify(body.V, X);
    // The best round so far (ties: the later, which pushed further).
    if (verify::violation_count(report) <= verify::violation_count(best_report)) {
      best_X = X;
      best_report = report;
      best_is_final = false;
    }
  }
  if (report.status == verify::FrameStatus::Clean) {
    best_X = X;
    best_report = report;
    best_is_final = false;
  }
  // The garment against itself: the crossings the pushes made are moved
  // apart, judged by final_verifier (whose report then stands). Kept: the
  // crossings made at best_X, when the untangling counted them, and the
  // positions before it (the correction carried over is the pushes').
  std::optional<int> made_at_best;
  std::optional<MatrixX3dR> pushed_X;
  if (o.untangle_passes > 0 && best_report.status == verify::FrameStatus::Clean && best_X != V_deformed &&
      best_X.allFinite() && V_deformed.allFinite()) {
    q.build();
    pushed_X = best_X;
    if (untangle(body, *q.scene, V_deformed, final_verifier, motion_is_clean, *pushed_X, best_X, best_report, r))
      best_is_final = true;
    made_at_best = r.untangling.pairs_after;
  }
  // The positions returned carry final_verifier's own report (unless they
  // are V_deformed, whose report the caller gave).
  if (!best_is_final && best_X != V_deformed) {
    best_report = final_verifier.verify(body.V, best_X);
    TRYON_ASSERT(best_report.status == report.status || best_X != X,
                 "two verifiers disagree on the same positions");
  }
  // A carried correction that could not be kept clean on a frame that is
  // clean without it is dropped.
  const bool keep_uncorrected = (best_report.status != verify::FrameStatus::Clean &&
                                 deformed_report.status == verify::FrameStatus::Clean) ||
                                (!carried && r.rounds == 0);
  if (keep_uncorrected) {
    best_X = V_deformed;
    best_report = deformed_report;
  }
  r.is_uncorrected = keep_uncorrected || best_X == V_deformed;
  V_out = best_X;
  r.report = best_report;
  r.pushed_vertices = static_cast<int>(std::count(ever_pushed.begin(), ever_pushed.end(), 1));

  // Measures of the correction (part 3).
  std::vector<int> moved;
  double sum = 0;
  for (int v = 0; v < n; ++v) {
    const Vec3 now = (V_out.row(v) - V_deformed.row(v)).transpose();
    r.max_correction_change = std::max(r.max_correction_change, (now - carried_.returned[v]).norm());
    carried_.returned[v] = now;
    carried_.pushes[v] =
        r.untangling.kept && !keep_uncorrected ? (pushed_X->row(v) - V_deformed.row(v)).transpose() : now;
    const double len = now.norm();
    if (len == 0) continue;
    moved.push_back(v);
    sum += len;
    r.max_correction = std::max(r.max_correction, len);
  }
  r.moved_vertices = static_cast<int>(moved.size());
  r.mean_correction = moved.empty() ? 0 : sum / static_cast<double>(moved.size());
  if (!moved.empty()) {
    q.build();
    std::vector<char> inside_before(n, 0);
    for (const verify::InsideVertex& iv : deformed_report.inside_vertices) inside_before[iv.vertex] = 1;
    std::vector<char> inside_after(n, 0);
    for (const verify::InsideVertex& iv : r.report.inside_vertices) inside_after[iv.vertex] = 1;
    std::vector<double> change(moved.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, moved.size(), 64), [&](const auto& range) {
      for (std::size_t i = range.begin(); i != range.end(); ++i) {
        const int v = moved[i];
        const double before = q.scene->closest_point(V_deformed.row(v).transpose()).distance;
        const double after = q.scene->closest_point(V_out.row(v).transpose()).distance;
        change[i] = (inside_after[v] ? -after : after) - (inside_before[v] ? -before : before);
      }
    });
    r.ease_change_median = median(change);
    for (double c : change)
      if (std::abs(c) > std::abs(r.ease_change_max)) r.ease_change_max = c;
    // Positions that are not numbers (an undecided frame) cross nothing
    // that can be said.
    if (made_at_best && !keep_uncorrected)
      r.self_intersections_made = *made_at_best;
    else if (V_deformed.allFinite() && V_out.allFinite())
      r.self_intersections_made =
          static_cast<int>(validate::CrossingsMade(garment_.F, topology_, V_deformed, V_out).made_count());
  }
  if (r.report.status != verify::FrameStatus::Clean)
    r.reason = r.report.status == verify::FrameStatus::Undecided
                   ? r.report.reason
                   : std::to_string(verify::violation_count(r.report)) + " violations left after " +
                         std::to_string(r.rounds) + " rounds";
  r.ms = ms_since(t0);
  return r;
}

}  // namespace tryon::contact
