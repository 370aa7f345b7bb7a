#include "tryon/motion/kinematics.h"

#include "tryon/core/errors.h"
#include "tryon/motion/rotation.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <limits>

namespace tryon::motion {

Eigen::Quaterniond local_rotation(const BvhMotion& motion, int frame, int joint) {
  const BvhJoint& j = motion.joints[joint];
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (std::size_t k = 0; k < j.channels.size(); ++k) {
    const Channel c = j.channels[k];
    if (!is_rotation(c)) continue;
    q = q * axis_rotation_degrees(static_cast<Axis>(axis_of(c)), motion.value(frame, j.first_channel + static_cast<int>(k)));
  }
  return q.normalized();
}

Eigen::Vector3d local_translation(const BvhMotion& motion, int frame, int joint) {
  const BvhJoint& j = motion.joints[joint];
  Eigen::Vector3d t = j.offset;
  const bool relative = j.parent >= 0 && motion.non_root_positions == PositionChannels::Relative;
  for (std::size_t k = 0; k < j.channels.size(); ++k) {
    const Channel c = j.channels[k];
    if (is_rotation(c)) continue;
    const double v = motion.value(frame, j.first_channel + static_cast<int>(k));
    t[axis_of(c)] = relative ? t[axis_of(c)] + v : v;
  }
  return t;
}

JointTrajectories forward_kinematics(const BvhMotion& motion) {
  JointTrajectories out;
  out.num_frames = motion.num_frames;
  out.num_joints = static_cast<int>(motion.joints.size());
  const std::size_t n = static_cast<std::size_t>(out.num_frames) * out.num_joints;
  out.p_world.resize(n);
  out.q_world.resize(n);
  TRYON_ASSERT(motion.values.size() == static_cast<std::size_t>(motion.num_frames) * motion.num_channels,
               "forward_kinematics: #values != #frames * #channels");
  tbb::parallel_for(tbb::blocked_range<int>(0, out.num_frames, 16), [&](const tbb::blocked_range<int>& range) {
    for (int f = range.begin(); f < range.end(); ++f) {
      const std::size_t base = static_cast<std::size_t>(f) * out.num_joints;
      for (int j = 0; j < out.num_joints; ++j) {
        const Eigen::Quaterniond q = local_rotation(motion, f, j);
        const Eigen::Vector3d t = local_translation(motion, f, j);
        const int p = motion.joints[j].parent;
        if (p < 0) {
          out.q_world[base + j] = q;
          out.p_world[base + j] = t;
        } else {
          const Eigen::Quaterniond& qp = out.q_world[base + p];
          out.p_world[base + j] = out.p_world[base + p] + qp * t;
          out.q_world[base + j] = (qp * q).normalized();
        }
      }
    }
  });
  return out;
}

RestPose rest_pose(const BvhMotion& motion) {
  RestPose rest;
  const int n = static_cast<int>(motion.joints.size());
  rest.p_joint.resize(n);
  rest.p_end_site.assign(n, Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  for (int j = 0; j < n; ++j) {
    const BvhJoint& joint = motion.joints[j];
    rest.p_joint[j] = joint.parent < 0 ? joint.offset : Eigen::Vector3d(rest.p_joint[joint.parent] + joint.offset);
    if (joint.has_end_site) rest.p_end_site[j] = rest.p_joint[j] + joint.end_site;
  }
  return rest;
}

Eigen::Vector3d end_site_position(const BvhMotion& motion, const JointTrajectories& poses, int frame, int joint) {
  TRYON_ASSERT(motion.joints[joint].has_end_site, "end_site_position: the joint has no End Site");
  return poses.position(frame, joint) + poses.orientation(frame, joint) * motion.joints[joint].end_site;
}

}  // namespace tryon::motion
