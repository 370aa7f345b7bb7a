// Bone-heat skin weights (tryon/rig/bone_heat.h) on the generated mannequin
// (ground-truth joints) and the MakeHuman body (its joint-* reference joints).
#include "rig/rig_fixtures.h"

#include "tryon/core/errors.h"
#include "tryon/core/geometry.h"
#include "tryon/rig/bone_heat.h"

#include <tbb/global_control.h>

#include <set>

using namespace tryon;
using tryon::test::RiggedBody;

namespace {

std::vector<std::set<int>> vertex_neighbours(const TriangleMesh& m) {
  std::vector<std::set<int>> n(m.num_vertices());
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      n[m.F(f, k)].insert(m.F(f, (k + 1) % 3));
      n[m.F(f, k)].insert(m.F(f, (k + 2) % 3));
    }
  return n;
}

// max_fallback: the share of vertices allowed to see no bone (fingers, toes,
// lips and eyelids of the MakeHuman body look at their bone through other skin).
void check_partition_of_unity(const RiggedBody& r, double max_fallback) {
  const rig::SkinWeights& w = r.weights;
  REQUIRE(w.num_vertices() == r.mesh.num_vertices());
  REQUIRE(w.max_influences() == 4);
  REQUIRE(w.num_joints() == r.skeleton.num_joints());
  REQUIRE_NOTHROW(rig::check_skin_weights(w));
  const Eigen::MatrixXd D = rig::dense_weights(w);
  CHECK(D.minCoeff() >= 0.0);
  CHECK((D.rowwise().sum().array() - 1.0).abs().maxCoeff() < 1e-12);
  CHECK(D.rowwise().maxCoeff().minCoeff() > 0.25);  // every vertex has a real owner (k = 4)
  // Every joint moves some part of the body.
  for (int j = 0; j < D.cols(); ++j) CHECK(D.col(j).maxCoeff() > 0.25);
  CHECK(static_cast<double>(w.fallback_vertices.size()) <= max_fallback * r.mesh.num_vertices());
}

// The bar: no vertex whose weight differs from its neighbours' mean by more than 0.5.
double max_smoothness_defect(const RiggedBody& r) {
  const Eigen::MatrixXd D = rig::dense_weights(r.weights);
  const auto nb = vertex_neighbours(r.mesh);
  double worst = 0;
  for (int v = 0; v < r.mesh.num_vertices(); ++v) {
    Eigen::RowVectorXd mean = Eigen::RowVectorXd::Zero(D.cols());
    for (int u : nb[v]) mean += D.row(u);
    mean /= static_cast<double>(nb[v].size());
    worst = std::max(worst, (D.row(v) - mean).cwiseAbs().maxCoeff());
  }
  return worst;
}

// The dominant joint of the body vertex nearest to the point a + t (b - a) between two joints.
std::string dominant_joint_near(const RiggedBody& r, const std::string& ja, const std::string& jb, double t) {
  const Eigen::Vector3d a = r.skeleton.joints[r.skeleton.find(ja)].position;
  const Eigen::Vector3d b = r.skeleton.joints[r.skeleton.find(jb)].position;
  const Eigen::RowVector3d p = (a + t * (b - a)).transpose();
  int best = 0;
  (r.mesh.V.rowwise() - p).rowwise().squaredNorm().minCoeff(&best);
  return r.skeleton.joints[r.weights.joint(best, 0)].name;
}

void check_dominance(const RiggedBody& r) {
  for (const std::string side : {"l_", "r_"}) {
    CHECK(dominant_joint_near(r, side + "elbow", side + "wrist", 0.5) == side + "elbow");
    CHECK(dominant_joint_near(r, side + "shoulder", side + "elbow", 0.5) == side + "shoulder");
    CHECK(dominant_joint_near(r, side + "hip", side + "knee", 0.5) == side + "hip");
    CHECK(dominant_joint_near(r, side + "knee", side + "ankle", 0.5) == side + "knee");
  }
  CHECK(dominant_joint_near(r, "spine_1", "spine_2", 0.5) == "spine_1");
  // Above the head joint: the head's own (leaf) bone.
  const int head = r.skeleton.find("head");
  int top = 0;
  r.mesh.V.col(1).maxCoeff(&top);
  CHECK(r.weights.joint(top, 0) == head);
}

// Posed (LBS or DQS) in the bent pose: triangles whose normal turned against the
// rotation of the joint that owns them most. "Away from the bent joints": every
// corner farther than 10% of the body height from each bent joint (rest positions).
int flipped_triangles_away(const RiggedBody& r, const rig::SkinWeights& weights, bool dqs, int* near_count = nullptr) {
  const auto pose = test::bent_pose();
  const auto T = rig::skinning_transforms_from_local(r.skeleton, test::local_rotations(r.skeleton, pose),
                                                     r.skeleton.joints[0].position);
  MatrixX3dR V(r.mesh.num_vertices(), 3);
  if (dqs) {
    rig::DualQuaternionSkinning(r.mesh.V, weights).apply(T, V);
  } else {
    rig::LinearBlendSkinning(r.mesh.V, weights).apply(T, V);
  }
  const Eigen::MatrixXd D = rig::dense_weights(weights);
  std::vector<Eigen::Vector3d> bent;
  for (const auto& [name, angles] : pose) bent.push_back(r.skeleton.joints[r.skeleton.find(name)].position);
  const double radius = 0.10 * r.height;
  int flipped = 0, near = 0;
  for (int f = 0; f < r.mesh.num_faces(); ++f) {
    const int a = r.mesh.F(f, 0), b = r.mesh.F(f, 1), c = r.mesh.F(f, 2);
    const Eigen::Vector3d n0 = (r.mesh.V.row(b) - r.mesh.V.row(a)).cross(r.mesh.V.row(c) - r.mesh.V.row(a)).transpose();
    const Eigen::Vector3d n1 = (V.row(b) - V.row(a)).cross(V.row(c) - V.row(a)).transpose();
    int owner = 0;
    (D.row(a) + D.row(b) + D.row(c)).maxCoeff(&owner);
    const bool is_flipped = n1.dot(T[owner].linear() * n0) <= 0;
    bool is_near = false;
    for (const Eigen::Vector3d& j : bent)
      for (int v : {a, b, c}) is_near = is_near || (r.mesh.V.row(v).transpose() - j).norm() < radius;
    if (is_flipped) (is_near ? near : flipped)++;
  }
  if (near_count) *near_count = near;
  return flipped;
}

}  // namespace

TEST_CASE("bone heat weights on the mannequin are non-negative and sum to one", "[rig][bone_heat]") {
  check_partition_of_unity(test::rigged_mannequin(), 0.01);
}

TEST_CASE("bone heat weights on the mannequin are smooth", "[rig][bone_heat]") {
  CHECK(max_smoothness_defect(test::rigged_mannequin()) <= 0.5);
}

TEST_CASE("bone heat gives each limb segment to the joint that moves it", "[rig][bone_heat]") {
  check_dominance(test::rigged_mannequin());
}

TEST_CASE("bone heat weights on the MakeHuman body", "[rig][bone_heat][data]") {
  const auto& r = test::rigged_makehuman();
  if (!r) return;
  check_partition_of_unity(*r, 0.30);
  CHECK(max_smoothness_defect(*r) <= 0.5);
  check_dominance(*r);
}

TEST_CASE("a bent pose flips no triangle away from the bent joints", "[rig][bone_heat]") {
  const auto& m = test::rigged_mannequin();
  for (const bool dqs : {false, true}) {
    int near = 0;
    CHECK(flipped_triangles_away(m, m.weights, dqs, &near) == 0);
    const auto& mh = test::rigged_makehuman();
    if (mh) CHECK(flipped_triangles_away(*mh, mh->weights, dqs, &near) == 0);
  }
  // The measure sees wrong weights: the left forearm given to the right elbow
  // follows the raised right arm and turns against its own joint.
  rig::SkinWeights wrong = m.weights;
  const int l = m.skeleton.find("l_elbow"), r = m.skeleton.find("r_elbow");
  for (int v = 0; v < wrong.num_vertices(); ++v)
    for (int s = 0; s < wrong.max_influences(); ++s)
      if (wrong.joint(v, s) == l) wrong.joint(v, s) = r;
  CHECK(flipped_triangles_away(m, wrong, false) > 20);
}

TEST_CASE("bone heat weights do not depend on the thread count", "[rig][bone_heat]") {
  const auto& r = test::rigged_mannequin();
  rig::SkinWeights one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = rig::bone_heat_weights(r.mesh, r.skeleton);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = rig::bone_heat_weights(r.mesh, r.skeleton);
  }
  CHECK(one.joint == two.joint);
  CHECK(one.weight == two.weight);  // bit for bit
  CHECK(one.fallback_vertices == two.fallback_vertices);
  CHECK(one.weight == r.weights.weight);
}

TEST_CASE("bone heat weights do not depend on the faces' orientation", "[rig][bone_heat]") {
  // Pinocchio gives garbage for inward faces; bone heat has no reason to care.
  const auto& r = test::rigged_mannequin();
  TriangleMesh m = r.mesh;
  m.F.col(1).swap(m.F.col(2));
  rig::BoneHeatReport report;
  const rig::SkinWeights w = rig::bone_heat_weights(m, r.skeleton, {}, &report);
  CHECK(report.is_inward);
  CHECK((rig::dense_weights(w) - rig::dense_weights(r.weights)).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(w.fallback_vertices == r.weights.fallback_vertices);
}

TEST_CASE("bone heat weights do not depend on the body's scale", "[rig][bone_heat]") {
  const auto& r = test::rigged_mannequin();
  for (const double s : {1e-3, 1e3}) {
    TriangleMesh m = r.mesh;
    m.V *= s;
    motion::Skeleton k = r.skeleton;
    for (auto& j : k.joints) j.position *= s;
    const rig::SkinWeights w = rig::bone_heat_weights(m, k);
    CHECK((rig::dense_weights(w) - rig::dense_weights(r.weights)).cwiseAbs().maxCoeff() < 1e-6);
  }
}

TEST_CASE("bone heat reports where its time goes and which vertices fell back", "[rig][bone_heat]") {
  const auto& r = test::rigged_mannequin();
  rig::BoneHeatReport report;
  const rig::SkinWeights w = rig::bone_heat_weights(r.mesh, r.skeleton, {}, &report);
  CHECK(report.num_bones == 24);
  CHECK(report.joints_outside.empty());  // 19 parent-child bones and 5 leaf bones
  CHECK(report.num_rays >= r.mesh.num_vertices());
  CHECK(report.factor_nonzeros > r.mesh.num_vertices());
  CHECK(static_cast<std::size_t>(report.num_invisible + report.num_nearest_fallback) >= w.fallback_vertices.size());
  CHECK(report.total.wall_ms >= report.solve.wall_ms);
  CHECK(report.total.cpu_ms > 0);
}

TEST_CASE("bone heat options change the weights as documented", "[rig][bone_heat]") {
  const auto& r = test::rigged_mannequin();
  rig::BoneHeatOptions o;
  o.max_influences = 2;
  const rig::SkinWeights two = rig::bone_heat_weights(r.mesh, r.skeleton, o);
  CHECK(two.max_influences() == 2);
  REQUIRE_NOTHROW(rig::check_skin_weights(two));
  // A larger heat constant pulls the weights towards the nearest bone: more rigid.
  o = {};
  o.heat = 10;
  const Eigen::MatrixXd hot = rig::dense_weights(rig::bone_heat_weights(r.mesh, r.skeleton, o));
  const Eigen::MatrixXd normal = rig::dense_weights(r.weights);
  CHECK(hot.rowwise().maxCoeff().mean() > normal.rowwise().maxCoeff().mean());
  o = {};
  o.max_influences = 0;
  CHECK_THROWS_AS(rig::bone_heat_weights(r.mesh, r.skeleton, o), InvalidInput);
  o = {};
  o.heat = -1;
  CHECK_THROWS_AS(rig::bone_heat_weights(r.mesh, r.skeleton, o), InvalidInput);
}

TEST_CASE("bone heat refuses bodies and skeletons it cannot weight", "[rig][bone_heat]") {
  const auto& r = test::rigged_mannequin();
  SECTION("open mesh") {
    TriangleMesh m = r.mesh;
    m.F.conservativeResize(m.num_faces() - 1, 3);
    CHECK_THROWS_WITH(rig::bone_heat_weights(m, r.skeleton), Catch::Contains("boundary loop"));
    CHECK_THROWS_AS(rig::bone_heat_weights(m, r.skeleton), TopologyError);
  }
  SECTION("inconsistent orientation") {
    TriangleMesh m = r.mesh;
    std::swap(m.F(0, 1), m.F(0, 2));
    CHECK_THROWS_WITH(rig::bone_heat_weights(m, r.skeleton), Catch::Contains("not consistently oriented"));
  }
  SECTION("two components") {
    TriangleMesh m = r.mesh;
    const TriangleMesh s = make_icosphere(1, 0.05);
    const int nv = m.num_vertices(), nf = m.num_faces();
    m.V.conservativeResize(nv + s.num_vertices(), 3);
    m.V.bottomRows(s.num_vertices()) = s.V.rowwise() + Eigen::RowVector3d(2, 0, 0);
    m.F.conservativeResize(nf + s.num_faces(), 3);
    m.F.bottomRows(s.num_faces()) = s.F.array() + nv;
    CHECK_THROWS_WITH(rig::bone_heat_weights(m, r.skeleton), Catch::Contains("components"));
  }
  SECTION("skeleton without positions") {
    CHECK_THROWS_AS(rig::bone_heat_weights(r.mesh, motion::human_skeleton()), InvalidInput);
  }
  SECTION("skeleton outside the body") {
    motion::Skeleton k = r.skeleton;
    for (auto& j : k.joints) j.position += Eigen::Vector3d(1.5, 0, 0);
    CHECK_THROWS_WITH(rig::bone_heat_weights(r.mesh, k), Catch::Contains("not inside the body"));
  }
  SECTION("a joint far beyond the body (fuzzer: 1e308 aborted inside Embree)") {
    motion::Skeleton k = r.skeleton;
    k.joints[3].position.x() = 1e308;
    CHECK_THROWS_WITH(rig::bone_heat_weights(r.mesh, k),
                      Catch::Contains("joint '" + k.joints[3].name + "'") &&
                          Catch::Contains("outside the body's bounding box, more than the box's size"));
    k = r.skeleton;
    for (auto& j : k.joints) j.position *= 100.0;  // centimetres
    CHECK_THROWS_WITH(rig::bone_heat_weights(r.mesh, k), Catch::Contains("in the same units?"));
  }
  SECTION("another skeleton") {
    motion::Skeleton k = r.skeleton;
    k.joints.pop_back();
    CHECK_THROWS_WITH(rig::bone_heat_weights(r.mesh, k), Catch::Contains("built-in skeleton"));
  }
}
