// Garments made for the mannequin: open 2-manifolds with the openings of a
// real garment, of the paper's sizes, and proven (exactly) outside their body.
#include "support/test_support.h"

#include "tryon/body/garment.h"
#include "tryon/body/mannequin.h"
#include "tryon/core/errors.h"
#include "tryon/validate/mesh_report.h"
#include "tryon/verify/frame_verifier.h"

#include <cmath>

using namespace tryon;

namespace {

std::vector<body::BodyParameters> garment_parameter_sets() {
  std::vector<body::BodyParameters> sets(4);
  sets[1] = {1.50, 0.30, 0.80, 0.62, 0.90, 0.44, 0.70};  // small, slim
  sets[2] = {2.00, 0.50, 1.30, 1.25, 1.20, 0.68, 1.02};  // tall, heavy
  sets[3] = {1.65, 0.36, 0.90, 0.68, 1.10, 0.50, 0.80};  // pear
  return sets;
}

void check_outside(const body::Mannequin& m, const body::Garment& g) {
  verify::VerifyOptions o;
  o.compute_clearance = false;
  const verify::FrameReport r = verify::verify_frame(m.mesh, g.mesh, o);
  INFO(r.reason);
  REQUIRE(r.status == verify::FrameStatus::Clean);
  REQUIRE(r.intersecting_pairs.empty());
}

// Boundary loops sorted by height of their centroid.
std::vector<Eigen::Vector3d> loop_centroids(const TriangleMesh& mesh, const validate::MeshReport& r) {
  std::vector<Eigen::Vector3d> c;
  for (const auto& loop : r.boundary_loops) {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    for (int v : loop) s += mesh.V.row(v).transpose();
    c.push_back(s / static_cast<double>(loop.size()));
  }
  std::sort(c.begin(), c.end(), [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a.y() < b.y(); });
  return c;
}

}  // namespace

TEST_CASE("garments: shirt and trousers are open manifolds with their openings, outside the body", "[body]") {
  TriangleMesh reference_shirt;
  for (const body::BodyParameters& p : garment_parameter_sets()) {
    CAPTURE(p.height, p.chest_girth, p.waist_girth, p.hip_girth);
    const body::Mannequin m = body::generate_mannequin(p);

    const body::Garment shirt = body::generate_garment(m, body::GarmentType::Shirt);
    const validate::MeshReport rs = validate::analyse_mesh(shirt.mesh);
    REQUIRE(rs.components.size() == 1);
    REQUIRE(rs.is_manifold());
    REQUIRE(rs.is_oriented());
    REQUIRE(rs.self_intersections.empty());
    REQUIRE(rs.degenerate_faces.empty());
    REQUIRE(std::abs(shirt.mesh.num_faces() - 5973) <= 0.02 * 5973);
    REQUIRE(std::abs(shirt.mesh.num_vertices() - 3101) <= 0.05 * 3101);
    // Neck, waist, two wrists: the waist lowest, the neck highest, wrists at +-x.
    REQUIRE(rs.boundary_loops.size() == 4);
    const auto cs = loop_centroids(shirt.mesh, rs);
    REQUIRE(std::abs(cs[0].x()) < 0.03);
    REQUIRE(std::abs(cs[3].x()) < 0.03);
    REQUIRE(std::abs(std::abs(cs[1].x()) - m.joints[m.find_joint("l_wrist")].position.x()) < 0.03);
    REQUIRE(cs[1].x() * cs[2].x() < 0);
    REQUIRE(cs[3].y() > m.joints[m.find_joint("spine_3")].position.y());
    REQUIRE(cs[0].y() < m.chest_level);
    check_outside(m, shirt);
    REQUIRE(shirt.min_ease > 0.005);
    REQUIRE(shirt.mean_ease > 0.01);
    REQUIRE(shirt.mean_ease < 0.02);
    // Same garment topology on every body.
    if (reference_shirt.is_empty()) reference_shirt = shirt.mesh;
    REQUIRE(shirt.mesh.F == reference_shirt.F);

    const body::Garment trousers = body::generate_garment(m, body::GarmentType::Trousers);
    const validate::MeshReport rt = validate::analyse_mesh(trousers.mesh);
    REQUIRE(rt.components.size() == 1);
    REQUIRE(rt.is_manifold());
    REQUIRE(rt.is_oriented());
    REQUIRE(rt.self_intersections.empty());
    REQUIRE(std::abs(trousers.mesh.num_faces() - 5973) <= 0.02 * 5973);
    // Waist and two ankles.
    REQUIRE(rt.boundary_loops.size() == 3);
    const auto ct = loop_centroids(trousers.mesh, rt);
    REQUIRE(ct[0].x() * ct[1].x() < 0);
    REQUIRE(ct[0].y() > m.joints[m.find_joint("l_ankle")].position.y());
    REQUIRE(ct[0].y() < m.joints[m.find_joint("l_knee")].position.y());
    REQUIRE(std::abs(ct[2].x()) < 0.03);
    REQUIRE(ct[2].y() > m.hip_level);
    check_outside(m, trousers);
    REQUIRE(trousers.mean_ease > 0.01);
    REQUIRE(trousers.mean_ease < 0.02);
  }
}

TEST_CASE("garments: a larger ease moves the garment away from the skin", "[body]") {
  const body::Mannequin m = body::generate_mannequin(garment_parameter_sets()[3]);
  body::GarmentOptions loose;
  loose.ease = 0.025;
  loose.target_faces = 2000;
  const body::Garment a = body::generate_garment(m, body::GarmentType::Shirt);
  const body::Garment b = body::generate_garment(m, body::GarmentType::Shirt, loose);
  REQUIRE(std::abs(b.mesh.num_faces() - 2000) <= 40);
  REQUIRE(a.mean_ease < 0.016);
  REQUIRE(b.mean_ease > 0.018);
  REQUIRE(b.mean_ease < 0.025);
  REQUIRE(validate::analyse_mesh(b.mesh).boundary_loops.size() == 4);
  check_outside(m, b);
}



TEST_CASE("garments: the suit holds both pieces, apart from each other and outside the body", "[body]") {
  for (const body::BodyParameters& p : {garment_parameter_sets()[2]}) {
    const body::Mannequin m = body::generate_mannequin(p);
    const body::Garment suit = body::generate_garment(m, body::GarmentType::Suit);
    REQUIRE(std::abs(suit.mesh.num_faces() - 18890) <= 0.02 * 18890);
    REQUIRE(std::abs(suit.mesh.num_vertices() - 9701) <= 0.05 * 9701);
    REQUIRE(suit.mesh.group_names == std::vector<std::string>{"shirt", "trousers"});
    const validate::MeshReport r = validate::analyse_mesh(suit.mesh);
    REQUIRE(r.components.size() == 2);
    REQUIRE(r.boundary_loops.size() == 7);
    REQUIRE(r.is_manifold());
    REQUIRE(r.self_intersections.empty());  // the shirt does not cut through the trousers
    check_outside(m, suit);
  }
}

TEST_CASE("garments: bad options name the option and the range", "[body]") {
  const body::Mannequin none;  // options are checked first
  body::GarmentOptions o;
  o.ease = 0.2;
  REQUIRE_THROWS_WITH(body::generate_garment(none, body::GarmentType::Shirt, o), Catch::Contains("ease") && Catch::Contains("[0.005, 0.03]"));
  o = {};
  o.target_faces = 50;
  REQUIRE_THROWS_WITH(body::generate_garment(none, body::GarmentType::Shirt, o), Catch::Contains("[1000, 200000]"));
  REQUIRE_THROWS_AS(body::generate_garment(none, body::GarmentType::Shirt), InvalidInput);
  REQUIRE(body::parse_garment_type("suit") == body::GarmentType::Suit);
  REQUIRE_THROWS_WITH(body::parse_garment_type("hat"), Catch::Contains("shirt, trousers, suit"));
}
