#include "tryon/motion/retarget.h"

#include "tryon/core/errors.h"
#include "tryon/motion/kinematics.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

namespace tryon::motion {

namespace {

// Our child of j that continues j's chain (same side), descending through joints
// of ours that are unmapped; -1 if none.
int aim_child(const Skeleton& ours, const JointMapping& map, int j) {
  int k = j;
  for (;;) {
    int next = -1;
    for (int c : ours.children(k))
      if (ours.joints[c].side == ours.joints[j].side) {
        next = c;
        break;
      }
    if (next < 0) return -1;
    if (map.source[next] >= 0) return next;
    k = next;
  }
}

// Our left and right hip, if both are mapped; empty otherwise.
std::vector<int> mapped_hips(const Skeleton& ours, const JointMapping& map) {
  const auto l = ours.joints_with_role(JointRole::Hip, Side::Left);
  const auto r = ours.joints_with_role(JointRole::Hip, Side::Right);
  if (l.empty() || r.empty() || map.source[l[0]] < 0 || map.source[r[0]] < 0) return {};
  return {l[0], r[0]};
}

// The rotation taking the frame (up, left) onto (up', left'): up exactly, left made
// orthogonal to it. Identity if either pair is degenerate.
Eigen::Quaterniond frame_rotation(const Eigen::Vector3d& up, const Eigen::Vector3d& left, const Eigen::Vector3d& up_to,
                                  const Eigen::Vector3d& left_to) {
  auto frame = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, Eigen::Matrix3d& F) {
    if (a.norm() < 1e-12 || b.norm() < 1e-12) return false;
    const Eigen::Vector3d e1 = a.normalized();
    const Eigen::Vector3d e2 = b - b.dot(e1) * e1;
    if (e2.norm() < 1e-9 * b.norm()) return false;
    F.col(0) = e1;
    F.col(1) = e2.normalized();
    F.col(2) = F.col(0).cross(F.col(1));
    return true;
  };
  Eigen::Matrix3d from, to;
  if (!frame(up, left, from) || !frame(up_to, left_to, to)) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::Matrix3d(to * from.transpose())).normalized();
}

}  // namespace

RestAlignment parse_rest_alignment(const std::string& text) {
  if (text == "relative") return RestAlignment::Relative;
  if (text == "absolute") return RestAlignment::Absolute;
  throw InvalidInput("rest alignment '" + text + "' is not 'relative' or 'absolute'");
}

const char* to_string(RestAlignment a) { return a == RestAlignment::Relative ? "relative" : "absolute"; }

RetargetedMotion retarget(const BvhMotion& source, const Skeleton& ours, const JointMapping& mapping,
                          const RetargetOptions& options) {
  if (!ours.has_positions) throw InvalidInput("retarget: our skeleton has no bind positions (read a skeleton file)");
  check_joint_mapping(mapping, source, ours);
  if (options.root_scale < 0 || !std::isfinite(options.root_scale))
    throw InvalidInput("the root scale must be a finite number > 0 (or 0 for the leg-length ratio)");

  RetargetedMotion out;
  out.skeleton = ours;
  out.num_frames = source.num_frames;
  out.frame_time = source.frame_time;
  out.mapping = mapping;
  out.conventions = detect_conventions(source, mapping, ours, options.conventions);
  const Eigen::Quaterniond C = out.conventions.to_ours;
  const Eigen::Quaterniond C_inv = C.conjugate();
  const RestPose rest = rest_pose(source);
  const int nj = ours.num_joints();

  // Root scale from the leg lengths.
  out.our_leg_length = leg_length(ours);
  {
    double total = 0;
    int sides = 0;
    for (Side side : {Side::Left, Side::Right}) {
      const auto hip = ours.joints_with_role(JointRole::Hip, side);
      const auto knee = ours.joints_with_role(JointRole::Knee, side);
      const auto ankle = ours.joints_with_role(JointRole::Ankle, side);
      if (hip.empty() || knee.empty() || ankle.empty()) continue;
      const int h = mapping.source[hip[0]], k = mapping.source[knee[0]], a = mapping.source[ankle[0]];
      if (h < 0 || k < 0 || a < 0) continue;
      total += (rest.p_joint[k] - rest.p_joint[h]).norm() + (rest.p_joint[a] - rest.p_joint[k]).norm();
      ++sides;
    }
    out.source_leg_length = sides > 0 ? total / sides : 0.0;
  }
  if (options.root_scale > 0) {
    out.root_scale = options.root_scale;
  } else if (out.source_leg_length > 0) {
    out.root_scale = out.our_leg_length / out.source_leg_length;
  } else if (out.conventions.unit_m > 0) {
    out.root_scale = out.conventions.unit_m;
  } else {
    throw InvalidInput("cannot scale the root translation: no leg (hip, knee, ankle) is mapped and the source "
                       "units are unknown; give a root scale or the units");
  }

  // Per joint of ours: its aim, where the source bone starts (the source joint, or for
  // the pelvis with both hips mapped the hips' midpoint: a source root away from the
  // hips, as MakeHuman's behind them, says nothing of where the spine leans), the
  // source bone's rest vector (our axes) and, for absolute alignment, the rotation
  // from our bind bone (or pelvis frame) to the source's.
  std::vector<int> aim_source(nj, -1);
  std::vector<std::vector<int>> aim_start(nj);
  std::vector<Eigen::Vector3d> d_rest(nj, Eigen::Vector3d::Zero());
  std::vector<Eigen::Quaterniond> R(nj, Eigen::Quaterniond::Identity());
  const double tiny = 1e-9 * std::max(1.0, out.conventions.height_units);
  const std::vector<int> hips = mapped_hips(ours, mapping);
  auto mean_of = [](const std::vector<int>& joints, auto position) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int i : joints) sum += position(i);
    return Eigen::Vector3d(sum / static_cast<double>(joints.size()));
  };
  for (int j = 0; j < nj; ++j) {
    const int s = mapping.source[j];
    const int p = ours.joints[j].parent;
    const int k = s >= 0 ? aim_child(ours, mapping, j) : -1;
    const bool from_hips = p < 0 && hips.size() == 2;
    if (k >= 0) {
      const int t = mapping.source[k];
      std::vector<int> start = {s};
      if (from_hips) start = {mapping.source[hips[0]], mapping.source[hips[1]]};
      const Eigen::Vector3d d =
          C * (rest.p_joint[t] - mean_of(start, [&](int i) { return rest.p_joint[i]; }));
      if (d.norm() > tiny) {
        aim_source[j] = t;
        aim_start[j] = start;
        d_rest[j] = d;
      }
    }
    if (options.rest_alignment == RestAlignment::Absolute) {
      if (aim_source[j] >= 0 && from_hips) {
        // The pelvis frame (hips' midpoint -> spine, then right hip -> left hip) onto the source's.
        auto our_position = [&](int i) { return ours.joints[i].position; };
        auto source_position = [&](int i) { return Eigen::Vector3d(C * rest.p_joint[mapping.source[i]]); };
        R[j] = frame_rotation(ours.joints[k].position - mean_of(hips, our_position),
                              our_position(hips[0]) - our_position(hips[1]), d_rest[j],
                              source_position(hips[0]) - source_position(hips[1]));
      } else if (aim_source[j] >= 0) {
        const Eigen::Vector3d ours_dir = ours.joints[k].position - ours.joints[j].position;
        R[j] = Eigen::Quaterniond::FromTwoVectors(ours_dir, d_rest[j]).normalized();
      } else if (p >= 0) {
        R[j] = R[p];
      }
    }
  }

  const JointTrajectories src = forward_kinematics(source);
  const int root_source = mapping.source[0];
  const Eigen::Vector3d bind_root = ours.joints[0].position;
  out.q_local.resize(static_cast<std::size_t>(out.num_frames) * nj);
  out.root_position.resize(out.num_frames);
  tbb::parallel_for(tbb::blocked_range<int>(0, out.num_frames, 16), [&](const tbb::blocked_range<int>& range) {
    std::vector<Eigen::Quaterniond> world(nj);
    for (int f = range.begin(); f < range.end(); ++f) {
      for (int j = 0; j < nj; ++j) {
        const int s = mapping.source[j];
        const int p = ours.joints[j].parent;
        if (s < 0) {
          world[j] = world[p];  // check_joint_mapping guarantees the root is mapped
        } else {
          Eigen::Quaterniond W = C * src.orientation(f, s) * C_inv;
          const int t = aim_source[j];
          if (t >= 0) {
            const Eigen::Vector3d d_now =
                C * (src.position(f, t) - mean_of(aim_start[j], [&](int i) { return src.position(f, i); }));
            if (d_now.norm() > tiny) W = Eigen::Quaterniond::FromTwoVectors(W * d_rest[j], d_now) * W;
          }
          world[j] = (W * R[j]).normalized();
        }
        const Eigen::Quaterniond local = p < 0 ? world[j] : world[p].conjugate() * world[j];
        out.q_local[static_cast<std::size_t>(f) * nj + j] = local.normalized();
      }
      out.root_position[f] =
          bind_root + out.root_scale * (C * (src.position(f, root_source) - rest.p_joint[root_source]));
    }
  });
  return out;
}

SkeletonPoses pose_skeleton(const RetargetedMotion& m) {
  SkeletonPoses out;
  out.num_frames = m.num_frames;
  out.num_joints = m.num_joints();
  const int nj = out.num_joints;
  out.p_world.resize(static_cast<std::size_t>(m.num_frames) * nj);
  out.q_world.resize(out.p_world.size());
  const Skeleton& s = m.skeleton;
  tbb::parallel_for(tbb::blocked_range<int>(0, m.num_frames, 16), [&](const tbb::blocked_range<int>& range) {
    for (int f = range.begin(); f < range.end(); ++f) {
      const std::size_t base = static_cast<std::size_t>(f) * nj;
      for (int j = 0; j < nj; ++j) {
        const int p = s.joints[j].parent;
        if (p < 0) {
          out.q_world[base + j] = m.local(f, j);
          out.p_world[base + j] = m.root_position[f];
        } else {
          out.q_world[base + j] = (out.q_world[base + p] * m.local(f, j)).normalized();
          out.p_world[base + j] =
              out.p_world[base + p] + out.q_world[base + p] * (s.joints[j].position - s.joints[p].position);
        }
      }
    }
  });
  return out;
}

BvhMotion retargeted_to_bvh(const RetargetedMotion& m, const EulerOrder& order) {
  const Skeleton& s = m.skeleton;
  const int nj = s.num_joints();
  // Depth-first order, children in index order (the order a BVH file lists joints in).
  std::vector<int> dfs;
  std::vector<int> stack = {0};
  while (!stack.empty()) {
    const int j = stack.back();
    stack.pop_back();
    dfs.push_back(j);
    const auto c = s.children(j);
    for (auto it = c.rbegin(); it != c.rend(); ++it) stack.push_back(*it);
  }
  TRYON_ASSERT(static_cast<int>(dfs.size()) == nj, "retargeted_to_bvh: the skeleton is not one tree");
  std::vector<int> position_in_file(nj, -1);
  for (int i = 0; i < nj; ++i) position_in_file[dfs[i]] = i;

  BvhMotion b;
  b.frame_time = m.frame_time;
  b.num_frames = m.num_frames;
  const Channel rot[3] = {static_cast<Channel>(static_cast<int>(Channel::Xrotation) + static_cast<int>(order[0])),
                          static_cast<Channel>(static_cast<int>(Channel::Xrotation) + static_cast<int>(order[1])),
                          static_cast<Channel>(static_cast<int>(Channel::Xrotation) + static_cast<int>(order[2]))};
  for (int i = 0; i < nj; ++i) {
    const int j = dfs[i];
    const SkeletonJoint& sj = s.joints[j];
    BvhJoint joint;
    joint.name = sj.name;
    joint.parent = sj.parent < 0 ? -1 : position_in_file[sj.parent];
    joint.offset = sj.parent < 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(sj.position - s.joints[sj.parent].position);
    if (sj.parent < 0) joint.channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition};
    joint.channels.insert(joint.channels.end(), rot, rot + 3);
    joint.first_channel = b.num_channels;
    b.num_channels += static_cast<int>(joint.channels.size());
    if (s.children(j).empty()) {
      joint.has_end_site = true;
      if (sj.end) {
        joint.end_site = *sj.end - sj.position;
      } else {
        joint.end_site = sj.parent < 0 ? Eigen::Vector3d(0, 0.1, 0)
                                       : Eigen::Vector3d((sj.position - s.joints[sj.parent].position) / 3.0);
      }
    }
    b.joints.push_back(joint);
  }
  b.values.resize(static_cast<std::size_t>(b.num_frames) * b.num_channels);
  for (int i = 0; i < nj; ++i) {
    const int j = dfs[i];
    const BvhJoint& joint = b.joints[i];
    int column = joint.first_channel;
    Eigen::Vector3d previous = Eigen::Vector3d::Zero();
    for (int f = 0; f < b.num_frames; ++f) {
      int c = column;
      if (joint.parent < 0)
        for (int k = 0; k < 3; ++k) b.value(f, c++) = m.root_position[f][k];
      Eigen::Vector3d angles = euler_degrees_from_quaternion(m.local(f, j), order);
      // Unwrap the first and last angle towards the previous frame (a 360 degree
      // change of one angle is the same rotation), so players interpolate smoothly.
      if (f > 0)
        for (int k : {0, 2}) angles[k] += 360.0 * std::round((previous[k] - angles[k]) / 360.0);
      previous = angles;
      for (int k = 0; k < 3; ++k) b.value(f, c++) = angles[k];
    }
  }
  return b;
}

}  // namespace tryon::motion
