#pragma once
// Internal: the map from template space to a body, Phi = Y o A o G.
//  G (girths): for each template height y, x -> odd monotone map with slope
//    g(y) for |x| < 0.19 m and 1 beyond 0.25 m (a C1 ramp between), and
//    z -> z (1 + (g(y) - 1) kappa(|x|)) with kappa 1 in the torso core and 0
//    outside |x| > 0.29 m; g(y) is a monotone cubic through control values at
//    fixed template heights (calf, thigh, hip, waist, chest, shoulder, neck, head).
//  A (shoulders and arms): above the chest (weight beta(y), 0 below y = 1.29,
//    1 above 1.36) x -> odd piecewise-linear map smoothed by C1 ramps: slope 1
//    in the neck core, a up to the shoulder joint, b along the arm to the
//    wrist, 1 over the hand (moved rigidly).
//  Y (lengths): y -> monotone C1 piecewise-linear map with slopes k_f (feet),
//    k_l (legs) and k_u (torso, neck, head).
// Each factor is, for fixed values of the other coordinates, strictly
// increasing in the one coordinate it changes, so Phi is a bijection of space:
// the continuous surface cannot fold or self-intersect, and joints inside the
// template stay inside.
#include <Eigen/Core>

#include <vector>

namespace tryon::body::internal {

struct BodyMap {
  // G: control heights and values of g(y).
  std::vector<double> g_heights, g_values;
  // A: slopes and knots (in G-space x).
  double arm_a = 1, arm_b = 1, knot0 = 0.09, knot1 = 0.19, knot2 = 0.77;
  // Y: template floor and top, slopes, knots.
  double floor0 = 0, k_f = 1, k_l = 1, k_u = 1, y_knot1 = 0.12, y_knot2 = 0.88;

  double girth_factor(double y_template) const;
  double g_x(double x, double g) const;          ///< G's x map at factor g
  double arm_x(double x_g) const;                ///< A's x map (beta = 1)
  double map_y(double y_template) const;
  Eigen::Vector3d apply(const Eigen::Vector3d& p_template) const;
};

constexpr double kCoreRadius = 0.22, kCoreRamp = 0.03, kArmRamp = 0.02, kLengthRamp = 0.04;

}  // namespace tryon::body::internal
