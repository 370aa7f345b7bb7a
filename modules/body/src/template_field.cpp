#include "template_field.h"

#include "interp.h"

#include <algorithm>
#include <cmath>

namespace tryon::body::internal {

namespace {

using Eigen::Vector3d;

// Polynomial smooth minimum (blend radius k, metres); smin <= min.
double smin(double a, double b, double k) {
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - h * h * k * 0.25;
}

// Exact signed distance to a rounded cone: spheres of radius r1 at a and r2
// at b joined by their common tangent cone (after Inigo Quilez).
double round_cone(const Vector3d& p, const Vector3d& a, const Vector3d& b, double r1, double r2) {
  const Vector3d ba = b - a;
  const double l2 = ba.squaredNorm();
  const double rr = r1 - r2;
  const double a2 = l2 - rr * rr;
  const double il2 = 1.0 / l2;
  const Vector3d pa = p - a;
  const double y = pa.dot(ba);
  const double z = y - l2;
  const double x2 = (pa * l2 - ba * y).squaredNorm();
  const double y2 = y * y * l2;
  const double z2 = z * z * l2;
  const double k = (rr > 0 ? 1.0 : (rr < 0 ? -1.0 : 0.0)) * rr * rr * x2;
  if ((z > 0 ? 1.0 : (z < 0 ? -1.0 : 0.0)) * a2 * z2 > k) return std::sqrt(x2 + z2) * il2 - r2;
  if ((y > 0 ? 1.0 : (y < 0 ? -1.0 : 0.0)) * a2 * y2 < k) return std::sqrt(x2 + y2) * il2 - r1;
  return (std::sqrt(x2 * a2 * il2) + y * rr) * il2 - r1;
}

// First-order signed distance to an axis-aligned ellipsoid (a bound, after Quilez).
double ellipsoid(const Vector3d& p, const Vector3d& c, const Vector3d& r) {
  const Vector3d q = p - c;
  const double k0 = q.cwiseQuotient(r).norm();
  const double k1 = q.cwiseQuotient(r.cwiseProduct(r)).norm();
  if (k1 < 1e-12) return -r.minCoeff();
  return k0 * (k0 - 1.0) / k1;
}

// Torso: elliptic generalised cylinder with semi-axes a(y) (x) and b(y) (z),
// between y0 and y1, edges rounded with radius rho.
double torso(const Vector3d& p) {
  static const std::vector<double> ys = {0.84, 0.93, 1.07, 1.19, 1.27, 1.38, 1.47};
  static const std::vector<double> as = {0.160, 0.172, 0.142, 0.152, 0.160, 0.165, 0.135};
  static const std::vector<double> bs = {0.115, 0.122, 0.100, 0.110, 0.118, 0.105, 0.085};
  constexpr double y0 = 0.82, y1 = 1.48, rho = 0.05;
  const double y = std::min(std::max(p.y(), ys.front()), ys.back());
  const double a = pchip(ys, as, y), b = pchip(ys, bs, y);
  const double zc = p.z() + 0.005;  // a slight backward shift of the torso axis
  const double r = std::sqrt((p.x() / a) * (p.x() / a) + (zc / b) * (zc / b));
  double d_r;
  if (r < 1e-9) {
    d_r = -std::min(a, b);
  } else {
    const double gx = p.x() / (a * a), gz = zc / (b * b);
    const double grad = std::sqrt(gx * gx + gz * gz) / r;
    d_r = (r - 1.0) / grad;
    d_r = std::max(d_r, -std::min(a, b));
  }
  const double d_y = std::max(y0 - p.y(), p.y() - y1);
  const double qx = d_r + rho, qy = d_y + rho;
  const double outside = std::sqrt(std::max(qx, 0.0) * std::max(qx, 0.0) + std::max(qy, 0.0) * std::max(qy, 0.0));
  return std::min(std::max(qx, qy), 0.0) + outside - rho;
}

}  // namespace

const std::vector<TemplateJoint>& template_joints() {
  static const std::vector<TemplateJoint> joints = {
      {"pelvis", nullptr, {0, 0.97, 0}},
      {"spine_1", "pelvis", {0, 1.07, 0}},
      {"spine_2", "spine_1", {0, 1.19, 0}},
      {"spine_3", "spine_2", {0, 1.32, 0}},
      {"neck", "spine_3", {0, 1.48, 0}},
      {"head", "neck", {0, 1.58, 0}},
      {"l_shoulder", "spine_3", {kShoulderX, kArmY, 0}},
      {"l_elbow", "l_shoulder", {kElbowX, kArmY, 0}},
      {"l_wrist", "l_elbow", {kWristX, kArmY, 0}},
      {"r_shoulder", "spine_3", {-kShoulderX, kArmY, 0}},
      {"r_elbow", "r_shoulder", {-kElbowX, kArmY, 0}},
      {"r_wrist", "r_elbow", {-kWristX, kArmY, 0}},
      {"l_hip", "pelvis", {kHipJointX, kHipJointY, 0}},
      {"l_knee", "l_hip", {kHipJointX, kKneeY, 0}},
      {"l_ankle", "l_knee", {kHipJointX, kAnkleY, 0}},
      {"l_toe", "l_ankle", {kHipJointX, 0.03, 0.14}},
      {"r_hip", "pelvis", {-kHipJointX, kHipJointY, 0}},
      {"r_knee", "r_hip", {-kHipJointX, kKneeY, 0}},
      {"r_ankle", "r_knee", {-kHipJointX, kAnkleY, 0}},
      {"r_toe", "r_ankle", {-kHipJointX, 0.03, 0.14}},
  };
  return joints;
}

int template_joint_index(const std::string& name) {
  const auto& j = template_joints();
  for (std::size_t i = 0; i < j.size(); ++i)
    if (name == j[i].name) return static_cast<int>(i);
  return -1;
}

double template_field(const Vector3d& p) {
  // Torso and the shoulder girdle.
  double f = torso(p);
  f = smin(f, round_cone(p, {-0.16, 1.405, -0.005}, {0.16, 1.405, -0.005}, 0.062, 0.062), 0.04);
  // Neck and head (the head a little forward of the neck).
  f = smin(f, round_cone(p, {0, 1.40, -0.01}, {0, 1.57, 0.0}, 0.060, 0.054), 0.03);
  f = smin(f, ellipsoid(p, {0, 1.645, 0.012}, {0.076, 0.105, 0.095}), 0.03);
  // Arms (x mirrored) with mitten hands, palms down.
  for (const double s : {1.0, -1.0}) {
    const Vector3d sh(s * kShoulderX, kArmY, 0), el(s * kElbowX, kArmY, 0), wr(s * kWristX, kArmY, 0);
    f = smin(f, round_cone(p, sh, el, 0.056, 0.040), 0.035);
    f = smin(f, round_cone(p, el, wr, 0.040, 0.028), 0.015);
    f = smin(f, ellipsoid(p, {s * (kWristX + 0.085), kArmY - 0.002, 0.0}, {0.092, 0.024, 0.048}), 0.02);
  }
  // Legs and feet.
  for (const double s : {1.0, -1.0}) {
    const Vector3d hip(s * kHipJointX, kHipJointY, -0.005), knee(s * kHipJointX, kKneeY, 0),
        ankle(s * kHipJointX, kAnkleY, 0);
    f = smin(f, round_cone(p, hip, knee, 0.082, 0.052), 0.04);
    f = smin(f, round_cone(p, knee, ankle, 0.052, 0.036), 0.02);
    f = smin(f, ellipsoid(p, {s * kHipJointX, 0.044, 0.055}, {0.048, 0.044, 0.128}), 0.03);
  }
  return f;
}

Vector3d template_field_gradient(const Vector3d& p) {
  constexpr double h = 1e-5;
  Vector3d g;
  for (int k = 0; k < 3; ++k) {
    Vector3d a = p, b = p;
    a[k] += h;
    b[k] -= h;
    g[k] = (template_field(a) - template_field(b)) / (2 * h);
  }
  return g;
}

Eigen::AlignedBox3d template_box(double margin) {
  const Vector3d lo(-0.93, 0.0, -0.14), hi(0.93, 1.75, 0.19);
  return Eigen::AlignedBox3d(lo - Vector3d::Constant(margin), hi + Vector3d::Constant(margin));
}

Vector3d project_to_level(const Vector3d& p, double level) {
  Vector3d q = p;
  for (int it = 0; it < 4; ++it) {
    const double v = template_field(q) - level;
    if (std::abs(v) < 1e-9) break;
    const Vector3d g = template_field_gradient(q);
    const double g2 = g.squaredNorm();
    if (g2 < 1e-12) break;
    Vector3d step = g * (v / g2);
    // Never move farther than a few millimetres: p is already near the surface.
    const double n = step.norm();
    if (n > 0.005) step *= 0.005 / n;
    q -= step;
  }
  return q;
}

}  // namespace tryon::body::internal
