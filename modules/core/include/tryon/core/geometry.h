#pragma once
// Small floating-point geometry helpers. These return approximate (double)
// quantities; decisions that must be exact (intersects? inside?) are made with
// CGAL's exact predicates elsewhere, never with these.
#include <Eigen/Core>

#include <cmath>

namespace tryon {

/// The sRGB transfer function and its inverse (IEC 61966-2-1), on [0, 1].
inline double srgb_to_linear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }
inline double linear_to_srgb(double c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055; }

/// Area of triangle (a, b, c); 0 for a degenerate triangle.
double triangle_area(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// Unit normal of (a, b, c), oriented by the right-hand rule:
/// n = (b - a) x (c - b) / |.|, as in the paper's section 4.
/// Returns the zero vector for a degenerate triangle (no NaN).
Eigen::Vector3d triangle_normal(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                const Eigen::Vector3d& c);

/// Which part of a triangle a closest point lies on.
enum class TriangleFeature { Vertex0, Vertex1, Vertex2, Edge01, Edge12, Edge20, Face };

struct ClosestPointOnTriangle {
  Eigen::Vector3d point;      ///< closest point of the closed triangle
  double squared_distance;    ///< |p - point|^2
  /// Barycentric coordinates of `point` (non-negative, sum 1).
  Eigen::Vector3d barycentric;
  TriangleFeature feature;
};

/// Closest point of the closed triangle (a, b, c) to p: the true Euclidean
/// distance to the triangle, not to its plane (Ericson, Real-Time Collision
/// Detection, 5.1.5). Robust for degenerate triangles (collinear or coincident
/// corners): they are treated as the union of their edges, so the result is
/// always finite for finite input.
ClosestPointOnTriangle closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                 const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// Closest point of segment [a, b] to p as the parameter t in [0, 1]
/// (a + t (b - a)); t = 0 for a zero-length segment.
double closest_point_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                const Eigen::Vector3d& b);

/// The power of two that brings a point set to unit size: the exponent e
/// with max |V(i, k) - V(0, k)| / 2^e in [1, 2) (0 for a single point or an
/// empty set). Dividing by 2^e is exact in floating point, so quantities
/// computed on the rescaled points have the same sign as on the originals
/// without their underflow: the orientation of a body 1e-108 m tall.
int unit_scale_exponent(const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& V);

/// Signed volume enclosed by the triangles F of V, in units of 2^(3e) where
/// e = unit_scale_exponent(V) (positive: a closed surface oriented outward).
/// Its sign is the orientation whatever the mesh's scale; the volume in the
/// mesh's own units is std::ldexp(result, 3 * e), which may underflow.
double unit_scaled_signed_volume(const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& V,
                                 const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>& F);

/// Signed volume in the mesh's own units (cubic metres); see
/// unit_scaled_signed_volume for the orientation of tiny meshes.
double signed_volume(const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& V,
                     const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>& F);

}  // namespace tryon
