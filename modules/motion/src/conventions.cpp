#include "tryon/motion/conventions.h"

#include "tryon/core/errors.h"
#include "tryon/motion/kinematics.h"

#include <cmath>
#include <limits>

namespace tryon::motion {

namespace {

// The signed coordinate axis nearest to v, skipping axis `skip` (-1: none); zero if v is zero there.
Eigen::Vector3d snap_to_axis(const Eigen::Vector3d& v, int skip = -1) {
  int best = -1;
  for (int k = 0; k < 3; ++k)
    if (k != skip && (best < 0 || std::abs(v[k]) > std::abs(v[best]))) best = k;
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  if (best >= 0 && std::abs(v[best]) > 0) a[best] = v[best] > 0 ? 1.0 : -1.0;
  return a;
}

int axis_index(const Eigen::Vector3d& a) {
  for (int k = 0; k < 3; ++k)
    if (a[k] != 0) return k;
  return -1;
}

Eigen::Vector3d up_vector(UpAxis up) {
  switch (up) {
    case UpAxis::PlusX: return Eigen::Vector3d::UnitX();
    case UpAxis::MinusX: return -Eigen::Vector3d::UnitX();
    case UpAxis::PlusY: return Eigen::Vector3d::UnitY();
    case UpAxis::MinusY: return -Eigen::Vector3d::UnitY();
    case UpAxis::PlusZ: return Eigen::Vector3d::UnitZ();
    case UpAxis::MinusZ: return -Eigen::Vector3d::UnitZ();
    case UpAxis::Auto: break;
  }
  return Eigen::Vector3d::UnitY();
}

int mapped(const JointMapping& map, const Skeleton& ours, JointRole role, Side side) {
  const auto j = ours.joints_with_role(role, side);
  if (j.empty() || static_cast<std::size_t>(j[0]) >= map.source.size()) return -1;
  return map.source[j[0]];
}

struct Unit {
  const char* name;
  double metres;
};

}  // namespace

UpAxis parse_up_axis(const std::string& text) {
  std::string t = text;
  if (!t.empty() && t[0] == '+') t = t.substr(1);
  for (char& c : t) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (t == "auto") return UpAxis::Auto;
  if (t == "y") return UpAxis::PlusY;
  if (t == "z") return UpAxis::PlusZ;
  if (t == "x") return UpAxis::PlusX;
  if (t == "-y") return UpAxis::MinusY;
  if (t == "-z") return UpAxis::MinusZ;
  if (t == "-x") return UpAxis::MinusX;
  throw InvalidInput("up axis '" + text + "' is not one of auto, y, z, x, -y, -z, -x");
}

const char* to_string(UpAxis up) {
  switch (up) {
    case UpAxis::Auto: return "auto";
    case UpAxis::PlusX: return "+x";
    case UpAxis::MinusX: return "-x";
    case UpAxis::PlusY: return "+y";
    case UpAxis::MinusY: return "-y";
    case UpAxis::PlusZ: return "+z";
    case UpAxis::MinusZ: return "-z";
  }
  return "?";
}

std::string axis_name(const Eigen::Vector3d& axis) {
  const int k = axis_index(axis);
  if (k < 0) return "?";
  return std::string(axis[k] > 0 ? "+" : "-") + static_cast<char>('x' + k);
}

SourceConventions detect_conventions(const BvhMotion& motion, const JointMapping& map, const Skeleton& ours,
                                     const ConventionOptions& options) {
  if (options.unit_m < 0 || !std::isfinite(options.unit_m))
    throw InvalidInput("the source unit must be a finite number of metres > 0 (or 0 to detect it)");
  SourceConventions c;
  const RestPose rest = rest_pose(motion);
  auto at = [&](int s) { return rest.p_joint[s]; };
  const int head = mapped(map, ours, JointRole::Head, Side::Center);
  const int neck = mapped(map, ours, JointRole::Neck, Side::Center);
  const int pelvis = mapped(map, ours, JointRole::Pelvis, Side::Center);
  const int la = mapped(map, ours, JointRole::Ankle, Side::Left), ra = mapped(map, ours, JointRole::Ankle, Side::Right);
  const int lh = mapped(map, ours, JointRole::Hip, Side::Left), rh = mapped(map, ours, JointRole::Hip, Side::Right);
  const int ls = mapped(map, ours, JointRole::Shoulder, Side::Left),
            rs = mapped(map, ours, JointRole::Shoulder, Side::Right);

  if (options.up != UpAxis::Auto) {
    c.up = up_vector(options.up);
  } else {
    const int top = head >= 0 ? head : neck;
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    if (top >= 0 && (la >= 0 || ra >= 0)) {
      Eigen::Vector3d feet = Eigen::Vector3d::Zero();
      int count = 0;
      for (int a : {la, ra})
        if (a >= 0) {
          feet += at(a);
          ++count;
        }
      v = at(top) - feet / count;
    } else if (top >= 0 && pelvis >= 0) {
      v = at(top) - at(pelvis);
    }
    const Eigen::Vector3d snapped = snap_to_axis(v);
    if (snapped.squaredNorm() > 0) {
      c.up = snapped;
      c.up_detected = true;
    }
  }
  const int up_k = axis_index(c.up);
  Eigen::Vector3d side_v = Eigen::Vector3d::Zero();
  if (lh >= 0 && rh >= 0) side_v = at(lh) - at(rh);
  if ((side_v - side_v.dot(c.up) * c.up).norm() <= 1e-12 && ls >= 0 && rs >= 0) side_v = at(ls) - at(rs);
  side_v -= side_v.dot(c.up) * c.up;
  c.left = snap_to_axis(side_v, up_k);
  if (c.left.squaredNorm() == 0) c.left = up_k == 0 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
  c.facing = c.left.cross(c.up);
  Eigen::Matrix3d M;
  M.row(0) = c.left.transpose();
  M.row(1) = c.up.transpose();
  M.row(2) = c.facing.transpose();
  c.to_ours = Eigen::Quaterniond(M).normalized();

  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t j = 0; j < rest.p_joint.size(); ++j) {
    for (const Eigen::Vector3d* p : {&rest.p_joint[j], &rest.p_end_site[j]}) {
      if (!p->allFinite()) continue;
      lo = std::min(lo, p->dot(c.up));
      hi = std::max(hi, p->dot(c.up));
    }
  }
  c.height_units = hi > lo ? hi - lo : 0.0;
  if (options.unit_m > 0) {
    c.unit_m = options.unit_m;
    c.unit_name = "given";
  } else if (c.height_units > 0) {
    static const Unit units[] = {{"metre", 1.0},         {"decimetre", 0.1}, {"centimetre", 0.01},
                                 {"millimetre", 0.001},  {"inch", 0.0254},   {"foot", 0.3048},
                                 {"CMU (1/0.45 inch)", 0.0254 / 0.45}};
    const Unit* best = nullptr;
    double best_error = 0;
    for (const Unit& u : units) {
      const double error = std::abs(std::log(c.height_units * u.metres / 1.7));
      if (!best || error < best_error) {
        best = &u;
        best_error = error;
      }
    }
    const double h = c.height_units * best->metres;
    if (h >= 1.0 && h <= 2.5) {
      c.unit_m = best->metres;
      c.unit_name = best->name;
      c.unit_detected = true;
    } else {
      c.unit_name = "unknown";
    }
  } else {
    c.unit_name = "unknown";
  }
  return c;
}

}  // namespace tryon::motion
