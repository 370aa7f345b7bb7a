// The continuous-time proof (verify/continuous_verifier.h): tunnelling
// between clean frames is found, clean motion is proven, bad input is refused.
#include "support/test_support.h"

#include "tryon/verify/continuous_verifier.h"
#include "tryon/verify/frame_verifier.h"

#include <Eigen/Geometry>

#include <array>
#include <random>


using namespace tryon;
using verify::FrameStatus;
using verify::IntervalStatus;

namespace {

// A closed box [lo, hi], outward.
TriangleMesh box_mesh(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  TriangleMesh m;
  m.V.resize(8, 3);
  for (int i = 0; i < 8; ++i)
    m.V.row(i) << (i & 1 ? hi.x() : lo.x()), (i & 2 ? hi.y() : lo.y()), (i & 4 ? hi.z() : lo.z());
  m.F.resize(12, 3);
  m.F << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5;
  return m;
}

// A square sheet of n x n cells in the plane z = height, over [-half, half]^2.
TriangleMesh sheet(int n, double half, double height) {
  TriangleMesh m;
  m.V.resize((n + 1) * (n + 1), 3);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.V.row(j * (n + 1) + i) << -half + 2 * half * i / n, -half + 2 * half * j / n, height;
  m.F.resize(2 * n * n, 3);
  for (int j = 0, f = 0; j < n; ++j)
    for (int i = 0; i < n; ++i, f += 2) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      m.F.row(f) << a, b, d;
      m.F.row(f + 1) << a, d, c;
    }
  return m;
}

MatrixX3dR shifted(const MatrixX3dR& V, const Eigen::Vector3d& d) {
  MatrixX3dR out = V;
  out.rowwise() += d.transpose();
  return out;
}

MatrixX3dR lerp(const MatrixX3dR& A, const MatrixX3dR& B, double t) { return A + t * (B - A); }

// A thin "forearm" (2 cm thick, dyadic sizes) and a garment panel above it.
struct Tunnel {
  TriangleMesh arm = box_mesh({-0.25, -0.0625, -0.015625}, {0.25, 0.0625, 0.015625});
  TriangleMesh panel = sheet(8, 0.125, 0.0625);
};

}  // namespace

TEST_CASE("continuous proof: a panel tunnelling through a thin part between two clean frames", "[verify][continuous]") {
  Tunnel s;
  // Frame 0: the panel 6.25 cm above the arm's middle; frame 1: as far below.
  const MatrixX3dR G0 = s.panel.V, G1 = shifted(s.panel.V, {0, 0, -0.125}), B = s.arm.V;
  verify::SequenceVerifier frames(s.arm, s.panel);
  REQUIRE(frames.verify(B, G0).status == FrameStatus::Clean);
  REQUIRE(frames.verify(B, G1).status == FrameStatus::Clean);

  const verify::ContinuousVerifier continuous(s.arm, s.panel);
  const verify::IntervalReport r = continuous.verify(B, G0, B, G1, FrameStatus::Clean);
  REQUIRE(r.status == IntervalStatus::Penetrating);
  REQUIRE(r.contact);
  // The panel (z = 0.0625 - 0.125 t) meets the arm's top (z = 0.015625) at
  // t = 0.375 exactly: the bracket holds it, and is at most the resolution wide.
  CHECK(r.contact->t_lo <= 0.375);
  CHECK(r.contact->t_hi >= 0.375 - 1e-6);
  CHECK(r.contact->t_hi - r.contact->t_lo <= verify::CcdOptions{}.time_resolution + 1e-12);
  CHECK(r.contact->distance_bound <= 1e-9);
  CHECK(std::abs(r.contact->position.z() - 0.015625) < 1e-3);
  CHECK(r.primitive_queries > 0);
  CHECK(r.contact_queries > 0);

  // The same motion at four times the frame rate: the sub-intervals before
  // t = 0.375 are clean, the one holding it penetrates at the same time.
  int first_penetrating = -1;
  for (int k = 0; k < 4; ++k) {
    const MatrixX3dR a = lerp(G0, G1, k / 4.0), b = lerp(G0, G1, (k + 1) / 4.0);
    const FrameStatus start = frames.verify(B, a).status;
    const verify::IntervalReport sub = continuous.verify(B, a, B, b, start);
    INFO("sub-interval " << k);
    if (k == 0) CHECK(sub.status == IntervalStatus::Clean);
    if (sub.status == IntervalStatus::Penetrating && first_penetrating < 0) {
      first_penetrating = k;
      REQUIRE(sub.contact);
      const double t_lo = (k + sub.contact->t_lo) / 4.0, t_hi = (k + sub.contact->t_hi) / 4.0;
      CHECK(t_lo <= 0.375);
      CHECK(t_hi >= 0.375 - 1e-6);
    }
  }
  CHECK(first_penetrating == 1);
}

TEST_CASE("continuous proof: motion that never touches is proven clean", "[verify][continuous]") {
  Tunnel s;
  const verify::ContinuousVerifier continuous(s.arm, s.panel);
  SECTION("a sleeve 1 mm around the arm, sliding 2 cm along it") {
    // Turned off the axes, so that the faces' boxes overlap.
    const Eigen::Matrix3d turn = (Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
    TriangleMesh arm = s.arm, sleeve = box_mesh({-0.3, -0.0635, -0.016625}, {0.3, 0.0635, 0.016625});
    arm.V = arm.V * turn.transpose();
    const MatrixX3dR S0 = sleeve.V * turn.transpose(), S1 = shifted(sleeve.V, {0.02, 0, 0}) * turn.transpose();
    sleeve.V = S0;
    const verify::ContinuousVerifier around(arm, sleeve);
    const verify::IntervalReport r = around.verify(arm.V, S0, arm.V, S1, FrameStatus::Clean);
    CHECK(r.status == IntervalStatus::Clean);
    CHECK(r.candidate_face_pairs > 0);  // the swept boxes overlap: the fixed axes separate
    CHECK(r.separated_face_pairs > 0);
  }
  SECTION("the same sleeve and the tunnelling panel 2^400 times larger (the axes' products overflow)") {
    const double big = std::ldexp(1.0, 400);
    const Eigen::Matrix3d turn = (Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
    TriangleMesh arm = s.arm, sleeve = box_mesh({-0.3, -0.0635, -0.016625}, {0.3, 0.0635, 0.016625});
    arm.V = big * arm.V * turn.transpose();
    const MatrixX3dR S0 = big * sleeve.V * turn.transpose(),
                     S1 = big * shifted(sleeve.V, {0.02, 0, 0}) * turn.transpose();
    sleeve.V = S0;
    const verify::IntervalReport clean = verify::ContinuousVerifier(arm, sleeve).verify(arm.V, S0, arm.V, S1, FrameStatus::Clean);
    CHECK(clean.status == IntervalStatus::Clean);
    TriangleMesh panel = s.panel, thin = s.arm;
    panel.V *= big;
    thin.V *= big;
    const verify::IntervalReport tunnel = verify::ContinuousVerifier(thin, panel).verify(
        thin.V, panel.V, thin.V, shifted(s.panel.V, {0, 0, -0.125}) * big, FrameStatus::Clean);
    REQUIRE(tunnel.status == IntervalStatus::Penetrating);
    REQUIRE(tunnel.contact);
    CHECK(tunnel.contact->t_lo <= 0.375);
    CHECK(tunnel.contact->t_hi >= 0.375 - 1.0 / 1024);
  }
  SECTION("arm and panel moving together (the bound garment of a moving body)") {
    const Eigen::Vector3d d(0.3, -0.2, 0.1);
    const MatrixX3dR G0 = shifted(s.panel.V, {0, 0, -0.045}), B1 = shifted(s.arm.V, d);
    const verify::IntervalReport r = continuous.verify(s.arm.V, G0, B1, shifted(G0, d), FrameStatus::Clean);
    CHECK(r.status == IntervalStatus::Clean);
  }
  SECTION("far apart: the broad phase decides alone") {
    const verify::IntervalReport r =
        continuous.verify(s.arm.V, s.panel.V, s.arm.V, shifted(s.panel.V, {0, 0, 0.5}), FrameStatus::Clean);
    CHECK(r.status == IntervalStatus::Clean);
    CHECK(r.decided_by_broad_phase);
    CHECK(r.primitive_queries == 0);
  }
}

TEST_CASE("continuous proof: a body part passing through a garment face (body vertex first)", "[verify][continuous]") {
  // One large garment triangle, and a small box whose corner points up at it.
  TriangleMesh garment;
  garment.V.resize(3, 3);
  garment.V << -1, -1, 0.5, 1, -1, 0.5, 0, 1, 0.5;
  garment.F.resize(1, 3);
  garment.F << 0, 1, 2;
  const TriangleMesh body = box_mesh({-0.0625, -0.0625, 0}, {0.0625, 0.0625, 0.125});
  const verify::ContinuousVerifier continuous(body, garment);
  const verify::IntervalReport r =
      continuous.verify(body.V, garment.V, shifted(body.V, {0, 0, 0.75}), garment.V, FrameStatus::Clean);
  REQUIRE(r.status == IntervalStatus::Penetrating);
  REQUIRE(r.contact);
  // The box's top (z = 0.125 + 0.75 t) reaches z = 0.5 at t = 0.5: its
  // vertices pierce the face.
  CHECK(r.contact->kind == "body vertex-garment face");
  CHECK(r.contact->t_lo <= 0.5);
  CHECK(r.contact->t_hi >= 0.5 - 1e-6);
}

TEST_CASE("continuous proof: the first frame decides what can be proven", "[verify][continuous]") {
  Tunnel s;
  const verify::ContinuousVerifier continuous(s.arm, s.panel);
  const MatrixX3dR G1 = shifted(s.panel.V, {0, 0, 0.1});
  const verify::IntervalReport pen = continuous.verify(s.arm.V, s.panel.V, s.arm.V, G1, FrameStatus::Penetrating);
  CHECK(pen.status == IntervalStatus::Penetrating);
  CHECK(pen.reason.find("first frame") != std::string::npos);
  const verify::IntervalReport und = continuous.verify(s.arm.V, s.panel.V, s.arm.V, G1, FrameStatus::Undecided);
  CHECK(und.status == IntervalStatus::Undecided);
  // Vertex counts other than the construction's, and NaN: undecided, named.
  const MatrixX3dR fewer = s.panel.V.topRows(s.panel.num_vertices() - 1);
  const verify::IntervalReport bad = continuous.verify(s.arm.V, s.panel.V, s.arm.V, fewer, FrameStatus::Clean);
  CHECK(bad.status == IntervalStatus::Undecided);
  CHECK(bad.reason.find("garment at the end") != std::string::npos);
  MatrixX3dR nan = s.arm.V;
  nan(3, 1) = std::numeric_limits<double>::quiet_NaN();
  const verify::IntervalReport n = continuous.verify(s.arm.V, s.panel.V, nan, G1, FrameStatus::Clean);
  CHECK(n.status == IntervalStatus::Undecided);
  CHECK(n.reason.find("non-finite") != std::string::npos);
  // Touching at the start (contact allowed per frame) is a contact here.
  const MatrixX3dR resting = shifted(s.panel.V, {0, 0, 0.015625 - 0.0625});
  const verify::IntervalReport touch = continuous.verify(s.arm.V, resting, s.arm.V, G1, FrameStatus::Clean);
  CHECK(touch.status == IntervalStatus::Penetrating);
  REQUIRE(touch.contact);
  CHECK(touch.contact->t_hi == 0);
}

namespace {

// Every vertex-face and edge-edge query of two meshes, with no broad phase:
// true when any of them is a contact (the same narrow phase the verifier
// runs, so only a pair its broad phase wrongly discarded can differ).
bool any_contact_by_brute_force(const TriangleMesh& body, const TriangleMesh& garment, const MatrixX3dR& B0,
                                const MatrixX3dR& G0, const MatrixX3dR& B1, const MatrixX3dR& G1) {
  auto edges = [](const MatrixX3iR& F) {
    std::vector<std::array<int, 2>> e;
    for (int f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k) e.push_back({F(f, k), F(f, (k + 1) % 3)});
    return e;
  };
  auto vertex_face = [](const MatrixX3dR& P0, const MatrixX3dR& P1, int v, const MatrixX3dR& T0, const MatrixX3dR& T1,
                        const MatrixX3iR& F, int f) {
    verify::CcdCorners at0, at1;
    at0[0] = P0.row(v).transpose(), at1[0] = P1.row(v).transpose();
    for (int c = 0; c < 3; ++c) at0[c + 1] = T0.row(F(f, c)).transpose(), at1[c + 1] = T1.row(F(f, c)).transpose();
    return verify::vertex_face_ccd(at0, at1).outcome == verify::CcdOutcome::Contact;
  };
  for (int v = 0; v < garment.num_vertices(); ++v)
    for (int f = 0; f < body.num_faces(); ++f)
      if (vertex_face(G0, G1, v, B0, B1, body.F, f)) return true;
  for (int v = 0; v < body.num_vertices(); ++v)
    for (int f = 0; f < garment.num_faces(); ++f)
      if (vertex_face(B0, B1, v, G0, G1, garment.F, f)) return true;
  for (const auto& eg : edges(garment.F))
    for (const auto& eb : edges(body.F)) {
      verify::CcdCorners at0, at1;
      const int ids[4] = {eg[0], eg[1], eb[0], eb[1]};
      for (int c = 0; c < 4; ++c) {
        const MatrixX3dR &V0 = c < 2 ? G0 : B0, &V1 = c < 2 ? G1 : B1;
        at0[c] = V0.row(ids[c]).transpose(), at1[c] = V1.row(ids[c]).transpose();
      }
      if (verify::edge_edge_ccd(at0, at1).outcome == verify::CcdOutcome::Contact) return true;
    }
  return false;
}

}  // namespace

TEST_CASE("continuous proof: the broad phase never discards a pair that meets, under large shared motion",
          "[verify][continuous]") {
  // Two triangles a few millimetres apart, both carried by one large rigid
  // motion (the garment following the skin) plus a small motion of their own
  // that makes about half of them meet. The verifier's answer must be the
  // brute force's: any pair its fixed-axis tests wrongly call apart shows.
  std::mt19937 rng(20261225);
  std::uniform_real_distribution<double> u(-1, 1);
  auto random_vector = [&](double scale) -> Eigen::Vector3d { return Eigen::Vector3d(u(rng), u(rng), u(rng)) * scale; };
  TriangleMesh body, garment;
  body.F.resize(1, 3);
  body.F << 0, 1, 2;
  garment.F = body.F;
  int contacts = 0, clean = 0, separated_by_axes = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    MatrixX3dR B0(3, 3), G0(3, 3), B1(3, 3), G1(3, 3);
    for (int c = 0; c < 3; ++c) B0.row(c) = random_vector(0.01).transpose();
    const Eigen::Vector3d n = (B0.row(1) - B0.row(0)).cross(B0.row(2) - B0.row(0)).normalized().transpose();
    for (int c = 0; c < 3; ++c)
      G0.row(c) = B0.row(c) + (0.002 * (1 + u(rng)) * n + random_vector(0.004)).transpose();
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.6 * u(rng), random_vector(1).normalized()).toRotationMatrix();
    const Eigen::Vector3d shift = random_vector(0.05);
    for (int c = 0; c < 3; ++c) {
      B1.row(c) = (turn * B0.row(c).transpose() + shift + random_vector(0.002)).transpose();
      G1.row(c) = (turn * G0.row(c).transpose() + shift + random_vector(0.004)).transpose();
    }
    body.V = B0;
    garment.V = G0;
    const verify::IntervalReport r = verify::ContinuousVerifier(body, garment).verify(B0, G0, B1, G1, FrameStatus::Clean);
    REQUIRE(r.status != IntervalStatus::Undecided);
    const bool meets = any_contact_by_brute_force(body, garment, B0, G0, B1, G1);
    INFO("trial " << trial);
    REQUIRE((r.status == IntervalStatus::Penetrating) == meets);
    (meets ? contacts : clean) += 1;
    separated_by_axes += r.separated_face_pairs;
  }
  // Both answers common, and the fixed axes decided many of the clean ones.
  CHECK(contacts > 400);
  CHECK(clean > 400);
  CHECK(separated_by_axes > 200);
}
