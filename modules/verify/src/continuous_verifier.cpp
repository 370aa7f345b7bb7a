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

// A mesh's faces, its edges (each once, a < b), the three edge ids of each
// face (edge k joins corners k and k + 1), and the owner of each vertex and
// edge: the first face that has it. A query between an element and a face
// (or edge) of the other mesh is made only from the face pair of its owner,
// so each is made once, without collecting and sorting them: an element is a
// part of its owner, so if it meets the other at some time, the owner does,
// and that pair survives the broad phase.
struct FaceTopology {
  MatrixX3iR F;
  std::vector<std::array<int, 2>> edges;
  std::vector<std::array<int, 3>> edges_of_face;
  std::vector<int> vertex_owner, edge_owner;
};

FaceTopology face_topology(const TriangleMesh& mesh) {
  FaceTopology t;
  t.F = mesh.F;
  t.vertex_owner.assign(static_cast<std::size_t>(mesh.num_vertices()), -1);
  std::map<std::array<int, 2>, int> id;
  t.edges_of_face.resize(static_cast<std::size_t>(mesh.num_faces()));
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      if (t.vertex_owner[a] < 0) t.vertex_owner[a] = f;
      const std::array<int, 2> key{std::min(a, b), std::max(a, b)};
      const auto [it, fresh] = id.emplace(key, static_cast<int>(t.edges.size()));
      if (fresh) {
        t.edges.push_back(key);
        t.edge_owner.push_back(f);
      }
      t.edges_of_face[f][k] = it->second;
    }
  return t;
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
// triangle's points are convex combinations of its corners). The axes: each
// face's normal at each end. A separation is declared only when rounding
// cannot undo it: projections in doubles carry at most gamma_3 sum|n_i x_i|
// <= 3.34e-16 |n|_inf |x|_1 of error each (Higham, "Accuracy and Stability
// of Numerical Algorithms", 3.1), so a gap larger than twice the bound E is
// real; outside the range where that bound holds (underflow, overflow) the
// projections are intervals with directed rounding.
using Interval = CGAL::Interval_nt_advanced;

struct MovingTriangle {
  Eigen::Vector3d at[2][3];  // [end][corner]
};

// Projections of all six positions: [lo, hi] of each triangle.
template <class Project>
void projection_ranges(const MovingTriangle& a, const MovingTriangle& b, const Project& project, double& a_lo,
                       double& a_hi, double& b_lo, double& b_hi) {
  a_lo = b_lo = std::numeric_limits<double>::infinity();
  a_hi = b_hi = -a_lo;
  for (int e = 0; e < 2; ++e)
    for (int c = 0; c < 3; ++c) {
      double lo, hi;
      project(a.at[e][c], lo, hi);
      a_lo = std::min(a_lo, lo), a_hi = std::max(a_hi, hi);
      project(b.at[e][c], lo, hi);
      b_lo = std::min(b_lo, lo), b_hi = std::max(b_hi, hi);
    }
}

bool separated_along(const Eigen::Vector3d& n, const MovingTriangle& a, const MovingTriangle& b, double max_l1) {
  double a_lo, a_hi, b_lo, b_hi;
  const double scale = n.cwiseAbs().maxCoeff() * max_l1;
  if (scale > 1e-250 && scale < 1e250) {
    const double E = 4e-16 * scale;  // >= gamma_3 |n|_inf |x|_1 for every position
    projection_ranges(a, b, [&](const Eigen::Vector3d& x, double& lo, double& hi) { lo = hi = n.dot(x); }, a_lo, a_hi,
                      b_lo, b_hi);
    // The computed differences are within a relative 2^-53 of the exact ones.
    return b_lo - a_hi > 4 * E || a_lo - b_hi > 4 * E;
  }
  CGAL::Protect_FPU_rounding<true> upward;
  projection_ranges(a, b,
                    [&](const Eigen::Vector3d& x, double& lo, double& hi) {
                      const Interval p = Interval(n(0)) * x(0) + Interval(n(1)) * x(1) + Interval(n(2)) * x(2);
                      lo = p.inf(), hi = p.sup();
                    },
                    a_lo, a_hi, b_lo, b_hi);
  return a_hi < b_lo || b_hi < a_lo;
}

bool separated_throughout(const MovingTriangle& a, const MovingTriangle& b) {
  double max_l1 = 0;
  for (const MovingTriangle* t : {&a, &b})
    for (int e = 0; e < 2; ++e)
      for (int c = 0; c < 3; ++c) max_l1 = std::max(max_l1, t->at[e][c].lpNorm<1>());
  for (const MovingTriangle* t : {&a, &b})
    for (int e = 0; e < 2; ++e) {
      const Eigen::Vector3d n = (t->at[e][1] - t->at[e][0]).cross(t->at[e][2] - t->at[e][0]);
      if (n.squaredNorm() > 0 && separated_along(n, a, b, max_l1)) return true;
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
};

Box3 edge_box(const MatrixX3dR& V0, const MatrixX3dR& V1, const std::array<int, 2>& e) {
  return swept_box(V0, V1, e.data(), 2);
}

// The queries of a face pair (g, b) that survived the broad phase, each
// only from its owner's pair, and only if its own swept boxes overlap.
void add_queries(const FaceTopology& garment, const FaceTopology& body, int g, int b, const Box3& garment_box,
                 const Box3& body_box, const MatrixX3dR& G0, const MatrixX3dR& G1, const MatrixX3dR& B0,
                 const MatrixX3dR& B1, std::vector<Primitive>& out) {
  for (int k = 0; k < 3; ++k) {
    const int v = garment.F(g, k), u = body.F(b, k);
    if (garment.vertex_owner[v] == g && boxes_overlap(point_box(G0, G1, v), body_box)) out.push_back({0, v, b});
    if (body.vertex_owner[u] == b && boxes_overlap(point_box(B0, B1, u), garment_box)) out.push_back({1, u, g});
  }
  for (int k = 0; k < 3; ++k) {
    const int eg = garment.edges_of_face[g][k];
    if (garment.edge_owner[eg] != g) continue;
    const Box3 box_g = edge_box(G0, G1, garment.edges[eg]);
    for (int j = 0; j < 3; ++j) {
      const int eb = body.edges_of_face[b][j];
      if (body.edge_owner[eb] == b && boxes_overlap(box_g, edge_box(B0, B1, body.edges[eb]))) out.push_back({2, eg, eb});
    }
  }
}

}  // namespace

struct ContinuousVerifier::Impl {
  ContinuousOptions options;
  FaceTopology body, garment;
  int body_vertices = 0, garment_vertices = 0;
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
  impl_->body = face_topology(body);
  impl_->garment = face_topology(garment);
  impl_->body_vertices = body.num_vertices();
  impl_->garment_vertices = garment.num_vertices();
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
  const int nb = static_cast<int>(s.body.F.rows()), ng = static_cast<int>(s.garment.F.rows());
  std::vector<Box3> body_boxes(nb);
  tbb::parallel_for(0, nb, [&](int f) { body_boxes[f] = swept_box(B0, B1, s.body.F.row(f).data(), 3); });
  const BoxGrid grid(body_boxes);
  std::vector<std::vector<Primitive>> per_face(ng);
  std::vector<long> candidates(ng, 0), separated(ng, 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, ng, 16), [&](const tbb::blocked_range<int>& range) {
    std::vector<int> hits;
    for (int g = range.begin(); g != range.end(); ++g) {
      const Box3 garment_box = swept_box(G0, G1, s.garment.F.row(g).data(), 3);
      grid.overlapping(garment_box, hits);  // in the grid's rounding mode
      if (hits.empty()) continue;
      const MovingTriangle tg = moving_triangle(G0, G1, s.garment.F, g);
      for (int b : hits) {
        ++candidates[g];
        if (separated_throughout(tg, moving_triangle(B0, B1, s.body.F, b))) {
          ++separated[g];
          continue;
        }
        add_queries(s.garment, s.body, g, b, garment_box, body_boxes[b], G0, G1, B0, B1, per_face[g]);
      }
    }
  });
  std::vector<Primitive> queries;  // in garment face order: deterministic
  for (int g = 0; g < ng; ++g) {
    r.candidate_face_pairs += candidates[g];
    r.separated_face_pairs += separated[g];
    queries.insert(queries.end(), per_face[g].begin(), per_face[g].end());
  }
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
        const MatrixX3iR& F = garment_vertex ? s.body.F : s.garment.F;
        set(0, P0, P1, p.a);
        for (int c = 0; c < 3; ++c) set(c + 1, T0, T1, F(p.b, c));
        answers[i] = vertex_face_ccd(at0, at1, s.options.ccd);
      } else {
        const std::array<int, 2>& eg = s.garment.edges[p.a];
        const std::array<int, 2>& eb = s.body.edges[p.b];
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
    const Eigen::Vector3d x = at(G0, G1, s.garment.F(p.b, 0), a.t_hi), y = at(G0, G1, s.garment.F(p.b, 1), a.t_hi),
                          z = at(G0, G1, s.garment.F(p.b, 2), a.t_hi);
    c.position = x + a.u * (y - x) + a.v * (z - x);
  } else {
    c.kind = "edge-edge";
    c.garment_edge = s.garment.edges[p.a];
    c.body_edge = s.body.edges[p.b];
    const Eigen::Vector3d x = at(G0, G1, c.garment_edge[0], a.t_hi), y = at(G0, G1, c.garment_edge[1], a.t_hi);
    c.position = x + a.u * (y - x);
  }
  r.contact = c;
  return finish(IntervalStatus::Penetrating, "");
}

}  // namespace tryon::verify
