#pragma once
// Continuous collision queries between two linearly moving primitives: a
// point against a triangle (vertex-face) and a segment against a segment
// (edge-edge), over the time interval [0, 1]. They are the narrow phase of the
// continuous-time proof (continuous_verifier.h, docs/verify.md).
//
// Method: inclusion-based bisection (Wang, Ferguson, Schneider, Dumas, Jiang,
// Panozzo 2021, "A Large Scale Benchmark and an Inclusion-Based Algorithm for
// Continuous Collision Detection", the "Tight Inclusion" method). A contact
// is a root of
//   vertex-face: F(t,u,v) = p(t) - a(t) - u (b(t)-a(t)) - v (c(t)-a(t)),
//                t in [0,1], u,v >= 0, u+v <= 1;
//   edge-edge:   F(t,u,v) = p(t) + u (q(t)-p(t)) - r(t) - v (s(t)-r(t)),
//                t, u, v in [0,1];
// with x(t) = x0 + t (x1 - x0) for every corner. F is multilinear in
// (t, u, v), so over a box of parameters its coordinates take their extremes
// at the box's eight corners (Wang et al., section 4). Each corner is
// evaluated in interval arithmetic with directed rounding (CGAL::Interval_nt),
// so the computed hull encloses the exact one: a box is discarded only when
// one coordinate of F is proven non-zero on all of it. Nothing is ever
// discarded that holds a root, so no contact is missed (no false negatives),
// whatever the coordinates; degenerate triangles and edges (repeated or
// collinear corners, zero-length motion) need no special case, since the
// parametrisation covers their points too.
//
// The search visits boxes depth first, earlier times first. A box is a
// contact when its hull puts the two points within the distance tolerance of
// each other everywhere on it; the points are then proven that close at the
// box's first time t_hi. The search then runs again on the times before
// t_hi - time_resolution, until that range is proven free: no exact contact
// happens before t_lo, and t_hi - t_lo <= time_resolution. (Searching for
// the earliest box directly, in time order, explodes when the contacts form
// a curve or a surface of parameters, as for parallel or coplanar motion.)
// A box budget bounds the work: a query that exhausts it before finding a
// contact is Unresolved, never Separate; one that exhausts the refinement's
// budget (as much again) keeps its proven contact with the lower bound proven
// so far (t_lo = 0 at worst).
#include <Eigen/Core>

#include <array>

namespace tryon::verify {

struct CcdOptions {
  /// Metres: candidate regions whose hull keeps the two points within this
  /// distance are contacts. Raised to 2^-44 (5.7e-14) times the largest
  /// coordinate magnitude of the query, below which rounding hides distances.
  double distance_tolerance = 1e-9;
  /// Fraction of the interval: a contact's time bracket [t_lo, t_hi] is at most this wide.
  double time_resolution = 1.0 / 1024;
  /// Boxes one query may examine to find a contact or prove there is none
  /// (beyond it: Unresolved), and as many again to narrow a contact's time.
  long max_boxes = 1000000;
};

enum class CcdOutcome {
  Separate,    ///< proven: the primitives share no point at any t in [0, 1]
  Contact,     ///< proven: within distance_bound of each other at t_hi, and no exact contact before t_lo
  Unresolved,  ///< the box budget ran out: neither proven (never read as Separate)
};

const char* to_string(CcdOutcome o);

struct CcdResult {
  CcdOutcome outcome = CcdOutcome::Separate;
  double t_lo = 1, t_hi = 1;  ///< Contact: the first contact's bracket; Unresolved: where the search stopped
  double distance_bound = 0;  ///< Contact: metres, an upper bound of the distance at t_hi
  double u = 0, v = 0;        ///< Contact: parameters (u, v) where the bound holds at t_hi
  long boxes = 0;             ///< boxes examined
};

/// The corners of a query at one time: {p, a, b, c} (vertex p, triangle abc)
/// or {p, q, r, s} (edge pq, edge rs).
using CcdCorners = std::array<Eigen::Vector3d, 4>;

/// Vertex p against triangle abc, moving linearly from `at0` to `at1`.
/// @pre finite coordinates
CcdResult vertex_face_ccd(const CcdCorners& at0, const CcdCorners& at1, const CcdOptions& options = {});

/// Edge pq against edge rs, moving linearly from `at0` to `at1`.
/// @pre finite coordinates
CcdResult edge_edge_ccd(const CcdCorners& at0, const CcdCorners& at1, const CcdOptions& options = {});

}  // namespace tryon::verify
