#include "support/test_support.h"
#include "validate/fixtures.h"

#include "tryon/core/cgal_adapter.h"
#include "tryon/io/mesh_io.h"
#include "tryon/io/mhclo.h"
#include "tryon/verify/frame_verifier.h"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <tbb/global_control.h>

#include <random>
#include <set>

using namespace tryon;
using verify::FrameStatus;

namespace {

// ---- The reference checker: brute force over all pairs, fully exact kernel
// (Epeck) and CGAL's own point-in-mesh test. Used only here.
using EK = CGAL::Exact_predicates_exact_constructions_kernel;
using EPoint = EK::Point_3;

EPoint ep(const TriangleMesh& m, int v) { return EPoint(m.V(v, 0), m.V(v, 1), m.V(v, 2)); }

bool ref_triangles_meet(const EPoint (&a)[3], const EPoint (&b)[3]) {
  auto parts = [](const EPoint (&t)[3], std::vector<EK::Triangle_3>& tris, std::vector<EK::Segment_3>& segs,
                  std::vector<EPoint>& pts) {
    if (!CGAL::collinear(t[0], t[1], t[2])) {
      tris.emplace_back(t[0], t[1], t[2]);
      return;
    }
    for (int i = 0; i < 3; ++i) {
      if (t[i] == t[(i + 1) % 3]) pts.push_back(t[i]);
      else segs.emplace_back(t[i], t[(i + 1) % 3]);
    }
  };
  std::vector<EK::Triangle_3> ta, tb;
  std::vector<EK::Segment_3> sa, sb;
  std::vector<EPoint> pa, pb;
  parts(a, ta, sa, pa);
  parts(b, tb, sb, pb);
  for (const auto& x : ta) {
    for (const auto& y : tb) if (CGAL::do_intersect(x, y)) return true;
    for (const auto& y : sb) if (CGAL::do_intersect(x, y)) return true;
    for (const auto& y : pb) if (x.has_on(y)) return true;
  }
  for (const auto& x : sa) {
    for (const auto& y : tb) if (CGAL::do_intersect(y, x)) return true;
    for (const auto& y : sb) if (CGAL::do_intersect(x, y)) return true;
    for (const auto& y : pb) if (x.has_on(y)) return true;
  }
  for (const auto& x : pa) {
    for (const auto& y : tb) if (y.has_on(x)) return true;
    for (const auto& y : sb) if (y.has_on(x)) return true;
    for (const auto& y : pb) if (x == y) return true;
  }
  return false;
}

struct Reference {
  std::vector<std::array<int, 2>> pairs;
  std::vector<int> inside;
  std::vector<int> touching;  // vertices exactly on the body surface
  bool is_clean() const { return pairs.empty() && inside.empty() && touching.empty(); }
};

using ESurface = CGAL::Surface_mesh<EPoint>;

ESurface to_exact_surface(const TriangleMesh& body) {
  ESurface sm;
  std::vector<ESurface::Vertex_index> vs;
  for (int v = 0; v < body.num_vertices(); ++v) vs.push_back(sm.add_vertex(ep(body, v)));
  for (int f = 0; f < body.num_faces(); ++f) sm.add_face(vs[body.F(f, 0)], vs[body.F(f, 1)], vs[body.F(f, 2)]);
  return sm;
}

Reference reference_check(const TriangleMesh& body, const TriangleMesh& garment) {
  Reference r;
  for (int g = 0; g < garment.num_faces(); ++g) {
    const EPoint tg[3] = {ep(garment, garment.F(g, 0)), ep(garment, garment.F(g, 1)), ep(garment, garment.F(g, 2))};
    for (int b = 0; b < body.num_faces(); ++b) {
      const EPoint tb[3] = {ep(body, body.F(b, 0)), ep(body, body.F(b, 1)), ep(body, body.F(b, 2))};
      if (ref_triangles_meet(tg, tb)) r.pairs.push_back({g, b});
    }
  }
  const ESurface sm = to_exact_surface(body);
  const CGAL::Side_of_triangle_mesh<ESurface, EK> side(sm);
  for (int v = 0; v < garment.num_vertices(); ++v) {
    const CGAL::Bounded_side where = side(ep(garment, v));
    if (where == CGAL::ON_BOUNDED_SIDE) r.inside.push_back(v);
    if (where == CGAL::ON_BOUNDARY) r.touching.push_back(v);
  }
  return r;
}

std::vector<int> inside_indices(const verify::FrameReport& r) {
  std::vector<int> out;
  for (const auto& v : r.inside_vertices) out.push_back(v.vertex);
  return out;
}

TriangleMesh unit_cube() {
  TriangleMesh cube;
  cube.V.resize(8, 3);
  cube.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1;
  cube.F.resize(12, 3);
  cube.F << 0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7;
  return cube;
}

// ---- Hard cases on purpose: garment corners taken exactly on body vertices,
// edges and faces, 1e-9 off them, on both sides, degenerate and sliver faces.
class HardCaseGenerator {
 public:
  HardCaseGenerator(const TriangleMesh& body, unsigned seed) : body_(body), rng_(seed) {}

  Eigen::Vector3d corner() {
    const Eigen::AlignedBox3d box = bounding_box(body_);
    const double scale = box.diagonal().norm();
    // Half the garments lean outward (near-misses and contacts, where a false
    // "clean" would hide); the others take corners anywhere.
    static const int outward_kinds[] = {3, 4, 5, 8, 3, 4, 5, 9, 1};
    const int kind = outward_ ? outward_kinds[pick(9)] : pick(10);
    // Outward garments keep each face's corners around one body face, so
    // they hug the surface instead of cutting chords through the body.
    const int f = outward_ ? face_ : pick(body_.num_faces());
    const Eigen::Vector3d a = body_.V.row(body_.F(f, 0)).transpose(), b = body_.V.row(body_.F(f, 1)).transpose(),
                          c = body_.V.row(body_.F(f, 2)).transpose();
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    const double tiny = 1e-9 * scale * (outward_ || pick(2) ? 1 : -1);
    switch (kind) {
      case 0: return a;                                  // a body vertex exactly
      case 1: return 0.5 * (a + b);                      // on (or a rounding off) an edge
      case 2: return (a + b + c) / 3.0;                  // inside a face (rounded)
      case 3: return a + tiny * n;                       // 1e-9 off a vertex
      case 4: return 0.5 * (a + b) + tiny * n;           // 1e-9 off an edge
      case 5: return (a + b + c) / 3.0 + tiny * n;       // 1e-9 off a face
      case 6: return box.center() + 0.3 * uniform_in_box(box);  // deep inside
      case 7: return box.center() + 1.5 * uniform_in_box(box);  // anywhere around
      case 8: return (a + b + c) / 3.0 + 0.05 * scale * (outward_ || pick(2) ? 1 : -1) * n;  // near the surface
      default: {
        // Dyadic point of a face: exactly on it where the face is axis-aligned (the cube).
        const int s = 1 + pick(6), t = 1 + pick(7 - s);
        return a + (s / 8.0) * (b - a) + (t / 8.0) * (c - a);
      }
    }
  }

  TriangleMesh garment() {
    outward_ = pick(2) == 0;
    TriangleMesh g;
    const int faces = 1 + pick(4);
    std::vector<Eigen::Vector3d> V;
    std::vector<Eigen::Vector3i> F;
    for (int f = 0; f < faces; ++f) {
      face_ = pick(body_.num_faces());
      Eigen::Vector3i tri;
      for (int k = 0; k < 3; ++k) {
        // Reuse an existing vertex sometimes: faces join into components.
        if (!V.empty() && pick(3) == 0) {
          tri(k) = pick(static_cast<int>(V.size()));
        } else {
          V.push_back(corner());
          tri(k) = static_cast<int>(V.size()) - 1;
        }
      }
      const int shape = pick(8);
      if (shape == 0) tri(2) = tri(1);  // zero-area (repeated corner)
      if (shape == 1) {                 // collinear corners
        V.push_back(0.5 * (V[tri(0)] + V[tri(1)]));
        tri(2) = static_cast<int>(V.size()) - 1;
      }
      if (shape == 2) {                 // sliver: third corner 1e-9 off the edge
        V.push_back(0.5 * (V[tri(0)] + V[tri(1)]) + Eigen::Vector3d(1e-9, -1e-9, 1e-9));
        tri(2) = static_cast<int>(V.size()) - 1;
      }
      F.push_back(tri);
    }
    g.V.resize(static_cast<int>(V.size()), 3);
    for (std::size_t i = 0; i < V.size(); ++i) g.V.row(static_cast<int>(i)) = V[i].transpose();
    g.F.resize(static_cast<int>(F.size()), 3);
    for (std::size_t i = 0; i < F.size(); ++i) g.F.row(static_cast<int>(i)) = F[i].transpose();
    return g;
  }

 private:
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  Eigen::Vector3d uniform_in_box(const Eigen::AlignedBox3d& box) {
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    return Eigen::Vector3d(u(rng_), u(rng_), u(rng_)).cwiseProduct(box.sizes());
  }
  const TriangleMesh& body_;
  std::mt19937 rng_;
  bool outward_ = false;
  int face_ = 0;
};

verify::VerifyOptions fast_options() {
  verify::VerifyOptions o;
  o.compute_clearance = false;
  o.check_body_self_intersections = false;
  o.require_same_units = false;  // the hard cases include garments of a few nanometres
  return o;
}

void run_hard_cases(const TriangleMesh& body, int cases, unsigned seed, int& clean_count, int& penetrating_count) {
  HardCaseGenerator gen(body, seed);
  for (int i = 0; i < cases; ++i) {
    const TriangleMesh garment = gen.garment();
    const verify::FrameReport r = verify::verify_frame(body, garment, fast_options());
    const Reference ref = reference_check(body, garment);
    INFO("case " << i << " seed " << seed << ": " << verify::to_string(r.status) << " " << r.reason);
    REQUIRE(r.status != FrameStatus::Undecided);
    if (r.status == FrameStatus::Clean) {
      // Never a false clean.
      REQUIRE(ref.is_clean());
      ++clean_count;
    } else {
      REQUIRE(r.status == FrameStatus::Penetrating);
      REQUIRE(r.intersecting_pairs == ref.pairs);
      REQUIRE(r.all_vertices_classified);
      REQUIRE(inside_indices(r) == ref.inside);
      REQUIRE(r.touching_vertices == ref.touching);
      REQUIRE_FALSE(ref.is_clean());
      ++penetrating_count;
    }
  }
}

}  // namespace

TEST_CASE("verifier agrees with the brute-force exact reference on 1,200 hard cases", "[verify][hard]") {
  int clean = 0, penetrating = 0;
  const TriangleMesh cube = unit_cube();
  const TriangleMesh sphere = make_icosphere(1);
  TriangleMesh far_cube = cube;  // large coordinates: 1e4 m away
  far_cube.V.array() += 1e4;
  run_hard_cases(cube, 400, 11, clean, penetrating);
  run_hard_cases(sphere, 400, 12, clean, penetrating);
  run_hard_cases(far_cube, 400, 13, clean, penetrating);
  // Both answers are well represented, so the agreement means something.
  REQUIRE(clean > 100);
  REQUIRE(penetrating > 150);
}

TEST_CASE("with contact allowed, clean still means no garment point strictly inside", "[verify][hard]") {
  const TriangleMesh cube = unit_cube();
  const ESurface sm = to_exact_surface(cube);
  const CGAL::Side_of_triangle_mesh<ESurface, EK> side(sm);
  HardCaseGenerator gen(cube, 21);
  verify::VerifyOptions o = fast_options();
  o.allow_contact = true;
  int clean = 0, tolerated = 0;
  for (int i = 0; i < 4000; ++i) {
    const TriangleMesh garment = gen.garment();
    if (!reference_check(cube, garment).inside.empty()) continue;  // keep the cases near the surface
    const verify::FrameReport r = verify::verify_frame(cube, garment, o);
    if (r.status != FrameStatus::Clean) continue;
    ++clean;
    tolerated += r.tolerated_contacts > 0;
    // Exact check of a dense set of points of every garment face.
    for (int f = 0; f < garment.num_faces(); ++f)
      for (int s = 0; s <= 8; ++s)
        for (int t = 0; s + t <= 8; ++t) {
          const EPoint a = ep(garment, garment.F(f, 0)), b = ep(garment, garment.F(f, 1)), c = ep(garment, garment.F(f, 2));
          const EK::FT u(s), v(t), w(8 - s - t);
          const EPoint p((u * a.x() + v * b.x() + w * c.x()) / 8, (u * a.y() + v * b.y() + w * c.y()) / 8,
                         (u * a.z() + v * b.z() + w * c.z()) / 8);
          INFO("case " << i << " face " << f);
          REQUIRE(side(p) != CGAL::ON_BOUNDED_SIDE);
        }
  }
  REQUIRE(clean > 50);
  REQUIRE(tolerated > 5);  // contacts really occurred and were tolerated
}

TEST_CASE("a garment shell around a sphere is clean, and pushing a cap 1 cm in flags exactly its vertices",
          "[verify]") {
  const TriangleMesh body = make_icosphere(4);
  TriangleMesh garment = make_icosphere(3, 1.005);
  // Open the shell: drop faces with all corners below y = -0.9 (a hole at the bottom).
  std::vector<int> drop;
  for (int f = 0; f < garment.num_faces(); ++f)
    if (garment.V(garment.F(f, 0), 1) < -0.9 && garment.V(garment.F(f, 1), 1) < -0.9 &&
        garment.V(garment.F(f, 2), 1) < -0.9)
      drop.push_back(f);
  garment = test::without_faces(garment, drop);
  remove_unreferenced_vertices(garment);
  verify::VerifyOptions o;
  const verify::FrameReport clean = verify::verify_frame(body, garment, o);
  REQUIRE(clean.status == FrameStatus::Clean);
  REQUIRE(clean.garment_components == 1);
  REQUIRE_FALSE(clean.all_vertices_classified);  // the proof's shortcut: one test per component
  REQUIRE(clean.clearance.is_computed);
  REQUIRE(clean.clearance.min > 0.004);
  REQUIRE(clean.clearance.min < 0.0051);
  REQUIRE(clean.clearance.p01 >= clean.clearance.min);
  REQUIRE(clean.clearance.mean >= clean.clearance.p01);

  TriangleMesh pushed = garment;
  std::vector<int> expected;
  for (int v = 0; v < pushed.num_vertices(); ++v)
    if (pushed.V(v, 1) > 0.9) {
      pushed.V.row(v) *= 0.99 / 1.005;
      expected.push_back(v);
    }
  const verify::FrameReport bad = verify::verify_frame(body, pushed, o);
  REQUIRE(bad.status == FrameStatus::Penetrating);
  REQUIRE(inside_indices(bad) == expected);
  REQUIRE_FALSE(bad.intersecting_pairs.empty());
  for (const auto& iv : bad.inside_vertices) {
    REQUIRE(iv.depth > 0.005);
    REQUIRE(iv.depth < 0.011);
  }

  // A clearance threshold above the actual clearance turns the clean frame into TooClose.
  o.clearance_threshold = 0.006;
  const verify::FrameReport close = verify::verify_frame(body, garment, o);
  REQUIRE(close.status == FrameStatus::TooClose);
  REQUIRE(close.too_close_vertices.size() == static_cast<std::size_t>(garment.num_vertices()));
}

TEST_CASE("a garment component entirely inside the body is found without any crossing face", "[verify]") {
  const TriangleMesh body = make_icosphere(3);
  TriangleMesh garment = test::concatenate(make_icosphere(1, 1.2), make_icosphere(1, 0.5));  // outer shell + inner ball
  const verify::FrameReport r = verify::verify_frame(body, garment, fast_options());
  REQUIRE(r.status == FrameStatus::Penetrating);
  REQUIRE(r.intersecting_pairs.empty());
  REQUIRE(r.garment_components == 2);
  REQUIRE(r.inside_vertices.size() == static_cast<std::size_t>(make_icosphere(1).num_vertices()));
}

TEST_CASE("bad frames are undecided with a reason, never clean", "[verify]") {
  const TriangleMesh body = make_icosphere(3);
  const TriangleMesh garment = make_icosphere(2, 1.1);
  verify::SequenceVerifier verifier(body, garment, fast_options());
  REQUIRE(verifier.verify(body.V, garment.V).status == FrameStatus::Clean);
  MatrixX3dR nan_body = body.V;
  nan_body(5, 1) = std::numeric_limits<double>::quiet_NaN();
  const verify::FrameReport nan = verifier.verify(nan_body, garment.V);
  REQUIRE(nan.status == FrameStatus::Undecided);
  REQUIRE_THAT(nan.reason, Catch::Contains("non-finite"));
  const verify::FrameReport fewer = verifier.verify(body.V, garment.V.topRows(10));
  REQUIRE(fewer.status == FrameStatus::Undecided);
  REQUIRE_THAT(fewer.reason, Catch::Contains("garment has 10 vertices"));

  const verify::FrameReport open = verify::verify_frame(test::without_faces(body, {0}), garment, fast_options());
  REQUIRE(open.status == FrameStatus::Undecided);
  REQUIRE_THAT(open.reason, Catch::Contains("not closed"));
  TriangleMesh inward = body;
  inward.F.col(1).swap(inward.F.col(2));
  const verify::FrameReport in = verify::verify_frame(inward, garment, fast_options());
  REQUIRE(in.status == FrameStatus::Undecided);
  REQUIRE_THAT(in.reason, Catch::Contains("inward"));
}

TEST_CASE("a frame whose garment is in other units is undecided, never clean", "[verify]") {
  const TriangleMesh body = make_icosphere(3);
  const TriangleMesh garment = make_icosphere(2, 1.1);
  verify::VerifyOptions o = fast_options();
  o.require_same_units = true;  // the default
  verify::SequenceVerifier verifier(body, garment, o);
  REQUIRE(verifier.verify(body.V, garment.V).status == FrameStatus::Clean);
  for (const double factor : {10.0, 100.0, 1000.0, 0.001}) {
    INFO("garment scaled by " << factor);
    const verify::FrameReport r = verifier.verify(body.V, garment.V * factor);
    REQUIRE(r.status == FrameStatus::Undecided);
    REQUIRE_THAT(r.reason, Catch::StartsWith("units?") && Catch::Contains("not in the same units"));
  }
  // A tenth puts the garment inside the body: decided, penetrating.
  REQUIRE(verifier.verify(body.V, garment.V * 0.1).status == FrameStatus::Penetrating);
}

TEST_CASE("orientation and verdict do not depend on the scale, down to 1e-108 m", "[verify]") {
  const TriangleMesh body = make_icosphere(3);
  const TriangleMesh garment = make_icosphere(2, 1.1);
  for (const double scale : {1e-108, 1e-30, 1.0, 1e30}) {
    INFO("scale " << scale);
    TriangleMesh b = body, g = garment;
    b.V *= scale;
    g.V *= scale;
    const verify::FrameReport r = verify::verify_frame(b, g, fast_options());
    REQUIRE(r.status == FrameStatus::Clean);
    REQUIRE(r.body_outward);
    b.F.col(1).swap(b.F.col(2));
    const verify::FrameReport inward = verify::verify_frame(b, g, fast_options());
    REQUIRE(inward.status == FrameStatus::Undecided);
    REQUIRE_THAT(inward.reason, Catch::Contains("inward"));
  }
}

TEST_CASE("a penetrating frame at 1e-8 and 1e8 has the same lists as at 1, and its distances scale with it",
          "[verify]") {
  const TriangleMesh body = make_icosphere(3);
  TriangleMesh garment = make_icosphere(2, 1.05);
  for (Eigen::Index v = 0; v < garment.V.rows(); ++v)  // a cap pushed through the body
    if (garment.V(v, 1) > 0.7) garment.V.row(v) *= 0.8;
  // Turned off the body's vertex directions (the two spheres' subdivisions
  // share them, which puts garment and body edges in common planes): the
  // scaled copies' rounding must not be able to flip a pair.
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  garment.V = (garment.V * turn.transpose()).eval();
  verify::VerifyOptions o;
  o.require_same_units = false;  // a 1e-8 m body is not a person in metres; the geometry is the same
  o.per_vertex_distances = true;
  const verify::FrameReport unit = verify::verify_frame(body, garment, o);
  REQUIRE(unit.status == FrameStatus::Penetrating);
  REQUIRE_FALSE(unit.intersecting_pairs.empty());
  REQUIRE_FALSE(unit.inside_vertices.empty());
  // 2^-27 and 2^27 scale exactly; 1e-8 and 1e8 round every coordinate.
  for (const double scale : {1e-8, 1e8, std::ldexp(1.0, -27), std::ldexp(1.0, 27)}) {
    INFO("scale " << scale);
    TriangleMesh b = body, g = garment;
    b.V *= scale;
    g.V *= scale;
    const verify::FrameReport r = verify::verify_frame(b, g, o);
    CHECK(r.status == unit.status);
    CHECK(r.intersecting_pairs == unit.intersecting_pairs);
    CHECK(r.touching_vertices == unit.touching_vertices);
    REQUIRE(r.inside_vertices.size() == unit.inside_vertices.size());
    for (std::size_t i = 0; i < r.inside_vertices.size(); ++i) {
      CHECK(r.inside_vertices[i].vertex == unit.inside_vertices[i].vertex);
      CHECK(r.inside_vertices[i].winding_number == unit.inside_vertices[i].winding_number);
      CHECK(r.inside_vertices[i].depth == Approx(unit.inside_vertices[i].depth * scale).epsilon(1e-5));
    }
    CHECK(r.clearance.min == Approx(unit.clearance.min * scale).epsilon(1e-5));
    CHECK(r.clearance.mean == Approx(unit.clearance.mean * scale).epsilon(1e-5));
    REQUIRE(r.clearance.per_vertex.size() == unit.clearance.per_vertex.size());
    double worst = 0;
    for (std::size_t v = 0; v < r.clearance.per_vertex.size(); ++v)
      worst = std::max(worst, std::abs(r.clearance.per_vertex[v] / scale - unit.clearance.per_vertex[v]));
    CHECK(worst < 1e-6);
  }
}

TEST_CASE("a self-intersecting body is reported and decided by winding number", "[verify]") {
  const TriangleMesh a = make_icosphere(3);
  TriangleMesh b = a;
  b.V.col(0).array() += 1.0;
  const TriangleMesh body = test::concatenate(a, b);  // two overlapping lobes (a skinned armpit, exaggerated)
  // A small garment triangle in the overlap: inside both lobes, winding number 2.
  TriangleMesh garment;
  garment.V.resize(3, 3);
  garment.V << 0.5, 0, 0, 0.6, 0, 0, 0.5, 0.1, 0;
  garment.F.resize(1, 3);
  garment.F << 0, 1, 2;
  verify::VerifyOptions o = fast_options();
  o.check_body_self_intersections = true;
  const verify::FrameReport r = verify::verify_frame(body, garment, o);
  REQUIRE(r.body_self_intersecting_pairs > 0);
  REQUIRE_THAT(r.inside_rule, Catch::Contains("self-intersects"));
  REQUIRE(r.status == FrameStatus::Penetrating);
  REQUIRE(r.inside_vertices.size() == 3);
  REQUIRE(r.inside_vertices[0].winding_number == 2);
}

TEST_CASE("MakeHuman garments placed by their .mhclo: penetrations found exactly as the reference finds them",
          "[verify][data]") {
  TRYON_REQUIRE_DATA(base_path, "makehuman/base.obj");
  const auto body = test::makehuman_body();
  if (!body) return;
  const TriangleMesh base = io::read_mesh(base_path);
  const cgal::SurfaceMesh sm = cgal::to_surface_mesh(*body);
  const CGAL::Side_of_triangle_mesh<cgal::SurfaceMesh, cgal::Kernel> side(sm);
  for (const std::string name : {"male_casualsuit01", "male_casualsuit03", "female_casualsuit01", "female_sportsuit01"}) {
    TRYON_REQUIRE_DATA(dir, "makehuman/clothes/" + name);
    TriangleMesh garment = io::read_mesh(dir / (name + ".obj"));
    garment.V = io::place_mhclo_garment(io::read_mhclo(dir / (name + ".mhclo")), base.V) * 0.1;
    const verify::FrameReport r = verify::verify_frame(*body, garment);
    INFO(name << ": " << r.inside_vertices.size() << " inside, " << r.intersecting_pairs.size() << " pairs");
    // What MakeHuman users get: the skin shows through (86 to 461 vertices, at most ~2.5 cm deep).
    REQUIRE(r.status == FrameStatus::Penetrating);
    REQUIRE(r.inside_vertices.size() >= 80);
    REQUIRE(r.inside_vertices.size() <= 470);
    double deepest = 0;
    for (const auto& v : r.inside_vertices) deepest = std::max(deepest, v.depth);
    REQUIRE(deepest < 0.026);
    // The inside list equals CGAL's exact point-in-mesh answer for every vertex.
    std::vector<int> expected;
    for (int v = 0; v < garment.num_vertices(); ++v)
      if (side(cgal::point(garment, v)) == CGAL::ON_BOUNDED_SIDE) expected.push_back(v);
    REQUIRE(inside_indices(r) == expected);
    WARN(name << ": " << r.inside_vertices.size() << " garment vertices inside the body, deepest "
              << deepest * 1000 << " mm, " << r.intersecting_pairs.size() << " intersecting face pairs");
  }
}

TEST_CASE("verification output does not depend on the thread count", "[verify]") {
  const TriangleMesh body = make_icosphere(4);
  TriangleMesh garment = make_icosphere(3, 1.0);  // crosses the body everywhere
  verify::FrameReport one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = verify::verify_frame(body, garment);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = verify::verify_frame(body, garment);
  }
  REQUIRE(one.status == FrameStatus::Penetrating);
  REQUIRE(one.intersecting_pairs == two.intersecting_pairs);
  REQUIRE(inside_indices(one) == inside_indices(two));
  REQUIRE(one.clearance.min == two.clearance.min);
  REQUIRE(one.clearance.mean == two.clearance.mean);
}

TEST_CASE("a sequence verifier carried from call to call gives a fresh verifier's report, whatever moved",
          "[verify]") {
  // What it carries (the refitted trees and Embree scene, the last nearest
  // faces, and after a call on the same body the pairs and distances away
  // from the garment vertices that moved) must change no answer. The calls
  // alternate as the contact response makes them: local pushes of a few
  // vertices on the same body (in and out of the body), a larger move, and
  // a new body position.
  const TriangleMesh body = make_icosphere(4);
  TriangleMesh garment = make_icosphere(3, 1.004);
  verify::VerifyOptions o;
  o.per_vertex_distances = true;
  verify::SequenceVerifier carried(body, garment, o);
  std::mt19937 rng(29);
  std::uniform_int_distribution<int> vertex(0, garment.num_vertices() - 1);
  std::uniform_real_distribution<double> scale(0.985, 1.01);
  MatrixX3dR B = body.V, G = garment.V;
  int penetrating = 0, clean = 0, incremental = 0;
  for (int call = 0; call < 40; ++call) {
    const int kind = call % 8;
    if (kind == 7) {
      B *= 1.001;  // the body moves: everything is found afresh
    } else if (kind == 6) {
      for (int v = 0; v < G.rows(); v += 2) G.row(v) *= scale(rng);  // half the garment: afresh too
    } else {
      const int count = 1 + call % 30;  // a few vertices, pushed in or out
      for (int k = 0; k < count; ++k) G.row(vertex(rng)) *= scale(rng);
      ++incremental;
    }
    TriangleMesh b = body, g = garment;
    b.V = B;
    g.V = G;
    const verify::FrameReport r = carried.verify(B, G);
    const verify::FrameReport fresh = verify::verify_frame(b, g, o);
    INFO("call " << call << ": " << verify::to_string(r.status) << " vs " << verify::to_string(fresh.status));
    REQUIRE(r.status == fresh.status);
    REQUIRE(r.intersecting_pairs == fresh.intersecting_pairs);
    REQUIRE(inside_indices(r) == inside_indices(fresh));
    REQUIRE(r.touching_vertices == fresh.touching_vertices);
    REQUIRE(r.clearance.per_vertex == fresh.clearance.per_vertex);
    REQUIRE(r.clearance.min == fresh.clearance.min);
    REQUIRE(r.clearance.p01 == fresh.clearance.p01);
    REQUIRE(r.clearance.mean == fresh.clearance.mean);
    for (std::size_t i = 0; i < r.inside_vertices.size(); ++i)
      REQUIRE(r.inside_vertices[i].depth == fresh.inside_vertices[i].depth);
    (r.status == FrameStatus::Clean ? clean : penetrating) += 1;
  }
  // Both verdicts occur, so the agreement means something.
  REQUIRE(penetrating > 5);
  REQUIRE(clean > 0);
  REQUIRE(incremental >= 30);
}
