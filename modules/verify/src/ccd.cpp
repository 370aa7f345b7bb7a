#include "tryon/verify/ccd.h"

#include <CGAL/Interval_nt.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace tryon::verify {

const char* to_string(CcdOutcome o) {
  switch (o) {
    case CcdOutcome::Separate: return "separate";
    case CcdOutcome::Contact: return "contact";
    case CcdOutcome::Unresolved: return "unresolved";
  }
  return "?";
}

namespace {

// Interval arithmetic that relies on the rounding mode being upward, which a
// Protect_FPU_rounding guard sets for the whole query (CGAL's fast form).
using Interval = CGAL::Interval_nt_advanced;

struct IntervalVector {
  Interval x[3];
};

// Both query kinds as F(t,u,v) = D(t) + u E(t) + v G(t), each of D, E, G the
// difference of two linearly moving points.
struct LinearQuery {
  Interval start[4][3], motion[4][3];  // x0 and x1 - x0 of the four corners
  bool is_triangle = false;            // u + v <= 1 (vertex-face) or the unit square (edge-edge)

  Interval position(int corner, int axis, double t) const {
    return start[corner][axis] + Interval(t) * motion[corner][axis];
  }
  // D, E, G at time t.
  void terms(double t, IntervalVector& D, IntervalVector& E, IntervalVector& G) const {
    for (int k = 0; k < 3; ++k) {
      const Interval x0 = position(0, k, t), x1 = position(1, k, t), x2 = position(2, k, t), x3 = position(3, k, t);
      if (is_triangle) {  // p - a, -(b - a), -(c - a)
        D.x[k] = x0 - x1;
        E.x[k] = x1 - x2;
        G.x[k] = x1 - x3;
      } else {  // p - r, q - p, -(s - r)
        D.x[k] = x0 - x2;
        E.x[k] = x1 - x0;
        G.x[k] = x2 - x3;
      }
    }
  }
};

struct ParameterBox {
  double t0, t1, u0, u1, v0, v1;
};

struct BoxHull {
  double lo[3], hi[3];        // per coordinate of F, enclosing the exact hull
  double variation[3] = {};   // largest change of F along t, u, v (for the split choice)
  bool excludes_zero() const {
    for (int k = 0; k < 3; ++k)
      if (lo[k] > 0 || hi[k] < 0) return true;
    return false;
  }
  double distance_bound() const {  // rounded upward: an upper bound
    double s = 0;
    for (int k = 0; k < 3; ++k) s += (hi[k] - lo[k]) * (hi[k] - lo[k]);
    return std::sqrt(s);
  }
};

BoxHull hull_of(const LinearQuery& q, const ParameterBox& b) {
  BoxHull h;
  double mid[2][2][2][3];  // corner midpoints [t][u][v][axis], for the variations
  for (int k = 0; k < 3; ++k) {
    h.lo[k] = std::numeric_limits<double>::infinity();
    h.hi[k] = -std::numeric_limits<double>::infinity();
  }
  const double ts[2] = {b.t0, b.t1}, us[2] = {b.u0, b.u1}, vs[2] = {b.v0, b.v1};
  for (int it = 0; it < 2; ++it) {
    IntervalVector D, E, G;
    q.terms(ts[it], D, E, G);
    for (int iu = 0; iu < 2; ++iu)
      for (int iv = 0; iv < 2; ++iv)
        for (int k = 0; k < 3; ++k) {
          const Interval f = D.x[k] + Interval(us[iu]) * E.x[k] + Interval(vs[iv]) * G.x[k];
          h.lo[k] = std::min(h.lo[k], f.inf());
          h.hi[k] = std::max(h.hi[k], f.sup());
          mid[it][iu][iv][k] = 0.5 * (f.inf() + f.sup());
        }
  }
  for (int a = 0; a < 2; ++a)
    for (int c = 0; c < 2; ++c)
      for (int k = 0; k < 3; ++k) {
        h.variation[0] = std::max(h.variation[0], std::abs(mid[1][a][c][k] - mid[0][a][c][k]));
        h.variation[1] = std::max(h.variation[1], std::abs(mid[a][1][c][k] - mid[a][0][c][k]));
        h.variation[2] = std::max(h.variation[2], std::abs(mid[a][c][1][k] - mid[a][c][0][k]));
      }
  return h;
}

// Halves box b along `axis` (0 t, 1 u, 2 v); false when it is too thin to halve.
bool split(const ParameterBox& b, int axis, ParameterBox& low, ParameterBox& high) {
  low = high = b;
  double *lo_end = nullptr, *hi_start = nullptr;
  double a = 0, c = 0;
  switch (axis) {
    case 0: a = b.t0, c = b.t1, lo_end = &low.t1, hi_start = &high.t0; break;
    case 1: a = b.u0, c = b.u1, lo_end = &low.u1, hi_start = &high.u0; break;
    default: a = b.v0, c = b.v1, lo_end = &low.v1, hi_start = &high.v0; break;
  }
  const double m = 0.5 * (a + c);  // exact for the dyadic bounds bisection makes
  if (!(m > a && m < c)) return false;
  *lo_end = m;
  *hi_start = m;
  return true;
}

// Depth-first search of the boxes with t <= t_max, lower times first, for
// one box that is a contact (within `tolerance` everywhere on it). Separate:
// every box was discarded. `boxes` counts across calls (one budget).
struct BoxSearch {
  CcdOutcome outcome = CcdOutcome::Separate;
  ParameterBox box{};
  double bound = 0;
};

BoxSearch search_boxes(const LinearQuery& q, double t_max, double tolerance, long max_boxes, long& boxes,
                       std::vector<ParameterBox>& stack) {
  BoxSearch found;
  stack.assign(1, ParameterBox{0, t_max, 0, 1, 0, 1});
  while (!stack.empty()) {
    const ParameterBox b = stack.back();
    stack.pop_back();
    if (q.is_triangle && b.u0 + b.v0 > 1) continue;  // outside the triangle (the sum of dyadics is exact)
    if (++boxes > max_boxes) {
      found.outcome = CcdOutcome::Unresolved;
      found.box = b;
      return found;
    }
    const BoxHull h = hull_of(q, b);
    if (h.excludes_zero()) continue;
    const double bound = h.distance_bound();
    if (bound <= tolerance) {
      found.outcome = CcdOutcome::Contact;
      found.box = b;
      found.bound = bound;
      return found;
    }
    ParameterBox low, high;
    const int axis = static_cast<int>(std::max_element(h.variation, h.variation + 3) - h.variation);
    bool halved = split(b, axis, low, high);
    // Too thin along that axis: try the others before giving up on the box.
    for (int other = 0; other < 3 && !halved; ++other) halved = other != axis && split(b, other, low, high);
    if (!halved) {
      found.outcome = CcdOutcome::Unresolved;
      found.box = b;
      return found;
    }
    stack.push_back(high);
    stack.push_back(low);  // popped first: earlier times (or lower parameters) first
  }
  return found;
}

CcdResult solve(const CcdCorners& at0, const CcdCorners& at1, bool is_triangle, const CcdOptions& options) {
  double magnitude = 0;
  for (int i = 0; i < 4; ++i) magnitude = std::max({magnitude, at0[i].cwiseAbs().maxCoeff(), at1[i].cwiseAbs().maxCoeff()});
  const double tolerance = std::max(options.distance_tolerance, std::ldexp(magnitude, -44));

  CGAL::Protect_FPU_rounding<true> upward;  // restores the caller's rounding mode on return
  LinearQuery q;
  q.is_triangle = is_triangle;
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) {
      q.start[i][k] = Interval(at0[i](k));
      q.motion[i][k] = Interval(at1[i](k)) - Interval(at0[i](k));
    }
  CcdResult result;
  std::vector<ParameterBox> stack;
  // A first contact anywhere; then, while one is known at time t, search
  // again below t - time_resolution, until that range is proven free. The
  // refinement has a budget of its own: when it runs out, the contact found
  // stands (it is proven), with the weaker lower bound proven so far.
  double t_max = 1;
  long budget = options.max_boxes;
  for (;;) {
    long boxes = 0;
    const BoxSearch s = search_boxes(q, t_max, tolerance, budget, boxes, stack);
    result.boxes += boxes;
    if (s.outcome == CcdOutcome::Unresolved) {
      if (result.outcome == CcdOutcome::Contact) return result;  // t_lo stays the last proven bound
      result.outcome = CcdOutcome::Unresolved;
      result.t_lo = s.box.t0;
      result.t_hi = s.box.t1;
      return result;
    }
    if (s.outcome == CcdOutcome::Separate) {
      if (result.outcome == CcdOutcome::Contact) result.t_lo = t_max;  // nothing exact before
      return result;
    }
    if (result.outcome != CcdOutcome::Contact) budget = options.max_boxes;  // the refinement's own budget
    budget -= result.outcome == CcdOutcome::Contact ? boxes : 0;
    result.outcome = CcdOutcome::Contact;
    result.t_lo = 0;
    result.t_hi = s.box.t0;  // within the bound at t0 (the whole box is)
    result.distance_bound = s.bound;
    result.u = s.box.u0;
    result.v = s.box.v0;
    t_max = s.box.t0 - options.time_resolution;
    if (t_max <= 0 || budget <= 0) return result;
  }
}

}  // namespace

CcdResult vertex_face_ccd(const CcdCorners& at0, const CcdCorners& at1, const CcdOptions& options) {
  return solve(at0, at1, true, options);
}

CcdResult edge_edge_ccd(const CcdCorners& at0, const CcdCorners& at1, const CcdOptions& options) {
  return solve(at0, at1, false, options);
}

}  // namespace tryon::verify
