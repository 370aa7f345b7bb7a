// The tape measure: definitions, invariances, the torso-only girth, bad input.
#include "reshape/reshape_fixtures.h"

#include "tryon/body/measure.h"
#include "tryon/body/population.h"
#include "tryon/core/errors.h"
#include "tryon/reshape/measure.h"

#include <tbb/global_control.h>

#include <cmath>

using namespace tryon;
using namespace tryon::reshape;

TEST_CASE("built-in measure definitions parse and are recognised by their counts", "[reshape][measure]") {
  for (const std::string& name : builtin_measure_definition_names()) {
    const MeasureDefinition d = builtin_measure_definition(name);
    REQUIRE(d.name == name);
    REQUIRE(d.landmarks.size() >= 7);
    for (const auto& [n, i] : d.landmarks) REQUIRE((i >= 0 && i < d.num_vertices));
    const auto r = recognise_template(d.num_vertices, d.num_faces);
    REQUIRE(r);
    REQUIRE(r->name == name);
  }
  REQUIRE_FALSE(recognise_template(100, 196));
  REQUIRE_THROWS_AS(builtin_measure_definition("robot"), InvalidInput);
}

TEST_CASE("a measure definition with a bad landmark or rule is refused naming it", "[reshape][measure]") {
  std::string text = builtin_measure_definition("mannequin").source_json;
  const std::string unknown = std::string(text).replace(text.find("\"from\": \"chest_front\""), 21, "\"from\": \"nose\"");
  REQUIRE_THROWS_WITH(parse_measure_definition(unknown, "d.json"), Catch::Contains("unknown landmark \"nose\""));
  const std::string out_of_range = std::string(text).replace(text.find("3386"), 4, "9999");
  REQUIRE_THROWS_WITH(parse_measure_definition(out_of_range, "d.json"), Catch::Contains("l_shoulder"));
  const std::string bad_rule = std::string(text).replace(text.find("min_between"), 11, "median_girth");
  REQUIRE_THROWS_WITH(parse_measure_definition(bad_rule, "d.json"), Catch::Contains("median_girth"));
  REQUIRE_THROWS_AS(parse_measure_definition("{", "d.json"), InvalidInput);
  // Counts and indices are integers in range (1.3e128 was an undefined
  // conversion to int; found by fuzz_measure_definition).
  const std::string huge = std::string(text).replace(text.find("6449"), 4, "1.3e128");
  REQUIRE_THROWS_WITH(parse_measure_definition(huge, "d.json"), Catch::Contains("d.json: num_vertices must be an integer"));
  const std::string fraction = std::string(text).replace(text.find("3386"), 4, "3386.5");
  REQUIRE_THROWS_WITH(parse_measure_definition(fraction, "d.json"), Catch::Contains("landmark \"l_shoulder\" must be an integer"));
}

TEST_CASE("the mannequin's tape measure converts to the survey's definitions by the population's factors",
          "[reshape][measure]") {
  // On the default mannequin the calibrated tape gives the survey values of
  // its proportions (the generator's values over the population's factors).
  const MeasureDefinition d = builtin_measure_definition("mannequin");
  const body::BodyParameters k = body::survey_to_mannequin_factors(), g = body::default_body_parameters();
  const ParameterVector tape = measure_body(body::generate_mannequin(g).mesh, d).values;
  for (int i = 0; i < kNumParameters; ++i) {
    INFO(parameter_names()[i]);
    const auto field = body::body_parameter_fields()[i].member;
    if (d.to_standard[i] != 1.0) REQUIRE(tape[i] == Approx(g.*field / (k.*field)).epsilon(1e-5));
  }
  REQUIRE(d.to_standard[1] != 1.0);
  REQUIRE(d.to_standard[5] != 1.0);
  REQUIRE(d.to_standard[6] != 1.0);
  REQUIRE(builtin_measure_definition("makehuman").to_standard == ParameterVector::Ones());
  // A factor out of [0.5, 2] or for no parameter is refused.
  std::string text = d.source_json;
  const auto at = text.find("1.097256");
  REQUIRE(at != std::string::npos);
  REQUIRE_THROWS_WITH(parse_measure_definition(std::string(text).replace(at, 8, "9.0"), "m.json"),
                      Catch::Contains("to_standard.shoulder_width"));
  const auto key = text.find("\"shoulder_width\": 1.09");
  REQUIRE(key != std::string::npos);
  REQUIRE_THROWS_WITH(parse_measure_definition(std::string(text).replace(key + 1, 14, "neck_girth"), "m.json"),
                      Catch::Contains("neck_girth"));
}

TEST_CASE("tape measure on the mannequin: construction, invariances, bad input, picture", "[reshape][measure]") {
  SECTION("agrees with the construction") {
    body::BodyParameters p = body::default_body_parameters();
    p.height = 1.82;
    p.chest_girth = 1.02;
    p.waist_girth = 0.86;
    const body::Mannequin m = body::generate_mannequin(p);
    const BodyMeasurements r = measure_body(m.mesh, builtin_measure_definition("mannequin"));
    REQUIRE(r.values[0] == Approx(body::mesh_height(m.mesh)).margin(1e-12));
    // The chest landmark lies within a few millimetres of the construction's chest
    // level, where the mannequin's girth is exact; waist = smallest girth, so not
    // larger than the girth at the construction's waist level.
    REQUIRE(std::abs(r.chest.y - m.chest_level) < 0.01);
    REQUIRE(r.chest.girth == Approx(p.chest_girth).margin(0.01));
    REQUIRE(r.waist.girth <= body::horizontal_girth(m.mesh, m.waist_level) + 1e-9);
    REQUIRE(r.hip.girth >= body::horizontal_girth(m.mesh, m.hip_level) - 1e-9);
    // Shoulder points are on top of the shoulders, close to the joints'
    // distance; the arm runs shoulder to wrist. Both are reported in the
    // survey's definitions: the landmark values over the generator's factors.
    const body::BodyParameters k = body::survey_to_mannequin_factors();
    REQUIRE(r.values[1] * k.shoulder_width == Approx(p.shoulder_width).margin(0.02));
    REQUIRE(r.values[5] * k.arm_length == Approx(p.arm_length).margin(0.02));
    REQUIRE(r.values[6] < m.joints[m.find_joint("l_hip")].position.y());
    REQUIRE(r.chest.num_loops == 1);
  }
  SECTION("invariant to translation, scales with the body") {
    const body::Mannequin m = body::generate_mannequin(body::default_body_parameters());
    const MeasureDefinition d = builtin_measure_definition("mannequin");
    const ParameterVector base = measure_body(m.mesh, d).values;
    TriangleMesh moved = m.mesh;
    moved.V.rowwise() += Eigen::RowVector3d(0.3, -0.7, 1.1);
    REQUIRE((measure_body(moved, d).values - base).cwiseAbs().maxCoeff() < 1e-9);
    TriangleMesh scaled = m.mesh;
    scaled.V *= 1.1;
    REQUIRE((measure_body(scaled, d).values - 1.1 * base).cwiseAbs().maxCoeff() < 1e-6);
  }
  SECTION("refuses bodies of another topology and non-manifold faces") {
    const MeasureDefinition d = builtin_measure_definition("mannequin");
    const TriangleMesh sphere = make_icosphere(2);
    REQUIRE_THROWS_WITH(measure_body(sphere, d), Catch::Contains("12894"));
    const body::Mannequin m = body::generate_mannequin(body::default_body_parameters());
    BodyMeasurer measurer(d, m.mesh.F);
    MatrixX3dR V = m.mesh.V;
    V(5, 1) = std::nan("");
    REQUIRE_THROWS_AS(measurer.measure(V), InvalidInput);
    MatrixX3iR open = m.mesh.F;
    open.row(0) = open.row(1);  // edge multiplicities broken
    REQUIRE_THROWS_AS(BodyMeasurer(d, open), InvalidInput);
  }
  SECTION("measurement_svg draws the planes, the landmarks and the sections") {
    const body::Mannequin m = body::generate_mannequin(body::default_body_parameters());
    const MeasureDefinition d = builtin_measure_definition("mannequin");
    const BodyMeasurements r = measure_body(m.mesh, d);
    const std::string svg = measurement_svg(m.mesh, r, "mannequin");
    REQUIRE(svg.rfind("<svg", 0) == 0);
    REQUIRE(svg.find("</svg>") != std::string::npos);
    REQUIRE(svg.find("chest") != std::string::npos);
    std::size_t circles = 0;
    for (std::size_t p = svg.find("<circle"); p != std::string::npos; p = svg.find("<circle", p + 1)) ++circles;
    REQUIRE(circles == 2 * d.landmarks.size());  // every landmark in both views
  }
}


TEST_CASE("the girth excludes the arms cut by the same plane (MakeHuman A-pose)", "[reshape][measure]") {
  const auto body = test::makehuman_body();
  if (!body) return;
  const MeasureDefinition d = builtin_measure_definition("makehuman");
  const BodyMeasurements r = measure_body(*body, d);
  // The chest plane cuts the torso and both upper arms, the waist plane the
  // torso and both forearms; the torso contour is the one that counts.
  REQUIRE(r.chest.num_loops == 3);
  REQUIRE(r.waist.num_loops == 3);
  REQUIRE(r.hip.num_loops == 1);
  const double all_points_hull = body::horizontal_girth(*body, r.chest.y);
  REQUIRE(r.chest.girth < all_points_hull - 0.3);
  for (const Eigen::Vector2d& q : r.chest.torso) REQUIRE(std::abs(q.x()) < 0.25);
  // Plausible adult values (MakeHuman's neutral base mesh), metres.
  REQUIRE(r.values[0] == Approx(1.659).margin(0.01));
  CAPTURE(r.values.transpose());
  REQUIRE((r.values[2] > 0.75 && r.values[2] < 1.0));
  REQUIRE(r.values[3] < r.values[2]);
  REQUIRE(r.values[3] < r.values[4]);
  REQUIRE((r.values[6] > 0.70 && r.values[6] < 0.85));
}



TEST_CASE("the tape measure gives the same values on one thread as on several, and restricted buckets cut as whole-body ones", "[reshape][measure]") {
  body::BodyParameters p = body::default_body_parameters();
  p.hip_girth = 1.04;
  const body::Mannequin m = body::generate_mannequin(p);
  const BodyMeasurer measurer(builtin_measure_definition("mannequin"), m.mesh.F);
  BodyMeasurements one, several;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = measurer.measure(m.mesh.V);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 4);
    several = measurer.measure(m.mesh.V);
  }
  for (int i = 0; i < kNumParameters; ++i) REQUIRE(one.values[i] == several.values[i]);  // bit for bit
  for (auto section : {&BodyMeasurements::chest, &BodyMeasurements::waist, &BodyMeasurements::hip}) {
    REQUIRE((one.*section).y == (several.*section).y);
    REQUIRE((one.*section).girth == (several.*section).girth);
    REQUIRE((one.*section).hull.size() == (several.*section).hull.size());
  }

  // Buckets over a height range: planes inside it cut exactly as with
  // buckets over the whole body (every face a plane crosses is in its
  // bucket); planes outside it are not cut.
  const double lo = one.hip.y - 0.05, hi = one.chest.y + 0.05;
  const BodyMeasurer::FaceBuckets whole = measurer.bucket_faces(m.mesh.V);
  const BodyMeasurer::FaceBuckets part = measurer.bucket_faces(m.mesh.V, lo, hi);
  REQUIRE(part.faces.size() < whole.faces.size());
  for (int i = 0; i <= 20; ++i) {
    const double y = lo + (hi - lo) * i / 20;
    const GirthSection a = measurer.section(m.mesh.V, whole, y), b = measurer.section(m.mesh.V, part, y);
    REQUIRE(a.num_loops >= 1);
    REQUIRE(a.num_loops == b.num_loops);
    REQUIRE(a.girth == b.girth);
    REQUIRE(a.torso.size() == b.torso.size());
  }
  REQUIRE(measurer.section(m.mesh.V, part, lo - 0.01).num_loops == 0);
  REQUIRE(measurer.section(m.mesh.V, part, hi + 0.01).num_loops == 0);
  REQUIRE(measurer.section(m.mesh.V, whole, one.top_y + 0.01).num_loops == 0);
}
