#pragma once
// A static floating-point filter for the 3D orientation predicate (Shewchuk,
// "Adaptive Precision Floating-Point Arithmetic and Fast Robust Geometric
// Predicates", 1997, orient3d with error bound A). It returns the sign only
// when the double computation provably has it right, and 0 ("cannot tell")
// otherwise, so callers fall back to CGAL's exact predicate. It is a speed-up
// for hot loops that reject most candidates, never a replacement: every 0
// must go to the exact test.
#include <cmath>
#include <initializer_list>

namespace tryon {

/// Sign of det[q - p, r - p, s - p] (CGAL::orientation(p, q, r, s): +1 when s
/// is on the side (q - p) x (r - p) points to), or 0 if not certain.
inline int orientation_if_certain(const double* p, const double* q, const double* r, const double* s) {
  // Shewchuk's expression and error bound, evaluated on a = q - p, b = r - p,
  // c = s - p: det = a . (b x c).
  const double adx = q[0] - p[0], bdx = r[0] - p[0], cdx = s[0] - p[0];
  const double ady = q[1] - p[1], bdy = r[1] - p[1], cdy = s[1] - p[1];
  const double adz = q[2] - p[2], bdz = r[2] - p[2], cdz = s[2] - p[2];
  const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
  const double cdxady = cdx * ady, adxcdy = adx * cdy;
  const double adxbdy = adx * bdy, bdxady = bdx * ady;
  const double det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
  const double permanent = (std::abs(bdxcdy) + std::abs(cdxbdy)) * std::abs(adz) +
                           (std::abs(cdxady) + std::abs(adxcdy)) * std::abs(bdz) +
                           (std::abs(adxbdy) + std::abs(bdxady)) * std::abs(cdz);
  // Near underflow a product's rounding error is no longer relative and the
  // bound no longer holds: give up if the permanent or any nonzero product is tiny.
  if (!(permanent > 1e-280) || !std::isfinite(permanent)) return 0;
  for (const double product : {bdxcdy, cdxbdy, cdxady, adxcdy, adxbdy, bdxady})
    if (product != 0 && std::abs(product) < 1e-290) return 0;
  constexpr double epsilon = 1.1102230246251565e-16;  // 2^-53
  constexpr double bound_a = (7.0 + 56.0 * epsilon) * epsilon;
  const double err = bound_a * permanent;
  if (det > err) return 1;
  if (-det > err) return -1;
  return 0;
}

/// Sign of det[q - p, r - p] for 2D points given as (x, y) pairs
/// (counter-clockwise p, q, r: +1), or 0 if not certain. Shewchuk's orient2d
/// with error bound A (ccwerrboundA), same underflow guard as above.
inline int orientation_2d_if_certain(double px, double py, double qx, double qy, double rx, double ry) {
  const double left = (qx - px) * (ry - py), right = (qy - py) * (rx - px);
  const double det = left - right, permanent = std::abs(left) + std::abs(right);
  if (!(permanent > 1e-280) || !std::isfinite(permanent)) return 0;
  if ((left != 0 && std::abs(left) < 1e-290) || (right != 0 && std::abs(right) < 1e-290)) return 0;
  constexpr double epsilon = 1.1102230246251565e-16;  // 2^-53
  constexpr double bound_a = (3.0 + 16.0 * epsilon) * epsilon;
  const double err = bound_a * permanent;
  if (det > err) return 1;
  if (-det > err) return -1;
  return 0;
}

}  // namespace tryon
