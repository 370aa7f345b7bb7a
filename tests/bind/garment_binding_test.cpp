#include "support/test_support.h"
#include "fuzz/fuzz_entries.h"
#include "validate/fixtures.h"

#include "tryon/bind/binding_io.h"
#include "tryon/body/garment.h"
#include "tryon/body/mannequin.h"
#include "tryon/bind/garment_binding.h"
#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/io/mesh_io.h"
#include "tryon/io/mhclo.h"

#include <Eigen/Geometry>
#include <tbb/global_control.h>

#include <cstring>
#include <fstream>

using namespace tryon;

namespace {

double relative_error(const MatrixX3dR& a, const MatrixX3dR& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1e-300, b.cwiseAbs().maxCoeff());
}

struct Case {
  std::string name;
  TriangleMesh body, garment;
};

// A synthetic pair: a lumpy sphere (non-uniform triangles) and an open shell
// 1-3 cm outside it.
Case synthetic_case() {
  Case c;
  c.name = "lumpy sphere";
  c.body = make_icosphere(3);
  for (int v = 0; v < c.body.num_vertices(); ++v) {
    const Eigen::Vector3d p = c.body.V.row(v).transpose();
    c.body.V.row(v) = (p * (1.0 + 0.1 * std::sin(3 * p.x()) * std::cos(2 * p.y()))).transpose();
  }
  c.garment = make_icosphere(3, 1.15);
  std::vector<int> drop;
  for (int f = 0; f < c.garment.num_faces(); ++f)
    if (c.garment.V(c.garment.F(f, 0), 1) > 0.9) drop.push_back(f);
  c.garment = test::without_faces(c.garment, drop);
  remove_unreferenced_vertices(c.garment);
  return c;
}

// The embedded default: the generated mannequin in its suit (no data needed).
Case mannequin_case() {
  Case c;
  c.name = "mannequin suit";
  const body::Mannequin m = body::generate_mannequin(body::default_body_parameters());
  c.body = m.mesh;
  c.garment = body::generate_garment(m, body::GarmentType::Suit).mesh;
  return c;
}

std::vector<Case> cases() {
  std::vector<Case> out = {synthetic_case(), mannequin_case()};
  const auto base_path = test::find_data("makehuman/base.obj");
  const auto body = test::makehuman_body();
  if (!base_path || !body) return out;
  const TriangleMesh base = io::read_mesh(*base_path);
  for (const std::string name : {"male_casualsuit01", "female_sportsuit01"}) {
    const auto dir = test::find_data("makehuman/clothes/" + name);
    if (!dir) continue;
    Case c;
    c.name = name;
    c.body = *body;
    c.garment = io::read_mesh(*dir / (name + ".obj"));
    c.garment.V = io::place_mhclo_garment(io::read_mhclo(*dir / (name + ".mhclo")), base.V) * 0.1;
    out.push_back(std::move(c));
  }
  return out;
}

bool same_terms(const bind::GarmentBinding& a, const bind::GarmentBinding& b, double tolerance) {
  if (a.offsets != b.offsets || a.terms.size() != b.terms.size()) return false;
  for (std::size_t i = 0; i < a.terms.size(); ++i) {
    const auto &x = a.terms[i], &y = b.terms[i];
    if (x.face != y.face) return false;
    for (auto [u, v] : {std::pair{x.weight, y.weight}, {x.l1, y.l1}, {x.l2, y.l2}, {x.l3, y.l3}, {x.d, y.d}})
      if (std::abs(u - v) > tolerance) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("the three backends bind identically and weights sum to 1", "[bind]") {
  for (const Case& c : cases()) {
    INFO(c.name);
    bind::BindOptions o;
    o.spatial.backend = spatial::Backend::BruteForce;
    const bind::GarmentBinding brute = bind::bind_garment_to_body(c.body, c.garment, o);
    o.spatial.backend = spatial::Backend::UniformGrid;
    const bind::GarmentBinding grid = bind::bind_garment_to_body(c.body, c.garment, o);
    o.spatial.backend = spatial::Backend::AabbTree;
    bind::BindReport report;
    const bind::GarmentBinding tree = bind::bind_garment_to_body(c.body, c.garment, o, &report);
    REQUIRE(same_terms(brute, grid, 1e-12));
    REQUIRE(same_terms(brute, tree, 1e-12));
    REQUIRE(report.vertices == c.garment.num_vertices());
    for (int v = 0; v < tree.num_garment_vertices(); ++v) {
      const int count = tree.offsets[v + 1] - tree.offsets[v];
      REQUIRE(count >= 1);
      REQUIRE(count <= o.max_triangles);
      double sum = 0;
      for (int k = tree.offsets[v]; k < tree.offsets[v + 1]; ++k) sum += tree.terms[k].weight;
      REQUIRE(std::abs(sum - 1.0) < 1e-12);
    }
  }
}

TEST_CASE("rest pose round trip, rigid motion, and scaling of the offsets", "[bind]") {
  for (const Case& c : cases()) {
    INFO(c.name);
    const bind::GarmentBinding b = bind::bind_garment_to_body(c.body, c.garment);
    REQUIRE(relative_error(bind::apply_binding(b, c.body), c.garment.V) < 1e-9);

    // Rotation plus translation: the garment follows rigidly.
    const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    const Eigen::RowVector3d t(0.3, -1.2, 2.5);
    TriangleMesh moved = c.body;
    moved.V = (c.body.V * R.transpose()).rowwise() + t;
    const MatrixX3dR expected = (c.garment.V * R.transpose()).rowwise() + t;
    REQUIRE(relative_error(bind::apply_binding(b, moved), expected) < 1e-9);

    // Uniform scaling by s: areas by s^2, so sqrt(A / A0) d scales by s.
    for (double s : {0.5, 2.0}) {
      TriangleMesh scaled = c.body;
      scaled.V *= s;
      REQUIRE(relative_error(bind::apply_binding(b, scaled), s * c.garment.V) < 1e-9);
    }
  }
}

TEST_CASE("range filter keeps the nearest triangle, far vertices fall back and are counted", "[bind]") {
  const Case c = synthetic_case();
  bind::BindOptions o;
  o.min_distance = 10.0;  // above every distance: only the nearest survives
  o.max_distance = 20.0;
  const bind::GarmentBinding only_nearest = bind::bind_garment_to_body(c.body, c.garment, o);
  bind::BindOptions one;
  one.max_triangles = 1;
  const bind::GarmentBinding nearest = bind::bind_garment_to_body(c.body, c.garment, one);
  REQUIRE(only_nearest.terms.size() == static_cast<std::size_t>(c.garment.num_vertices()));
  for (std::size_t i = 0; i < nearest.terms.size(); ++i) REQUIRE(only_nearest.terms[i].face == nearest.terms[i].face);

  bind::BindOptions tight;
  tight.max_distance = 0.001;  // the shell is 1-30 cm out: nothing within range
  bind::BindReport report;
  const bind::GarmentBinding fallback = bind::bind_garment_to_body(c.body, c.garment, tight, &report);
  REQUIRE(report.fell_back_to_nearest == c.garment.num_vertices());
  REQUIRE(relative_error(bind::apply_binding(fallback, c.body), c.garment.V) < 1e-9);
}

TEST_CASE("a vertex on the body surface binds to that triangle alone with weight 1", "[bind]") {
  const TriangleMesh body = make_icosphere(2);
  TriangleMesh garment;
  garment.V = body.V.topRows(5);  // on body vertices: distance 0
  garment.F.resize(0, 3);
  bind::BindReport report;
  const bind::GarmentBinding b = bind::bind_garment_to_body(body, garment, {}, &report);
  REQUIRE(report.on_surface == 5);
  for (int v = 0; v < 5; ++v) {
    REQUIRE(b.offsets[v + 1] - b.offsets[v] == 1);
    REQUIRE(b.terms[b.offsets[v]].weight == 1.0);
  }
  REQUIRE(relative_error(bind::apply_binding(b, body), garment.V) < 1e-12);
}

TEST_CASE("binding is bit-identical for 1 and 2 threads", "[bind]") {
  const Case c = cases().back();
  bind::GarmentBinding one, two;
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
    one = bind::bind_garment_to_body(c.body, c.garment);
  }
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 2);
    two = bind::bind_garment_to_body(c.body, c.garment);
  }
  REQUIRE(same_terms(one, two, 0.0));
  MatrixX3dR a, b;
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
    bind::GarmentDeformer d(one, c.body.F);
    d.deform(c.body.V * 1.01, a);
  }
  bind::GarmentDeformer d(one, c.body.F);
  d.deform(c.body.V * 1.01, b);
  REQUIRE(a == b);
}

TEST_CASE("zero-area body triangles never make NaN", "[bind]") {
  Case c = synthetic_case();
  // Collapse face 0 of the body to a point: it must not be bound (A0 = 0).
  TriangleMesh body = c.body;
  const int a = body.F(0, 0), b = body.F(0, 1), cc = body.F(0, 2);
  body.V.row(b) = body.V.row(a);
  body.V.row(cc) = body.V.row(a);
  bind::BindReport report;
  const bind::GarmentBinding binding = bind::bind_garment_to_body(body, c.garment, {}, &report);
  REQUIRE(report.degenerate_body_faces >= 1);
  for (const auto& t : binding.terms) REQUIRE(t.area0 > 0);
  REQUIRE(bind::apply_binding(binding, body).allFinite());
  // A face that collapses in a deformed frame gives a finite result too.
  TriangleMesh collapsed = c.body;
  for (int f = 0; f < 50; ++f) collapsed.V.row(collapsed.F(f, 1)) = collapsed.V.row(collapsed.F(f, 0));
  const bind::GarmentBinding rest = bind::bind_garment_to_body(c.body, c.garment);
  REQUIRE(bind::apply_binding(rest, collapsed).allFinite());
}

TEST_CASE("binding file round trip and rejection of mismatched or corrupt files", "[bind]") {
  const Case c = synthetic_case();
  const bind::GarmentBinding b = bind::bind_garment_to_body(c.body, c.garment);
  test::ScratchDir dir;
  bind::save_binding(dir / "g.binding", b);
  const bind::GarmentBinding back = bind::load_binding(dir / "g.binding");
  REQUIRE(same_terms(b, back, 0.0));
  REQUIRE(back.garment_faces == c.garment.F);
  REQUIRE(back.body_rest_checksum == b.body_rest_checksum);
  REQUIRE(bind::apply_binding(back, c.body) == bind::apply_binding(b, c.body));

  REQUIRE_THROWS_WITH(bind::check_body_matches(b, make_icosphere(2), "other.obj"), Catch::Contains("other.obj has"));
  REQUIRE_THROWS_AS(bind::apply_binding(b, make_icosphere(2)), InvalidInput);
  // Same counts, other faces.
  TriangleMesh shuffled = c.body;
  shuffled.F.row(0).swap(shuffled.F.row(1));
  REQUIRE_THROWS_WITH(bind::check_body_matches(b, shuffled, "b.obj"), Catch::Contains("other faces"));

  std::string bytes = read_file_to_string(dir / "g.binding");
  test::write_text(dir / "truncated.binding", bytes.substr(0, bytes.size() / 2));
  REQUIRE_THROWS_AS(bind::load_binding(dir / "truncated.binding"), InvalidInput);
  bytes[bytes.size() / 2] ^= 0x5a;
  test::write_text(dir / "corrupt.binding", bytes);
  REQUIRE_THROWS_WITH(bind::load_binding(dir / "corrupt.binding"), Catch::Contains("checksum"));
  test::write_text(dir / "junk.binding", "hello");
  REQUIRE_THROWS_WITH(bind::load_binding(dir / "junk.binding"), Catch::Contains("not a tryon binding"));

  // A file with a valid checksum but a non-finite number (a writer's bug):
  // refused on reading, naming the term, not blamed on a deformed output.
  std::string payload = read_file_to_string(dir / "g.binding");
  payload.resize(payload.size() - 8);  // without the checksum
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(payload.data() + payload.size() - 8, &nan, 8);  // the last term's weight
  const int last_vertex = b.num_garment_vertices() - 1;
  const int last_term = static_cast<int>(b.terms.size()) - b.offsets[last_vertex] - 1;
  REQUIRE_THROWS_WITH(bind::parse_binding(fuzz::with_checksum(payload), "nan.binding"),
                      Catch::Contains("nan.binding: garment vertex " + std::to_string(last_vertex) + ", term " +
                                      std::to_string(last_term) + " holds a non-finite number"));
}

TEST_CASE("bad binding input: clear errors", "[bind]") {
  const Case c = synthetic_case();
  bind::BindOptions o;
  o.max_triangles = 0;
  REQUIRE_THROWS_WITH(bind::bind_garment_to_body(c.body, c.garment, o), Catch::Contains("m (triangles per vertex)"));
  o = {};
  o.min_distance = 0.1;
  o.max_distance = 0.01;
  REQUIRE_THROWS_WITH(bind::bind_garment_to_body(c.body, c.garment, o), Catch::Contains("larger than max"));
  TriangleMesh nan = c.garment;
  nan.V(3, 0) = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_THROWS_WITH(bind::bind_garment_to_body(c.body, nan), Catch::Contains("garment: vertex 3"));
  REQUIRE_THROWS_AS(bind::bind_garment_to_body(TriangleMesh{}, c.garment), InvalidInput);
  REQUIRE_THROWS_AS(bind::bind_garment_to_body(c.body, TriangleMesh{}), InvalidInput);
}

TEST_CASE("a sliver body triangle of positive area binds without NaN", "[bind]") {
  // Corners almost collinear: the Gram-matrix barycentrics cancel to 0/0 here.
  TriangleMesh body;
  body.V.resize(3, 3);
  body.V << 0, 0, 0, 1, 0, 0, 2, 1e-9, 0;
  body.F.resize(1, 3);
  body.F << 0, 1, 2;
  TriangleMesh garment;
  garment.V.resize(1, 3);
  garment.V << 0.5, 0.1, 0.2;
  garment.F.resize(0, 3);
  const bind::GarmentBinding b = bind::bind_garment_to_body(body, garment);
  REQUIRE(b.terms.size() == 1);
  REQUIRE(std::isfinite(b.terms[0].l1));
  REQUIRE(std::isfinite(b.terms[0].l2));
  REQUIRE(std::isfinite(b.terms[0].l3));
  const MatrixX3dR back = bind::apply_binding(b, body);
  REQUIRE(back.allFinite());
  REQUIRE((back - garment.V).norm() < 1e-6);
}
