// The continuous collision queries (verify/ccd.h) against an exact reference
// on generated queries whose answers are known by construction, covering the
// degenerate cases of Wang et al. 2021's benchmark.
#include "support/test_support.h"

#include "tryon/verify/ccd.h"

#include <CGAL/Exact_rational.h>
#include <CGAL/Interval_nt.h>
#include <tbb/parallel_for.h>

#include <map>
#include <random>
#include <vector>

using namespace tryon;
using verify::CcdCorners;
using verify::CcdOutcome;

namespace {

// ---- The reference: exact rational arithmetic. It bisects the parameter
// box of F(t,u,v) in all three directions at once, breadth first, discards a
// box only when one coordinate of F is exactly positive (or negative) at all
// eight corners (F is multilinear, so those are its extremes), and reports a
// contact only on an exact zero of F at a corner inside the domain. Every
// generated query below puts its contact, if any, at parameters with at most
// five binary digits, which the corners of the fifth level reach; a query
// the reference cannot decide fails the test. Each sign is that of the exact
// rational value (CGAL::Exact_rational, GMP); an interval evaluation with
// certain sign stands in for it (a filter, as in CGAL's kernels).
using Rational = CGAL::Exact_rational;
using SafeInterval = CGAL::Interval_nt<true>;  // protects its own rounding mode

enum class Truth { Separate, Contact, Unknown };

struct ExactQuery {
  CcdCorners at0, at1;
  bool is_triangle;
  template <class N>
  N value(int k, const N& t, const N& u, const N& v) const {
    // Explicit N everywhere: GMP wrappers may build expression templates.
    auto x = [&](int c) -> N { return N(at0[c](k)) + t * (N(at1[c](k)) - N(at0[c](k))); };
    const N x0 = x(0), x1 = x(1), x2 = x(2), x3 = x(3);
    if (is_triangle) return N(x0 - x1 - u * (x2 - x1) - v * (x3 - x1));
    return N(x0 + u * (x1 - x0) - x2 - v * (x3 - x2));
  }
  CGAL::Sign sign(int k, double t, double u, double v) const {
    const SafeInterval f = value<SafeInterval>(k, SafeInterval(t), SafeInterval(u), SafeInterval(v));
    if (f.inf() > 0) return CGAL::POSITIVE;
    if (f.sup() < 0) return CGAL::NEGATIVE;
    return CGAL::sign(value<Rational>(k, Rational(t), Rational(u), Rational(v)));
  }
};

// A constructed contact is confirmed by one exact evaluation at its
// parameters (F = 0 exactly: the construction had no rounding); any other
// query by the exact bisection.
Truth reference(const CcdCorners& at0, const CcdCorners& at1, bool is_triangle, const double* witness,
                int max_depth = 48) {
  const ExactQuery q{at0, at1, is_triangle};
  if (witness) {
    for (int k = 0; k < 3; ++k)
      if (CGAL::sign(q.value<Rational>(k, Rational(witness[0]), Rational(witness[1]), Rational(witness[2]))) !=
          CGAL::ZERO)
        return Truth::Unknown;
    return Truth::Contact;
  }
  struct Box {
    double t0, t1, u0, u1, v0, v1;
  };
  std::vector<Box> level{{0, 1, 0, 1, 0, 1}}, next;
  long visited = 0;
  for (int depth = 0; !level.empty(); ++depth) {
    next.clear();
    for (const Box& b : level) {
      if (is_triangle && b.u0 + b.v0 > 1) continue;
      if (++visited > 2000000) return Truth::Unknown;
      int positive[3] = {0, 0, 0}, negative[3] = {0, 0, 0};
      for (double t : {b.t0, b.t1})
        for (double u : {b.u0, b.u1})
          for (double v : {b.v0, b.v1}) {
            bool zero = true;
            for (int k = 0; k < 3; ++k) {
              const CGAL::Sign s = q.sign(k, t, u, v);
              positive[k] += s == CGAL::POSITIVE;
              negative[k] += s == CGAL::NEGATIVE;
              zero = zero && s == CGAL::ZERO;
            }
            if (zero && (!is_triangle || u + v <= 1)) return Truth::Contact;
          }
      bool excluded = false;
      for (int k = 0; k < 3; ++k) excluded = excluded || positive[k] == 8 || negative[k] == 8;
      if (excluded) continue;
      const double tm = 0.5 * (b.t0 + b.t1), um = 0.5 * (b.u0 + b.u1), vm = 0.5 * (b.v0 + b.v1);
      for (int i = 0; i < 8; ++i)
        next.push_back({i & 1 ? tm : b.t0, i & 1 ? b.t1 : tm, i & 2 ? um : b.u0, i & 2 ? b.u1 : um,
                        i & 4 ? vm : b.v0, i & 4 ? b.v1 : vm});
    }
    if (depth == max_depth && !next.empty()) return Truth::Unknown;
    std::swap(level, next);
  }
  return Truth::Separate;
}

// ---- Generated queries with their answers known by construction.
struct Query {
  std::string family;
  bool is_triangle;
  CcdCorners at0, at1;
  Truth expected;
  bool has_witness = false;  // a contact constructed at these parameters
  double witness[3] = {0, 0, 0};
};

class Generator {
 public:
  explicit Generator(unsigned seed) : rng_(seed) {}
  // A coordinate with 10 binary digits after the point, in [-1, 1].
  double coordinate() { return std::uniform_int_distribution<int>(-1024, 1024)(rng_) / 1024.0; }
  Eigen::Vector3d point() { return {coordinate(), coordinate(), coordinate()}; }
  // A parameter k/16 strictly inside (0, 1), or with `closed` also 0 and 1.
  double parameter(bool closed = false) {
    return std::uniform_int_distribution<int>(closed ? 0 : 1, closed ? 16 : 15)(rng_) / 16.0;
  }
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }

 private:
  std::mt19937 rng_;
};

Eigen::Vector3d at(const Eigen::Vector3d& x0, const Eigen::Vector3d& x1, double t) { return x0 + t * (x1 - x0); }

// A vertex that meets triangle abc at time t* at barycentric (u*, v*): the
// triangle moves at random, the vertex along a random line through the
// meeting point. All arithmetic is exact (few binary digits).
Query vertex_meets_face(Generator& g, double t, double u, double v, const std::string& family) {
  Query q{family, true, {}, {}, Truth::Contact, true, {t, u, v}};
  for (int c = 1; c < 4; ++c) {
    q.at0[c] = g.point();
    q.at1[c] = g.point();
  }
  const Eigen::Vector3d a = at(q.at0[1], q.at1[1], t), b = at(q.at0[2], q.at1[2], t), c = at(q.at0[3], q.at1[3], t);
  const Eigen::Vector3d meet = a + u * (b - a) + v * (c - a), d = g.point();
  q.at0[0] = meet - t * d;
  q.at1[0] = meet + (1 - t) * d;
  return q;
}

// Edge pq meets edge rs at time t*, at pq's parameter u* and rs's v*
// (1 - v* a power of two keeps the construction exact).
Query edges_meet(Generator& g, double t, double u, double v, const std::string& family) {
  Query q{family, false, {}, {}, Truth::Contact, true, {t, u, v}};
  q.at0[0] = g.point(), q.at1[0] = g.point(), q.at0[1] = g.point(), q.at1[1] = g.point();
  const Eigen::Vector3d meet = at(q.at0[0], q.at1[0], t) + u * (at(q.at0[1], q.at1[1], t) - at(q.at0[0], q.at1[0], t));
  // s(t*) at random; r(t*) = (meet - v s) / (1 - v); both move through them.
  const Eigen::Vector3d s = g.point(), r = (meet - v * s) / (1 - v), dr = g.point(), ds = g.point();
  q.at0[2] = r - t * dr, q.at1[2] = r + (1 - t) * dr;
  q.at0[3] = s - t * ds, q.at1[3] = s + (1 - t) * ds;
  return q;
}

double split_parameter(Generator& g) {  // v in (0, 1) with 1 - v a power of two
  static const double values[] = {0.5, 0.75, 0.875, 0.9375, 0.96875};
  return values[g.pick(5)];
}

void shift_all(Query& q, const Eigen::Vector3d& offset) {
  for (int c = 0; c < 4; ++c) q.at0[c] += offset, q.at1[c] += offset;
}

// A query whose two primitives stay on opposite sides of the plane z = 0 at
// distance >= gap throughout (linear motion keeps z between its ends).
Query separated_by_plane(Generator& g, bool is_triangle, double gap, const std::string& family) {
  Query q{family, is_triangle, {}, {}, Truth::Separate};
  const int first_other = is_triangle ? 1 : 2;
  for (int c = 0; c < 4; ++c) {
    q.at0[c] = g.point(), q.at1[c] = g.point();
    for (CcdCorners* x : {&q.at0, &q.at1}) {
      double& z = (*x)[c](2);
      z = c < first_other ? gap + std::abs(z) : -std::abs(z) * 0.5;  // the vertex or edge above, the other below 0
    }
  }
  return q;
}

std::vector<Query> generate_queries() {
  Generator g(20261218);
  std::vector<Query> out;
  auto add = [&](Query q) { out.push_back(std::move(q)); };
  const double far[] = {1024.0, 65536.0, 1048576.0};  // 2^10 .. 2^20 m from the origin
  for (int i = 0; i < 700; ++i) {
    double u = g.parameter(), v = g.parameter();
    if (u + v >= 1) u = 1 - v - 1.0 / 16;
    if (u <= 0) u = 1.0 / 16, v = 0.5;
    // Vertex-face: through the interior, at t = 0 or 1, on an edge, at a corner.
    add(vertex_meets_face(g, g.parameter(), u, v, "vf crossing"));
    add(vertex_meets_face(g, i % 2 ? 1.0 : 0.0, u, v, "vf on face at t=0 or 1"));
    const double w = g.parameter();
    const double edge_u[3] = {w, 0, 1 - w}, edge_v[3] = {0, w, w};
    add(vertex_meets_face(g, g.parameter(), edge_u[i % 3], edge_v[i % 3], "vf on a face edge"));
    const double corner_u[3] = {0, 1, 0}, corner_v[3] = {0, 0, 1};
    add(vertex_meets_face(g, g.parameter(true), corner_u[i % 3], corner_v[i % 3], "vf at a face corner"));
    // Edge-edge: crossing, at an end point, at t = 0 or 1.
    add(edges_meet(g, g.parameter(), g.parameter(), split_parameter(g), "ee crossing"));
    add(edges_meet(g, g.parameter(), i % 2 ? 0.0 : 1.0, split_parameter(g), "ee at an end point"));
    add(edges_meet(g, i % 2 ? 1.0 : 0.0, g.parameter(), split_parameter(g), "ee at t=0 or 1"));
    // Far from the origin: the same contacts, shifted (exactly) by up to 2^20 m.
    {
      Query q = vertex_meets_face(g, g.parameter(), u, v, "far from the origin (vf)");
      shift_all(q, Eigen::Vector3d(far[i % 3], -far[(i + 1) % 3], far[(i + 2) % 3]));
      add(q);
      Query e = edges_meet(g, g.parameter(), g.parameter(), split_parameter(g), "far from the origin (ee)");
      shift_all(e, Eigen::Vector3d(-far[i % 3], far[(i + 2) % 3], far[(i + 1) % 3]));
      add(e);
    }
    // Separated, by gaps from 2^-28 m (3.7 nm) to 0.25 m, near and far.
    const double gap = std::ldexp(1.0, -2 - (i % 27));
    add(separated_by_plane(g, true, gap, "vf separated"));
    add(separated_by_plane(g, false, gap, "ee separated"));
    {
      Query q = separated_by_plane(g, i % 2 == 0, gap, "separated far from the origin");
      shift_all(q, Eigen::Vector3d(far[i % 3], far[i % 3], 0));
      add(q);
    }
  }
  for (int i = 0; i < 500; ++i) {
    // Near misses: a static triangle in the plane z = 0 and a vertex crossing
    // that plane once, beside an edge by 2^-8 .. 2^-27 m; an edge passing
    // over another at a height of the same; all under a common translation
    // (the relative motion, hence the answer, unchanged).
    const double margin = std::ldexp(1.0, -8 - (i % 20));
    const Eigen::Vector3d drift = g.point();
    {
      Query q{"vf near miss beside an edge", true, {}, {}, Truth::Separate};
      q.at0[1] = q.at1[1] = Eigen::Vector3d(0, 0, 0);
      q.at0[2] = q.at1[2] = Eigen::Vector3d(1, 0, 0);
      q.at0[3] = q.at1[3] = Eigen::Vector3d(0, 1, 0);
      const double u = g.parameter();
      const Eigen::Vector3d beside(u + margin, 1 - u + margin, 0), dir(g.coordinate(), g.coordinate(), 0.5);
      const double t = g.parameter();
      q.at0[0] = beside - t * dir, q.at1[0] = beside + (1 - t) * dir;
      for (int c = 0; c < 4; ++c) q.at1[c] += drift;
      add(q);
    }
    {
      Query q{"ee near miss (passing over)", false, {}, {}, Truth::Separate};
      q.at0[0] = q.at1[0] = Eigen::Vector3d(0, 0, 0);
      q.at0[1] = q.at1[1] = Eigen::Vector3d(1, 0, 0);
      q.at0[2] = Eigen::Vector3d(-1, -0.5, margin), q.at0[3] = Eigen::Vector3d(-1, 0.5, margin);
      q.at1[2] = Eigen::Vector3d(2, -0.5 + g.coordinate(), margin), q.at1[3] = Eigen::Vector3d(2, 0.5, margin);
      for (int c = 0; c < 4; ++c) q.at1[c] += drift;
      add(q);
    }
  }
  for (int i = 0; i < 300; ++i) {
    // Zero-length motion: resting contact, or resting apart.
    {
      Query q = vertex_meets_face(g, 0.0, 0.25, 0.25 + (i % 3) / 8.0, "zero-length motion (contact)");
      q.at1 = q.at0;
      add(q);
      Query s = separated_by_plane(g, i % 2 == 0, std::ldexp(1.0, -3 - i % 25), "zero-length motion (apart)");
      s.at1 = s.at0;
      add(s);
    }
    // Motion of 2^-30 m (about 1e-9 m): a vertex that reaches the face at
    // t = 1/2 from a tiny distance; and one that stays 2^-27 m away.
    {
      Query q = vertex_meets_face(g, 0.5, 0.25, 0.25, "motion of 1e-9 m (contact)");  // witness (1/2, 1/4, 1/4) kept
      const Eigen::Vector3d d(0, 0, std::ldexp(1.0, -30));
      for (int c = 1; c < 4; ++c) q.at1[c] = q.at0[c];
      const Eigen::Vector3d a = q.at0[1], b = q.at0[2], c = q.at0[3];
      const Eigen::Vector3d on_face = a + 0.25 * (b - a) + 0.25 * (c - a);
      q.at0[0] = on_face - 0.5 * d;
      q.at1[0] = on_face + 0.5 * d;
      add(q);
      Query s = separated_by_plane(g, true, std::ldexp(1.0, -27), "motion of 1e-9 m (apart)");
      for (int c = 0; c < 4; ++c) s.at1[c] = s.at0[c] + Eigen::Vector3d(0, 0, c == 0 ? std::ldexp(1.0, -31) : 0);
      add(s);
    }
    // Coplanar (grazing): everything in the plane z = 0 at all times. The
    // vertex slides into the triangle, or passes beside it.
    {
      Query q{"coplanar vf (grazing contact)", true, {}, {}, Truth::Contact};
      for (int c = 1; c < 4; ++c) q.at0[c] = q.at1[c] = Eigen::Vector3d(0, 0, 0);
      q.at0[2] = q.at1[2] = Eigen::Vector3d(1, 0, 0);
      q.at0[3] = q.at1[3] = Eigen::Vector3d(0, 1, 0);
      const double y = (i % 15 + 1) / 16.0;
      q.at0[0] = Eigen::Vector3d(-1 - g.parameter(), y, 0);
      q.at1[0] = Eigen::Vector3d(1 - y + g.parameter(), y, 0);  // crosses x = 0 inside the triangle
      add(q);
      Query s = q;
      s.family = "coplanar vf (passing beside)";
      s.expected = Truth::Separate;
      s.at0[0] = Eigen::Vector3d(-1, -std::ldexp(1.0, -(i % 20) - 4), 0);  // below y = 0, moving along x
      s.at1[0] = Eigen::Vector3d(2, -std::ldexp(1.0, -(i % 20) - 4), 0);
      add(s);
    }
    // Parallel edges: collinear overlap at t = 1/2, or parallel at an offset.
    {
      Query q{"parallel ee (collinear at t=1/2)", false, {}, {}, Truth::Contact};
      const double off = std::ldexp(1.0, -(i % 24) - 2);
      q.at0[0] = Eigen::Vector3d(0, 0, 0), q.at0[1] = Eigen::Vector3d(1, 0, 0);
      q.at1[0] = Eigen::Vector3d(0, 0, 0), q.at1[1] = Eigen::Vector3d(1, 0, 0);
      q.at0[2] = Eigen::Vector3d(0.5, off, 0), q.at0[3] = Eigen::Vector3d(1.5, off, 0);
      q.at1[2] = Eigen::Vector3d(0.5, -off, 0), q.at1[3] = Eigen::Vector3d(1.5, -off, 0);
      add(q);
      Query s = q;
      s.family = "parallel ee (offset)";
      s.expected = Truth::Separate;
      s.at1[2] = Eigen::Vector3d(0.5, off * 0.5, 0), s.at1[3] = Eigen::Vector3d(1.5, off * 0.5, 0);
      add(s);
      Query c = q;  // coplanar crossing: rs rotates in the plane z = 0 across pq
      c.family = "coplanar ee (crossing)";
      c.at0[2] = Eigen::Vector3d(0.5, 0.25, 0), c.at0[3] = Eigen::Vector3d(0.5, 1, 0);
      c.at1[2] = Eigen::Vector3d(0.5, -0.25, 0), c.at1[3] = Eigen::Vector3d(0.5, 1, 0);
      add(c);
      Query n = c;  // the same above the end of pq: never meets
      n.family = "coplanar ee (beyond the end)";
      n.expected = Truth::Separate;
      for (CcdCorners* x : {&n.at0, &n.at1})
        for (int k = 2; k < 4; ++k) (*x)[k](0) = 1 + std::ldexp(1.0, -(i % 24) - 2);
      add(n);
    }
  }
  return out;
}

struct Tally {
  int total = 0, contact = 0, separate = 0, false_negative = 0, false_positive = 0, unresolved = 0;
  long boxes = 0;
};

}  // namespace

TEST_CASE("continuous collision queries: no false negatives against the exact reference", "[verify][ccd]") {
  const std::vector<Query> queries = generate_queries();
  REQUIRE(queries.size() >= 10000);
  // Both answers for every query (in parallel), then the tallies in order.
  std::vector<Truth> truth(queries.size());
  std::vector<verify::CcdResult> result(queries.size());
  tbb::parallel_for(std::size_t(0), queries.size(), [&](std::size_t i) {
    const Query& q = queries[i];
    truth[i] = reference(q.at0, q.at1, q.is_triangle, q.has_witness ? q.witness : nullptr);
    result[i] = q.is_triangle ? verify::vertex_face_ccd(q.at0, q.at1) : verify::edge_edge_ccd(q.at0, q.at1);
  });
  std::map<std::string, Tally> by_family;
  Tally all;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const Query& q = queries[i];
    const verify::CcdResult& r = result[i];
    INFO(q.family << ", query " << i);
    REQUIRE(truth[i] != Truth::Unknown);  // every query decided exactly
    REQUIRE(truth[i] == q.expected);      // the reference agrees with the construction
    const bool contact = truth[i] == Truth::Contact;
    for (Tally* t : {&by_family[q.family], &all}) {
      ++t->total;
      t->boxes += r.boxes;
      (contact ? t->contact : t->separate)++;
      t->unresolved += r.outcome == CcdOutcome::Unresolved;
      t->false_negative += contact && r.outcome == CcdOutcome::Separate;
      t->false_positive += !contact && r.outcome == CcdOutcome::Contact;
    }
    CHECK_FALSE((contact && r.outcome == CcdOutcome::Separate));
    // A contact's bracket: within [0, 1], t_lo <= t_hi, and the constructed
    // contact time is not before the proven lower bound.
    if (r.outcome == CcdOutcome::Contact) {
      CHECK(0 <= r.t_lo);
      CHECK(r.t_lo <= r.t_hi);
      CHECK(r.t_hi <= 1);
      CHECK(r.distance_bound <= 1e-9 * 1.0000001 + std::ldexp(1.0, -44) * 2e6);
      if (q.has_witness) CHECK(r.t_lo <= q.witness[0]);
    }
  }
  for (const auto& [family, t] : by_family)
    std::printf("  %-36s %5d queries (%4d contact), %d false negatives, %d false positives, %d unresolved, %.1f boxes\n",
                family.c_str(), t.total, t.contact, t.false_negative, t.false_positive, t.unresolved,
                static_cast<double>(t.boxes) / t.total);
  CHECK(all.false_negative == 0);
  CHECK(all.unresolved == 0);
  // Separations of 2^-27 m and more are above the 1e-9 m tolerance: the
  // queries prove them, except where the gap is within a few tolerances.
  CHECK(all.false_positive <= all.separate / 100);
}
