#include "tryon/verify/continuous_verifier.h"

#include "tryon/core/box_grid.h"
#include "tryon/core/errors.h"
#include "tryon/core/timing.h"

#include <CGAL/Interval_nt.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <map>
#include <tuple>

namespace tryon::verify {

const char* to_string(IntervalStatus s) {
  switch (s) {
    case IntervalStatus::Clean: return "clean";
    case IntervalStatus::Penetrating: return "penetrating";
    case IntervalStatus::Undecided: return "undecided";
  }
  return "?";
}

namespace {

// The edges of a mesh, each once (a < b), and the three edge ids of each face
// (edge k joins corners k and k + 1).
struct EdgeList {
  std::vector<std::array<int, 2>> edges;
  std::vector<std::array<int, 3>> of_face;
};

EdgeList edge_list(const MatrixX3iR& F) {
  EdgeList e;
  std::map<std::array<int, 2>, int> id;
  e.of_face.resize(static_cast<std::size_t>(F.rows()));
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      const std::array<int, 2> key{std::min(a, b), std::max(a, b)};
      const auto [it, fresh] = id.emplace(key, static_cast<int>(e.edges.size()));
      if (fresh) e.edges.push_back(key);
      e.of_face[f][k] = it->second;
    }
  return e;
}

Box3 point_box(const MatrixX3dR& V0, const MatrixX3dR& V1, int v) {
  const Eigen::Array3d a = V0.row(v).transpose().array(), b = V1.row(v).transpose().array();
  return {a.min(b), a.max(b)};
}

Box3 swept_box(const MatrixX3dR& V0, const MatrixX3dR& V1, const int* corners, int n) {
  Box3 box = point_box(V0, V1, corners[0]);
  for (int i = 1; i < n; ++i) box = box_union(box, point_box(V0, V1, corners[i]));
  return box;
}

// A fixed axis n separates the two moving triangles for all t in [0, 1] when
// every projection of one at both ends lies below every projection of the
// other at both ends (each point's projection is linear in t, and a
// triangle's points are convex combinations of its corners). Projections in
// interval arithmetic: a separation is declared only when rounding cannot
// undo it. The axes: each face's normal at each end.
using Interval = CGAL::Interval_nt_advanced;

struct MovingTriangle {
  Eigen::Vector3d at[2][3];  // [end][corner]
};

bool separated_along(const Eigen::Vector3d& n, const MovingTriangle& a, const MovingTriangle& b) {
  double a_lo = std::numeric_limits<double>::infinity(), a_hi = -a_lo, b_lo = a_lo, b_hi = -a_lo;
  for (int e = 0; e < 2; ++e)
    for (int c = 0; c < 3; ++c) {
      const Interval pa = Interval(n(0)) * a.at[e][c](0) + Interval(n(1)) * a.at[e][c](1) + Interval(n(2)) * a.at[e][c](2);
      const Interval pb = Interval(n(0)) * b.at[e][c](0) + Interval(n(1)) * b.at[e][c](1) + Interval(n(2)) * b.at[e][c](2);
      a_lo = std::min(a_lo, pa.inf()), a_hi = std::max(a_hi, pa.sup());
      b_lo = std::min(b_lo, pb.inf()), b_hi = std::max(b_hi, pb.sup());
    }
  return a_hi < b_lo || b_hi < a_lo;
}

bool separated_throughout(const MovingTriangle& a, const MovingTriangle& b) {
  for (const MovingTriangle* t : {&a, &b})
    for (int e = 0; e < 2; ++e) {
      const Eigen::Vector3d n = (t->at[e][1] - t->at[e][0]).cross(t->at[e][2] - t->at[e][0]);
      if (n.squaredNorm() > 0 && separated_along(n, a, b)) return true;
    }
  return false;
}

MovingTriangle moving_triangle(const MatrixX3dR& V0, const MatrixX3dR& V1, const MatrixX3iR& F, int f) {
  MovingTriangle t;
  for (int c = 0; c < 3; ++c) {
    t.at[0][c] = V0.row(F(f, c)).transpose();
    t.at[1][c] = V1.row(F(f, c)).transpose();
  }
  return t;
}

// One primitive query: kind 0 garment vertex-body face, 1 body vertex-garment
// face, 2 garment edge-body edge; (a, b) the two element ids.
struct Primitive {
  int kind, a, b;
  bool operator<(const Primitive& o) const { return std::tie(kind, a, b) < std::tie(o.kind, o.a, o.b); }
  bool operator==(const Primitive& o) const { return kind == o.kind && a == o.a && b == o.b; }
};

}  // namespace

struct ContinuousVerifier::Impl {
  ContinuousOptions options;
  MatrixX3iR body_F, garment_F;
  int body_vertices = 0, garment_vertices = 0;
  EdgeList body_edges, garment_edges;
};

ContinuousVerifier::ContinuousVerifier(const TriangleMesh& body, const TriangleMesh& garment,
                                       const ContinuousOptions& options)
    : impl_(std::make_unique<Impl>()) {
  check_mesh(body, "body");
  check_mesh(garment, "garment");
  if (!(options.ccd.distance_tolerance > 0) || !std::isfinite(options.ccd.distance_tolerance))
    throw InvalidInput("continuous check: the distance tolerance must be finite and > 0");
  if (!(options.ccd.time_resolution > 0 && options.ccd.time_resolution <= 1))
    throw InvalidInput("continuous check: the time resolution must be in (0, 1]");
  if (options.ccd.max_boxes < 1) throw InvalidInput("continuous check: the box budget must be at least 1");
  impl_->options = options;
  impl_->body_F = body.F;
  impl_->garment_F = garment.F;
  impl_->body_vertices = body.num_vertices();
  impl_->garment_vertices = garment.num_vertices();
  impl_->body_edges = edge_list(body.F);
  impl_->garment_edges = edge_list(garment.F);
}

ContinuousVerifier::~ContinuousVerifier() = default;

IntervalReport ContinuousVerifier::verify(const MatrixX3dR& B0, const MatrixX3dR& G0, const MatrixX3dR& B1,
                                          const MatrixX3dR& G1, FrameStatus first_frame) const {
  const auto t_start = Clock::now();
  const Impl& s = *impl_;
  IntervalReport r;
  auto finish = [&](IntervalStatus status, const std::string& why) {
    r.status = status;
    r.reason = why;
    r.timings.total_ms = ms_since(t_start);
    return r;
  };
  for (const auto& [V, n, what] : {std::tuple<const MatrixX3dR&, int, const char*>{B0, s.body_vertices, "body at the start"},
                                   {B1, s.body_vertices, "body at the end"},
                                   {G0, s.garment_vertices, "garment at the start"},
                                   {G1, s.garment_vertices, "garment at the end"}}) {
    if (V.rows() != n)
      return finish(IntervalStatus::Undecided, std::string(what) + " has " + std::to_string(V.rows()) +
                                                   " vertices, expected " + std::to_string(n));
    if (!V.allFinite()) return finish(IntervalStatus::Undecided, std::string(what) + " has non-finite coordinates");
  }
  if (first_frame == FrameStatus::Undecided)
    return finish(IntervalStatus::Undecided, "the interval's first frame is undecided: no proof starts from it");
  if (first_frame == FrameStatus::Penetrating)
    return finish(IntervalStatus::Penetrating, "the interval's first frame penetrates");

  // Broad phase: swept boxes, then a fixed separating axis per face pair.
  const auto t_broad = Clock::now();
  const int nb = static_cast<int>(s.body_F.rows()), ng = static_cast<int>(s.garment_F.rows());
  std::vector<Box3> body_boxes(nb);
  tbb::parallel_for(0, nb, [&](int f) { body_boxes[f] = swept_box(B0, B1, s.body_F.row(f).data(), 3); });
  const BoxGrid grid(std::move(body_boxes));
  std::vector<std::vector<Primitive>> per_face(ng);
  std::vector<long> candidates(ng, 0), separated(ng, 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, ng, 16), [&](const tbb::blocked_range<int>& range) {
    std::vector<int> hits;
    for (int g = range.begin(); g != range.end(); ++g) {
      grid.overlapping(swept_box(G0, G1, s.garment_F.row(g).data(), 3), hits);  // in the grid's rounding mode
      if (hits.empty()) continue;
      CGAL::Protect_FPU_rounding<true> upward;  // for the interval projections
      const MovingTriangle tg = moving_triangle(G0, G1, s.garment_F, g);
      for (int b : hits) {
        ++candidates[g];
        if (separated_throughout(tg, moving_triangle(B0, B1, s.body_F, b))) {
          ++separated[g];
          continue;
        }
        std::vector<Primitive>& out = per_face[g];
        for (int k = 0; k < 3; ++k) {
          out.push_back({0, s.garment_F(g, k), b});
          out.push_back({1, s.body_F(b, k), g});
          for (int j = 0; j < 3; ++j) out.push_back({2, s.garment_edges.of_face[g][k], s.body_edges.of_face[b][j]});
        }
      }
    }
  });
  std::vector<Primitive> queries;
  for (int g = 0; g < ng; ++g) {
    r.candidate_face_pairs += candidates[g];
    r.separated_face_pairs += separated[g];
    queries.insert(queries.end(), per_face[g].begin(), per_face[g].end());
  }
  std::sort(queries.begin(), queries.end());
  queries.erase(std::unique(queries.begin(), queries.end()), queries.end());
  r.primitive_queries = static_cast<long>(queries.size());
  r.decided_by_broad_phase = queries.empty();
  r.timings.broad_ms = ms_since(t_broad);

  // Narrow phase: every query, in parallel; the answers in query order.
  const auto t_narrow = Clock::now();
  std::vector<CcdResult> answers(queries.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, queries.size(), 64), [&](const auto& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const Primitive& p = queries[i];
      CcdCorners at0, at1;
      auto set = [&](int slot, const MatrixX3dR& V0, const MatrixX3dR& V1, int v) {
        at0[slot] = V0.row(v).transpose();
        at1[slot] = V1.row(v).transpose();
      };
      if (p.kind == 0 || p.kind == 1) {
        const bool garment_vertex = p.kind == 0;
        const MatrixX3dR &P0 = garment_vertex ? G0 : B0, &P1 = garment_vertex ? G1 : B1;
        const MatrixX3dR &T0 = garment_vertex ? B0 : G0, &T1 = garment_vertex ? B1 : G1;
        const MatrixX3iR& F = garment_vertex ? s.body_F : s.garment_F;
        set(0, P0, P1, p.a);
        for (int c = 0; c < 3; ++c) set(c + 1, T0, T1, F(p.b, c));
        answers[i] = vertex_face_ccd(at0, at1, s.options.ccd);
      } else {
        const std::array<int, 2>& eg = s.garment_edges.edges[p.a];
        const std::array<int, 2>& eb = s.body_edges.edges[p.b];
        set(0, G0, G1, eg[0]);
        set(1, G0, G1, eg[1]);
        set(2, B0, B1, eb[0]);
        set(3, B0, B1, eb[1]);
        answers[i] = edge_edge_ccd(at0, at1, s.options.ccd);
      }
    }
  });
  r.timings.narrow_ms = ms_since(t_narrow);

  // The first contact: the earliest proven near-contact (t_hi), ties by
  // query order; no exact contact anywhere before the smallest t_lo.
  std::size_t first = queries.size();
  double t_lo = 1;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const CcdResult& a = answers[i];
    r.boxes += a.boxes;
    r.unresolved_queries += a.outcome == CcdOutcome::Unresolved;
    r.queries_past_first_box += a.boxes > 1 || a.outcome != CcdOutcome::Separate;
    if (a.outcome != CcdOutcome::Contact) continue;
    ++r.contact_queries;
    t_lo = std::min(t_lo, a.t_lo);
    if (first == queries.size() || a.t_hi < answers[first].t_hi) first = i;
  }
  if (first == queries.size()) {
    if (r.unresolved_queries > 0)
      return finish(IntervalStatus::Undecided, std::to_string(r.unresolved_queries) +
                                                   " contact queries exceeded their box budget (no proof either way)");
    return finish(IntervalStatus::Clean, "");
  }
  const Primitive& p = queries[first];
  const CcdResult& a = answers[first];
  IntervalContact c;
  c.t_lo = t_lo;
  c.t_hi = a.t_hi;
  c.distance_bound = a.distance_bound;
  auto at = [](const MatrixX3dR& V0, const MatrixX3dR& V1, int v, double t) -> Eigen::Vector3d {
    return (V0.row(v) + t * (V1.row(v) - V0.row(v))).transpose();
  };
  if (p.kind == 0) {
    c.kind = "garment vertex-body face";
    c.garment_vertex = p.a;
    c.body_face = p.b;
    c.position = at(G0, G1, p.a, a.t_hi);
  } else if (p.kind == 1) {
    c.kind = "body vertex-garment face";
    c.body_vertex = p.a;
    c.garment_face = p.b;
    const Eigen::Vector3d x = at(G0, G1, s.garment_F(p.b, 0), a.t_hi), y = at(G0, G1, s.garment_F(p.b, 1), a.t_hi),
                          z = at(G0, G1, s.garment_F(p.b, 2), a.t_hi);
    c.position = x + a.u * (y - x) + a.v * (z - x);
  } else {
    c.kind = "edge-edge";
    c.garment_edge = s.garment_edges.edges[p.a];
    c.body_edge = s.body_edges.edges[p.b];
    const Eigen::Vector3d x = at(G0, G1, c.garment_edge[0], a.t_hi), y = at(G0, G1, c.garment_edge[1], a.t_hi);
    c.position = x + a.u * (y - x);
  }
  r.contact = c;
  return finish(IntervalStatus::Penetrating, "");
}

}  // namespace tryon::verify
