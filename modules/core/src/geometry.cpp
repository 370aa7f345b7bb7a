#include "tryon/core/geometry.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace tryon {

double triangle_area(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return 0.5 * (b - a).cross(c - a).norm();
}

Eigen::Vector3d triangle_normal(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - b);
  const double len = n.norm();
  if (!(len > 0.0) || !std::isfinite(len)) return Eigen::Vector3d::Zero();
  return n / len;
}

double closest_point_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  if (!(len2 > 0.0)) return 0.0;
  return std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
}

namespace {

ClosestPointOnTriangle make_result(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b, const Eigen::Vector3d& c, double u,
                                   double v, double w, TriangleFeature feature) {
  ClosestPointOnTriangle r;
  r.barycentric = Eigen::Vector3d(u, v, w);
  r.point = u * a + v * b + w * c;
  r.squared_distance = (p - r.point).squaredNorm();
  r.feature = feature;
  return r;
}

// Degenerate triangle: the closest point of the union of the three edges.
ClosestPointOnTriangle closest_point_on_edges(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                              const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const double t01 = closest_point_on_segment(p, a, b);
  const double t12 = closest_point_on_segment(p, b, c);
  const double t20 = closest_point_on_segment(p, c, a);
  ClosestPointOnTriangle best = make_result(p, a, b, c, 1 - t01, t01, 0, TriangleFeature::Edge01);
  const ClosestPointOnTriangle e12 = make_result(p, a, b, c, 0, 1 - t12, t12, TriangleFeature::Edge12);
  const ClosestPointOnTriangle e20 = make_result(p, a, b, c, t20, 0, 1 - t20, TriangleFeature::Edge20);
  if (e12.squared_distance < best.squared_distance) best = e12;
  if (e20.squared_distance < best.squared_distance) best = e20;
  return best;
}

}  // namespace

ClosestPointOnTriangle closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                 const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  using F = TriangleFeature;
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return make_result(p, a, b, c, 1, 0, 0, F::Vertex0);

  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return make_result(p, a, b, c, 0, 1, 0, F::Vertex1);

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double denom = d1 - d3;
    if (!(denom > 0)) return closest_point_on_edges(p, a, b, c);
    const double v = d1 / denom;
    return make_result(p, a, b, c, 1 - v, v, 0, F::Edge01);
  }

  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return make_result(p, a, b, c, 0, 0, 1, F::Vertex2);

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double denom = d2 - d6;
    if (!(denom > 0)) return closest_point_on_edges(p, a, b, c);
    const double w = d2 / denom;
    return make_result(p, a, b, c, 1 - w, 0, w, F::Edge20);
  }

  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double denom = (d4 - d3) + (d5 - d6);
    if (!(denom > 0)) return closest_point_on_edges(p, a, b, c);
    const double w = (d4 - d3) / denom;
    return make_result(p, a, b, c, 0, 1 - w, w, F::Edge12);
  }

  const double sum = va + vb + vc;
  // A (near-)degenerate triangle makes the face region empty or ill-conditioned:
  // the face case is only trusted when the area term is a meaningful fraction
  // of the squared edge lengths.
  const double scale = ab.squaredNorm() * ac.squaredNorm();
  if (!(sum > 1e-14 * scale) || !std::isfinite(sum)) return closest_point_on_edges(p, a, b, c);
  const double v = vb / sum, w = vc / sum;
  return make_result(p, a, b, c, 1 - v - w, v, w, F::Face);
}

int unit_scale_exponent(const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& V) {
  if (V.rows() < 2) return 0;
  const double extent = (V.rowwise() - V.row(0)).cwiseAbs().maxCoeff();
  if (!(extent > 0) || !std::isfinite(extent)) return 0;
  int e = 0;
  std::frexp(extent, &e);  // extent = m 2^e, m in [0.5, 1)
  return e - 1;
}

double unit_scaled_signed_volume(const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& V,
                                 const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>& F) {
  if (V.rows() == 0) return 0;
  const double s = std::ldexp(1.0, -unit_scale_exponent(V));
  // Relative to one vertex (smaller round-off), then rescaled exactly.
  const Eigen::RowVector3d o = V.row(0);
  double v = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = ((V.row(F(f, 0)) - o) * s).transpose();
    const Eigen::Vector3d b = ((V.row(F(f, 1)) - o) * s).transpose();
    const Eigen::Vector3d c = ((V.row(F(f, 2)) - o) * s).transpose();
    v += a.dot(b.cross(c));
  }
  return v / 6.0;
}

double signed_volume(const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& V,
                     const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>& F) {
  return std::ldexp(unit_scaled_signed_volume(V, F), 3 * unit_scale_exponent(V));
}

}  // namespace tryon
