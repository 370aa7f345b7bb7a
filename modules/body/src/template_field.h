#pragma once
// Internal: the template mannequin as an implicit surface. The template is the
// body for the template parameters (template_parameters() in mannequin.cpp),
// in the bind pose (T-pose, palms down, legs straight and parallel, feet
// forward), metres, y up, facing +z, left = +x, soles on y = 0.
//
// The field is a smooth union (polynomial smooth minimum) of exact or
// first-order signed distances of rounded cones, ellipsoids and an elliptic
// generalised cylinder (the torso): negative inside, about the signed
// distance near the surface (it under-estimates the distance, so its level set
// {f = e} lies at least about e outside the zero set).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <string>
#include <vector>

namespace tryon::body::internal {

struct TemplateJoint {
  const char* name;
  const char* parent;  ///< nullptr for the root
  Eigen::Vector3d position;  ///< template bind pose, metres
};

/// The 20 joints of the project's human skeleton (data/skeleton/human.json),
/// parents before children, at their template positions.
const std::vector<TemplateJoint>& template_joints();
int template_joint_index(const std::string& name);

/// Template heights (metres) of the levels where the girths are defined.
constexpr double kHipLevel = 0.93;
constexpr double kWaistLevel = 1.07;
constexpr double kChestLevel = 1.27;

/// Template x of the shoulder and wrist joints, y of the arm axis, y of the hip
/// and ankle joints (the template_joints() values, for the deformation).
constexpr double kShoulderX = 0.19;
constexpr double kElbowX = 0.475;
constexpr double kWristX = 0.735;
constexpr double kArmY = 1.43;
constexpr double kHipJointX = 0.10;
constexpr double kHipJointY = 0.92;
constexpr double kKneeY = 0.50;
constexpr double kAnkleY = 0.08;

/// Signed field of the template body at p (metres); negative inside.
double template_field(const Eigen::Vector3d& p);

/// Central-difference gradient of template_field.
Eigen::Vector3d template_field_gradient(const Eigen::Vector3d& p);

/// A box that contains the template body with a margin of `margin` metres.
Eigen::AlignedBox3d template_box(double margin);

/// Moves p onto the level set {template_field = level} by Newton steps along
/// the gradient (a few iterations; p should already be close).
Eigen::Vector3d project_to_level(const Eigen::Vector3d& p, double level);

}  // namespace tryon::body::internal
