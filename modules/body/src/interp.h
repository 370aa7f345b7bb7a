#pragma once
// Internal: small one-dimensional interpolants shared by the template field
// and the body map.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace tryon::body::internal {

/// C1 ramp of half-width w: 0 for u <= -w, u for u >= w, (u + w)^2 / (4 w) between.
inline double smooth_ramp(double u, double w) {
  if (u <= -w) return 0.0;
  if (u >= w) return u;
  return (u + w) * (u + w) / (4.0 * w);
}

/// 0 below e0, 1 above e1, C1 cubic between.
inline double smoothstep(double e0, double e1, double x) {
  const double t = std::min(1.0, std::max(0.0, (x - e0) / (e1 - e0)));
  return t * t * (3.0 - 2.0 * t);
}

/// Monotone piecewise cubic Hermite (Fritsch-Carlson) through (xs[i], vs[i]),
/// constant outside [xs.front(), xs.back()]; never overshoots its data, so it
/// stays positive when the data are. @pre xs increasing, size >= 2
inline double pchip(const std::vector<double>& xs, const std::vector<double>& vs, double x) {
  const std::size_t n = xs.size();
  if (x <= xs[0]) return vs[0];
  if (x >= xs[n - 1]) return vs[n - 1];
  std::size_t i = 0;
  while (x > xs[i + 1]) ++i;
  auto slope = [&](std::size_t k) { return (vs[k + 1] - vs[k]) / (xs[k + 1] - xs[k]); };
  auto tangent = [&](std::size_t k) {
    if (k == 0) return slope(0);
    if (k == n - 1) return slope(n - 2);
    const double s0 = slope(k - 1), s1 = slope(k);
    return s0 * s1 <= 0 ? 0.0 : 2.0 / (1.0 / s0 + 1.0 / s1);
  };
  const double h = xs[i + 1] - xs[i];
  const double t = (x - xs[i]) / h, t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * vs[i] + (t3 - 2 * t2 + t) * h * tangent(i) + (-2 * t3 + 3 * t2) * vs[i + 1] +
         (t3 - t2) * h * tangent(i + 1);
}

}  // namespace tryon::body::internal
