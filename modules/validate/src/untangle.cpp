#include "tryon/validate/untangle.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <numeric>

namespace tryon::validate {
namespace {

using Vec3 = Eigen::Vector3d;

using Triangle = std::array<Vec3, 3>;

Triangle triangle(const MatrixX3dR& V, const MatrixX3iR& F, int f) {
  return {V.row(F(f, 0)).transpose(), V.row(F(f, 1)).transpose(), V.row(F(f, 2)).transpose()};
}

// The separating axis theorem's candidates for two triangles: both face
// normals and the nine cross products of an edge of p with an edge of q.
// Unnormalised; the same index gives the same construction for any two
// triangles, so an axis can be followed from the input to the current faces.
std::array<Vec3, 11> candidate_axes(const Triangle& p, const Triangle& q) {
  std::array<Vec3, 11> axes;
  axes[0] = (p[1] - p[0]).cross(p[2] - p[0]);
  axes[1] = (q[1] - q[0]).cross(q[2] - q[0]);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) axes[2 + 3 * i + j] = (p[(i + 1) % 3] - p[i]).cross(q[(j + 1) % 3] - q[j]);
  return axes;
}

// A unit axis, or none when the construction is degenerate (parallel edges,
// a sliver): relative to the lengths it was made from.
bool unit_axis(const Vec3& a, const Triangle& p, const Triangle& q, Vec3& unit) {
  double scale = 0;
  for (int k = 0; k < 3; ++k)
    scale = std::max({scale, (p[(k + 1) % 3] - p[k]).squaredNorm(), (q[(k + 1) % 3] - q[k]).squaredNorm()});
  if (!(a.norm() > 1e-9 * scale)) return false;
  unit = a.normalized();
  return true;
}

struct Interval {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
};

Interval along(const Triangle& t, const Vec3& a) {
  Interval r;
  for (const Vec3& x : t) {
    r.lo = std::min(r.lo, x.dot(a));
    r.hi = std::max(r.hi, x.dot(a));
  }
  return r;
}

// One way to separate two faces p and q: q moves `shift` along
// q_direction relative to p (p against it), after which they have the order
// along a separating axis they had in the input, `gap` apart.
struct AxisMove {
  Vec3 q_direction = Vec3::Zero();
  double shift = 0;
};

// Every such move of the faces (now p1, q1) by an axis that separated them
// in the input (p0, q0), recomputed on the current faces.
std::vector<AxisMove> separating_moves(const Triangle& p0, const Triangle& q0, const Triangle& p1, const Triangle& q1,
                                       double gap) {
  const std::array<Vec3, 11> axes0 = candidate_axes(p0, q0), axes1 = candidate_axes(p1, q1);
  std::vector<AxisMove> moves;
  for (int k = 0; k < 11; ++k) {
    Vec3 a0, a1;
    if (!unit_axis(axes0[k], p0, q0, a0) || !unit_axis(axes1[k], p1, q1, a1)) continue;
    const Interval ip0 = along(p0, a0), iq0 = along(q0, a0);
    int order = 0;  // +1: p below q along a0 in the input
    if (ip0.hi < iq0.lo) order = 1;
    else if (iq0.hi < ip0.lo) order = -1;
    else continue;  // this axis did not separate them in the input
    if (a1.dot(a0) < 0) a1 = -a1;  // follow the input's orientation of the axis
    const Interval ip1 = along(p1, a1), iq1 = along(q1, a1);
    const double shift = order > 0 ? ip1.hi + gap - iq1.lo : iq1.hi + gap - ip1.lo;
    if (shift > 0) moves.push_back({order * a1, shift});
  }
  return moves;
}

// Where a vertex stands against the body: its distance and the distance's
// gradient (unit, pointing away from the body).
struct BodySide {
  double distance = 0;
  Vec3 away = Vec3::Zero();
};

// How far a face may move along the unit direction u before a corner comes
// nearer the body than min_distance, to first order in the move (the pass
// then checks each move exactly), at most max_step.
double room_along(const MatrixX3iR& F, int f, const Vec3& u, const std::vector<BodySide>& side, double min_distance,
                  double max_step) {
  double room = max_step;
  for (int k = 0; k < 3; ++k) {
    const BodySide& b = side[F(f, k)];
    const double approach = -u.dot(b.away);
    if (approach > 1e-6) room = std::min(room, std::max(0.0, b.distance - min_distance) / approach);
  }
  return room;
}

bool share_a_vertex(const MatrixX3iR& F, int f, int g) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (F(f, i) == F(g, j)) return true;
  return false;
}


// Where the corners of the crossing faces stand against the body.
std::vector<BodySide> body_sides(const MatrixX3dR& V, const MatrixX3iR& F,
                                 const std::vector<std::array<int, 2>>& made, const EmbreeScene& body) {
  std::vector<BodySide> side(static_cast<std::size_t>(V.rows()));
  std::vector<char> measured(static_cast<std::size_t>(V.rows()), 0);
  std::vector<int> corners;
  for (const auto& pr : made)
    for (int f : pr)
      for (int k = 0; k < 3; ++k) {
        const int v = F(f, k);
        if (!measured[v]) corners.push_back(v);
        measured[v] = 1;
      }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, corners.size(), 32), [&](const auto& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const int v = corners[i];
      const Vec3 x = V.row(v).transpose();
      const ClosestSurfacePoint c = body.closest_point(x);
      side[v].distance = c.distance;
      if (c.distance > 0) side[v].away = (x - c.point) / c.distance;
    }
  });
  return side;
}

// One pass's moves (zero where none): for each pair, the axis with the
// shortest move the body leaves room for (to first order; when none has
// room, the one that gets furthest), split between the two faces; each
// vertex by the mean of what its crossing faces ask of it (the longest ask
// instead overshoots where several pairs share corners); split-seam copies
// by the longest of their cluster. `asked` marks the vertices asked to move;
// `sharing` counts the pairs left alone.
std::vector<Vec3> pass_moves(const MatrixX3dR& V_input, const MatrixX3dR& V, const MatrixX3iR& F,
                             const std::vector<std::array<int, 2>>& made, const std::vector<BodySide>& side,
                             const MeshLinks& links, const UntangleOptions& options, std::vector<char>& asked,
                             int& sharing) {
  const int n = static_cast<int>(V.rows());
  std::vector<Vec3> move(n, Vec3::Zero());
  std::vector<int> requests(n, 0);
  sharing = 0;
  for (const auto& pr : made) {
    if (share_a_vertex(F, pr[0], pr[1])) {
      ++sharing;
      continue;
    }
    const std::vector<AxisMove> moves = separating_moves(triangle(V_input, F, pr[0]), triangle(V_input, F, pr[1]),
                                                         triangle(V, F, pr[0]), triangle(V, F, pr[1]), options.gap);
    const AxisMove* chosen = nullptr;
    double chosen_p = 0, chosen_q = 0, chosen_score = -1;
    for (const AxisMove& m : moves) {
      const double room_p = room_along(F, pr[0], -m.q_direction, side, options.min_distance, options.max_step);
      const double room_q = room_along(F, pr[1], m.q_direction, side, options.min_distance, options.max_step);
      // Half each, the rest to whichever face has room.
      double move_p = std::min(0.5 * m.shift, room_p);
      const double move_q = std::min(m.shift - move_p, room_q);
      move_p = std::min(m.shift - move_q, room_p);
      const bool enough = move_p + move_q >= m.shift;
      // Enough room: the shorter the better; else the larger fraction done.
      const double score = enough ? 2 + 1 / (1 + m.shift / options.max_step) : (move_p + move_q) / m.shift;
      if (score > chosen_score) {
        chosen = &m;
        chosen_score = score;
        chosen_p = move_p;
        chosen_q = move_q;
      }
    }
    if (chosen == nullptr || chosen_p + chosen_q <= 0) continue;
    for (int k = 0; k < 3; ++k) {
      move[F(pr[0], k)] -= chosen_p * chosen->q_direction;
      move[F(pr[1], k)] += chosen_q * chosen->q_direction;
      ++requests[F(pr[0], k)];
      ++requests[F(pr[1], k)];
    }
  }
  for (int v = 0; v < n; ++v)
    if (requests[v] > 1) move[v] /= requests[v];
  for (const std::vector<int>& cl : links.clusters) {
    int longest = -1;
    for (int v : cl)
      if (requests[v] > 0 && (longest < 0 || move[v].squaredNorm() > move[longest].squaredNorm())) longest = v;
    if (longest < 0) continue;
    for (int v : cl) {
      move[v] = move[longest];
      requests[v] = std::max(requests[v], 1);
    }
  }
  asked.assign(n, 0);
  for (int v = 0; v < n; ++v) asked[v] = requests[v] > 0 && move[v].squaredNorm() > 0;
  return move;
}

// Applies each asked move that the body allows: its way clear of the body
// (a ray along it) and its end at least min_distance from it; else halved,
// at most four times, then dropped. Marks the vertices moved in `moved` and
// those shortened or dropped in `held`; false when none moved.
bool apply_checked_moves(const std::vector<Vec3>& move, const std::vector<char>& asked, const EmbreeScene& body,
                         double min_distance, MatrixX3dR& V, std::vector<char>& moved, std::vector<char>& held) {
  const int n = static_cast<int>(V.rows());
  moved.assign(n, 0);
  std::vector<int> ids;
  for (int v = 0; v < n; ++v)
    if (asked[v]) ids.push_back(v);
  // Each vertex on its own (its check reads the body only): in parallel,
  // the same result for any thread count.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ids.size(), 16), [&](const auto& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const int v = ids[i];
      const Vec3 x = V.row(v).transpose();
      Vec3 m = move[v];
      bool safe = false;
      for (int tries = 0; tries < 5; ++tries, m *= 0.5) {
        if (tries > 0) held[v] = 1;
        safe = !body.first_hit(x, m, 0.0, 1.0).is_hit && body.closest_point(x + m).distance >= min_distance;
        if (safe) break;
      }
      if (!safe) {
        held[v] = 1;
        continue;
      }
      V.row(v) = (x + m).transpose();
      moved[v] = 1;
    }
  });
  return std::find(moved.begin(), moved.end(), 1) != moved.end();
}

}  // namespace

SplitSeams split_seams(const MatrixX3dR& V) {
  const int n = static_cast<int>(V.rows());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  auto less = [&](int a, int b) {
    for (int k = 0; k < 3; ++k)
      if (V(a, k) != V(b, k)) return V(a, k) < V(b, k);
    return a < b;
  };
  std::sort(order.begin(), order.end(), less);
  SplitSeams s;
  s.cluster_of.assign(n, -1);
  for (int i = 0; i < n;) {
    int j = i + 1;
    while (j < n && V.row(order[j]) == V.row(order[i])) ++j;
    if (j - i > 1) {
      std::vector<int> c(order.begin() + i, order.begin() + j);
      std::sort(c.begin(), c.end());
      for (int v : c) s.cluster_of[v] = static_cast<int>(s.clusters.size());
      s.clusters.push_back(std::move(c));
    }
    i = j;
  }
  return s;
}

UntangleStats untangle_crossings_made(const MatrixX3dR& V_input, const MatrixX3iR& F,
                                      const SelfIntersectionTopology& topology, const MeshLinks& links,
                                      const EmbreeScene& body, const UntangleOptions& options, MatrixX3dR& V,
                                      CrossingsMade& crossings, std::vector<char>& moved) {
  const int n = static_cast<int>(V.rows());
  UntangleStats stats;
  std::vector<std::array<int, 2>> made = crossings.made();
  stats.pairs_before = stats.pairs_after = static_cast<int>(made.size());
  const MatrixX3dR V_start = V;
  MatrixX3dR best_V = V;
  CrossingsMade best = crossings;
  std::vector<char> held(n, 0), asked, step_moved;
  TriangleMesh mesh;
  mesh.F = F;
  mesh.V = V;
  int passes_without_gain = 0;
  for (int pass = 0; pass < options.max_passes && !made.empty(); ++pass) {
    const std::vector<BodySide> side = body_sides(mesh.V, F, made, body);
    const std::vector<Vec3> move =
        pass_moves(V_input, mesh.V, F, made, side, links, options, asked, stats.sharing_vertices);
    ++stats.passes;
    if (!apply_checked_moves(move, asked, body, options.min_distance, mesh.V, step_moved, held)) break;
    crossings.update(mesh, topology, step_moved);
    made = crossings.made();
    if (static_cast<int>(made.size()) < stats.pairs_after) {
      stats.pairs_after = static_cast<int>(made.size());
      best_V = mesh.V;
      best = crossings;
      passes_without_gain = 0;
    } else if (++passes_without_gain >= 4) {
      break;
    }
  }
  V = best_V;
  crossings = std::move(best);
  moved.assign(n, 0);
  for (int v = 0; v < n; ++v) {
    moved[v] = V.row(v) != V_start.row(v);
    stats.moved_vertices += moved[v];
  }
  stats.held_by_body = static_cast<int>(std::count(held.begin(), held.end(), 1));
  return stats;
}

JudgedUntangle untangle_keeping_clean(const MatrixX3dR& V_input, const MatrixX3iR& F,
                                      const SelfIntersectionTopology& topology, const MeshLinks& links,
                                      const EmbreeScene& body, const UntangleOptions& options,
                                      const std::function<Judgement(const MatrixX3dR&)>& judge, MatrixX3dR& V,
                                      CrossingsMade& crossings, std::vector<char>& moved) {
  const int n = static_cast<int>(V.rows());
  JudgedUntangle out;
  moved.assign(n, 0);
  const MatrixX3dR V_start = V;
  const std::size_t made_at_start = crossings.made_count();
  MatrixX3dR X = V;
  CrossingsMade trial = crossings;
  std::vector<char> step_moved;
  out.moves = untangle_crossings_made(V_input, F, topology, links, body, options, X, trial, step_moved);
  if (out.moves.pairs_after >= out.moves.pairs_before) return out;
  TriangleMesh mesh;
  mesh.F = F;
  for (int attempt = 0;; ++attempt) {
    const Judgement verdict = judge(X);
    if (verdict.is_clean) break;
    if (attempt == 3) return out;
    // The violations' vertices, then `attempt + 1` rings around them.
    std::vector<char> region(n, 0);
    std::vector<int> frontier;
    auto add = [&](int v) {
      if (!region[v]) {
        region[v] = 1;
        frontier.push_back(v);
      }
    };
    for (int v : verdict.violation_vertices) add(v);
    for (int ring = 0; ring <= attempt; ++ring) {
      const std::vector<int> last = frontier;
      for (int v : last)
        for (int i = links.adj_offsets[v]; i < links.adj_offsets[v + 1]; ++i) add(links.adj[i]);
    }
    // Split-seam copies go back together.
    for (int v = 0; v < n; ++v)
      if (region[v] && links.cluster_of[v] >= 0)
        for (int u : links.clusters[links.cluster_of[v]]) region[u] = 1;
    std::vector<char> back(n, 0);
    bool any = false;
    for (int v = 0; v < n; ++v)
      if (region[v] && X.row(v) != V_start.row(v)) {
        X.row(v) = V_start.row(v);
        back[v] = 1;
        any = true;
      }
    if (!any) return out;  // nothing of the untangling is near the violations
    ++out.reverts;
    mesh.V = X;
    trial.update(mesh, topology, back);
    if (trial.made_count() >= made_at_start) return out;
  }
  out.kept = true;
  V = X;
  crossings = std::move(trial);
  moved.assign(n, 0);
  out.moves.moved_vertices = 0;
  for (int v = 0; v < n; ++v) {
    moved[v] = V.row(v) != V_start.row(v);
    out.moves.moved_vertices += moved[v];
  }
  out.moves.pairs_after = static_cast<int>(crossings.made_count());
  return out;
}

}  // namespace tryon::validate
