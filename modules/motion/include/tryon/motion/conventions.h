#pragma once
// A BVH file's axis and unit conventions, detected from its rest pose or given.
//
// Up axis: the signed coordinate axis nearest to (head - mean of the ankles) at the
// rest pose, or (head - pelvis) without legs, or +y when neither is mapped.
// Left: the signed axis, orthogonal to up, nearest to (left hip - right hip), else
// (left shoulder - right shoulder), else +x (z-up: +x too). Facing = left x up.
// The rotation `to_ours` maps those axes onto ours (left +x, up +y, facing +z).
// Units: the standing height at the rest pose (highest minus lowest joint or End
// Site along up) compared with a 1.7 m person: the unit among metre, decimetre,
// centimetre, millimetre, inch, foot and the CMU unit (1/0.45 inch) that puts it
// nearest 1.7 m (by ratio); "unknown" if that is outside 1.0 to 2.5 m.
#include "tryon/motion/bvh.h"
#include "tryon/motion/joint_mapping.h"

#include <Eigen/Geometry>

#include <string>

namespace tryon::motion {

enum class UpAxis { Auto, PlusY, PlusZ, MinusY, MinusZ, PlusX, MinusX };

/// "auto", "y", "z", "-y", "-z", "x", "-x" (a leading '+' is allowed); InvalidInput otherwise.
UpAxis parse_up_axis(const std::string& text);
const char* to_string(UpAxis up);

struct ConventionOptions {
  /// The source's up axis; Auto detects it from the rest pose.
  UpAxis up = UpAxis::Auto;
  /// Metres per source unit; 0 (default) detects it from the rest-pose height.
  double unit_m = 0.0;
};

struct SourceConventions {
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();    ///< source axis pointing up (unit, signed axis)
  Eigen::Vector3d left = Eigen::Vector3d::UnitX();  ///< source axis to the character's left
  Eigen::Vector3d facing = Eigen::Vector3d::UnitZ();  ///< left x up
  bool up_detected = false;
  /// Rotation from source axes to ours: to_ours * up = +y, to_ours * left = +x.
  Eigen::Quaterniond to_ours = Eigen::Quaterniond::Identity();
  double height_units = 0.0;  ///< rest-pose height along up, source units
  double unit_m = 0.0;        ///< metres per source unit; 0 if unknown
  std::string unit_name;      ///< "centimetre", "CMU (1/0.45 inch)", ..., "given", "unknown"
  bool unit_detected = false;
};

/// "+y", "-z", ... for a signed unit axis.
std::string axis_name(const Eigen::Vector3d& axis);

/// Detects (or takes from `options`) the conventions of `motion`, using `mapping`
/// (onto human_skeleton() roles) to find head, ankles, hips and shoulders.
SourceConventions detect_conventions(const BvhMotion& motion, const JointMapping& mapping,
                                     const Skeleton& ours, const ConventionOptions& options = {});

}  // namespace tryon::motion
