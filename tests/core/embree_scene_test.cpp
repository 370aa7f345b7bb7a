#include "support/test_support.h"

#include "tryon/core/embree_scene.h"

using namespace tryon;

TEST_CASE("Embree rays against a sphere: first hit and crossing parity", "[core][embree]") {
  const TriangleMesh sphere = make_icosphere(3, 1.0);
  const EmbreeScene scene(sphere);
  REQUIRE(scene.num_faces() == sphere.num_faces());

  // From the centre, every ray leaves once, near distance 1 (inscribed polyhedron).
  const RayHit hit = scene.first_hit({0, 0, 0}, Eigen::Vector3d(0.3, 0.5, 0.8).normalized());
  REQUIRE(hit.is_hit);
  REQUIRE(hit.t > 0.98);
  REQUIRE(hit.t <= 1.0 + 1e-6);
  REQUIRE(hit.face >= 0);
  REQUIRE(hit.face < sphere.num_faces());
  REQUIRE(scene.all_hits({0, 0, 0}, {0.3, 0.5, 0.8}).size() == 1);  // odd: inside

  // From outside through the sphere: two crossings (even: outside).
  const auto hits = scene.all_hits({0.1, 0.05, -5}, {0, 0, 1});
  REQUIRE(hits.size() == 2);
  REQUIRE(hits[0].t < hits[1].t);
  // Missing the sphere entirely.
  REQUIRE_FALSE(scene.first_hit({0, 3, -5}, {0, 0, 1}).is_hit);
  REQUIRE(scene.all_hits({0, 3, -5}, {0, 0, 1}).empty());
}
