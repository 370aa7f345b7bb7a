// Linear blend and dual quaternion skinning (tryon/rig/skinning.h).
#include "rig/rig_fixtures.h"

#include "tryon/core/errors.h"
#include "tryon/rig/skinning.h"

#include <tbb/global_control.h>

#include <cmath>
#include <random>

using namespace tryon;

namespace {

double max_row_distance(const MatrixX3dR& A, const MatrixX3dR& B) { return (A - B).rowwise().norm().maxCoeff(); }

double volume(const MatrixX3dR& V, const MatrixX3iR& F) {
  double v = 0;
  for (int f = 0; f < F.rows(); ++f)
    v += V.row(F(f, 0)).dot(V.row(F(f, 1)).cross(V.row(F(f, 2))));
  return v / 6.0;
}

Eigen::Isometry3d random_rigid(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(n(rng), n(rng), n(rng));
  return T;
}

// A closed tube along x from 0 to 1, radius 0.1, with capped ends; two joints
// (at x = 0 and x = 0.5), the weight passing from the first to the second
// smoothly over x in [0.3, 0.7].
struct Tube {
  TriangleMesh mesh;
  rig::SkinWeights weights;
};

Tube make_tube() {
  const int rings = 41, segments = 32;
  Tube t;
  TriangleMesh& m = t.mesh;
  m.V.resize(rings * segments + 2, 3);
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const double a = 2 * M_PI * s / segments;
      m.V.row(r * segments + s) << static_cast<double>(r) / (rings - 1), 0.1 * std::cos(a), 0.1 * std::sin(a);
    }
  const int c0 = rings * segments, c1 = c0 + 1;
  m.V.row(c0) << 0, 0, 0;
  m.V.row(c1) << 1, 0, 0;
  std::vector<Eigen::RowVector3i> F;
  for (int r = 0; r + 1 < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const int a = r * segments + s, b = r * segments + (s + 1) % segments, c = a + segments, d = b + segments;
      F.emplace_back(a, b, d);
      F.emplace_back(a, d, c);
    }
  for (int s = 0; s < segments; ++s) {
    F.emplace_back(c0, (s + 1) % segments, s);
    const int base = (rings - 1) * segments;
    F.emplace_back(c1, base + s, base + (s + 1) % segments);
  }
  m.F.resize(static_cast<int>(F.size()), 3);
  for (std::size_t i = 0; i < F.size(); ++i) m.F.row(static_cast<int>(i)) = F[i];
  REQUIRE(volume(m.V, m.F) > 0);  // outward

  rig::SkinWeights& w = t.weights;
  const int nv = m.num_vertices();
  w.joint = rig::MatrixXiR::Constant(nv, 2, -1);
  w.weight = rig::MatrixXdR::Zero(nv, 2);
  w.joint_names = {"root", "twist"};
  w.body = rig::body_fingerprint(m);
  for (int v = 0; v < nv; ++v) {
    const double u = std::clamp((m.V(v, 0) - 0.3) / 0.4, 0.0, 1.0);
    const double w1 = u * u * (3 - 2 * u);
    if (w1 <= 0 || w1 >= 1) {
      w.joint(v, 0) = w1 >= 1 ? 1 : 0;
      w.weight(v, 0) = 1;
    } else {
      w.joint(v, 0) = w1 >= 0.5 ? 1 : 0;
      w.weight(v, 0) = w1 >= 0.5 ? w1 : 1 - w1;
      w.joint(v, 1) = 1 - w.joint(v, 0);
      w.weight(v, 1) = 1 - w.weight(v, 0);
    }
  }
  rig::check_skin_weights(w);
  return t;
}

}  // namespace

TEST_CASE("identity transforms give the rest pose", "[rig][skinning]") {
  const auto& r = test::rigged_mannequin();
  const std::vector<Eigen::Isometry3d> I(r.skeleton.num_joints(), Eigen::Isometry3d::Identity());
  const MatrixX3dR N = vertex_normals(r.mesh.V, r.mesh.F);
  MatrixX3dR V(r.mesh.num_vertices(), 3), N_out(r.mesh.num_vertices(), 3);
  rig::LinearBlendSkinning lbs(r.mesh.V, r.weights, N);
  lbs.apply(I, V, N_out);
  CHECK(max_row_distance(V, r.mesh.V) < 1e-12);
  CHECK(max_row_distance(N_out, N) < 1e-12);
  rig::DualQuaternionSkinning dqs(r.mesh.V, r.weights, N);
  dqs.apply(I, V, N_out);
  CHECK(max_row_distance(V, r.mesh.V) < 1e-12);
  CHECK(max_row_distance(N_out, N) < 1e-12);
  // The bind pose through forward kinematics is the identity too.
  const auto T = rig::skinning_transforms_from_local(
      r.skeleton, std::vector<Eigen::Quaterniond>(r.skeleton.num_joints(), Eigen::Quaterniond::Identity()),
      r.skeleton.joints[0].position);
  lbs.apply(T, V);
  CHECK(max_row_distance(V, r.mesh.V) < 1e-12);
}

TEST_CASE("a vertex weighted to one joint moves rigidly with it", "[rig][skinning]") {
  const auto& r = test::rigged_mannequin();
  std::mt19937 rng(7);
  std::vector<Eigen::Isometry3d> T;
  for (int j = 0; j < r.skeleton.num_joints(); ++j) T.push_back(random_rigid(rng));
  MatrixX3dR V_lbs(r.mesh.num_vertices(), 3), V_dqs(r.mesh.num_vertices(), 3);
  rig::LinearBlendSkinning(r.mesh.V, r.weights).apply(T, V_lbs);
  rig::DualQuaternionSkinning dqs(r.mesh.V, r.weights);
  dqs.apply(T, V_dqs);
  int rigid = 0;
  for (int v = 0; v < r.mesh.num_vertices(); ++v) {
    if (r.weights.joint(v, 1) >= 0) continue;
    ++rigid;
    const Eigen::Vector3d expected = T[r.weights.joint(v, 0)] * r.mesh.V.row(v).transpose();
    CHECK((V_lbs.row(v).transpose() - expected).norm() < 1e-12);
    CHECK((V_dqs.row(v).transpose() - expected).norm() < 1e-12);
  }
  CHECK(rigid > 100);  // the hands, feet and head top
  // One rigid motion for every joint: the whole body moves rigidly, normals included.
  const Eigen::Isometry3d G = random_rigid(rng);
  const std::vector<Eigen::Isometry3d> same(r.skeleton.num_joints(), G);
  const MatrixX3dR N = vertex_normals(r.mesh.V, r.mesh.F);
  MatrixX3dR N_out(r.mesh.num_vertices(), 3);
  const MatrixX3dR expected = ((G.linear() * r.mesh.V.transpose()).colwise() + G.translation()).transpose();
  const MatrixX3dR expected_n = (G.linear() * N.transpose()).transpose();
  rig::LinearBlendSkinning(r.mesh.V, r.weights, N).apply(same, V_lbs, N_out);
  CHECK(max_row_distance(V_lbs, expected) < 1e-12);
  CHECK(max_row_distance(N_out, expected_n) < 1e-12);
  rig::DualQuaternionSkinning dqs_n(r.mesh.V, r.weights, N);
  dqs_n.apply(same, V_dqs, N_out);
  CHECK(max_row_distance(V_dqs, expected) < 1e-12);
  CHECK(max_row_distance(N_out, expected_n) < 1e-12);
}

TEST_CASE("skinning transforms follow the skeleton's forward kinematics", "[rig][skinning]") {
  const auto& r = test::rigged_mannequin();
  const motion::Skeleton& s = r.skeleton;
  const auto q = test::local_rotations(s, {{"l_elbow", {0, 0, 90}}});
  const auto T = rig::skinning_transforms_from_local(s, q, s.joints[0].position);
  const int elbow = s.find("l_elbow"), wrist = s.find("l_wrist"), shoulder = s.find("l_shoulder");
  // The joints themselves: the elbow stays, the wrist swings up about +z.
  CHECK((T[elbow] * s.joints[elbow].position - s.joints[elbow].position).norm() < 1e-12);
  const Eigen::Vector3d forearm = s.joints[wrist].position - s.joints[elbow].position;
  const Eigen::Vector3d wrist_now = T[wrist] * s.joints[wrist].position;
  CHECK((wrist_now - (s.joints[elbow].position + Eigen::Vector3d(0, forearm.norm(), 0))).norm() < 1e-9);
  CHECK((T[shoulder].matrix() - Eigen::Matrix4d::Identity()).norm() < 1e-12);
  // From world poses directly.
  std::vector<Eigen::Vector3d> p;
  std::vector<Eigen::Quaterniond> qw;
  for (int j = 0; j < s.num_joints(); ++j) {
    p.push_back(T[j] * s.joints[j].position);
    qw.emplace_back(T[j].linear());
  }
  const auto T2 = rig::skinning_transforms(s, p, qw);
  for (int j = 0; j < s.num_joints(); ++j) CHECK((T2[j].matrix() - T[j].matrix()).norm() < 1e-12);
}

TEST_CASE("dual quaternion skinning keeps the volume of a twisted tube", "[rig][skinning]") {
  // The candy-wrapper artefact: LBS averages the two rotations' matrices,
  // which shrinks the tube where the weights are 1/2 (to cos 45 deg of its radius at 90 deg).
  const Tube t = make_tube();
  const double v0 = volume(t.mesh.V, t.mesh.F);
  std::vector<Eigen::Isometry3d> T(2, Eigen::Isometry3d::Identity());
  T[1].linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  MatrixX3dR V(t.mesh.num_vertices(), 3);
  rig::LinearBlendSkinning(t.mesh.V, t.weights).apply(T, V);
  const double v_lbs = volume(V, t.mesh.F);
  rig::DualQuaternionSkinning dqs(t.mesh.V, t.weights);
  dqs.apply(T, V);
  const double v_dqs = volume(V, t.mesh.F);
  CHECK(v_lbs < 0.9 * v0);
  CHECK(std::abs(v_dqs - v0) < 0.01 * v0);
  CHECK(std::abs(v_dqs - v0) < 0.1 * std::abs(v_lbs - v0));
  // DQS: every vertex keeps its distance from the axis.
  const Eigen::VectorXd r0 = t.mesh.V.rightCols<2>().rowwise().norm();
  CHECK((V.rightCols<2>().rowwise().norm() - r0).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("skinning does not depend on the thread count", "[rig][skinning]") {
  const auto& r = test::rigged_mannequin();
  std::mt19937 rng(3);
  std::vector<Eigen::Isometry3d> T;
  for (int j = 0; j < r.skeleton.num_joints(); ++j) T.push_back(random_rigid(rng));
  rig::LinearBlendSkinning lbs(r.mesh.V, r.weights);
  rig::DualQuaternionSkinning dqs(r.mesh.V, r.weights);
  MatrixX3dR L1(r.mesh.num_vertices(), 3), L2 = L1, D1 = L1, D2 = L1;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    lbs.apply(T, L1);
    dqs.apply(T, D1);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    lbs.apply(T, L2);
    dqs.apply(T, D2);
  }
  CHECK(L1 == L2);
  CHECK(D1 == D2);
}

TEST_CASE("skinning refuses inputs of the wrong size", "[rig][skinning]") {
  const auto& r = test::rigged_mannequin();
  rig::LinearBlendSkinning lbs(r.mesh.V, r.weights);
  MatrixX3dR V(r.mesh.num_vertices(), 3), small(10, 3);
  const std::vector<Eigen::Isometry3d> I(r.skeleton.num_joints(), Eigen::Isometry3d::Identity());
  CHECK_THROWS_AS(lbs.apply(std::vector<Eigen::Isometry3d>(3, Eigen::Isometry3d::Identity()), V), InvalidInput);
  CHECK_THROWS_AS(lbs.apply(I, small), InvalidInput);
  CHECK_THROWS_WITH(lbs.apply(I, V, V), Catch::Contains("rest normals"));
  CHECK_THROWS_AS(rig::LinearBlendSkinning(small, r.weights), InvalidInput);
  CHECK_THROWS_AS(rig::DualQuaternionSkinning(small, r.weights), InvalidInput);
  CHECK_THROWS_AS(rig::skinning_transforms(r.skeleton, {}, {}), InvalidInput);
}
