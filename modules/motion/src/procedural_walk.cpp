#include "tryon/motion/procedural_walk.h"

#include "tryon/core/errors.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace tryon::motion {

namespace {

constexpr double kPi = 3.14159265358979323846;

double radians(double degrees) { return degrees * kPi / 180.0; }

void check_range(const char* name, double value, double lo, double hi, bool open_low = false) {
  const bool ok = std::isfinite(value) && (open_low ? value > lo : value >= lo) && value <= hi;
  if (!ok)
    throw InvalidInput(std::string("walk option ") + name + " = " + std::to_string(value) + " is outside " +
                       (open_low ? "(" : "[") + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

Eigen::Quaterniond about(const Eigen::Vector3d& axis, double angle) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis));
}

int required_joint(const Skeleton& s, const char* name) {
  const int j = s.find(name);
  if (j < 0) throw InvalidInput(std::string("generate_walk: the skeleton has no joint '") + name + "'");
  return j;
}

}  // namespace

void check_walk_options(const WalkOptions& o) {
  check_range("duration_s", o.duration_s, 0.0, 600.0, true);
  check_range("fps", o.fps, 1.0, 240.0);
  check_range("cycle_s", o.cycle_s, 0.3, 5.0);
  check_range("hip_amplitude_deg", o.hip_amplitude_deg, 0.0, 45.0);
  check_range("knee_amplitude_deg", o.knee_amplitude_deg, 0.0, 90.0);
  check_range("arm_drop_deg", o.arm_drop_deg, 0.0, 85.0);
  check_range("arm_swing_deg", o.arm_swing_deg, 0.0, 45.0);
  check_range("elbow_bend_deg", o.elbow_bend_deg, 0.0, 90.0);
}

RetargetedMotion generate_walk(const Skeleton& skeleton, const WalkOptions& o) {
  if (!skeleton.has_positions) throw InvalidInput("generate_walk: the skeleton has no bind positions");
  check_walk_options(o);

  struct Side {
    int hip, knee, ankle, shoulder, elbow;
    double sign;  // +1 left (+x), -1 right
    double phase;
  };
  const Side sides[2] = {
      {required_joint(skeleton, "l_hip"), required_joint(skeleton, "l_knee"), required_joint(skeleton, "l_ankle"),
       required_joint(skeleton, "l_shoulder"), required_joint(skeleton, "l_elbow"), 1.0, 0.0},
      {required_joint(skeleton, "r_hip"), required_joint(skeleton, "r_knee"), required_joint(skeleton, "r_ankle"),
       required_joint(skeleton, "r_shoulder"), required_joint(skeleton, "r_elbow"), -1.0, kPi}};
  const int pelvis = required_joint(skeleton, "pelvis");
  const int spine = required_joint(skeleton, "spine_1");

  RetargetedMotion m;
  m.skeleton = skeleton;
  m.frame_time = 1.0 / o.fps;
  m.num_frames = walk_frame_count(o);
  const int nj = skeleton.num_joints();
  m.q_local.assign(static_cast<std::size_t>(m.num_frames) * nj, Eigen::Quaterniond::Identity());
  m.root_position.assign(m.num_frames, skeleton.joints[pelvis].position);
  m.our_leg_length = leg_length(skeleton);
  m.root_scale = 1.0;

  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  const double A_hip = radians(o.hip_amplitude_deg), A_knee = radians(o.knee_amplitude_deg);
  const double drop = radians(o.arm_drop_deg), A_arm = radians(o.arm_swing_deg), bend = radians(o.elbow_bend_deg);
  // Two steps per cycle, each about the chord between the extreme thigh angles.
  const double speed = 2.0 * (2.0 * m.our_leg_length * std::sin(A_hip)) / o.cycle_s;

  for (int f = 0; f < m.num_frames; ++f) {
    const double t = f * m.frame_time;
    const double phi0 = 2.0 * kPi * t / o.cycle_s;
    auto local = [&](int j) -> Eigen::Quaterniond& { return m.q_local[static_cast<std::size_t>(f) * nj + j]; };
    for (const Side& s : sides) {
      const double phi = phi0 + s.phase;
      // Rotation about +x by a negative angle swings a downward bone forward (+z).
      const double hip = -A_hip * std::sin(phi);
      // The foot swings forward while cos(phi) > 0; the knee bends then, most mid-swing.
      const double knee = A_knee * std::max(0.0, std::cos(phi));
      local(s.hip) = about(X, hip);
      local(s.knee) = about(X, knee);
      local(s.ankle) = about(X, -0.8 * (hip + knee));  // sole roughly level
      // Arms: lower from the T-pose about z (towards -y on each side), then swing
      // about x opposite to the leg of the same side.
      local(s.shoulder) = about(X, A_arm * std::sin(phi)) * about(Z, -s.sign * drop);
      // Forearm bent forward (+z) in the bind frame, where it points along +-x.
      local(s.elbow) = about(Y, -s.sign * bend);
    }
    local(spine) = about(Y, radians(3.0) * std::sin(phi0));
    m.root_position[f] += Eigen::Vector3d(0.0, 0.0, speed * t);
  }

  // Lower the pelvis so the lower ankle stays at its bind height.
  const SkeletonPoses unplanted = pose_skeleton(m);
  for (int f = 0; f < m.num_frames; ++f) {
    double raise = std::numeric_limits<double>::infinity();
    for (const Side& s : sides)
      raise = std::min(raise, unplanted.position(f, s.ankle).y() - skeleton.joints[s.ankle].position.y());
    m.root_position[f].y() -= raise;
  }
  return m;
}

int walk_frame_count(const WalkOptions& o) { return std::max(1, static_cast<int>(std::lround(o.duration_s * o.fps))); }

}  // namespace tryon::motion
