// The generated mannequin: a valid closed body whatever the parameters, the
// same topology for every parameter set, measured parameters as requested,
// ground-truth joints inside the body. Each TEST_CASE runs in its own process
// (catch_discover_tests), so the template (a few seconds) is built once per case.
#include "support/test_support.h"
#include "validate/fixtures.h"

#include "tryon/body/mannequin.h"
#include "tryon/body/measure.h"
#include "tryon/core/errors.h"
#include "tryon/validate/mesh_report.h"
#include "tryon/verify/point_in_mesh.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <set>

using namespace tryon;

namespace {

// Parameter sets across the accepted ranges: default, small and slim, tall and
// heavy, pear-shaped, apple-shaped (waist above hips).
std::vector<body::BodyParameters> parameter_sets() {
  std::vector<body::BodyParameters> sets(5);
  sets[1] = {1.50, 0.30, 0.80, 0.62, 0.90, 0.44, 0.70};
  sets[2] = {2.00, 0.50, 1.30, 1.25, 1.20, 0.68, 1.02};
  sets[3] = {1.65, 0.36, 0.90, 0.68, 1.10, 0.50, 0.80};
  sets[4] = {1.80, 0.36, 1.20, 1.30, 1.15, 0.60, 0.78};
  return sets;
}

double joint_distance(const body::Mannequin& m, const std::string& a, const std::string& b) {
  return (m.joints[m.find_joint(a)].position - m.joints[m.find_joint(b)].position).norm();
}

}  // namespace

TEST_CASE("mannequin: valid, in correspondence and measuring as requested for a range of parameters", "[body]") {
  const body::Mannequin reference = body::generate_mannequin(body::default_body_parameters());
  // The paper's body: 6,449 vertices and 12,894 faces; ours within 2%, F = 2V - 4.
  REQUIRE(std::abs(reference.mesh.num_faces() - 12894) <= 0.02 * 12894);
  REQUIRE(std::abs(reference.mesh.num_vertices() - 6449) <= 0.02 * 6449);
  REQUIRE(reference.mesh.num_faces() == 2 * reference.mesh.num_vertices() - 4);
  int reference_top = 0;
  reference.mesh.V.col(1).maxCoeff(&reference_top);

  for (const body::BodyParameters& p : parameter_sets()) {
    CAPTURE(p.height, p.shoulder_width, p.chest_girth, p.waist_girth, p.hip_girth, p.arm_length, p.leg_length);
    const body::Mannequin m = body::generate_mannequin(p);
    test::require_valid_closed_body(m.mesh);

    // Same topology: the very same faces, so vertex i is the same place everywhere
    // (the top of the head is the same vertex on every body).
    REQUIRE(m.mesh.num_vertices() == reference.mesh.num_vertices());
    REQUIRE(m.mesh.F == reference.mesh.F);
    int top = 0;
    m.mesh.V.col(1).maxCoeff(&top);
    REQUIRE(top == reference_top);

    // Frame: soles on y = 0, y up; measured height and girths within 1 cm.
    REQUIRE(std::abs(m.mesh.V.col(1).minCoeff()) < 1e-9);
    REQUIRE(std::abs(body::mesh_height(m.mesh) - p.height) < 0.01);
    const double levels[3] = {m.hip_level, m.waist_level, m.chest_level};
    const double girths[3] = {p.hip_girth, p.waist_girth, p.chest_girth};
    REQUIRE(m.hip_level < m.waist_level);
    REQUIRE(m.waist_level < m.chest_level);
    for (int l = 0; l < 3; ++l) {
      const body::HorizontalSlice s = body::slice_horizontal(m.mesh, levels[l]);
      CAPTURE(l, s.hull_perimeter, girths[l]);
      REQUIRE(s.num_loops == 1);  // the torso alone: the arms are above the chest level
      REQUIRE(std::abs(s.hull_perimeter - girths[l]) < 0.01);
    }

    // Joints: all of the skeleton's, named as motion's, inside the body.
    REQUIRE(m.joints.size() == 20);
    for (const char* name : {"pelvis", "spine_1", "spine_2", "spine_3", "neck", "head", "l_shoulder", "l_elbow",
                             "l_wrist", "r_shoulder", "r_elbow", "r_wrist", "l_hip", "l_knee", "l_ankle", "r_hip",
                             "r_knee", "r_ankle", "l_toe", "r_toe"})
      REQUIRE(m.find_joint(name) >= 0);
    verify::PointInMeshClassifier inside(m.mesh);
    for (const body::Joint& j : m.joints) {
      CAPTURE(j.name);
      REQUIRE(inside.classify(j.position).side == verify::PointSide::Inside);
      if (j.parent >= 0) REQUIRE(j.parent < static_cast<int>(&j - m.joints.data()));
    }
    // The character's left is +x; it faces +z (toes in front of the ankles).
    REQUIRE(m.joints[m.find_joint("l_shoulder")].position.x() > 0);
    REQUIRE(m.joints[m.find_joint("r_hip")].position.x() < 0);
    REQUIRE(m.joints[m.find_joint("l_toe")].position.z() > m.joints[m.find_joint("l_ankle")].position.z() + 0.05);
    // Lengths defined on the joints.
    REQUIRE(std::abs(joint_distance(m, "l_shoulder", "r_shoulder") - p.shoulder_width) < 1e-3);
    for (const char* side : {"l_", "r_"}) {
      const std::string s(side);
      REQUIRE(std::abs(joint_distance(m, s + "shoulder", s + "elbow") + joint_distance(m, s + "elbow", s + "wrist") -
                       p.arm_length) < 1e-3);
      REQUIRE(std::abs(joint_distance(m, s + "hip", s + "knee") + joint_distance(m, s + "knee", s + "ankle") -
                       p.leg_length) < 1e-3);
    }
    // T-pose: the arm chain is horizontal.
    REQUIRE(std::abs(m.joints[m.find_joint("l_wrist")].position.y() - m.joints[m.find_joint("l_shoulder")].position.y()) <
            1e-9);
  }
}

TEST_CASE("mannequin: the seed changes the secondary shape only, deterministically", "[body]") {
  const body::BodyParameters p = body::default_body_parameters();
  body::MannequinOptions a, b;
  a.seed = 11;
  b.seed = 12;
  const body::Mannequin m11 = body::generate_mannequin(p, a), again = body::generate_mannequin(p, a);
  const body::Mannequin m12 = body::generate_mannequin(p, b), neutral = body::generate_mannequin(p);
  REQUIRE(m11.mesh.V == again.mesh.V);  // bit for bit
  REQUIRE((m11.mesh.V - m12.mesh.V).cwiseAbs().maxCoeff() > 1e-3);
  REQUIRE((m11.mesh.V - neutral.mesh.V).cwiseAbs().maxCoeff() > 1e-3);
  for (const body::Mannequin* m : {&m11, &m12}) {
    test::require_valid_closed_body(m->mesh);
    REQUIRE(std::abs(body::horizontal_girth(m->mesh, m->chest_level) - p.chest_girth) < 0.01);
    REQUIRE(std::abs(body::horizontal_girth(m->mesh, m->waist_level) - p.waist_girth) < 0.01);
    REQUIRE(std::abs(body::horizontal_girth(m->mesh, m->hip_level) - p.hip_girth) < 0.01);
    REQUIRE(std::abs(body::mesh_height(m->mesh) - p.height) < 0.01);
  }
}

TEST_CASE("mannequin: resolution option from 1k faces, within 2% of the request", "[body]") {
  for (const int faces : {1000, 20000}) {
    CAPTURE(faces);
    body::MannequinOptions o;
    o.target_faces = faces;
    const body::Mannequin m = body::generate_mannequin(parameter_sets()[2], o);
    REQUIRE(std::abs(m.mesh.num_faces() - faces) <= 0.02 * faces);
    REQUIRE(std::abs(m.mesh.num_faces() - faces) <= 1);  // exact up to the parity of a closed mesh
    test::require_valid_closed_body(m.mesh);
    REQUIRE(std::abs(body::horizontal_girth(m.mesh, m.waist_level) - 1.25) < 0.01);
  }
}

TEST_CASE("mannequin: joints file is a skeleton file of the project's skeleton", "[body]") {
  body::MannequinOptions o;
  o.target_faces = 1000;
  const body::Mannequin m = body::generate_mannequin(body::default_body_parameters(), o);
  const nlohmann::json j = nlohmann::json::parse(body::joints_to_json(m));
  REQUIRE(j["joints"].size() == 20);
  std::set<std::string> names;
  for (const auto& joint : j["joints"]) {
    names.insert(joint["name"].get<std::string>());
    const int i = m.find_joint(joint["name"].get<std::string>());
    REQUIRE(i >= 0);
    REQUIRE(joint["position"][1].get<double>() == m.joints[i].position.y());
    if (m.joints[i].parent < 0)
      REQUIRE(joint["parent"].is_null());
    else
      REQUIRE(joint["parent"] == m.joints[m.joints[i].parent].name);
  }
  REQUIRE(names.size() == 20);
  REQUIRE(j["joints"][0]["name"] == "pelvis");
}

TEST_CASE("mannequin: bad parameters name the parameter and the accepted range", "[body]") {
  auto message = [](const body::BodyParameters& p) {
    try {
      body::check_body_parameters(p);
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  body::BodyParameters p;
  REQUIRE(message(p).empty());
  p.height = -1.7;
  REQUIRE(message(p).find("height") != std::string::npos);
  REQUIRE(message(p).find("[1.40, 2.10]") != std::string::npos);
  p = {};
  p.chest_girth = 40;
  REQUIRE(message(p).find("chest_girth") != std::string::npos);
  p = {};
  p.leg_length = std::nan("");
  REQUIRE(message(p).find("leg_length") != std::string::npos);
  // Inconsistent: a waist three times the hips (each within its absolute range).
  p = {};
  p.waist_girth = 1.44;
  p.hip_girth = 0.76;
  p.chest_girth = 1.2;
  const std::string m = message(p);
  REQUIRE(m.find("waist_girth / hip_girth") != std::string::npos);
  REQUIRE(m.find("[0.60, 1.25]") != std::string::npos);
  // Legs too long for the height.
  p = {};
  p.leg_length = 1.0;
  REQUIRE(message(p).find("leg_length / height") != std::string::npos);
  // generate_mannequin checks too, and checks the face count.
  p = {};
  p.arm_length = 0.01;
  REQUIRE_THROWS_AS(body::generate_mannequin(p), InvalidInput);
  body::MannequinOptions o;
  o.target_faces = 10;
  REQUIRE_THROWS_WITH(body::generate_mannequin({}, o), Catch::Contains("[1000, 600000]"));
}
