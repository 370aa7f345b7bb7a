#include "tryon/verify/continuous_verifier.h"

#include "face_box_tree.h"

#include "tryon/core/errors.h"
#include "tryon/core/timing.h"

#include <CGAL/Interval_nt.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/scalable_allocator.h>

#include <algorithm>
#include <map>
#include <optional>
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

// A fixed axis n separates two moving triangles for all t in [0, 1] when,
// at each end, every corner of one projects below every corner of the other
// (the same one below at both ends). For a corner pair (i, j) the gap
// n.(b_j(t) - a_i(t)) is linear in t, so positive at both ends means positive
// throughout; a triangle's points at time t are convex combinations of its
// corners at time t. Unlike a test of both ends' ranges together, a motion
// the two share (the garment following the skin) does not spoil it. The
// axes: the three coordinate axes (exact: on the per-end boxes) and each
// face's normal at each end. A separation along a normal is declared only
// when rounding cannot undo it: projections in doubles carry at most
// gamma_3 sum|n_i x_i| <= 3.34e-16 |n|_inf |x|_1 of error each (Higham,
// "Accuracy and Stability of Numerical Algorithms", 3.1), so a gap larger
// than twice the bound E is real; outside the range where that bound holds
// (underflow, overflow) the projections are intervals with directed rounding.
using Interval = CGAL::Interval_nt_advanced;

// A face at the interval's two ends, with what the fixed-axis tests need of
// it, computed once per interval.
struct MovingFace {
  Eigen::Vector3d at[2][3];  // [end][corner]
  internal::EndBoxes box;    // of the corners at each end
  Eigen::Vector3d normal[2];  // at each end (rounded: any fixed axis serves)
  double own[2][2][2];        // [normal's end][end][lo, hi]: own corners projected on normal[normal's end]
  double max_l1 = 0;          // largest |x|_1 of its corners
};

MovingFace moving_face(const MatrixX3dR& V0, const MatrixX3dR& V1, const MatrixX3iR& F, int f) {
  MovingFace m;
  for (int c = 0; c < 3; ++c) {
    m.at[0][c] = V0.row(F(f, c)).transpose();
    m.at[1][c] = V1.row(F(f, c)).transpose();
  }
  for (int e = 0; e < 2; ++e) {
    m.box.at[e].lo = m.at[e][0].array().min(m.at[e][1].array()).min(m.at[e][2].array());
    m.box.at[e].hi = m.at[e][0].array().max(m.at[e][1].array()).max(m.at[e][2].array());
    m.normal[e] = (m.at[e][1] - m.at[e][0]).cross(m.at[e][2] - m.at[e][0]);
    for (int c = 0; c < 3; ++c) m.max_l1 = std::max(m.max_l1, m.at[e][c].lpNorm<1>());
  }
  for (int ne = 0; ne < 2; ++ne)
    for (int e = 0; e < 2; ++e) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (int c = 0; c < 3; ++c) {
        const double p = m.normal[ne].dot(m.at[e][c]);
        lo = std::min(lo, p), hi = std::max(hi, p);
      }
      m.own[ne][e][0] = lo, m.own[ne][e][1] = hi;
    }
  return m;
}

// The projections of `other`'s corners on n, per end: [end][lo, hi].
void project_corners(const Eigen::Vector3d& n, const MovingFace& other, double (&range)[2][2]) {
  for (int e = 0; e < 2; ++e) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int c = 0; c < 3; ++c) {
      const double p = n.dot(other.at[e][c]);
      lo = std::min(lo, p), hi = std::max(hi, p);
    }
    range[e][0] = lo, range[e][1] = hi;
  }
}

bool apart_at_both_ends(const double (&a)[2][2], const double (&b)[2][2], double margin) {
  return (b[0][0] - a[0][1] > margin && b[1][0] - a[1][1] > margin) ||
         (a[0][0] - b[0][1] > margin && a[1][0] - b[1][1] > margin);
}

// The same test with every projection an interval (upward rounding).
bool apart_along_in_intervals(const Eigen::Vector3d& n, const MovingFace& a, const MovingFace& b) {
  CGAL::Protect_FPU_rounding<true> upward;
  auto project = [&](const MovingFace& face, double (&range)[2][2]) {
    for (int e = 0; e < 2; ++e) {
      range[e][0] = std::numeric_limits<double>::infinity();
      range[e][1] = -range[e][0];
      for (int c = 0; c < 3; ++c) {
        const Eigen::Vector3d& x = face.at[e][c];
        const Interval p = Interval(n(0)) * x(0) + Interval(n(1)) * x(1) + Interval(n(2)) * x(2);
        range[e][0] = std::min(range[e][0], p.inf()), range[e][1] = std::max(range[e][1], p.sup());
      }
    }
  };
  double ra[2][2], rb[2][2];
  project(a, ra);
  project(b, rb);
  return apart_at_both_ends(ra, rb, 0);
}

// Apart along `axis`'s normal at end ne throughout the interval.
bool apart_along_normal(const MovingFace& axis, int ne, const MovingFace& other, double max_l1) {
  const Eigen::Vector3d& n = axis.normal[ne];
  const double scale = n.cwiseAbs().maxCoeff() * max_l1;
  if (!(scale > 0)) return false;  // a degenerate face has no normal
  if (scale < 1e-250 || scale > 1e250) return apart_along_in_intervals(n, axis, other);
  const double E = 4e-16 * scale;  // >= gamma_3 |n|_inf |x|_1 for every position
  double mine[2][2], theirs[2][2];
  for (int e = 0; e < 2; ++e) mine[e][0] = axis.own[ne][e][0], mine[e][1] = axis.own[ne][e][1];
  project_corners(n, other, theirs);
  // The computed differences are within a relative 2^-53 of the exact ones.
  return apart_at_both_ends(mine, theirs, 4 * E);
}

// Apart along one of the faces' normals (the coordinate axes are the box
// tests' before).
bool separated_throughout(const MovingFace& a, const MovingFace& b) {
  const double max_l1 = std::max(a.max_l1, b.max_l1);
  for (const auto& [axis, other] : {std::pair<const MovingFace*, const MovingFace*>{&b, &a}, {&a, &b}})
    for (int ne = 0; ne < 2; ++ne)
      if (apart_along_normal(*axis, ne, *other, max_l1)) return true;
  return false;
}

// One primitive query: kind 0 garment vertex-body face, 1 body vertex-garment
// face, 2 garment edge-body edge; (a, b) the two element ids.
struct Primitive {
  int kind, a, b;
};

internal::EndBoxes point_boxes(const MatrixX3dR& V0, const MatrixX3dR& V1, int v) {
  const Eigen::Array3d a = V0.row(v).transpose().array(), b = V1.row(v).transpose().array();
  return {{{a, a}, {b, b}}};
}

internal::EndBoxes edge_boxes(const MatrixX3dR& V0, const MatrixX3dR& V1, const std::array<int, 2>& e) {
  return internal::end_boxes_union(point_boxes(V0, V1, e[0]), point_boxes(V0, V1, e[1]));
}

// The queries of a face pair (g, b) that survived the broad phase, each
// only from its owner's pair, and only if its elements are not apart on a
// coordinate axis at both ends.
void add_queries(const FaceTopology& garment, const FaceTopology& body, int g, int b, const MovingFace& garment_face,
                 const MovingFace& body_face, const MatrixX3dR& G0, const MatrixX3dR& G1, const MatrixX3dR& B0,
                 const MatrixX3dR& B1, std::vector<Primitive>& out) {
  for (int k = 0; k < 3; ++k) {
    const int v = garment.F(g, k), u = body.F(b, k);
    if (garment.vertex_owner[v] == g && !internal::apart_on_a_coordinate(point_boxes(G0, G1, v), body_face.box))
      out.push_back({0, v, b});
    if (body.vertex_owner[u] == b && !internal::apart_on_a_coordinate(point_boxes(B0, B1, u), garment_face.box))
      out.push_back({1, u, g});
  }
  for (int k = 0; k < 3; ++k) {
    const int eg = garment.edges_of_face[g][k];
    if (garment.edge_owner[eg] != g) continue;
    const internal::EndBoxes box_g = edge_boxes(G0, G1, garment.edges[eg]);
    for (int j = 0; j < 3; ++j) {
      const int eb = body.edges_of_face[b][j];
      if (body.edge_owner[eb] == b && !internal::apart_on_a_coordinate(box_g, edge_boxes(B0, B1, body.edges[eb])))
        out.push_back({2, eg, eb});
    }
  }
}

// The broad phase: the two trees, then the faces' normals per face pair
// left; the queries of what remains, in garment face order, then body face
// order (deterministic whatever the trees and the threads).
struct BroadPhase {
  std::vector<Primitive> queries;
  long candidate_face_pairs = 0, separated_face_pairs = 0;
};

BroadPhase broad_phase(const FaceTopology& body, const FaceTopology& garment, const internal::FaceBoxTree& body_tree,
                       const internal::FaceBoxTree& garment_tree, const std::vector<int>& garment_parts,
                       const MatrixX3dR& B0, const MatrixX3dR& G0, const MatrixX3dR& B1, const MatrixX3dR& G1) {
  const int nb = static_cast<int>(body.F.rows()), ng = static_cast<int>(garment.F.rows());
  // Per-interval buffers from TBB's allocator, which keeps large blocks for
  // the next interval: the system allocator returns them, and touching fresh
  // pages again cost more than the whole broad phase.
  std::vector<MovingFace, tbb::scalable_allocator<MovingFace>> body_faces(nb), garment_faces(ng);
  tbb::parallel_for(0, nb, [&](int f) { body_faces[f] = moving_face(B0, B1, body.F, f); });
  tbb::parallel_for(0, ng, [&](int f) { garment_faces[f] = moving_face(G0, G1, garment.F, f); });
  internal::FaceBoxTree::Boxes<internal::EndBoxes> body_nodes, garment_nodes;
  tbb::parallel_invoke(
      [&] { body_nodes = body_tree.refit([&](int f) -> const internal::EndBoxes& { return body_faces[f].box; }); },
      [&] {
        garment_nodes = garment_tree.refit([&](int f) -> const internal::EndBoxes& { return garment_faces[f].box; });
      });
  // Each task owns the garment faces of one subtree: it alone writes their
  // counts and queries.
  std::vector<std::vector<Primitive>> per_face(ng);
  std::vector<long> candidates(ng, 0), separated(ng, 0);
  tbb::parallel_for(std::size_t{0}, garment_parts.size(), [&](std::size_t part) {
    std::vector<std::pair<int, int>, tbb::scalable_allocator<std::pair<int, int>>> near;
    internal::FaceBoxTree::for_each_near_pair(
        garment_tree, garment_nodes, garment_parts[part], body_tree, body_nodes, [&](int g, int b) {
          if (!internal::apart_on_a_coordinate(garment_faces[g].box, body_faces[b].box)) near.emplace_back(g, b);
        });
    std::sort(near.begin(), near.end());
    for (const auto& [g, b] : near) {
      const MovingFace &tg = garment_faces[g], &tb = body_faces[b];
      ++candidates[g];
      if (separated_throughout(tg, tb)) {
        ++separated[g];
        continue;
      }
      add_queries(garment, body, g, b, tg, tb, G0, G1, B0, B1, per_face[g]);
    }
  });
  BroadPhase out;
  for (int g = 0; g < ng; ++g) {
    out.candidate_face_pairs += candidates[g];
    out.separated_face_pairs += separated[g];
    out.queries.insert(out.queries.end(), per_face[g].begin(), per_face[g].end());
  }
  return out;
}

// The narrow phase: every query, in parallel; the answers in query order.
std::vector<CcdResult> narrow_phase(const std::vector<Primitive>& queries, const FaceTopology& body,
                                    const FaceTopology& garment, const MatrixX3dR& B0, const MatrixX3dR& G0,
                                    const MatrixX3dR& B1, const MatrixX3dR& G1, const CcdOptions& options) {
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
        const MatrixX3iR& F = garment_vertex ? body.F : garment.F;
        set(0, P0, P1, p.a);
        for (int c = 0; c < 3; ++c) set(c + 1, T0, T1, F(p.b, c));
        answers[i] = vertex_face_ccd(at0, at1, options);
      } else {
        const std::array<int, 2>& eg = garment.edges[p.a];
        const std::array<int, 2>& eb = body.edges[p.b];
        set(0, G0, G1, eg[0]);
        set(1, G0, G1, eg[1]);
        set(2, B0, B1, eb[0]);
        set(3, B0, B1, eb[1]);
        answers[i] = edge_edge_ccd(at0, at1, options);
      }
    }
  });
  return answers;
}

}  // namespace

struct ContinuousVerifier::Impl {
  ContinuousOptions options;
  FaceTopology body, garment;
  std::optional<internal::FaceBoxTree> body_tree, garment_tree;  // on the rest meshes
  std::vector<int> garment_parts;  // the garment tree's subtrees: the broad phase's parallel tasks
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
  impl_->body_tree.emplace(body.V, body.F);
  impl_->garment_tree.emplace(garment.V, garment.F);
  impl_->garment_parts = impl_->garment_tree->subtrees(256);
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

  const auto t_broad = Clock::now();
  const BroadPhase near = broad_phase(s.body, s.garment, *s.body_tree, *s.garment_tree, s.garment_parts, B0, G0, B1, G1);
  const std::vector<Primitive>& queries = near.queries;
  r.candidate_face_pairs = near.candidate_face_pairs;
  r.separated_face_pairs = near.separated_face_pairs;
  r.primitive_queries = static_cast<long>(queries.size());
  r.decided_by_broad_phase = queries.empty();
  r.timings.broad_ms = ms_since(t_broad);

  const auto t_narrow = Clock::now();
  const std::vector<CcdResult> answers = narrow_phase(queries, s.body, s.garment, B0, G0, B1, G1, s.options.ccd);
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
