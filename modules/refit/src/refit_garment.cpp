#include "tryon/refit/refit_garment.h"

#include "tryon/validate/untangle.h"

#include "tryon/core/embree_scene.h"
#include "tryon/core/errors.h"
#include "tryon/core/geometry.h"
#include "tryon/core/timing.h"
#include "tryon/spatial/nearest_triangles.h"
#include "tryon/validate/intersections.h"
#include "tryon/validate/mesh_report.h"
#include "tryon/verify/point_in_mesh.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <iterator>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <set>
#include <utility>

namespace tryon::refit {

namespace {

using Vec3 = Eigen::Vector3d;
using validate::made_crossings;

// A wall-clock limit (RefitOptions::time_budget_s; 0: none).
struct TimeBudget {
  double seconds;
  Clock::time_point start;
  bool exceeded() const {
    return seconds > 0 && std::chrono::duration<double>(Clock::now() - start).count() > seconds;
  }
};

// Passes of the self-intersection guard per round (each reverts or carries
// at least one vertex; what is left after this many counts as introduced).
constexpr int kMaxGuardPasses = 64;
// Runs of the separating-axis untangling on the best clean state (step 6).
constexpr int kUntangleRuns = 4;
// Rounds of growing violations that, far past the best round, are
// divergence; and the crossings a garment may gain beyond ten times its own
// before their growth is (the fine tuning makes some crossings on the way,
// which it undoes once clean; a run that feeds on itself makes hundreds of
// thousands).
constexpr int kDivergenceRounds = 2;
constexpr std::size_t kCrossingAllowance = 2000;

// A state's violations: what the verifier found (intersecting face pairs,
// inside and too close vertices; unlike verify::violation_count, not the
// touching vertices, so that the ranking of rounds stays as it was). An undecided
// verdict lists only what it got to, so it ranks after every decided state.
int refit_violation_count(const verify::FrameReport& r) {
  if (r.status == verify::FrameStatus::Undecided) return std::numeric_limits<int>::max() / 2;
  return static_cast<int>(r.intersecting_pairs.size() + r.inside_vertices.size() + r.too_close_vertices.size());
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// A reshaped body is the template moved by a plausible change of shape
// (MakeHuman's most extreme height is 1.44 times its template): one 10
// times smaller or larger is in other units (a --base-out body in metres
// read at 0.1), and refitting to it runs away.
void check_same_units(const TriangleMesh& T, const TriangleMesh& B) {
  const double t = bounding_box(T).diagonal().norm(), b = bounding_box(B).diagonal().norm();
  if (!(b >= 0.5 * t && b <= 2.0 * t)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "the body is %.3g m across and the template body %.3g m (ratio %.3g)", b, t, b / t);
    throw InvalidInput(std::string(buf) +
                       ": a reshaped body within a factor 2 of its template is expected; are they in the same units?");
  }
}


Vec3 row(const MatrixX3dR& V, int i) { return V.row(i).transpose(); }

constexpr int kGrain = 64;

// ---- Topology -------------------------------------------------------------

// Checks that every edge of `mesh` is used by exactly two faces, once in each
// direction (closed and consistently oriented), naming the first bad edge.
void check_closed_oriented(const TriangleMesh& mesh, const std::string& what) {
  std::map<std::pair<int, int>, int> directed;  // (a, b) -> uses
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) ++directed[{mesh.F(f, k), mesh.F(f, (k + 1) % 3)}];
  int boundary = 0;
  std::pair<int, int> first_boundary{-1, -1};
  for (const auto& [e, uses] : directed) {
    if (uses > 1)
      throw TopologyError(what + ": edge (" + std::to_string(e.first) + ", " + std::to_string(e.second) +
                          ") is used " + std::to_string(uses) +
                          " times in the same direction (non-manifold or inconsistently oriented)");
    if (directed.find({e.second, e.first}) == directed.end()) {
      if (boundary == 0) first_boundary = e;
      ++boundary;
    }
  }
  if (boundary > 0)
    throw TopologyError(what + " is not closed: " + std::to_string(boundary) + " boundary edges, e.g. (" +
                        std::to_string(first_boundary.first) + ", " + std::to_string(first_boundary.second) +
                        "); refitting needs a closed body (inside and outside must mean something)");
}

// Angle-weighted vertex normals (Thuermer and Wuethrich): the normal field
// pushes follow, smooth across edges.
MatrixX3dR vertex_normals(const TriangleMesh& m) { return tryon::vertex_normals(m.V, m.F, NormalWeighting::Angle); }

// The smooth body normal at a point of face f with barycentrics b.
Vec3 smooth_normal(const TriangleMesh& m, const MatrixX3dR& N, int f, const Vec3& b) {
  Vec3 n = Vec3::Zero();
  for (int k = 0; k < 3; ++k) n += b(k) * row(N, m.F(f, k));
  if (n.norm() > 1e-12) return n.normalized();
  return triangle_normal(row(m.V, m.F(f, 0)), row(m.V, m.F(f, 1)), row(m.V, m.F(f, 2)));
}

struct SurfacePoint {
  int face = -1;
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::Zero();  // smooth outward normal there
  double distance = 0;         // unsigned, approximate
};

SurfacePoint closest_on_body(const EmbreeScene& scene, const TriangleMesh& body, const MatrixX3dR& N, const Vec3& p) {
  SurfacePoint s;
  const ClosestSurfacePoint c = scene.closest_point(p);
  TRYON_ASSERT(c.is_found, "closest point query without a bound found nothing");
  s.face = c.face;
  s.point = c.point;
  s.distance = c.distance;
  const ClosestPointOnTriangle t = closest_point_on_triangle(p, row(body.V, body.F(c.face, 0)),
                                                             row(body.V, body.F(c.face, 1)), row(body.V, body.F(c.face, 2)));
  s.normal = smooth_normal(body, N, c.face, t.barycentric);
  return s;
}

// Fixed, irregular ray directions for the parity vote (none along an axis,
// where the bodies' own symmetry would make grazing hits common).
Vec3 ray_direction(int i) {
  static const double d[8][3] = {{0.2316, 0.9144, 0.3321},  {-0.8512, 0.1937, 0.4877}, {0.3761, -0.4402, -0.8153},
                                 {-0.1297, -0.9633, 0.2349}, {0.7071, 0.1101, -0.6986}, {-0.4409, 0.5318, -0.7230},
                                 {0.9390, -0.3121, 0.1446},  {-0.5650, -0.2890, -0.7726}};
  return Vec3(d[i][0], d[i][1], d[i][2]).normalized();
}

struct GarmentTopology {
  std::vector<int> adj_offsets, adj;  // vertex-vertex adjacency (CSR)
  std::vector<char> is_fixed;         // boundary loop, seam or non-manifold: never smoothed
  std::vector<char> is_boundary;      // on a boundary edge
  std::vector<std::vector<int>> clusters;  // vertices at exactly the same position (split seams)
  std::vector<int> cluster_of;        // -1 or index into clusters
  std::vector<int> vertex_group;      // group of the first face using the vertex, -1 without groups
};

GarmentTopology garment_topology(const TriangleMesh& g) {
  const int n = g.num_vertices();
  GarmentTopology t;
  std::map<std::pair<int, int>, std::vector<int>> edge_faces;
  for (int f = 0; f < g.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      int a = g.F(f, k), b = g.F(f, (k + 1) % 3);
      if (a > b) std::swap(a, b);
      edge_faces[{a, b}].push_back(f);
    }
  std::vector<std::vector<int>> nb(n);
  t.is_fixed.assign(n, 0);
  t.is_boundary.assign(n, 0);
  for (const auto& [e, faces] : edge_faces) {
    nb[e.first].push_back(e.second);
    nb[e.second].push_back(e.first);
    bool seam = faces.size() != 2;
    if (faces.size() == 1) t.is_boundary[e.first] = t.is_boundary[e.second] = 1;
    if (faces.size() == 2 && g.has_groups() && g.face_group[faces[0]] != g.face_group[faces[1]]) seam = true;
    if (seam) t.is_fixed[e.first] = t.is_fixed[e.second] = 1;
  }
  t.adj_offsets.assign(n + 1, 0);
  for (int v = 0; v < n; ++v) {
    std::sort(nb[v].begin(), nb[v].end());
    t.adj_offsets[v + 1] = t.adj_offsets[v] + static_cast<int>(nb[v].size());
    t.adj.insert(t.adj.end(), nb[v].begin(), nb[v].end());
  }
  // Split seams: distinct vertices at the same position must move together.
  validate::SplitSeams seams = validate::split_seams(g.V);
  t.clusters = std::move(seams.clusters);
  t.cluster_of = std::move(seams.cluster_of);
  for (const std::vector<int>& c : t.clusters)
    for (int v : c) t.is_fixed[v] = 1;
  t.vertex_group.assign(n, -1);
  if (g.has_groups())
    for (int f = g.num_faces() - 1; f >= 0; --f)
      for (int k = 0; k < 3; ++k) t.vertex_group[g.F(f, k)] = g.face_group[f];
  return t;
}

// ---- Statistics -------------------------------------------------------------

double quantile(std::vector<double> x, double q) {
  if (x.empty()) return 0;
  const std::size_t k = static_cast<std::size_t>(std::floor(q * static_cast<double>(x.size() - 1) + 0.5));
  std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(k), x.end());
  return x[k];
}

int ease_class(double e) {
  if (e < 0) return 0;
  if (e < 0.005) return 1;
  if (e < 0.020) return 2;
  return 3;
}
const char* const kClassNames[4] = {"inside", "tight", "fitted", "loose"};

EaseRegionStats region_stats(const std::string& name, const std::vector<int>& vs, const std::vector<double>& e0,
                             const std::vector<double>& e1) {
  EaseRegionStats s;
  s.name = name;
  s.vertices = static_cast<int>(vs.size());
  if (vs.empty()) return s;
  std::vector<double> a, b, d, ad;
  int same = 0;
  for (int v : vs) {
    a.push_back(e0[v]);
    b.push_back(e1[v]);
    d.push_back(e1[v] - e0[v]);
    ad.push_back(std::abs(e1[v] - e0[v]));
    if (ease_class(e0[v]) == ease_class(e1[v])) ++same;
  }
  s.template_median = quantile(a, 0.5);
  s.fitted_median = quantile(b, 0.5);
  s.change_median = quantile(d, 0.5);
  s.abs_change_median = quantile(ad, 0.5);
  s.abs_change_p95 = quantile(ad, 0.95);
  s.abs_change_max = *std::max_element(ad.begin(), ad.end());
  s.same_class_fraction = static_cast<double>(same) / static_cast<double>(vs.size());
  return s;
}

// An opening beyond the tolerance, in words.
std::string opening_sentence(std::size_t k, const RefitResult::Opening& o, double opening_tolerance) {
  char text[320];
  std::snprintf(text, sizeof text,
                "opening %zu (%d vertices, around (%.3f, %.3f, %.3f)) is %.3f times its length after the global "
                "adjustment (%.1f -> %.1f mm; at most %g%% either way)",
                k, o.vertices, o.centroid.x(), o.centroid.y(), o.centroid.z(), o.ratio, o.length_global * 1e3,
                o.length_after * 1e3, opening_tolerance * 100);
  return text;
}

// Why `r` is worse than the garment it started from, and the openings that grew
// because they were inside the skin (see RefitResult::worse_than_input).
void judge_against_input(RefitResult& r, double opening_tolerance) {
  r.worse_than_input.clear();
  r.openings_grown_to_clear_skin.clear();
  if (r.self_intersections_before >= 0 && r.self_intersections_after > r.self_intersections_before)
    r.worse_than_input.push_back("the garment crosses itself at " + std::to_string(r.self_intersections_after) +
                                 " face pairs, the input at " + std::to_string(r.self_intersections_before));
  for (std::size_t k = 0; k < r.openings.size(); ++k) {
    const RefitResult::Opening& o = r.openings[k];
    if (std::abs(o.ratio - 1.0) <= opening_tolerance) continue;  // a NaN ratio is beyond
    if (o.inside_after_global > 0 && o.ratio > 1)
      r.openings_grown_to_clear_skin.push_back(opening_sentence(k, o, opening_tolerance) + "; " +
                                               std::to_string(o.inside_after_global) +
                                               " of its vertices were inside the body after the global adjustment, "
                                               "so it had to grow to clear the skin");
    else
      r.worse_than_input.push_back(opening_sentence(k, o, opening_tolerance));
  }
}

double loop_length(const MatrixX3dR& V, const std::vector<int>& loop) {
  double len = 0;
  for (std::size_t i = 0; i < loop.size(); ++i) len += (V.row(loop[i]) - V.row(loop[(i + 1) % loop.size()])).norm();
  return len;
}

// A garment vertex's required displacement this round; of several, the
// longest wins (the others are re-examined next round).
void require(std::vector<Vec3>& req, std::vector<char>& has, int v, const Vec3& d) {
  if (!has[v] || d.squaredNorm() > req[v].squaredNorm()) req[v] = d;
  has[v] = 1;
}

// The global adjustment without the area factor: equation 1 of coat-to-mesh
// with sqrt(A / A0) = 1, p = sum_i w_i (l1 x1 + l2 x2 + l3 x3 + d n). The
// binding's sqrt(A / A0) is right for animation, where a stretched patch of
// skin carries a proportionally thicker layer of cloth with it over the
// frames; a refit to another body must keep the ease allowance, an absolute
// distance (the garment's cut, not the body's size, decides it): with the
// factor, a body 1.44 times taller (MakeHuman's height slider at 1, 2.38 m)
// gets every offset about 40% larger (median ease change 3.3 to 4.7 mm over
// the four MakeHuman garments, 10 mm for the loose regions).
MatrixX3dR apply_binding_keeping_offsets(const bind::GarmentBinding& binding, const TriangleMesh& body) {
  const int n = binding.num_garment_vertices();
  MatrixX3dR V(n, 3);
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 512), [&](const tbb::blocked_range<int>& r) {
    for (int v = r.begin(); v != r.end(); ++v) {
      Vec3 p = Vec3::Zero();
      for (int k = binding.offsets[v]; k < binding.offsets[v + 1]; ++k) {
        const bind::BoundTriangle& t = binding.terms[k];
        const Vec3 x1 = row(body.V, body.F(t.face, 0)), x2 = row(body.V, body.F(t.face, 1)),
                   x3 = row(body.V, body.F(t.face, 2));
        const Vec3 c = (x2 - x1).cross(x3 - x2);  // the binding's normal convention
        const double len = c.norm();
        const Vec3 nrm = len > 0 && std::isfinite(len) ? Vec3(c / len) : Vec3::Zero();
        p += t.weight * (t.l1 * x1 + t.l2 * x2 + t.l3 * x3 + t.d * nrm);
      }
      V.row(v) = p.transpose();
    }
  });
  return V;
}

}  // namespace

const char* ease_class_name(double ease) { return kClassNames[ease_class(ease)]; }

void check_refit_bodies(const TriangleMesh& T, const TriangleMesh& B, const std::string& template_name,
                        const std::string& body_name) {
  if (B.num_vertices() != T.num_vertices() || B.num_faces() != T.num_faces())
    throw InvalidInput(body_name + " has " + std::to_string(B.num_vertices()) + " vertices and " +
                       std::to_string(B.num_faces()) + " faces, but " + template_name + " has " +
                       std::to_string(T.num_vertices()) + " and " + std::to_string(T.num_faces()) +
                       ": a reshaped body must keep the template's topology (garments are refitted only to a body "
                       "of their template's topology, a reshaped copy of it, not to another mesh such as a proxy)");
  for (int f = 0; f < T.num_faces(); ++f)
    if (B.F.row(f) != T.F.row(f))
      throw InvalidInput(body_name + " face " + std::to_string(f) + " is (" + std::to_string(B.F(f, 0)) + ", " +
                         std::to_string(B.F(f, 1)) + ", " + std::to_string(B.F(f, 2)) + "), " + template_name +
                         " face " + std::to_string(f) + " is (" + std::to_string(T.F(f, 0)) + ", " +
                         std::to_string(T.F(f, 1)) + ", " + std::to_string(T.F(f, 2)) +
                         "): a reshaped body must keep the template's faces");
}

void check_refit_options(const RefitOptions& o) {
  auto bad = [](const std::string& what) { throw InvalidInput("refit option " + what); };
  if (!(o.min_clearance > 0) || !std::isfinite(o.min_clearance)) bad("min_clearance must be finite and > 0 (metres)");
  if (o.max_iterations < 1) bad("max_iterations must be >= 1");
  if (o.max_self_intersection_rounds < 0) bad("max_self_intersection_rounds must be >= 0");
  if (o.untangle_passes < 0) bad("untangle_passes must be >= 0");
  if (o.global_repair_attempts < 0) bad("global_repair_attempts must be >= 0");
  if (!(o.time_budget_s >= 0) || !std::isfinite(o.time_budget_s)) bad("time_budget_s must be finite and >= 0 (0: none)");
  if (!(o.opening_tolerance >= 0 && o.opening_tolerance <= 1)) bad("opening_tolerance must be in [0, 1]");
  if (!(o.target_margin >= 0 && o.target_margin <= 1)) bad("target_margin must lie in [0, 1]");
  if (o.rays < 1 || o.rays > 8) bad("rays must lie in [1, 8]");
  if (!(o.case_two_radius > 0) || !std::isfinite(o.case_two_radius)) bad("case_two_radius must be finite and > 0");
  if (!(o.spread_tangential > 0) || !std::isfinite(o.spread_tangential)) bad("spread_tangential must be finite and > 0");
  if (!(o.spread_normal > 0) || !std::isfinite(o.spread_normal)) bad("spread_normal must be finite and > 0");
  if (o.smoothing_rings < 0) bad("smoothing_rings must be >= 0");
  if (o.smoothing_steps < 0) bad("smoothing_steps must be >= 0");
  if (!(o.smoothing_lambda > 0 && o.smoothing_lambda <= 1)) bad("smoothing_lambda must lie in (0, 1]");
}

namespace {

// How step 6 acts on the clean states between rounds (refit_garment).
enum class UntangleBetweenRounds { any_gain, complete_only };

RefitResult refit_one_way(const TriangleMesh& template_body, const TriangleMesh& body, const TriangleMesh& garment,
                          const RefitOptions& o, UntangleBetweenRounds between_rounds) {
  const auto t_total = Clock::now();
  RefitResult result;
  RefitTimings& tm = result.timings;
  const TriangleMesh& T = template_body;
  const TriangleMesh& B = body;

  // ---- Preconditions.
  auto t0 = Clock::now();
  check_refit_options(o);
  check_mesh(T, "template body");
  check_mesh(B, "body");
  check_mesh(garment, "garment");
  if (T.is_empty()) throw InvalidInput("template body is empty");
  if (garment.is_empty()) throw InvalidInput("garment is empty");
  check_refit_bodies(T, B);
  check_closed_oriented(T, "template body");
  check_same_units(T, B);
  if (unit_scaled_signed_volume(T.V, T.F) <= 0) throw TopologyError("template body faces point inward (negative volume): orient it outward");
  if (unit_scaled_signed_volume(B.V, B.F) <= 0) throw TopologyError("body faces point inward (negative volume) or the body is inside out");
  const int n = garment.num_vertices();
  const double c_min = o.min_clearance;
  const double margin = o.target_margin * c_min;
  tm.checks_ms = ms_since(t0);

  // ---- Template ease: signed distance of every garment vertex to the
  // template body (exact sign, approximate distance).
  t0 = Clock::now();
  std::vector<double>& ease0 = result.template_ease;
  ease0.assign(n, 0);
  std::vector<int> orientation(garment.num_faces(), 1);  // +1: face normal points away from the body
  {
    const EmbreeScene scene_t(T);
    const verify::PointInMeshClassifier classify_t(T);
    const MatrixX3dR NT = vertex_normals(T);
    std::vector<char> inside(n, 0);
    tbb::parallel_for(tbb::blocked_range<int>(0, n, kGrain), [&](const tbb::blocked_range<int>& r) {
      for (int v = r.begin(); v != r.end(); ++v) {
        const Vec3 p = row(garment.V, v);
        const double d = scene_t.closest_point(p).distance;
        const verify::PointClassification pc = classify_t.classify(p);
        inside[v] = pc.side == verify::PointSide::Inside;
        ease0[v] = pc.side == verify::PointSide::Inside ? -d : pc.side == verify::PointSide::OnBoundary ? 0.0 : d;
      }
    });
    result.inside_template = static_cast<int>(std::count(inside.begin(), inside.end(), 1));
    // Which side of each garment face faces away from the body: the sign of
    // its normal against the body normal below it, voted per component when
    // the garment is consistently oriented (a fold does not flip a face).
    std::vector<double> vote(garment.num_faces(), 0);
    tbb::parallel_for(tbb::blocked_range<int>(0, garment.num_faces(), kGrain), [&](const tbb::blocked_range<int>& r) {
      for (int f = r.begin(); f != r.end(); ++f) {
        const Vec3 a = row(garment.V, garment.F(f, 0)), b = row(garment.V, garment.F(f, 1)),
                   c = row(garment.V, garment.F(f, 2));
        const SurfacePoint s = closest_on_body(scene_t, T, NT, (a + b + c) / 3.0);
        vote[f] = triangle_normal(a, b, c).dot(s.normal) * triangle_area(a, b, c);
      }
    });
    validate::MeshAnalysisOptions topo_only;
    topo_only.check_self_intersections = false;
    const validate::MeshReport gr = validate::analyse_mesh(garment, topo_only);
    if (gr.is_oriented()) {
      std::vector<double> sum(gr.components.size(), 0);
      for (int f = 0; f < garment.num_faces(); ++f) sum[gr.face_component[f]] += vote[f];
      for (int f = 0; f < garment.num_faces(); ++f) orientation[f] = sum[gr.face_component[f]] < 0 ? -1 : 1;
    } else {
      for (int f = 0; f < garment.num_faces(); ++f) orientation[f] = vote[f] < 0 ? -1 : 1;
    }
    result.boundary_loops = static_cast<int>(gr.boundary_loops.size());
  }
  tm.template_ease_ms = ms_since(t0);

  // ---- 1. Global adjustment: coat-to-mesh binding on the template,
  // evaluated on the body (equation 1 of the paper's section 4).
  t0 = Clock::now();
  const bind::GarmentBinding binding = bind::bind_garment_to_body(T, garment, o.binding, &result.bind_report);
  if (result.bind_report.fell_back_to_nearest == n) {
    double nearest = std::numeric_limits<double>::infinity();
    for (double e : ease0) nearest = std::min(nearest, std::abs(e));
    throw InvalidInput("garment is farther than the binding's max distance (" + std::to_string(o.binding.max_distance) +
                       " m) from the template body everywhere (nearest vertex " + std::to_string(nearest) +
                       " m away): is it placed on this body, in the same units?");
  }
  tm.bind_ms = ms_since(t0);
  t0 = Clock::now();
  MatrixX3dR V = o.scale_offsets_with_area ? bind::apply_binding(binding, B) : apply_binding_keeping_offsets(binding, B);
  const MatrixX3dR V_global = V;
  tm.global_ms = ms_since(t0);

  // ---- Structures over the body (which never changes) and the garment's topology.
  t0 = Clock::now();
  const EmbreeScene scene_b(B);
  const verify::PointInMeshClassifier classify_b(B);
  const MatrixX3dR NB = vertex_normals(B);
  const GarmentTopology topo = garment_topology(garment);
  TriangleMesh current;  // the garment as it moves (faces fixed)
  current.F = garment.F;
  current.V = V;
  verify::VerifyOptions vo;
  vo.clearance_threshold = c_min;
  vo.compute_clearance = true;
  vo.per_vertex_distances = true;
  verify::SequenceVerifier verifier(B, current, vo);
  auto current_with = [&](const MatrixX3dR& X) -> const TriangleMesh& {
    current.V = X;
    return current;
  };
  // The garment's vertex stars, built once for every exact self-intersection test.
  const validate::SelfIntersectionTopology garment_si_topology(garment.F, n);
  tm.setup_ms = ms_since(t0);

  // Target distance of each vertex once pushed: its template ease, at least
  // the minimum clearance, plus the margin.
  std::vector<double> target(n), boost(n, 0.0);
  for (int v = 0; v < n; ++v) target[v] = std::max(ease0[v], c_min) + margin;

  // Round 0: the verifier's view of the global adjustment.
  t0 = Clock::now();
  verify::FrameReport report = verifier.verify(B.V, V);
  // The verifier tests the body for self-intersections on its first frame.
  result.body_self_intersections = report.body_self_intersecting_pairs;
  tm.verify_ms += ms_since(t0);
  result.inside_after_global = static_cast<int>(report.inside_vertices.size());
  std::vector<char> inside_global(n, 0);  // an opening inside the skin must grow to clear it
  for (const verify::InsideVertex& iv : report.inside_vertices) inside_global[iv.vertex] = 1;

  std::vector<char> ever_case_one(n, 0), ever_case_two(n, 0), ever_smoothed(n, 0), ever_boosted(n, 0), ever_spread(n, 0),
      ever_untangled(n, 0);
  std::vector<char> needs_ray_test(n, 1);  // first round: every vertex; later: the moved ones
  const int nb = B.num_vertices();

  // Garment self-intersections of the input: the refit must add none.
  std::vector<std::array<int, 2>> self_before, introduced;
  // The garment's self-intersecting pairs at the current positions, kept
  // exact by the incremental checks of each round (step 4c).
  std::vector<std::array<int, 2>> pairs_now;
  if (o.check_self_intersections) {
    t0 = Clock::now();
    self_before = validate::self_intersecting_face_pairs(garment, garment_si_topology);
    pairs_now = validate::self_intersecting_face_pairs(current_with(V), garment_si_topology);
    result.self_intersections_after_global = static_cast<int>(pairs_now.size());
    // ---- 1b. Local repair of the crossings the global adjustment made (a
    // crease deepened by the new shape folds the offsets of neighbouring
    // layers into each other, e.g. the armpits of a much larger bust): the
    // global displacement U = V - V_input is smoothed (umbrella operator,
    // Jacobi steps) over the vertices of the faces in the created pairs and
    // rings around them, wider each attempt (1, 3, 6, ... rings), the rest
    // held. A patch whose displacement is nearly uniform moves almost
    // rigidly, and the input had no such crossing there. Each attempt is checked exactly (incremental); the
    // fine tuning then resolves what this brings into the body.
    std::vector<std::array<int, 2>> created = made_crossings(pairs_now, self_before);
    if (!created.empty()) {
      std::vector<Vec3> U(n);
      for (int v = 0; v < n; ++v) U[v] = row(V, v) - row(garment.V, v);
      std::vector<char> in_region(n, 0);
      std::vector<int> region;
      // The attempt with the fewest created pairs is kept (none at all: the
      // adjustment as it was), so the repair never makes it worse.
      MatrixX3dR best_V = V;
      std::vector<std::array<int, 2>> best_pairs = pairs_now;
      std::size_t best_created = created.size();
      for (int attempt = 0; attempt < o.global_repair_attempts && !created.empty(); ++attempt) {
        // The created pairs' corners, then attempt + 1 rings around the region
        // so far (it grows by 1, 3, 6, ... rings).
        for (const auto& pr : created)
          for (int f : pr)
            for (int k = 0; k < 3; ++k)
              if (!in_region[garment.F(f, k)]) {
                in_region[garment.F(f, k)] = 1;
                region.push_back(garment.F(f, k));
              }
        for (int ring = 0; ring < attempt + 1; ++ring) {
          const std::vector<int> frontier = region;
          for (int v : frontier)
            for (int i = topo.adj_offsets[v]; i < topo.adj_offsets[v + 1]; ++i)
              if (!in_region[topo.adj[i]]) {
                in_region[topo.adj[i]] = 1;
                region.push_back(topo.adj[i]);
              }
        }
        std::sort(region.begin(), region.end());
        std::vector<Vec3> next = U;
        for (int step = 0; step < 4 * o.smoothing_steps + 8; ++step) {
          for (int v : region) {
            const int deg = topo.adj_offsets[v + 1] - topo.adj_offsets[v];
            if (deg == 0) continue;
            Vec3 mean = Vec3::Zero();
            for (int i = topo.adj_offsets[v]; i < topo.adj_offsets[v + 1]; ++i) mean += U[topo.adj[i]];
            next[v] = 0.5 * U[v] + 0.5 * mean / deg;
          }
          for (int v : region) U[v] = next[v];
          // Split-seam copies move as one (their mean).
          for (const std::vector<int>& cl : topo.clusters) {
            if (!in_region[cl[0]]) continue;
            Vec3 mean = Vec3::Zero();
            for (int v : cl) mean += U[v];
            for (int v : cl) U[v] = mean / static_cast<double>(cl.size());
          }
        }
        for (int v : region) V.row(v) = (row(garment.V, v) + U[v]).transpose();
        pairs_now = validate::self_intersecting_face_pairs_after_moving(current_with(V), garment_si_topology, pairs_now, in_region);
        created = made_crossings(pairs_now, self_before);
        ++result.global_repair_attempts;
        if (created.size() < best_created) {
          best_created = created.size();
          best_V = V;
          best_pairs = pairs_now;
        }
      }
      V = best_V;
      pairs_now = std::move(best_pairs);
      result.self_intersections_after_repair = static_cast<int>(pairs_now.size());
      report = verifier.verify(B.V, V);  // the judge's view of the repaired positions
    }
    tm.self_intersection_ms += ms_since(t0);
  }
  struct Snapshot {
    MatrixX3dR V;
    verify::FrameReport report;
    std::vector<std::array<int, 2>> introduced;
    int self_after = 0, iterations = 0;
    std::vector<std::array<int, 2>> pairs;  // every crossing of the garment with itself there (exact)
  };
  // The guard's incremental update: only the faces that use a vertex whose
  // displacement changed since `next` was computed can have gained or lost a
  // pair; their pairs are recomputed against the whole garment (exact).
  auto recheck_changed = [&](const std::vector<Vec3>& D_current, std::vector<Vec3>& D_checked, MatrixX3dR& X,
                             std::vector<std::array<int, 2>>& next) {
    std::vector<char> changed(n, 0);
    bool any = false;
    for (int v = 0; v < n; ++v)
      if (D_checked[v] != D_current[v]) {
        changed[v] = 1;
        any = true;
        D_checked[v] = D_current[v];
        X.row(v) = V.row(v) + D_current[v].transpose();
      }
    if (any) next = validate::self_intersecting_face_pairs_after_moving(current_with(X), garment_si_topology, next, changed);
  };
  std::optional<Snapshot> best;
  // The best state that is not clean (fewest violations, then fewest garment
  // self-intersections): returned when the refit stops short of clean, so
  // a run that went wrong returns its best attempt, not its last.
  std::optional<Snapshot> best_unclean;
  int best_violations = std::numeric_limits<int>::max();
  std::size_t best_crossings = 0;
  auto made_by_refit = [&]() { return made_crossings(pairs_now, self_before); };
  // Round 0 (the global adjustment and its repair) is a candidate too.
  if (report.status != verify::FrameStatus::Clean) {
    best_unclean = Snapshot{V, report, made_by_refit(), static_cast<int>(pairs_now.size()), 0, pairs_now};
    best_violations = refit_violation_count(report);
    best_crossings = pairs_now.size();
  }
  int growing_rounds = 0, previous_violations = refit_violation_count(report), crossing_growth_rounds = 0;
  std::size_t previous_crossings = pairs_now.size();
  const TimeBudget budget{o.time_budget_s, t_total};
  int self_rounds = 0;
  bool self_checked = false;  // the current positions' introduced pairs are known
  int self_after_count = 0;

  // Step 6 (untangle.h): the crossings the refit made in a clean state
  // moved apart along the axes that separated them in the input, no vertex
  // coming nearer the body than the clearance, judged again; true only when
  // proven clean with fewer crossings made by the refit. X and pairs are
  // the state's positions and crossings, replaced then, with the verdict
  // and the vertices moved; `take` counts a result the caller keeps.
  validate::UntangleOptions untangle_options;
  untangle_options.min_distance = c_min + 0.5 * margin;
  untangle_options.gap = 0.5 * c_min;
  untangle_options.max_passes = o.untangle_passes;
  const validate::MeshLinks links{topo.clusters, topo.cluster_of, topo.adj_offsets, topo.adj};
  auto untangle = [&](MatrixX3dR& X, std::vector<std::array<int, 2>>& pairs, verify::FrameReport& verdict,
                      std::vector<char>& moved) {
    const auto t_start = Clock::now();
    double judge_ms = 0;
    verify::FrameReport judged;
    auto judge = [&](const MatrixX3dR& Y) {
      const auto t_judge = Clock::now();
      judged = verifier.verify(B.V, Y);
      judge_ms += ms_since(t_judge);
      return validate::Judgement{judged.status == verify::FrameStatus::Clean,
                                 verify::violation_vertices(judged, garment.F)};
    };
    validate::CrossingsMade crossings(pairs, self_before, garment.num_faces());
    const validate::JudgedUntangle ju = validate::untangle_keeping_clean(
        garment.V, garment.F, garment_si_topology, links, scene_b, untangle_options, judge, X, crossings, moved);
    if (ju.kept) pairs = crossings.now();
    RefitResult::Untangling& ut = result.untangling;
    ++ut.runs;
    ut.passes += ju.moves.passes;
    ut.reverts += ju.reverts;
    ut.pairs_before += ju.moves.pairs_before;
    ut.pairs_after += ju.kept ? ju.moves.pairs_after : ju.moves.pairs_before;
    if (ju.kept) verdict = judged;
    tm.verify_ms += judge_ms;
    tm.self_intersection_ms += ms_since(t_start) - judge_ms;
    return ju.kept;
  };
  auto take = [&](const std::vector<char>& moved) {
    ++result.untangling.kept;
    for (int v = 0; v < n; ++v) ever_untangled[v] = ever_untangled[v] || moved[v];
  };

  result.stop_reason = "the iteration limit (" + std::to_string(o.max_iterations) + " rounds) was reached";
  for (int it = 1; it <= o.max_iterations; ++it) {
    if (report.status == verify::FrameStatus::Clean) {
      // Clean against the body: the last word is the garment's own
      // self-intersections (exact), checked only now (they cost a search).
      if (!o.check_self_intersections) break;
      t0 = Clock::now();
      const std::vector<std::array<int, 2>>& after = pairs_now;
      introduced = made_crossings(after, self_before);
      tm.self_intersection_ms += ms_since(t0);
      self_checked = true;
      self_after_count = static_cast<int>(after.size());
      // Keep the best clean state: undoing crossings must never cost the
      // clean verdict, and gives up after a few rounds.
      if (!best || introduced.size() < best->introduced.size())
        best = Snapshot{V, report, introduced, self_after_count, it - 1, pairs_now};
      if (introduced.empty()) {
        result.stop_reason = "clean";
        break;
      }
      // Step 6 between rounds: kept on any gain, or only when it clears
      // every crossing the refit made (then the lift rounds below go the
      // way they go without it); see refit_garment.
      if (o.untangle_passes > 0) {
        MatrixX3dR X = V;
        std::vector<std::array<int, 2>> pairs = pairs_now;
        verify::FrameReport verdict;
        std::vector<char> moved;
        if (untangle(X, pairs, verdict, moved) &&
            (between_rounds == UntangleBetweenRounds::any_gain || made_crossings(pairs, self_before).empty())) {
          take(moved);
          V = std::move(X);
          pairs_now = std::move(pairs);
          report = std::move(verdict);
          introduced = made_crossings(pairs_now, self_before);
          self_after_count = static_cast<int>(pairs_now.size());
          for (int v = 0; v < n; ++v) needs_ray_test[v] = needs_ray_test[v] || moved[v];
          if (introduced.size() < best->introduced.size())
            best = Snapshot{V, report, introduced, self_after_count, it - 1, pairs_now};
          if (introduced.empty()) {
            result.stop_reason = "clean";
            break;
          }
        }
      }
      if (++self_rounds > o.max_self_intersection_rounds) {
        result.stop_reason = "clean; the crossings the refit made in the garment were undone for " +
                             std::to_string(o.max_self_intersection_rounds) + " rounds, the best clean state is kept";
        break;
      }
    } else {
      introduced.clear();
      self_checked = false;
      // After a clean state every round counts as one of undoing crossings
      // (a lift that made it unclean again included): bounded, the best
      // clean state kept.
      if (best && ++self_rounds > o.max_self_intersection_rounds) break;
    }
    // The budget is looked at after the clean state above was recorded.
    if (budget.exceeded()) {
      result.stop_reason = "the time budget of " + number_text(o.time_budget_s) + " s was spent after " +
                           std::to_string(it - 1) + " rounds";
      result.budget_reached = true;
      break;
    }
    RefitIteration round;
    std::vector<Vec3> req(n, Vec3::Zero());
    std::vector<char> has_req(n, 0);

    // A pair of garment faces the refit made cross: the face that lay
    // farther from the body in the template goes back above the other one,
    // along the body normal under it (not its own normal, which a fold such
    // as a collar turns over): its lowest corner past the other face's
    // highest corner plus half the clearance, at most a centimetre a round.
    for (const auto& pr : introduced) {
      const double e0 = ease0[garment.F(pr[0], 0)] + ease0[garment.F(pr[0], 1)] + ease0[garment.F(pr[0], 2)];
      const double e1 = ease0[garment.F(pr[1], 0)] + ease0[garment.F(pr[1], 1)] + ease0[garment.F(pr[1], 2)];
      const int outer = e0 >= e1 ? pr[0] : pr[1], inner = e0 >= e1 ? pr[1] : pr[0];
      Vec3 centroid = Vec3::Zero();
      for (int k = 0; k < 3; ++k) centroid += row(V, garment.F(outer, k)) / 3.0;
      const Vec3 m = closest_on_body(scene_b, B, NB, centroid).normal;
      double top = -std::numeric_limits<double>::infinity(), bottom = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 3; ++k) {
        top = std::max(top, row(V, garment.F(inner, k)).dot(m));
        bottom = std::min(bottom, row(V, garment.F(outer, k)).dot(m));
      }
      const double lift = std::min(std::max(top - bottom, 0.0) + 0.5 * c_min, 0.01);
      for (int k = 0; k < 3; ++k) require(req, has_req, garment.F(outer, k), lift * m);
      ++round.self_intersection_pairs;
    }

    // Evidence from the verifier: faces still crossing the body get their
    // corners pushed further each round they cross.
    std::vector<char> known_inside(n, 0);
    for (const verify::InsideVertex& iv : report.inside_vertices) known_inside[iv.vertex] = 1;
    for (int v : report.touching_vertices) known_inside[v] = 1;
    {
      // A face with a corner inside is case one's; only faces crossing with
      // every corner outside (a body edge through the panel) are boosted.
      std::set<int> corners;
      for (const auto& pr : report.intersecting_pairs) {
        bool corner_inside = false;
        for (int k = 0; k < 3; ++k) corner_inside = corner_inside || known_inside[garment.F(pr[0], k)];
        if (!corner_inside)
          for (int k = 0; k < 3; ++k) corners.insert(garment.F(pr[0], k));
      }
      for (int v : corners) {
        boost[v] += c_min;
        ever_boosted[v] = 1;
      }
      round.boosted_vertices = static_cast<int>(corners.size());
    }

    // ---- 2. Case one: garment vertices inside the body, and vertices
    // closer than the clearance (or than their boosted target).
    t0 = Clock::now();
    std::vector<SurfacePoint> sp(n);
    std::vector<char> candidate(n, 0), inside(n, 0);
    tbb::parallel_for(tbb::blocked_range<int>(0, n, kGrain), [&](const tbb::blocked_range<int>& r) {
      for (int v = r.begin(); v != r.end(); ++v) {
        const Vec3 p = row(V, v);
        sp[v] = closest_on_body(scene_b, B, NB, p);
        bool odd = false;
        if (needs_ray_test[v])
          for (int k = 0; k < o.rays && !odd; ++k) odd = scene_b.all_hits(p, ray_direction(k)).size() % 2 == 1;
        candidate[v] = odd || known_inside[v];
        if (candidate[v]) {
          const verify::PointClassification pc = classify_b.classify(p);
          inside[v] = pc.side == verify::PointSide::Inside || pc.side == verify::PointSide::OnBoundary;
        }
      }
    });
    for (int v = 0; v < n; ++v) {
      round.case_one_candidates += candidate[v];
      round.case_one_inside += inside[v];
      const double want = target[v] + boost[v];
      const bool too_close = !inside[v] && sp[v].distance < c_min + 0.5 * margin;
      const bool short_of_boost = !inside[v] && boost[v] > 0 && sp[v].distance < want;
      round.too_close += too_close;
      if (inside[v] || too_close || short_of_boost) {
        require(req, has_req, v, sp[v].point + want * sp[v].normal - row(V, v));
        ever_case_one[v] = 1;
      }
    }
    tm.case_one_ms += ms_since(t0);

    // ---- 3. Case two: body vertices on the wrong side of the garment
    // surface near them (AABB tree over the current garment).
    t0 = Clock::now();
    {
      current.V = V;
      const auto tree = spatial::make_nearest_triangles(current);
      struct Hit {
        int face = -1;
        double amount = 0;  // along the body normal
      };
      std::vector<Hit> hits(nb);
      tbb::parallel_for(tbb::blocked_range<int>(0, nb, kGrain), [&](const tbb::blocked_range<int>& r) {
        std::vector<spatial::TriangleDistance> near;
        for (int b = r.begin(); b != r.end(); ++b) {
          const Vec3 x = row(B.V, b);
          tree->query(x, 1, o.case_two_radius, near);
          if (near.empty()) continue;
          const int g = near[0].face;
          const Vec3 a = row(V, garment.F(g, 0)), bb = row(V, garment.F(g, 1)), c = row(V, garment.F(g, 2));
          const ClosestPointOnTriangle cp = closest_point_on_triangle(x, a, bb, c);
          // Near an opening the body legitimately continues past the
          // garment's edge: no decision there (the verifier still judges).
          bool at_boundary = false;
          for (int k = 0; k < 3; ++k)
            if (cp.barycentric(k) > 0 && topo.is_boundary[garment.F(g, k)]) at_boundary = true;
          if (at_boundary) continue;
          // A bump through a panel has its nearest garment point inside the
          // panel's face; nearest on an edge or a corner, the body passes
          // beside the face, not through it (a hand past a turned-back cuff,
          // whose fold is no boundary): pushing there moved whole cuff layers
          // through each other. Body edges through a panel with no vertex
          // over a face interior are caught by the verifier (the boost).
          if (cp.barycentric.minCoeff() <= 0) continue;
          const Vec3 m = orientation[g] * triangle_normal(a, bb, c);
          const Vec3 nrm = row(NB, b);
          const double cosine = m.dot(nrm);
          if (cosine < 0.5) continue;  // another layer or a panel seen edge-on
          const double s = (x - cp.point).dot(m);  // > 0: the body vertex is outside the garment
          // Through the panel, or grazing it: the panel goes to the minimum
          // clearance above the body vertex (a body vertex just below a
          // coarse panel is no violation: clearance is a vertex property).
          if (s > -0.25 * c_min) hits[b] = {g, (s + c_min + margin) / cosine};
        }
      });
      for (int b = 0; b < nb; ++b) {
        if (hits[b].face < 0) continue;
        ++round.case_two_body_vertices;
        const Vec3 d = hits[b].amount * row(NB, b);
        for (int k = 0; k < 3; ++k) {
          const int v = garment.F(hits[b].face, k);
          require(req, has_req, v, d);
          ever_case_two[v] = 1;
        }
      }
    }
    tm.case_two_ms += ms_since(t0);

    // ---- 4a. The push spreads to the garment region around each pushed
    // vertex as a field of space, D(x) = gamma(x) sum_k alpha_k(x) r_k
    // (Shepard weights alpha of the requirements r_k within reach, gamma the
    // largest kernel value, 1 at a pushed vertex): every layer above a pushed
    // spot (a folded collar, a hem) moves with it, so layers keep their
    // order. The kernel is a column along the push direction (radius
    // spread_normal, at least 2 |r_k| so that the map x -> x + D(x) stays
    // monotone along it) and narrow across (spread_tangential): the
    // tangential falloff is a shear, which cannot fold the garment.
    t0 = Clock::now();
    std::vector<Vec3> D(n, Vec3::Zero());
    std::vector<int> pushed;
    for (int v = 0; v < n; ++v)
      if (has_req[v]) pushed.push_back(v);
    round.pushed_vertices = static_cast<int>(pushed.size());
    if (!pushed.empty()) {
      struct Push {
        Vec3 p, r, dir;
        double inv_t2, inv_n2, inv_below2;
      };
      std::vector<Push> pushes;
      double reach = 0;
      for (int v : pushed) {
        const double len = req[v].norm();
        if (len == 0) continue;
        const double rn = std::max(o.spread_normal, 2 * len);
        const double below = 0.25 * o.spread_tangential;
        pushes.push_back({row(V, v), req[v], req[v] / len, 1 / (o.spread_tangential * o.spread_tangential), 1 / (rn * rn),
                          1 / (below * below)});
        reach = std::max(reach, std::max(rn, o.spread_tangential));
      }
      // Uniform hash grid of the pushes, cell = the largest reach.
      auto key = [&](const Vec3& x) {
        return std::array<long long, 3>{static_cast<long long>(std::floor(x(0) / reach)),
                                        static_cast<long long>(std::floor(x(1) / reach)),
                                        static_cast<long long>(std::floor(x(2) / reach))};
      };
      std::map<std::array<long long, 3>, std::vector<int>> grid;
      for (int k = 0; k < static_cast<int>(pushes.size()); ++k) grid[key(pushes[k].p)].push_back(k);
      tbb::parallel_for(tbb::blocked_range<int>(0, n, kGrain), [&](const tbb::blocked_range<int>& r) {
        for (int v = r.begin(); v != r.end(); ++v) {
          const Vec3 x = row(V, v);
          const auto c = key(x);
          double wsum = 0, wmax = 0;
          Vec3 acc = Vec3::Zero();
          std::vector<std::pair<int, double>> above;  // pushes this point lies above, with their weights
          for (long long i = c[0] - 1; i <= c[0] + 1; ++i)
            for (long long j = c[1] - 1; j <= c[1] + 1; ++j)
              for (long long l = c[2] - 1; l <= c[2] + 1; ++l) {
                const auto it = grid.find({i, j, l});
                if (it == grid.end()) continue;
                for (int k : it->second) {  // in index order: deterministic sums
                  const Push& q = pushes[k];
                  const Vec3 d = x - q.p;
                  const double dn = d.dot(q.dir);
                  // One-sided column: what lies above the pushed vertex moves
                  // with it, what lies below (an inner layer) hardly does.
                  const double s2 = (d.squaredNorm() - dn * dn) * q.inv_t2 + dn * dn * (dn > 0 ? q.inv_n2 : q.inv_below2);
                  if (s2 >= 1) continue;
                  const double w = (1 - s2) * (1 - s2) * (1 - s2);
                  wsum += w;
                  wmax = std::max(wmax, w);
                  acc += w * q.r;
                  if (dn > 0) above.emplace_back(k, w);
                }
              }
          if (wsum > 0) D[v] = (wmax / wsum) * acc;
          // A layer above a pushed vertex is carried at least w |r| along
          // that push, so the blend of unequal pushes cannot let the
          // pushed layer pass it (index order: deterministic).
          std::sort(above.begin(), above.end());
          for (const auto& [k, w] : above) {
            const double along = D[v].dot(pushes[k].dir), need = w * pushes[k].r.norm();
            if (along < need) D[v] += (need - along) * pushes[k].dir;
          }
        }
      });
      // A pushed vertex moves at least as far as it must along its own push
      // (more when a push below it carries it: layers keep their order).
      for (int v : pushed) {
        const double rr = req[v].squaredNorm(), along = D[v].dot(req[v]);
        if (along < rr) D[v] += (rr - along) / rr * req[v];
      }
      for (int v = 0; v < n; ++v)
        if (!has_req[v] && D[v].squaredNorm() > 0) ever_spread[v] = 1;
    }
    // Split-seam copies move as one (the longest displacement of the cluster).
    for (const std::vector<int>& cl : topo.clusters) {
      int best = cl[0];
      for (int v : cl)
        if (D[v].squaredNorm() > D[best].squaredNorm()) best = v;
      for (int v : cl) D[v] = D[best];
    }
    const std::vector<Vec3> D_spread = D;  // before the smoothing (the guard below falls back to it)

    // ---- 4b. Laplacian smoothing of the displacement over the moved region
    // (umbrella operator, Jacobi steps) on the free vertices within
    // `smoothing_rings` rings of a moved vertex; pushed vertices, boundary
    // loops and seams hold their displacement.
    std::vector<int> free_vertices;
    {
      std::vector<int> ring(n, -1), frontier;
      for (int v = 0; v < n; ++v)
        if (D[v].squaredNorm() > 0) {
          ring[v] = 0;
          frontier.push_back(v);
          if (!has_req[v] && !topo.is_fixed[v]) free_vertices.push_back(v);
        }
      for (int k = 1; k <= o.smoothing_rings; ++k) {
        std::vector<int> next;
        for (int v : frontier)
          for (int i = topo.adj_offsets[v]; i < topo.adj_offsets[v + 1]; ++i) {
            const int u = topo.adj[i];
            if (ring[u] >= 0) continue;
            ring[u] = k;
            next.push_back(u);
            if (!topo.is_fixed[u]) free_vertices.push_back(u);
          }
        frontier = std::move(next);
      }
      std::sort(free_vertices.begin(), free_vertices.end());
    }
    if (!free_vertices.empty() && o.smoothing_steps > 0) {
      std::vector<Vec3> next = D;
      const int nf = static_cast<int>(free_vertices.size());
      for (int step = 0; step < o.smoothing_steps; ++step) {
        tbb::parallel_for(tbb::blocked_range<int>(0, nf, kGrain), [&](const tbb::blocked_range<int>& r) {
          for (int i = r.begin(); i != r.end(); ++i) {
            const int v = free_vertices[i];
            Vec3 mean = Vec3::Zero();
            const int deg = topo.adj_offsets[v + 1] - topo.adj_offsets[v];
            for (int j = topo.adj_offsets[v]; j < topo.adj_offsets[v + 1]; ++j) mean += D[topo.adj[j]];
            if (deg > 0) mean /= deg;
            next[v] = (1 - o.smoothing_lambda) * D[v] + o.smoothing_lambda * mean;
          }
        });
        for (int v : free_vertices) D[v] = next[v];
      }
      for (int v : free_vertices)
        if (D[v].squaredNorm() > 0) {
          ever_smoothed[v] = 1;
          ++round.smoothed_vertices;
        }
    }

    // ---- 4c. Guard against garment self-intersections (exact, incremental:
    // only the faces using a moved vertex can gain or lose a pair). A pair
    // the round's move would create that involves a vertex the pushes did
    // not require to move is undone there: first that vertex's smoothing
    // (back to the spread field), then its spread; the pushed vertices keep
    // their moves (the body comes first; crossings they make are undone by
    // the lift above once clean). Each step reverts at least one vertex, so
    // it ends; reverting everything gives back the round's start for the
    // vertices concerned.
    tm.smoothing_ms += ms_since(t0);
    t0 = Clock::now();
    if (o.check_self_intersections) {
      std::vector<char> moving(n, 0);
      for (int v = 0; v < n; ++v) moving[v] = D[v].squaredNorm() > 0;
      MatrixX3dR X = V;
      for (int v = 0; v < n; ++v) X.row(v) = V.row(v) + D[v].transpose();
      std::vector<std::array<int, 2>> next =
          validate::self_intersecting_face_pairs_after_moving(current_with(X), garment_si_topology, pairs_now, moving);
      std::vector<char> guard_level(n, 0), carried(n, 0);
      std::vector<Vec3> D_checked = D;  // the displacement `next` was computed for
      for (int pass = 0;; ++pass) {
        std::vector<std::array<int, 2>> created;
        std::set_difference(next.begin(), next.end(), pairs_now.begin(), pairs_now.end(), std::back_inserter(created));
        if (created.empty()) break;
        if (pass >= kMaxGuardPasses || budget.exceeded()) {
          // What is left is counted as introduced (and undone once clean).
          ++round.guard_passes_cut;
          break;
        }
        std::set<int> smoothed_back, spread_back;
        // A pushed face through an unpushed one that lay farther from the body
        // in the template: that outer face is carried along the push, past
        // the pushed face's highest corner plus half the clearance (layers
        // keep their order), at most twice per vertex.
        std::map<int, Vec3> carry;
        for (const auto& pr : created) {
          auto pushed_face = [&](int f) {
            return has_req[garment.F(f, 0)] || has_req[garment.F(f, 1)] || has_req[garment.F(f, 2)];
          };
          auto face_ease = [&](int f) {
            return ease0[garment.F(f, 0)] + ease0[garment.F(f, 1)] + ease0[garment.F(f, 2)];
          };
          const bool p0 = pushed_face(pr[0]), p1 = pushed_face(pr[1]);
          if (p0 == p1) continue;
          const int inner = p0 ? pr[0] : pr[1], outer = p0 ? pr[1] : pr[0];
          if (face_ease(outer) <= face_ease(inner)) continue;
          Vec3 dir = Vec3::Zero();
          for (int k = 0; k < 3; ++k) dir += D[garment.F(inner, k)];
          if (dir.norm() == 0) continue;
          dir.normalize();
          double top = -std::numeric_limits<double>::infinity();
          for (int k = 0; k < 3; ++k) top = std::max(top, X.row(garment.F(inner, k)).dot(dir.transpose()));
          for (int k = 0; k < 3; ++k) {
            const int u = garment.F(outer, k);
            if (has_req[u] || carried[u] >= 2) continue;
            const double lift = top + 0.5 * c_min - X.row(u).dot(dir.transpose());
            if (lift > 0) {
              auto it_c = carry.find(u);
              const Vec3 d = lift * dir;
              if (it_c == carry.end() || d.squaredNorm() > it_c->second.squaredNorm()) carry[u] = d;
            }
          }
        }
        if (!carry.empty()) {
          for (const auto& [u, d] : carry) {
            const int c = topo.cluster_of[u];
            if (c < 0) {
              D[u] += d;
              ++carried[u];
            } else {
              for (int w : topo.clusters[c]) {
                D[w] += d;
                ++carried[w];
              }
            }
            guard_level[u] = 2;
          }
          round.guarded_vertices += static_cast<int>(carry.size());
          recheck_changed(D, D_checked, X, next);
          continue;
        }
        for (const auto& pr : created)
          for (int f : pr)
            for (int k = 0; k < 3; ++k) {
              const int v = garment.F(f, k);
              if (has_req[v] || guard_level[v] == 2) continue;
              if (guard_level[v] == 0 && D[v] != D_spread[v]) smoothed_back.insert(v);
              else if (D[v].squaredNorm() > 0) spread_back.insert(v);
            }
        // Each vertex only goes forward (moved, then smoothing undone, then
        // not moved), so the loop ends. Split-seam copies move as one: a
        // cluster is reverted only when none of it was pushed.
        auto revert = [&](int v, bool to_spread) {
          const int c = topo.cluster_of[v];
          const std::vector<int> one{v};
          const std::vector<int>& group = c < 0 ? one : topo.clusters[c];
          for (int u : group)
            if (has_req[u]) return false;
          for (int u : group) {
            D[u] = to_spread ? D_spread[u] : Vec3::Zero();
            guard_level[u] = static_cast<char>(std::max<int>(guard_level[u], to_spread ? 1 : 2));
          }
          return true;
        };
        int reverted = 0;
        if (!smoothed_back.empty())
          for (int v : smoothed_back) reverted += revert(v, true);
        else
          for (int v : spread_back) reverted += revert(v, false);
        round.guarded_vertices += reverted;
        if (reverted == 0) break;
        recheck_changed(D, D_checked, X, next);
      }
      pairs_now = std::move(next);
      tm.self_intersection_ms += ms_since(t0);
      t0 = Clock::now();
    }

    std::fill(needs_ray_test.begin(), needs_ray_test.end(), 0);
    for (int v = 0; v < n; ++v)
      if (D[v].squaredNorm() > 0) {
        V.row(v) += D[v].transpose();
        needs_ray_test[v] = 1;
      }
    tm.smoothing_ms += ms_since(t0);

    // ---- The judge.
    t0 = Clock::now();
    report = verifier.verify(B.V, V);
    tm.verify_ms += ms_since(t0);
    round.status = report.status;
    round.intersecting_pairs = static_cast<int>(report.intersecting_pairs.size());
    round.inside_vertices = static_cast<int>(report.inside_vertices.size());
    round.too_close_vertices = static_cast<int>(report.too_close_vertices.size());
    round.min_clearance = report.clearance.min;
    result.rounds.push_back(round);
    result.iterations = it;

    // Divergence: violations growing round after round well past the best
    // seen, or the garment's crossings with itself growing past what it
    // came with, mean the pushes feed on each other (a body whose parts
    // press into each other, a garment in other units). Stop and return
    // the best state instead of pushing on (docs/refit.md, "Stopping").
    const int violations = refit_violation_count(report);
    const std::size_t crossings = pairs_now.size();
    const bool decided = report.status != verify::FrameStatus::Undecided;
    if (report.status != verify::FrameStatus::Clean &&
        (violations < best_violations || (violations == best_violations && crossings < best_crossings))) {
      best_unclean = Snapshot{V, report, made_by_refit(), static_cast<int>(crossings), it, pairs_now};
      best_violations = violations;
      best_crossings = crossings;
    }
    growing_rounds = decided && violations > previous_violations ? growing_rounds + 1 : 0;
    previous_violations = violations;
    crossing_growth_rounds = crossings > previous_crossings ? crossing_growth_rounds + 1 : 0;
    previous_crossings = crossings;
    // Only before the first clean state and on a round that is not clean:
    // once clean, the rounds undo crossings (bounded above).
    const bool may_diverge = !best && report.status != verify::FrameStatus::Clean && decided;
    const bool violations_diverge =
        may_diverge && growing_rounds >= kDivergenceRounds && violations > 2 * best_violations + 20;
    const bool crossings_diverge = may_diverge && o.check_self_intersections &&
                                   crossing_growth_rounds >= kDivergenceRounds &&
                                   crossings > 10 * self_before.size() + kCrossingAllowance;
    if (violations_diverge || crossings_diverge) {
      result.diverged = true;
      result.stop_reason =
          "diverged in round " + std::to_string(it) + ": " +
          (violations_diverge ? std::to_string(violations) + " violations after " + std::to_string(growing_rounds) +
                                    " rounds of growth (the best round had " + std::to_string(best_violations) + ")"
                              : "the garment crosses itself at " + std::to_string(crossings) + " face pairs (it came with " +
                                    std::to_string(self_before.size()) + ")");
      break;
    }
  }

  // The final state, when clean and not yet weighed against the best clean
  // one (the loop ended right after the round that made it).
  if (report.status == verify::FrameStatus::Clean && !self_checked) {
    const std::vector<std::array<int, 2>> made =
        o.check_self_intersections ? made_by_refit() : std::vector<std::array<int, 2>>{};
    if (!best || made.size() < best->introduced.size())
      best = Snapshot{V, report, made, static_cast<int>(pairs_now.size()), result.iterations, pairs_now};
  }
  // Step 6 on the best clean state, when the rounds left crossings there:
  // each run starts from the last one kept (its passes stopped without a
  // gain; a new start measures again), at most kUntangleRuns.
  for (int run = 0; best && !best->introduced.empty() && o.check_self_intersections && o.untangle_passes > 0 &&
                    run < kUntangleRuns;
       ++run) {
    MatrixX3dR X = best->V;
    std::vector<std::array<int, 2>> pairs = best->pairs;
    verify::FrameReport verdict;
    std::vector<char> moved;
    if (!untangle(X, pairs, verdict, moved)) break;
    take(moved);
    std::vector<std::array<int, 2>> made = made_crossings(pairs, self_before);
    const int count = static_cast<int>(pairs.size());
    best = Snapshot{std::move(X), std::move(verdict), std::move(made), count, best->iterations, std::move(pairs)};
  }
  if (best) {
    // A clean state exists: the one with the fewest crossings the refit made
    // (rounds after it stay out of `rounds`).
    V = best->V;
    report = std::move(best->report);
    introduced = best->introduced;
    self_after_count = best->self_after;
    self_checked = true;
    result.rounds.resize(best->iterations);
    result.iterations = best->iterations;
    result.kept_round = best->iterations;
  } else if (best_unclean && best_violations < refit_violation_count(report)) {
    // Not clean: the round with the fewest violations, not the last (every
    // round stays in `rounds`, so the report shows how it went).
    V = best_unclean->V;
    report = std::move(best_unclean->report);
    introduced = best_unclean->introduced;
    self_after_count = best_unclean->self_after;
    self_checked = o.check_self_intersections;
    result.kept_round = best_unclean->iterations;
  } else {
    result.kept_round = result.iterations;
  }
  result.garment = garment;
  result.garment.V = V;
  result.garment.N.resize(0, 3);
  result.is_clean = report.status == verify::FrameStatus::Clean;
  result.inside_after = static_cast<int>(report.inside_vertices.size());
  result.moved_case_one = static_cast<int>(std::count(ever_case_one.begin(), ever_case_one.end(), 1));
  result.moved_case_two = static_cast<int>(std::count(ever_case_two.begin(), ever_case_two.end(), 1));
  result.moved_by_smoothing = static_cast<int>(std::count(ever_smoothed.begin(), ever_smoothed.end(), 1));
  result.moved_by_spread = static_cast<int>(std::count(ever_spread.begin(), ever_spread.end(), 1));
  result.moved_by_boost = static_cast<int>(std::count(ever_boosted.begin(), ever_boosted.end(), 1));
  result.untangling.moved_vertices = static_cast<int>(std::count(ever_untangled.begin(), ever_untangled.end(), 1));

  // ---- Self-intersections before and after (exact).
  if (o.check_self_intersections) {
    if (!self_checked) {
      t0 = Clock::now();
      const std::vector<std::array<int, 2>>& after = pairs_now;  // exact: kept up to date by step 4c
      introduced = made_crossings(after, self_before);
      result.self_intersections_after = static_cast<int>(after.size());
      tm.self_intersection_ms += ms_since(t0);
    } else {
      result.self_intersections_after = self_after_count;
    }
    result.self_intersections_before = static_cast<int>(self_before.size());
    result.introduced_self_intersections = introduced;
  }

  // Clean: say whether crossings it made remain, and why.
  if (result.is_clean) {
    const std::size_t left = result.introduced_self_intersections.size();
    std::string why = left == 0 ? "clean"
                      : self_rounds > 0
                          ? "clean; " + std::to_string(left) + " crossings the refit made in the garment remain after " +
                                std::to_string(std::min(self_rounds, o.max_self_intersection_rounds)) +
                                " rounds of undoing them (the clean state with the fewest is kept)"
                          : "clean; " + std::to_string(left) +
                                " crossings the refit made in the garment remain (no round was left to undo them)";
    if (result.budget_reached) why += "; " + result.stop_reason;
    result.stop_reason = why;
  }

  // ---- Ease after the refit, per region; boundary loop lengths.
  t0 = Clock::now();
  std::vector<double>& ease1 = result.fitted_ease;
  ease1 = report.clearance.per_vertex;
  if (static_cast<int>(ease1.size()) != n) {  // verdict without distances (Undecided): measure here
    ease1.assign(n, 0);
    for (int v = 0; v < n; ++v) ease1[v] = scene_b.closest_point(row(V, v)).distance;
  }
  for (const verify::InsideVertex& iv : report.inside_vertices) ease1[iv.vertex] = -std::abs(ease1[iv.vertex]);
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  result.ease_regions.push_back(region_stats("all", all, ease0, ease1));
  std::vector<std::vector<int>> by_class(4);
  for (int v = 0; v < n; ++v) by_class[ease_class(ease0[v])].push_back(v);
  for (int c = 0; c < 4; ++c)
    if (!by_class[c].empty()) result.ease_regions.push_back(region_stats(kClassNames[c], by_class[c], ease0, ease1));
  if (garment.has_groups()) {
    for (int g = 0; g < static_cast<int>(garment.group_names.size()); ++g) {
      std::vector<int> vs;
      std::vector<std::vector<int>> cls(4);
      for (int v = 0; v < n; ++v)
        if (topo.vertex_group[v] == g) {
          vs.push_back(v);
          cls[ease_class(ease0[v])].push_back(v);
        }
      if (vs.empty()) continue;
      result.ease_regions.push_back(region_stats(garment.group_names[g], vs, ease0, ease1));
      for (int c = 0; c < 4; ++c)
        if (!cls[c].empty())
          result.ease_regions.push_back(
              region_stats(garment.group_names[g] + "/" + kClassNames[c], cls[c], ease0, ease1));
    }
  }
  {
    validate::MeshAnalysisOptions topo_only;
    topo_only.check_self_intersections = false;
    const validate::MeshReport gr = validate::analyse_mesh(garment, topo_only);
    result.boundary_length_ratio_min = std::numeric_limits<double>::infinity();
    result.boundary_length_ratio_max = 0;
    for (const auto& loop : gr.boundary_loops) {
      RefitResult::Opening opening;
      opening.vertices = static_cast<int>(loop.size());
      opening.length_global = loop_length(V_global, loop);
      opening.length_after = loop_length(V, loop);
      // A loop of length 0 after the global adjustment has no ratio: NaN, beyond any tolerance.
      opening.ratio = opening.length_global > 0 ? opening.length_after / opening.length_global
                                                : std::numeric_limits<double>::quiet_NaN();
      for (int v : loop) {
        opening.centroid += V.row(v).transpose();
        opening.inside_after_global += inside_global[v];
      }
      opening.centroid /= std::max<double>(1.0, static_cast<double>(loop.size()));
      result.boundary_length_ratio_min = std::min(result.boundary_length_ratio_min, opening.ratio);
      result.boundary_length_ratio_max = std::max(result.boundary_length_ratio_max, opening.ratio);
      result.openings.push_back(opening);
    }
    if (gr.boundary_loops.empty()) result.boundary_length_ratio_min = result.boundary_length_ratio_max = 1;
  }
  judge_against_input(result, o.opening_tolerance);
  tm.ease_ms = ms_since(t0);
  result.verdict = std::move(report);
  tm.total_ms = ms_since(t_total);
  return result;
}

// Better for a user: clean before not clean, then fewer crossings made by
// the refit, then fewer violations.
bool better_refit(const RefitResult& a, const RefitResult& b) {
  if (a.is_clean != b.is_clean) return a.is_clean;
  if (a.introduced_self_intersections.size() != b.introduced_self_intersections.size())
    return a.introduced_self_intersections.size() < b.introduced_self_intersections.size();
  return refit_violation_count(a.verdict) < refit_violation_count(b.verdict);
}

}  // namespace

// Two ways with step 6 between the rounds (docs/refit.md, "Undoing
// crossings"): keeping every gain reaches no crossings on more garments
// (the sleeve and side panel of a crease, which the lift alone cannot
// part), but a partial gain kept can send the lift rounds where they no
// longer clear what they cleared before. So the first way keeps every gain
// and, only when crossings the refit made remain, the second keeps only
// complete untanglings and the better result is returned. The second way's
// rounds go as they go without step 6 until an untangling clears
// everything, and step 6 after the rounds only lowers the count, so the
// result never has more crossings made by the refit than the refit without
// step 6 (untangle_passes = 0) when that one is clean: the first way is
// clean then too (both go the same way up to the first clean state, and a
// clean state once reached is kept). Without a time budget; both ways are
// deterministic.
RefitResult refit_garment(const TriangleMesh& template_body, const TriangleMesh& body, const TriangleMesh& garment,
                          const RefitOptions& o) {
  RefitResult first = refit_one_way(template_body, body, garment, o, UntangleBetweenRounds::any_gain);
  // Not clean, no clean state was reached, so step 6 never ran and the
  // second way would repeat the first. With a time budget, the second way
  // gets what the first left, if that is at least as much as it took.
  const double first_s = first.timings.total_ms / 1000;
  if (o.untangle_passes == 0 || !o.check_self_intersections || !first.is_clean ||
      first.introduced_self_intersections.empty() || first.budget_reached ||
      (o.time_budget_s > 0 && o.time_budget_s - first_s < first_s))
    return first;
  RefitOptions o_second = o;
  if (o.time_budget_s > 0) o_second.time_budget_s = o.time_budget_s - first_s;
  RefitResult second = refit_one_way(template_body, body, garment, o_second, UntangleBetweenRounds::complete_only);
  const double both_ms = first.timings.total_ms + second.timings.total_ms;
  RefitResult& kept = better_refit(second, first) ? second : first;
  kept.untangling.second_way_run = true;
  kept.untangling.second_way_kept = &kept == &second;
  kept.timings.total_ms = both_ms;
  return std::move(kept);
}

}  // namespace tryon::refit
