#include "body_map.h"

#include "interp.h"

#include <cmath>

namespace tryon::body::internal {

double BodyMap::girth_factor(double y) const { return pchip(g_heights, g_values, y); }

double BodyMap::g_x(double x, double g) const {
  const double u = std::abs(x);
  const double v = g * u + (1.0 - g) * smooth_ramp(u - kCoreRadius, kCoreRamp);
  return x < 0 ? -v : v;
}

double BodyMap::arm_x(double x) const {
  const double u = std::abs(x);
  const double v = u + (arm_a - 1.0) * smooth_ramp(u - knot0, kArmRamp) +
                   (arm_b - arm_a) * smooth_ramp(u - knot1, kArmRamp) + (1.0 - arm_b) * smooth_ramp(u - knot2, kArmRamp);
  return x < 0 ? -v : v;
}

double BodyMap::map_y(double y) const {
  return k_f * (y - floor0) + (k_l - k_f) * smooth_ramp(y - y_knot1, kLengthRamp) +
         (k_u - k_l) * smooth_ramp(y - y_knot2, kLengthRamp);
}

Eigen::Vector3d BodyMap::apply(const Eigen::Vector3d& p) const {
  const double y = p.y();
  // G
  const double g = girth_factor(y);
  const double kappa = 1.0 - smoothstep(kCoreRadius - 0.03, kCoreRadius + 0.07, std::abs(p.x()));
  const double z = p.z() * (1.0 + (g - 1.0) * kappa);
  double x = g_x(p.x(), g);
  // A
  const double beta = smoothstep(1.29, 1.36, y);
  if (beta > 0) x = beta * arm_x(x) + (1.0 - beta) * x;
  // Y
  return Eigen::Vector3d(x, map_y(y), z);
}

}  // namespace tryon::body::internal
