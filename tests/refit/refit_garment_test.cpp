#include "reshape/reshape_fixtures.h"
#include "support/makehuman_sweep.h"
#include "support/test_support.h"

#include "tryon/body/garment.h"
#include "tryon/body/mannequin.h"
#include "tryon/core/errors.h"
#include "tryon/io/mesh_io.h"
#include "tryon/io/mhclo.h"
#include "tryon/refit/refit_garment.h"
#include "tryon/reshape/makehuman.h"
#include "tryon/validate/intersections.h"
#include "tryon/validate/mesh_report.h"
#include "tryon/verify/frame_verifier.h"

#include <limits>
#include <tbb/global_control.h>

#include <algorithm>
#include <map>

using namespace tryon;

namespace {

// What every refit must give, checked independently of the refit's own report.
// `max_opening_growth`: how much longer a boundary loop may get than after
// the global adjustment (an opening that lies inside the skin, as the
// MakeHuman garments' collars and cuffs do, must grow to get out).
void check_refit_bars(const TriangleMesh& body, const TriangleMesh& garment, const refit::RefitResult& r,
                      double min_clearance, double max_opening_growth = 0.05) {
  // Proven clean by a fresh verifier run, with the clearance threshold.
  verify::VerifyOptions vo;
  vo.clearance_threshold = min_clearance;
  const verify::FrameReport v = verify::verify_frame(body, r.garment, vo);
  INFO("status " << verify::to_string(v.status) << ", pairs " << v.intersecting_pairs.size() << ", inside "
                 << v.inside_vertices.size() << ", min clearance " << v.clearance.min);
  CHECK(r.is_clean);
  CHECK(v.status == verify::FrameStatus::Clean);
  CHECK(v.clearance.min >= min_clearance);
  CHECK(r.inside_after == 0);
  // Topology unchanged, boundary loops preserved.
  CHECK(r.garment.F == garment.F);
  CHECK(r.garment.num_vertices() == garment.num_vertices());
  validate::MeshAnalysisOptions topo;
  topo.check_self_intersections = false;
  CHECK(validate::analyse_mesh(r.garment, topo).boundary_loops == validate::analyse_mesh(garment, topo).boundary_loops);
  // The openings keep their size (against the global adjustment's result).
  INFO("boundary length ratio " << r.boundary_length_ratio_min << " .. " << r.boundary_length_ratio_max);
  CHECK(r.boundary_length_ratio_min > 0.95);
  CHECK(r.boundary_length_ratio_max < 1 + max_opening_growth);
}

double median_abs_ease_change(const refit::RefitResult& r) { return r.ease_regions.front().abs_change_median; }

// The refit made no crossing of the garment with itself, checked
// independently of its own bookkeeping (exact test of both meshes).
void check_no_crossings_made(const TriangleMesh& garment, const refit::RefitResult& r) {
  const auto before = validate::self_intersecting_face_pairs(garment);
  const auto after = validate::self_intersecting_face_pairs(r.garment);
  INFO("self-intersections: input " << before.size() << ", after " << after.size());
  CHECK(after.size() <= before.size());
  CHECK(static_cast<int>(after.size()) == r.self_intersections_after);
  CHECK(r.introduced_self_intersections.empty());
}

struct MannequinCase {
  body::Mannequin template_body;
  body::Garment garment;
};

const MannequinCase& mannequin_case(body::GarmentType type) {
  static std::map<body::GarmentType, MannequinCase> cache;
  auto it = cache.find(type);
  if (it == cache.end()) {
    MannequinCase c;
    c.template_body = body::generate_mannequin(body::default_body_parameters());
    c.garment = body::generate_garment(c.template_body, type);
    it = cache.emplace(type, std::move(c)).first;
  }
  return it->second;
}

// A MakeHuman garment placed by its .mhclo on the default human (the
// template) and one body of the slider sweep (tests/support/makehuman_sweep.h).
struct MakehumanRefitCase {
  TriangleMesh template_body, body, garment;
};

MakehumanRefitCase makehuman_refit_case(const std::filesystem::path& dir, const std::string& garment_name,
                                        const std::string& body_name) {
  const reshape::MakehumanData& mh = *test::makehuman_data();
  const MatrixX3dR V_template = reshape::makehuman_vertices(mh, reshape::MakehumanShape{});
  MakehumanRefitCase c;
  c.template_body = reshape::makehuman_body_mesh(mh, V_template);
  const auto sweep = test::makehuman_shape_sweep();
  const auto it = std::find_if(sweep.begin(), sweep.end(), [&](const auto& s) { return s.name == body_name; });
  REQUIRE(it != sweep.end());
  c.body = reshape::makehuman_body_mesh(mh, reshape::makehuman_vertices(mh, it->shape));
  const std::filesystem::path folder = dir / "clothes" / garment_name;
  c.garment = io::read_mesh(folder / (garment_name + ".obj"));
  c.garment.V = io::place_mhclo_garment(io::read_mhclo(folder / (garment_name + ".mhclo")), V_template);
  return c;
}

}  // namespace

TEST_CASE("refit moves a mannequin shirt onto reshaped mannequins with no penetration", "[refit]") {
  const MannequinCase& c = mannequin_case(body::GarmentType::Shirt);
  body::BodyParameters wide = body::default_body_parameters();
  wide.waist_girth = 0.95;
  wide.chest_girth = 1.06;
  body::BodyParameters tall = body::default_body_parameters();
  tall.height = 1.90;
  tall.arm_length = 0.59;
  tall.leg_length = 0.92;
  for (const body::BodyParameters& p : {wide, tall}) {
    const body::Mannequin b = body::generate_mannequin(p);
    const refit::RefitResult r = refit::refit_garment(c.template_body.mesh, b.mesh, c.garment.mesh);
    check_refit_bars(b.mesh, c.garment.mesh, r, 0.002);
    CHECK(r.introduced_self_intersections.empty());
    CHECK(median_abs_ease_change(r) < 0.003);
    // The generated garment sits at its ease outside the template: nothing inside to begin with.
    CHECK(r.inside_template == 0);
  }
}

TEST_CASE("refit of mannequin trousers to a slim body keeps tight tight and loose loose", "[refit]") {
  const MannequinCase& c = mannequin_case(body::GarmentType::Trousers);
  body::BodyParameters slim = body::default_body_parameters();
  slim.waist_girth = 0.70;
  slim.hip_girth = 0.92;
  const body::Mannequin b = body::generate_mannequin(slim);
  const refit::RefitResult r = refit::refit_garment(c.template_body.mesh, b.mesh, c.garment.mesh);
  check_refit_bars(b.mesh, c.garment.mesh, r, 0.002);
  CHECK(median_abs_ease_change(r) < 0.003);
  for (const refit::EaseRegionStats& e : r.ease_regions) {
    INFO(e.name << ": " << e.same_class_fraction);
    if (e.name != "inside" && e.vertices > 50) CHECK(e.same_class_fraction > 0.8);
  }
}

TEST_CASE("refit resolves a MakeHuman garment that penetrates its own template", "[refit][makehuman]") {
  TRYON_REQUIRE_DATA(dir, "makehuman");
  const reshape::MakehumanData& mh = *test::makehuman_data();
  // base.obj itself (metres), where data/README.md counts the penetrations.
  const TriangleMesh body = reshape::makehuman_body_mesh(mh, mh.V_base);
  TriangleMesh garment = io::read_mesh(dir / "clothes/female_sportsuit01/female_sportsuit01.obj");
  garment.V = io::place_mhclo_garment(io::read_mhclo(dir / "clothes/female_sportsuit01/female_sportsuit01.mhclo"), mh.V_base);
  // The target body is the template itself: only the penetrations change.
  const refit::RefitResult r = refit::refit_garment(body, body, garment);
  CHECK(r.inside_template >= 86);  // data/README.md: 86 to 461 vertices inside
  CHECK(r.inside_after_global == r.inside_template);  // the binding reproduces the rest pose
  check_refit_bars(body, garment, r, 0.002, 0.4);
  // Only the penetrating region moved: most vertices keep their ease.
  CHECK(median_abs_ease_change(r) < 0.003);
  // Vertices that were outside at more than the clearance and were not
  // pushed moved only with the smoothing of their neighbours.
  CHECK(r.moved_case_one >= r.inside_template);
}

TEST_CASE("mhclo placement on reshaped MakeHuman vertices needs no unit or floor conversion", "[refit][makehuman]") {
  TRYON_REQUIRE_DATA(dir, "makehuman");
  const reshape::MakehumanData& mh = *test::makehuman_data();
  // makehuman_vertices works in metres and moves the body onto the floor:
  // the .mhclo offsets scale with the base's own reference distances and the
  // barycentric weights sum to 1, so placing on that same list gives the
  // garment in the same units and frame, with no factor or shift to apply.
  const MatrixX3dR V = reshape::makehuman_vertices(mh, test::makehuman_shape_sweep()[3].shape);
  REQUIRE(reshape::makehuman_body_mesh(mh, V).V.col(1).minCoeff() == 0.0);
  const Eigen::RowVector3d shift(0.3, -1.2, 0.05);
  for (const char* name : {"female_casualsuit01", "female_sportsuit01", "male_casualsuit01", "male_casualsuit03"}) {
    INFO(name);
    const io::MhcloFitting fit = io::read_mhclo(dir / "clothes" / name / (std::string(name) + ".mhclo"));
    const MatrixX3dR metres = io::place_mhclo_garment(fit, V);
    const MatrixX3dR decimetres = io::place_mhclo_garment(fit, MatrixX3dR(10.0 * V));
    CHECK((decimetres * 0.1 - metres).cwiseAbs().maxCoeff() < 1e-12);
    const MatrixX3dR shifted = io::place_mhclo_garment(fit, MatrixX3dR(V.rowwise() + shift));
    // The weights are printed with 6 digits (their sums are 1 to about 1e-5), so
    // a 1.2 m shift moves the garment by some micrometres relative to the body.
    CHECK(((shifted.rowwise() - shift) - metres).cwiseAbs().maxCoeff() < 5e-5);
  }
}

TEST_CASE("refit fits a MakeHuman garment to a reshaped MakeHuman body", "[refit][makehuman]") {
  TRYON_REQUIRE_DATA(dir, "makehuman");
  const reshape::MakehumanData& mh = *test::makehuman_data();
  // Template: MakeHuman's default human, the garment placed on its vertices.
  const MatrixX3dR V_template = reshape::makehuman_vertices(mh, reshape::MakehumanShape{});
  const TriangleMesh template_body = reshape::makehuman_body_mesh(mh, V_template);
  const io::MhcloFitting fit = io::read_mhclo(dir / "clothes/male_casualsuit03/male_casualsuit03.mhclo");
  TriangleMesh garment = io::read_mesh(dir / "clothes/male_casualsuit03/male_casualsuit03.obj");
  garment.V = io::place_mhclo_garment(fit, V_template);
  const auto sweep = test::makehuman_shape_sweep();
  // "tall": the height slider at 1 (2.38 m, inside the reshape predictor's
  // feasible range: refit_bench --feasibility), where offsets scaled with the
  // triangles' area would change the ease by 4.6 mm (median).
  for (const char* name : {"waist-large", "heavy", "tall"}) {
    const auto it = std::find_if(sweep.begin(), sweep.end(), [&](const auto& s) { return s.name == name; });
    REQUIRE(it != sweep.end());
    const MatrixX3dR Vb = reshape::makehuman_vertices(mh, it->shape);
    const TriangleMesh body = reshape::makehuman_body_mesh(mh, Vb);
    INFO(name);
    // MakeHuman's own target combinations make neighbouring toes touch
    // (docs/reshape.md: every body of the sweep, the template too, has 50 to
    // 56 such pairs, below 3 cm): allowed there, far below the garment.
    double pairs_top = -1;
    for (const auto& p : validate::self_intersecting_face_pairs(body))
      for (int f : p)
        for (int k = 0; k < 3; ++k) pairs_top = std::max(pairs_top, body.V(body.F(f, k), 1));
    CHECK(pairs_top < 0.04);
    CHECK(pairs_top < garment.V.col(1).minCoeff() - 0.02);
    const refit::RefitResult r = refit::refit_garment(template_body, body, garment);
    check_refit_bars(body, garment, r, 0.002, 0.4);
    CHECK(r.introduced_self_intersections.empty());
    CHECK(median_abs_ease_change(r) < 0.003);
    // MakeHuman's own fitting on the same body (the same vertex list) penetrates.
    TriangleMesh placed = garment;
    placed.V = io::place_mhclo_garment(fit, Vb);
    CHECK(verify::verify_frame(body, placed).status == verify::FrameStatus::Penetrating);
  }
}

TEST_CASE("refit adds no garment self-intersection where the fine tuning or the global adjustment made them", "[refit][makehuman]") {
  TRYON_REQUIRE_DATA(dir, "makehuman");
  // male_casualsuit01 on waist-large: the cuff's layers crossed in the fine
  // tuning (smoothing, pushes beside the turned-back cuff); female_sportsuit01
  // on short: the global adjustment folds the shoulders' offsets (11 pairs);
  // male_casualsuit03 on bust-large (beyond the feasible range, 6.5 sd): the
  // global adjustment made 51 pairs at the armpits.
  const std::pair<const char*, const char*> cases[] = {
      {"male_casualsuit01", "waist-large"}, {"female_sportsuit01", "short"}, {"male_casualsuit03", "bust-large"}};
  for (const auto& [garment_name, body_name] : cases) {
    INFO(garment_name << " on " << body_name);
    const auto [template_body, body, garment] = makehuman_refit_case(dir, garment_name, body_name);
    const refit::RefitResult r = refit::refit_garment(template_body, body, garment);
    check_refit_bars(body, garment, r, 0.002, 0.4);
    CHECK(median_abs_ease_change(r) < 0.003);
    INFO("self-intersections after the global adjustment " << r.self_intersections_after_global);
    check_no_crossings_made(garment, r);
    if (std::string(body_name) == "short") {
      // The repair and the guard ran here: the same garment on one thread.
      REQUIRE(r.global_repair_attempts > 0);
      tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
      CHECK(refit::refit_garment(template_body, body, garment).garment.V == r.garment.V);
    }
  }
}

TEST_CASE("refit moves apart, along separating axes, the crossings its pushes make at the armpits", "[refit][makehuman]") {
  TRYON_REQUIRE_DATA(dir, "makehuman");
  const auto [template_body, body, garment] = makehuman_refit_case(dir, "female_sportsuit01", "bust-large");

  // Without the untangling the lift rounds leave crossings at the armpits
  // (the sleeve and the side panel pushed towards the two sides of the
  // crease): the case needs it.
  refit::RefitOptions without_untangling;
  without_untangling.untangle_passes = 0;
  const refit::RefitResult lifted = refit::refit_garment(template_body, body, garment, without_untangling);
  REQUIRE(lifted.is_clean);
  REQUIRE(!lifted.introduced_self_intersections.empty());
  CHECK(lifted.untangling.runs == 0);
  CHECK(lifted.untangling.moved_vertices == 0);

  const refit::RefitResult r = refit::refit_garment(template_body, body, garment);
  // Clean by a fresh verifier (every vertex at least the clearance away:
  // the untangling's moves keep it), openings as for every MakeHuman refit.
  check_refit_bars(body, garment, r, 0.002, 0.4);
  CHECK(median_abs_ease_change(r) < 0.003);
  INFO("self-intersections without the untangling " << lifted.self_intersections_after);
  check_no_crossings_made(garment, r);
  // The untangling did it: runs kept, vertices moved.
  CHECK(r.untangling.kept >= 1);
  CHECK(r.untangling.moved_vertices > 0);
  CHECK(r.untangling.pairs_after < r.untangling.pairs_before);
  // Deterministic for any thread count.
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  CHECK(refit::refit_garment(template_body, body, garment).garment.V == r.garment.V);
}

TEST_CASE("refit pushes a garment vertex out of a sphere and a sphere bump out of a garment", "[refit]") {
  // Body: unit sphere (r = 0.1 m). Garment: a shell at r = 0.11 made of the
  // same sphere's faces with one vertex dented 2 cm inside (case one).
  const TriangleMesh body = make_icosphere(3, 0.1);
  TriangleMesh dented = make_icosphere(3, 0.11);
  dented.V.row(0) *= 0.08 / 0.11;
  const refit::RefitResult r = refit::refit_garment(body, body, dented);
  CHECK(r.inside_template == 1);
  CHECK(r.rounds.front().case_one_inside == 1);
  CHECK(r.is_clean);
  CHECK(r.fitted_ease[0] >= 0.002);
  // Case two: the body grows a bump under a garment face while every garment
  // vertex stays outside it.
  TriangleMesh bumped = body;
  // A coarse garment over a fine body: the shell at subdivision 1 has big faces.
  const TriangleMesh coarse = make_icosphere(1, 0.11);
  const Eigen::Vector3d c0 = (coarse.V.row(coarse.F(0, 0)) + coarse.V.row(coarse.F(0, 1)) + coarse.V.row(coarse.F(0, 2))).transpose() / 3;
  int bump = 0;
  for (int v = 0; v < body.num_vertices(); ++v)
    if (body.V.row(v).dot(c0.normalized()) > body.V.row(bump).dot(c0.normalized())) bump = v;
  bumped.V.row(bump) = (0.113 * c0.normalized()).transpose();  // through the face's plane, between its corners
  verify::VerifyOptions no_clearance;
  no_clearance.compute_clearance = false;
  const verify::FrameReport before = verify::verify_frame(bumped, coarse, no_clearance);
  REQUIRE(before.status == verify::FrameStatus::Penetrating);
  REQUIRE(before.inside_vertices.empty());  // no garment vertex inside: case two
  const refit::RefitResult r2 = refit::refit_garment(bumped, bumped, coarse);
  CHECK(r2.rounds.front().case_two_body_vertices >= 1);
  CHECK(r2.is_clean);
}

TEST_CASE("refit keeps the ease allowance on a larger body unless asked to scale offsets with area", "[refit]") {
  // Template: sphere r = 0.1 m; body: the same faces scaled by 1.5 (every
  // triangle 2.25 times larger). Garment: a shell 1 cm outside the template.
  const TriangleMesh tmpl = make_icosphere(3, 0.1);
  TriangleMesh big = tmpl;
  big.V *= 1.5;
  const TriangleMesh shell = make_icosphere(2, 0.11);
  const refit::RefitResult kept = refit::refit_garment(tmpl, big, shell);
  REQUIRE(kept.is_clean);
  // The ease is an absolute distance: the shell stays about 1 cm outside.
  CHECK(median_abs_ease_change(kept) < 0.001);
  refit::RefitOptions scaled;
  scaled.scale_offsets_with_area = true;  // coat-to-mesh's sqrt(A / A0), as for animation
  const refit::RefitResult grown = refit::refit_garment(tmpl, big, shell, scaled);
  REQUIRE(grown.is_clean);
  // sqrt(2.25) = 1.5: the offsets grow by half, about 5 mm.
  CHECK(median_abs_ease_change(grown) > 0.004);
  CHECK(median_abs_ease_change(grown) < 0.006);
}

TEST_CASE("refit refuses bodies of another topology, open bodies and far garments", "[refit]") {
  const TriangleMesh body = make_icosphere(3, 0.1);
  const TriangleMesh garment = make_icosphere(2, 0.11);
  SECTION("another topology") {
    CHECK_THROWS_AS(refit::refit_garment(body, make_icosphere(2, 0.1), garment), InvalidInput);
    TriangleMesh flipped = body;
    std::swap(flipped.F(5, 1), flipped.F(5, 2));
    CHECK_THROWS_WITH(refit::refit_garment(body, flipped, garment), Catch::Contains("face 5"));
  }
  SECTION("open template body") {
    TriangleMesh open = body;
    open.F.conservativeResize(open.num_faces() - 1, 3);
    CHECK_THROWS_AS(refit::refit_garment(open, open, garment), TopologyError);
  }
  SECTION("garment far from the body") {
    TriangleMesh far = garment;
    far.V.col(0).array() += 1.0;
    CHECK_THROWS_WITH(refit::refit_garment(body, body, far), Catch::Contains("max distance"));
  }
  SECTION("options") {
    refit::RefitOptions o;
    o.min_clearance = 0;
    CHECK_THROWS_AS(refit::refit_garment(body, body, garment, o), InvalidInput);
    o = {};
    o.time_budget_s = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_WITH(refit::refit_garment(body, body, garment, o), Catch::Contains("time_budget_s"));
    o = {};
    o.untangle_passes = -1;
    CHECK_THROWS_WITH(refit::refit_garment(body, body, garment, o), Catch::Contains("untangle_passes"));
  }
  SECTION("a body in other units than its template (a metre body read at 0.1)") {
    TriangleMesh small = body;
    small.V *= 0.1;
    CHECK_THROWS_WITH(refit::refit_garment(body, small, garment), Catch::Contains("are they in the same units?"));
    TriangleMesh large = body;
    large.V *= 10.0;
    CHECK_THROWS_WITH(refit::refit_garment(body, large, garment), Catch::Contains("ratio 10"));
    large = body;
    large.V *= 1.9;  // a big but plausible change of shape
    CHECK_NOTHROW(refit::refit_garment(body, large, garment));
  }
}

TEST_CASE("refit says why it stopped, keeps its best round, and reports a body that intersects itself", "[refit]") {
  const TriangleMesh body = make_icosphere(3, 0.1);
  TriangleMesh dented = make_icosphere(3, 0.11);
  dented.V.row(0) *= 0.08 / 0.11;  // one vertex 2 cm inside: case one
  const refit::RefitResult clean = refit::refit_garment(body, body, dented);
  REQUIRE(clean.is_clean);
  CHECK(clean.stop_reason == "clean");
  CHECK(clean.kept_round == clean.iterations);
  CHECK_FALSE(clean.diverged);
  CHECK(clean.body_self_intersections == 0);

  // A budget already spent: the global adjustment is returned, and said so.
  refit::RefitOptions spent;
  spent.time_budget_s = 1e-9;
  const refit::RefitResult cut = refit::refit_garment(body, body, dented, spent);
  CHECK(cut.budget_reached);
  CHECK_FALSE(cut.is_clean);
  CHECK(cut.iterations == 0);
  CHECK(cut.kept_round == 0);
  CHECK_THAT(cut.stop_reason, Catch::StartsWith("the time budget of 1e-09 s was spent after 0 rounds"));

  // Clean in its only round: "clean", not "the iteration limit".
  refit::RefitOptions one;
  one.max_iterations = 1;
  TriangleMesh deep = make_icosphere(3, 0.11);
  for (int v = 0; v < deep.num_vertices(); ++v)
    if (deep.V(v, 1) > 0.09) deep.V.row(v) *= 0.5;
  const refit::RefitResult single = refit::refit_garment(body, body, deep, one);
  REQUIRE(single.is_clean);
  CHECK(single.stop_reason == "clean");
  CHECK(single.kept_round == 1);

  // Two spheres pressed into each other: the body's own crossings are counted.
  TriangleMesh two = body;
  const TriangleMesh other = make_icosphere(3, 0.1);
  two.V.conservativeResize(body.num_vertices() + other.num_vertices(), 3);
  two.V.bottomRows(other.num_vertices()) = other.V.rowwise() + Eigen::RowVector3d(0.15, 0, 0);
  two.F.conservativeResize(body.num_faces() + other.num_faces(), 3);
  two.F.bottomRows(other.num_faces()) = other.F.array() + body.num_vertices();
  TriangleMesh shell = make_icosphere(3, 0.11);
  const refit::RefitResult pressed = refit::refit_garment(two, two, shell);
  CHECK(pressed.body_self_intersections > 0);
}

TEST_CASE("refit gives the same garment for 1 and 2 threads", "[refit]") {
  const MannequinCase& c = mannequin_case(body::GarmentType::Shirt);
  body::BodyParameters p = body::default_body_parameters();
  p.chest_girth = 1.10;
  const body::Mannequin b = body::generate_mannequin(p);
  refit::RefitResult one, two;
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
    one = refit::refit_garment(c.template_body.mesh, b.mesh, c.garment.mesh);
  }
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 2);
    two = refit::refit_garment(c.template_body.mesh, b.mesh, c.garment.mesh);
  }
  CHECK(one.garment.V == two.garment.V);
  CHECK(one.iterations == two.iterations);
}

TEST_CASE("refit on a body that presses into itself ends with its best round and says why", "[refit][makehuman]") {
  TRYON_REQUIRE_DATA(dir, "makehuman");
  const reshape::MakehumanData& mh = *test::makehuman_data();
  const MatrixX3dR V_template = reshape::makehuman_vertices(mh, reshape::MakehumanShape{});
  const TriangleMesh template_body = reshape::makehuman_body_mesh(mh, V_template);
  // Issue 28's short heavy woman, forced through the reshape model: her body
  // intersects itself where it presses into itself, and the refit used to
  // run away on it (459,376 garment crossings, 25 s).
  reshape::ParameterVector p;
  p << 1.55, 0.35, 1.10, 1.02, 1.18, 0.50, 0.68;
  reshape::ReshapeOptions forced;
  forced.is_forced = true;
  const reshape::ReshapeResult heavy = reshape::reshape_body(test::small_makehuman_model(), p, forced);
  for (const char* name : {"female_casualsuit01", "female_sportsuit01", "male_casualsuit01", "male_casualsuit03"}) {
    INFO(name);
    const io::MhcloFitting fit = io::read_mhclo(dir / "clothes" / name / (std::string(name) + ".mhclo"));
    TriangleMesh garment = io::read_mesh(dir / "clothes" / name / (std::string(name) + ".obj"));
    garment.V = io::place_mhclo_garment(fit, V_template);
    const refit::RefitResult r = refit::refit_garment(template_body, heavy.body, garment);
    INFO(r.stop_reason << "; kept round " << r.kept_round << " of " << r.iterations);
    CHECK_FALSE(r.stop_reason.empty());
    CHECK(r.kept_round <= r.iterations);
    // The verdict is the kept positions' (a fresh verifier agrees) ...
    verify::VerifyOptions vo;
    vo.clearance_threshold = 0.002;
    const verify::FrameReport fresh = verify::verify_frame(heavy.body, r.garment, vo);
    CHECK(fresh.status == r.verdict.status);
    CHECK(fresh.intersecting_pairs.size() == r.verdict.intersecting_pairs.size());
    // ... and, not clean, the fewest violations of any round: the best
    // attempt is returned, not the last.
    const auto violations = [](const refit::RefitIteration& it) {
      return it.intersecting_pairs + it.inside_vertices + it.too_close_vertices;
    };
    if (!r.is_clean) {
      int fewest = std::numeric_limits<int>::max();
      for (const refit::RefitIteration& it : r.rounds) fewest = std::min(fewest, violations(it));
      const int kept = static_cast<int>(r.verdict.intersecting_pairs.size() + r.verdict.inside_vertices.size() +
                                        r.verdict.too_close_vertices.size());
      CHECK(kept <= fewest);
    }
    // The garment's crossings with itself stay far from a runaway.
    CHECK(r.self_intersections_after <= 10 * r.self_intersections_before + 2000);
  }
}
