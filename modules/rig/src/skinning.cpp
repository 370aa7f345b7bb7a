#include "tryon/rig/skinning.h"

#include "tryon/motion/rotation.h"

#include "tryon/core/errors.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

namespace tryon::rig {

namespace {

constexpr int kBlock = 2048;  // vertices per task: large enough to amortise scheduling

// CSR copy of the used slots (the per-frame loop then touches no padding).
void build_csr(const MatrixX3dR& V_rest, const SkinWeights& w, const MatrixX3dR& N_rest, std::vector<int>& offset,
               std::vector<int>& joint, std::vector<double>& weight, const char* who) {
  check_skin_weights(w, who);
  if (w.num_vertices() != V_rest.rows())
    throw InvalidInput(std::string(who) + ": the weights are for " + std::to_string(w.num_vertices()) +
                       " vertices, the rest body has " + std::to_string(V_rest.rows()));
  if (N_rest.rows() != 0 && N_rest.rows() != V_rest.rows())
    throw InvalidInput(std::string(who) + ": " + std::to_string(N_rest.rows()) + " rest normals for " +
                       std::to_string(V_rest.rows()) + " vertices");
  const int nv = w.num_vertices();
  offset.assign(nv + 1, 0);
  joint.clear();
  weight.clear();
  joint.reserve(static_cast<std::size_t>(w.num_influences()));
  weight.reserve(static_cast<std::size_t>(w.num_influences()));
  for (int v = 0; v < nv; ++v) {
    for (int s = 0; s < w.max_influences() && w.joint(v, s) >= 0; ++s) {
      joint.push_back(w.joint(v, s));
      weight.push_back(w.weight(v, s));
    }
    offset[v + 1] = static_cast<int>(joint.size());
  }
}

void check_frame(const std::vector<Eigen::Isometry3d>& T, int num_joints, Eigen::Index rows_out, int nv,
                 const char* who) {
  if (static_cast<int>(T.size()) != num_joints)
    throw InvalidInput(std::string(who) + ": " + std::to_string(T.size()) + " joint transforms, the weights have " +
                       std::to_string(num_joints) + " joints");
  if (rows_out != nv)
    throw InvalidInput(std::string(who) + ": output has " + std::to_string(rows_out) + " rows, the body " +
                       std::to_string(nv) + " vertices");
}

}  // namespace

std::vector<Eigen::Isometry3d> skinning_transforms(const motion::Skeleton& bind,
                                                   const std::vector<Eigen::Vector3d>& p_world,
                                                   const std::vector<Eigen::Quaterniond>& q_world) {
  if (!bind.has_positions) throw InvalidInput("skinning transforms: skeleton '" + bind.name + "' has no positions");
  const int nj = bind.num_joints();
  if (static_cast<int>(p_world.size()) != nj || static_cast<int>(q_world.size()) != nj)
    throw InvalidInput("skinning transforms: " + std::to_string(p_world.size()) + " positions and " +
                       std::to_string(q_world.size()) + " rotations for " + std::to_string(nj) + " joints");
  std::vector<Eigen::Isometry3d> T(nj);
  for (int j = 0; j < nj; ++j) {
    const Eigen::Matrix3d R = q_world[j].normalized().toRotationMatrix();
    T[j].linear() = R;
    T[j].translation() = p_world[j] - R * bind.joints[j].position;
    T[j].makeAffine();
  }
  return T;
}

void skinning_transforms(const motion::Skeleton& bind, const motion::SkeletonPoses& poses, int frame,
                         std::vector<Eigen::Isometry3d>& out) {
  if (!bind.has_positions) throw InvalidInput("skinning transforms: skeleton '" + bind.name + "' has no positions");
  const int nj = bind.num_joints();
  if (poses.num_joints != nj || frame < 0 || frame >= poses.num_frames)
    throw InvalidInput("skinning transforms: frame " + std::to_string(frame) + " of " +
                       std::to_string(poses.num_frames) + " with " + std::to_string(poses.num_joints) +
                       " joints, the skeleton has " + std::to_string(nj));
  if (static_cast<int>(out.size()) != nj) out.resize(nj);
  for (int j = 0; j < nj; ++j) {
    const Eigen::Matrix3d R = poses.orientation(frame, j).normalized().toRotationMatrix();
    out[j].linear() = R;
    out[j].translation() = poses.position(frame, j) - R * bind.joints[j].position;
    out[j].makeAffine();
  }
}

Eigen::Quaterniond local_rotation_degrees(const Eigen::Vector3d& xyz_degrees) {
  return motion::quaternion_from_euler_degrees({motion::Axis::Z, motion::Axis::Y, motion::Axis::X},
                                               Eigen::Vector3d(xyz_degrees.z(), xyz_degrees.y(), xyz_degrees.x()));
}

std::vector<Eigen::Isometry3d> skinning_transforms_from_local(const motion::Skeleton& bind,
                                                              const std::vector<Eigen::Quaterniond>& q_local,
                                                              const Eigen::Vector3d& p_root) {
  if (static_cast<int>(q_local.size()) != bind.num_joints())
    throw InvalidInput("skinning transforms: " + std::to_string(q_local.size()) + " local rotations for " +
                       std::to_string(bind.num_joints()) + " joints");
  motion::RetargetedMotion motion;
  motion.skeleton = bind;
  motion.num_frames = 1;
  motion.q_local = q_local;
  motion.root_position = {p_root};
  const motion::SkeletonPoses poses = motion::pose_skeleton(motion);
  std::vector<Eigen::Isometry3d> T;
  skinning_transforms(bind, poses, 0, T);
  return T;
}

// ---------------------------------------------------------------- LBS

LinearBlendSkinning::LinearBlendSkinning(const MatrixX3dR& V_rest, const SkinWeights& weights,
                                         const MatrixX3dR& N_rest)
    : V_rest_(V_rest), N_rest_(N_rest), num_joints_(weights.num_joints()) {
  build_csr(V_rest, weights, N_rest, offset_, joint_, weight_, "linear blend skinning");
}

template <bool kNormals>
void LinearBlendSkinning::run(const std::vector<Eigen::Isometry3d>& T, Eigen::Ref<MatrixX3dR>* V_out,
                              Eigen::Ref<MatrixX3dR>* N_out) const {
  const int nv = num_vertices();
  check_frame(T, num_joints_, V_out->rows(), nv, "linear blend skinning");
  if (kNormals) {
    if (N_rest_.rows() != nv) throw InvalidInput("linear blend skinning: normals asked for, but built without rest normals");
    check_frame(T, num_joints_, N_out->rows(), nv, "linear blend skinning (normals)");
  }
  const int* offset = offset_.data();
  const int* joint = joint_.data();
  const double* weight = weight_.data();
  // Raw pointers (rows of 3, stride from the Ref): the loop then reloads nothing
  // through `this` or the Ref after each store.
  const double* rest = V_rest_.data();
  const double* rest_n = N_rest_.data();
  double* out = V_out->data();
  const Eigen::Index out_stride = V_out->outerStride();
  double* out_n = kNormals ? N_out->data() : nullptr;
  const Eigen::Index out_n_stride = kNormals ? N_out->outerStride() : 0;
  const Eigen::Isometry3d* transforms = T.data();
  tbb::parallel_for(tbb::blocked_range<int>(0, nv, kBlock), [=](const tbb::blocked_range<int>& range) {
    for (int v = range.begin(); v != range.end(); ++v) {
      // Blend the top three rows of the 4x4 matrices (column-major: 4 doubles per
      // column; the 4th row rides along, it keeps the loop a plain 16-wide FMA).
      double M[16] = {0};
      for (int i = offset[v]; i < offset[v + 1]; ++i) {
        const double* A = transforms[joint[i]].matrix().data();
        const double w = weight[i];
        for (int e = 0; e < 16; ++e) M[e] += w * A[e];
      }
      const double x = rest[3 * v], y = rest[3 * v + 1], z = rest[3 * v + 2];
      double* o = out + out_stride * v;
      o[0] = M[0] * x + M[4] * y + M[8] * z + M[12];
      o[1] = M[1] * x + M[5] * y + M[9] * z + M[13];
      o[2] = M[2] * x + M[6] * y + M[10] * z + M[14];
      if constexpr (kNormals) {
        const double a = rest_n[3 * v], b = rest_n[3 * v + 1], c = rest_n[3 * v + 2];
        const double nx = M[0] * a + M[4] * b + M[8] * c, ny = M[1] * a + M[5] * b + M[9] * c,
                     nz = M[2] * a + M[6] * b + M[10] * c;
        const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
        const double s = len > 0 ? 1.0 / len : 0.0;
        double* on = out_n + out_n_stride * v;
        on[0] = nx * s;
        on[1] = ny * s;
        on[2] = nz * s;
      }
    }
  });
}

void LinearBlendSkinning::apply(const std::vector<Eigen::Isometry3d>& T, Eigen::Ref<MatrixX3dR> V_out) const {
  run<false>(T, &V_out, nullptr);
}

void LinearBlendSkinning::apply(const std::vector<Eigen::Isometry3d>& T, Eigen::Ref<MatrixX3dR> V_out,
                                Eigen::Ref<MatrixX3dR> N_out) const {
  run<true>(T, &V_out, &N_out);
}

// ---------------------------------------------------------------- DQS

DualQuaternionSkinning::DualQuaternionSkinning(const MatrixX3dR& V_rest, const SkinWeights& weights,
                                               const MatrixX3dR& N_rest)
    : V_rest_(V_rest), N_rest_(N_rest), dq_(8 * static_cast<std::size_t>(weights.num_joints())),
      num_joints_(weights.num_joints()) {
  build_csr(V_rest, weights, N_rest, offset_, joint_, weight_, "dual quaternion skinning");
}

template <bool kNormals>
void DualQuaternionSkinning::run(const std::vector<Eigen::Isometry3d>& T, Eigen::Ref<MatrixX3dR>* V_out,
                                 Eigen::Ref<MatrixX3dR>* N_out) {
  const int nv = num_vertices();
  check_frame(T, num_joints_, V_out->rows(), nv, "dual quaternion skinning");
  if (kNormals) {
    if (N_rest_.rows() != nv)
      throw InvalidInput("dual quaternion skinning: normals asked for, but built without rest normals");
    check_frame(T, num_joints_, N_out->rows(), nv, "dual quaternion skinning (normals)");
  }
  // Unit dual quaternion of each rigid T = (R, t): real q, dual (1/2) t q (eq. 2).
  for (int j = 0; j < num_joints_; ++j) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(T[j].linear()).normalized();
    const Eigen::Vector3d t = T[j].translation();
    double* d = &dq_[8 * static_cast<std::size_t>(j)];
    d[0] = q.w(), d[1] = q.x(), d[2] = q.y(), d[3] = q.z();
    // (0, t) * (w, v) = (-t.v, w t + t x v)
    const Eigen::Vector3d v = q.vec();
    const Eigen::Vector3d e = 0.5 * (q.w() * t + t.cross(v));
    d[4] = -0.5 * t.dot(v), d[5] = e.x(), d[6] = e.y(), d[7] = e.z();
  }
  const int* offset = offset_.data();
  const int* joint = joint_.data();
  const double* weight = weight_.data();
  const double* dq = dq_.data();
  const double* rest = V_rest_.data();
  const double* rest_n = N_rest_.data();
  double* out = V_out->data();
  const Eigen::Index out_stride = V_out->outerStride();
  double* out_n = kNormals ? N_out->data() : nullptr;
  const Eigen::Index out_n_stride = kNormals ? N_out->outerStride() : 0;
  tbb::parallel_for(tbb::blocked_range<int>(0, nv, kBlock), [=](const tbb::blocked_range<int>& range) {
    for (int v = range.begin(); v != range.end(); ++v) {
      double b[8] = {0};
      const double* pivot = dq + 8 * joint[offset[v]];
      for (int i = offset[v]; i < offset[v + 1]; ++i) {
        const double* d = dq + 8 * joint[i];
        // Antipodality: q and -q are one rotation; blend on the pivot's side.
        const double dot = d[0] * pivot[0] + d[1] * pivot[1] + d[2] * pivot[2] + d[3] * pivot[3];
        const double w = dot < 0 ? -weight[i] : weight[i];
        for (int e = 0; e < 8; ++e) b[e] += w * d[e];
      }
      // Normalising the blend by its real part's norm s (eq. 4) scales both the
      // rotation and the translation below by 1 / s^2 (each is a product of two
      // blended parts), so one division replaces a square root and a division.
      const double n2 = b[0] * b[0] + b[1] * b[1] + b[2] * b[2] + b[3] * b[3];
      const double inv2 = 2.0 / n2;  // > 0: a same-side blend of unit quaternions
      const double w0 = b[0], x0 = b[1], y0 = b[2], z0 = b[3];
      const double we = b[4], xe = b[5], ye = b[6], ze = b[7];
      // Rotation of p by q = s (w, u) unit: p + 2 u x (u x p + w p) / s^2.
      auto rotate = [&](double px, double py, double pz, double& ox, double& oy, double& oz) {
        const double cx = y0 * pz - z0 * py + w0 * px, cy = z0 * px - x0 * pz + w0 * py,
                     cz = x0 * py - y0 * px + w0 * pz;
        ox = px + inv2 * (y0 * cz - z0 * cy);
        oy = py + inv2 * (z0 * cx - x0 * cz);
        oz = pz + inv2 * (x0 * cy - y0 * cx);
      };
      // Translation 2 (w0 e - we u + u x e) / s^2 (eq. 5).
      const double tx = inv2 * (w0 * xe - we * x0 + y0 * ze - z0 * ye);
      const double ty = inv2 * (w0 * ye - we * y0 + z0 * xe - x0 * ze);
      const double tz = inv2 * (w0 * ze - we * z0 + x0 * ye - y0 * xe);
      double ox, oy, oz;
      rotate(rest[3 * v], rest[3 * v + 1], rest[3 * v + 2], ox, oy, oz);
      double* o = out + out_stride * v;
      o[0] = ox + tx;
      o[1] = oy + ty;
      o[2] = oz + tz;
      if constexpr (kNormals) {
        rotate(rest_n[3 * v], rest_n[3 * v + 1], rest_n[3 * v + 2], ox, oy, oz);
        double* on = out_n + out_n_stride * v;
        on[0] = ox;
        on[1] = oy;
        on[2] = oz;
      }
    }
  });
}

void DualQuaternionSkinning::apply(const std::vector<Eigen::Isometry3d>& T, Eigen::Ref<MatrixX3dR> V_out) {
  run<false>(T, &V_out, nullptr);
}

void DualQuaternionSkinning::apply(const std::vector<Eigen::Isometry3d>& T, Eigen::Ref<MatrixX3dR> V_out,
                                   Eigen::Ref<MatrixX3dR> N_out) {
  run<true>(T, &V_out, &N_out);
}

}  // namespace tryon::rig
