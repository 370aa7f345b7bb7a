#include "tryon/contact/body_contact.h"

#include "displacement_field.h"
#include "tryon/core/embree_scene.h"
#include "tryon/core/errors.h"
#include "tryon/core/geometry.h"
#include "tryon/core/timing.h"
#include "tryon/rig/skinning.h"
#include "tryon/verify/point_in_mesh.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace tryon::contact {

namespace {

using internal::Vec3;

// Passes undoing the pairs a round created (each reverts the vertices of
// the faces in new pairs).
constexpr int kRevertPasses = 3;

// Attempts at relaxing a fold left after the push rounds (1, 2, 3 rings).
constexpr int kFoldRelaxAttempts = 3;

// "Just outside" a surface: far below any feature, far above rounding.
double just_outside(const TriangleMesh& m) { return 1e-6 * bounding_box(m).diagonal().norm(); }

std::vector<int> corners_of(const TriangleMesh& m, const std::vector<std::array<int, 2>>& pairs) {
  std::vector<int> vs;
  for (const auto& p : pairs)
    for (int f : p)
      for (int k = 0; k < 3; ++k) vs.push_back(m.F(f, k));
  std::sort(vs.begin(), vs.end());
  vs.erase(std::unique(vs.begin(), vs.end()), vs.end());
  return vs;
}

}  // namespace

void check_body_contact_options(const BodyContactOptions& o) {
  auto bad = [](const std::string& what) { throw InvalidInput("body contact: " + what); };
  if (!(o.gap >= 0 && std::isfinite(o.gap))) bad("gap must be a finite number >= 0 (metres)");
  if (o.max_rounds < 1) bad("max_rounds must be >= 1");
  if (o.candidate_rings < 1) bad("candidate_rings must be >= 1");
  if (o.falloff_rings < 0 || o.falloff_steps < 0) bad("falloff_rings and falloff_steps must be >= 0");
  if (!(o.falloff_lambda > 0 && o.falloff_lambda <= 1)) bad("falloff_lambda must lie in (0, 1]");
  if (!(o.search_distance > 0 && std::isfinite(o.search_distance))) bad("search_distance must be a finite number > 0");
}

BodyContactResolver::BodyContactResolver(const TriangleMesh& rest_body, const BodyContactOptions& options)
    : mesh_(rest_body), options_(options), topology_(rest_body) {
  check_mesh(rest_body);
  check_body_contact_options(options);
  rest_pairs_ = validate::self_intersecting_face_pairs(mesh_, topology_);
}

BodyContactResolver::~BodyContactResolver() = default;

void BodyContactResolver::keep_queries_current() {
  if (!keep_scene_current(scene_, mesh_)) return;
  if (inside_) inside_->refit();
  else inside_ = std::make_unique<verify::PointInMeshClassifier>(mesh_);
}

std::vector<std::array<int, 2>> BodyContactResolver::pairs_after_moving(const std::vector<std::array<int, 2>>& pairs,
                                                                        const std::vector<char>& moved) const {
  return validate::self_intersecting_face_pairs_after_moving(mesh_, topology_, pairs, moved);
}

std::vector<std::array<int, 2>> BodyContactResolver::push_round(std::vector<int> candidates,
                                                                const std::vector<std::array<int, 2>>& pairs,
                                                                std::vector<char>& ever_pushed, int& pushed_count) {
  const BodyContactOptions& o = options_;
  const int n = mesh_.num_vertices();
  const double eps = just_outside(mesh_);
  const MatrixX3dR N = vertex_normals(mesh_.V, mesh_.F);
  keep_queries_current();
  const EmbreeScene& scene = *scene_;
  const verify::PointInMeshClassifier& inside = *inside_;
  const std::vector<int> around = internal::ring_neighbourhood(topology_, candidates, o.candidate_rings);
  candidates.insert(candidates.end(), around.begin(), around.end());
  std::sort(candidates.begin(), candidates.end());
  // Signed gap to the other part along the vertex's own normal (step 2),
  // and the push back to the contact surface (step 3).
  std::vector<Vec3> push(candidates.size(), Vec3::Zero());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, candidates.size(), 32), [&](const auto& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const int v = candidates[i];
      const Vec3 x = mesh_.V.row(v).transpose(), nv = N.row(v).transpose();
      if (nv.squaredNorm() == 0) continue;
      // Behind v along -n: leaving the other part (when buried), then
      // its own part's far side; a push never exceeds a third of its
      // own part's thickness there (a finger or a toe is not pushed
      // through itself).
      const std::vector<double> behind = internal::facing_hits(scene, mesh_, v, x, -nv, nv, eps, o.search_distance, 2);
      const bool buried = inside.classify(x + eps * nv).side == verify::PointSide::Inside;
      double s, thickness;
      if (buried) {
        if (behind.empty()) continue;  // no surface found behind it: left to the next round's neighbours
        s = -behind[0];
        thickness = behind.size() > 1 ? behind[1] : o.search_distance;
      } else {
        s = internal::first_facing_hit(scene, mesh_, v, x, nv, nv, eps, o.gap);
        if (s < 0) continue;
        thickness = behind.empty() ? o.search_distance : behind[0];
      }
      push[i] = -std::min(0.5 * (o.gap - s), thickness / 3) * nv;
    }
  });
  std::vector<Vec3> D(n, Vec3::Zero());
  std::vector<int> pushed;
  for (std::size_t i = 0; i < candidates.size(); ++i)
    if (push[i].squaredNorm() > 0) {
      D[candidates[i]] = push[i];
      pushed.push_back(candidates[i]);
      ever_pushed[candidates[i]] = 1;
    }
  pushed_count = static_cast<int>(pushed.size());
  if (pushed.empty()) return pairs;
  // Step 4: the falloff.
  const std::vector<int> falloff = internal::ring_neighbourhood(topology_, pushed, o.falloff_rings);
  internal::smooth_displacement(topology_, falloff, o.falloff_steps, o.falloff_lambda, D);
  std::vector<char> moved(n, 0);
  for (int v : pushed) moved[v] = 1;
  for (int v : falloff) moved[v] = D[v].squaredNorm() > 0 ? 1 : 0;
  for (int v = 0; v < n; ++v)
    if (moved[v]) mesh_.V.row(v) += D[v].transpose();
  // Step 5: the exact test, incrementally. A round that did not lower the
  // count made pairs somewhere (a push that drove a finger into its
  // neighbour): those are undone where they were made (the vertices of
  // their faces go back, a few passes at most), so the round keeps what it
  // resolved elsewhere.
  std::vector<std::array<int, 2>> next = pairs_after_moving(pairs, moved);
  for (int pass = 0; pass < kRevertPasses && !next.empty() && next.size() >= pairs.size(); ++pass) {
    std::vector<char> back(n, 0);
    bool any = false;
    for (const auto& p : next)
      if (!std::binary_search(pairs.begin(), pairs.end(), p))
        for (int f : p)
          for (int k = 0; k < 3; ++k)
            if (moved[mesh_.F(f, k)]) back[mesh_.F(f, k)] = 1, any = true;
    if (!any) break;
    for (int v = 0; v < n; ++v)
      if (back[v]) mesh_.V.row(v) -= D[v].transpose();
    const std::vector<std::array<int, 2>> before_revert = next;
    next = pairs_after_moving(before_revert, back);
    for (int v = 0; v < n; ++v)
      if (back[v]) moved[v] = 0;
  }
  return next;
}

void BodyContactResolver::summarise(const MatrixX3dR& V0, double volume_before, const std::vector<char>& ever_pushed,
                                    BodyContactResult& r) const {
  const int n = mesh_.num_vertices();
  double sum = 0;
  for (int v = 0; v < n; ++v) {
    const double d = (mesh_.V.row(v) - V0.row(v)).norm();
    if (d == 0) continue;
    ++r.moved_vertices;
    sum += d;
    if (d > r.max_displacement) {
      r.max_displacement = d;
      r.most_displaced_vertex = v;
    }
  }
  r.mean_displacement = r.moved_vertices > 0 ? sum / r.moved_vertices : 0;
  for (int v = 0; v < n; ++v) r.contact_vertices += ever_pushed[v] && mesh_.V.row(v) != V0.row(v) ? 1 : 0;
  r.volume_change = volume_before != 0 ? signed_volume(mesh_.V, mesh_.F) / volume_before - 1 : 0;
}

std::vector<std::array<int, 2>> BodyContactResolver::load(const MatrixX3dR& V) {
  if (V.rows() != mesh_.num_vertices())
    throw InvalidInput("body contact: the posed body has " + std::to_string(V.rows()) + " vertices, its rest body " +
                       std::to_string(mesh_.num_vertices()));
  mesh_.V = V;
  return validate::self_intersecting_face_pairs(mesh_, topology_);
}

std::vector<std::array<int, 2>> BodyContactResolver::relax_folds(std::vector<std::array<int, 2>> pairs) {
  const int n = mesh_.num_vertices();
  for (int attempt = 1; attempt <= kFoldRelaxAttempts && !pairs.empty(); ++attempt) {
    std::vector<int> region = corners_of(mesh_, pairs);
    const std::vector<int> around = internal::ring_neighbourhood(topology_, region, attempt);
    region.insert(region.end(), around.begin(), around.end());
    std::sort(region.begin(), region.end());
    std::vector<Vec3> P(n);
    for (int v = 0; v < n; ++v) P[v] = mesh_.V.row(v).transpose();
    internal::smooth_displacement(topology_, region, 2 * options_.falloff_steps, options_.falloff_lambda, P);
    const MatrixX3dR before = mesh_.V;
    std::vector<char> moved(n, 0);
    for (int v : region)
      if (P[v] != before.row(v).transpose()) {
        moved[v] = 1;
        mesh_.V.row(v) = P[v].transpose();
      }
    std::vector<std::array<int, 2>> next = pairs_after_moving(pairs, moved);
    if (next.size() < pairs.size()) pairs = std::move(next);
    else mesh_.V = before;
  }
  return pairs;
}

BodyContactResult BodyContactResolver::resolve(MatrixX3dR& V) {
  const auto t0 = Clock::now();
  BodyContactResult r;
  std::vector<std::array<int, 2>> pairs = load(V);
  r.pairs_before = static_cast<int>(pairs.size());
  const int n = mesh_.num_vertices();
  if (!pairs.empty()) {
    const MatrixX3dR V0 = V;
    const double volume_before = signed_volume(mesh_.V, mesh_.F);
    std::vector<char> ever_pushed(n, 0);
    // The state with the fewest pairs so far is what is returned: a round
    // that made more (a push through a thin part) is not kept.
    MatrixX3dR best_V = mesh_.V;
    std::vector<std::array<int, 2>> best_pairs = pairs;
    for (int round = 0; round < options_.max_rounds && !pairs.empty(); ++round) {
      ++r.rounds;
      int pushed = 0;
      pairs = push_round(corners_of(mesh_, pairs), pairs, ever_pushed, pushed);
      if (pushed == 0) {
        r.reason = "no vertex of the " + std::to_string(pairs.size()) +
                   " intersecting face pairs is buried in another part or within the gap of one";
        break;
      }
      if (pairs.size() < best_pairs.size()) {
        best_V = mesh_.V;
        best_pairs = pairs;
      }
    }
    mesh_.V = best_V;
    pairs = best_pairs;
    if (!pairs.empty()) pairs = relax_folds(pairs);
    summarise(V0, volume_before, ever_pushed, r);
    V = mesh_.V;
  }
  r.pairs_after = static_cast<int>(pairs.size());
  r.is_proven_free = pairs.empty();
  if (r.is_proven_free) r.reason.clear();  // a fold the pushes could not reach, relaxed (step 6)
  else if (r.reason.empty())
    r.reason = std::to_string(pairs.size()) + " self-intersecting face pairs left after " + std::to_string(r.rounds) +
               " rounds";
  r.remaining_pairs = std::move(pairs);
  r.ms = ms_since(t0);
  return r;
}

BodyContactResult BodyContactResolver::widen_gaps(MatrixX3dR& V, const std::vector<Eigen::Vector3d>& near_points) {
  const auto t0 = Clock::now();
  BodyContactResult r;
  const std::vector<std::array<int, 2>> pairs = load(V);
  r.pairs_before = static_cast<int>(pairs.size());
  // The corners of the body faces nearest the points are the seeds, and
  // those of the faces across the gap from them (the other side: a point
  // between two parts is nearest only one of them).
  std::vector<int> seeds;
  {
    keep_queries_current();
    const EmbreeScene& scene = *scene_;
    auto add_corners = [&](int face) {
      for (int k = 0; k < 3; ++k) seeds.push_back(mesh_.F(face, k));
    };
    for (const Eigen::Vector3d& p : near_points) {
      const ClosestSurfacePoint c = scene.closest_point(p);
      if (c.is_found) add_corners(c.face);
    }
    std::sort(seeds.begin(), seeds.end());
    seeds.erase(std::unique(seeds.begin(), seeds.end()), seeds.end());
    const MatrixX3dR N = vertex_normals(mesh_.V, mesh_.F);
    const double eps = just_outside(mesh_);
    const std::vector<int> near_side = seeds;
    for (int v : near_side) {
      const Vec3 x = mesh_.V.row(v).transpose(), nv = N.row(v).transpose();
      if (nv.squaredNorm() == 0) continue;
      const double s = internal::first_facing_hit(scene, mesh_, v, x, nv, nv, eps, options_.gap);
      if (s < 0) continue;
      const ClosestSurfacePoint c = scene.closest_point(x + s * nv);
      if (c.is_found) add_corners(c.face);
    }
  }
  std::sort(seeds.begin(), seeds.end());
  seeds.erase(std::unique(seeds.begin(), seeds.end()), seeds.end());
  std::vector<std::array<int, 2>> after = pairs;
  if (!seeds.empty()) {
    const MatrixX3dR V0 = V;
    const double volume_before = signed_volume(mesh_.V, mesh_.F);
    std::vector<char> ever_pushed(mesh_.num_vertices(), 0);
    r.rounds = 1;
    int pushed = 0;
    after = push_round(seeds, pairs, ever_pushed, pushed);
    // Never more self-intersections than it came with: then nothing moves.
    if (after.size() > pairs.size()) {
      mesh_.V = V0;
      after = pairs;
      r.reason = "widening the gaps would make the body intersect itself";
    } else {
      summarise(V0, volume_before, ever_pushed, r);
      V = mesh_.V;
    }
  }
  r.pairs_after = static_cast<int>(after.size());
  r.is_proven_free = after.empty();
  if (!r.is_proven_free && r.reason.empty())
    r.reason = std::to_string(after.size()) + " self-intersecting face pairs left";
  r.remaining_pairs = std::move(after);
  r.ms = ms_since(t0);
  return r;
}

}  // namespace tryon::contact
