#include "tryon/verify/garment_scale.h"

#include "tryon/core/errors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

namespace tryon::verify {

namespace {

Eigen::AlignedBox3d box_of(const MatrixX3dR& V) {
  Eigen::AlignedBox3d b;
  for (Eigen::Index i = 0; i < V.rows(); ++i) b.extend(V.row(i).transpose());
  return b;
}

std::string metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g m", v);
  return buf;
}

}  // namespace

std::optional<std::string> garment_scale_problem(const MatrixX3dR& V_body, const MatrixX3dR& V_garment) {
  if (V_body.rows() == 0 || V_garment.rows() == 0) return std::nullopt;
  const Eigen::AlignedBox3d body = box_of(V_body), garment = box_of(V_garment);
  const double body_size = body.diagonal().norm(), garment_size = garment.diagonal().norm();
  if (!(body_size > 0)) return "the body has no extent (all its vertices at one point)";
  const double ratio = garment_size / body_size;
  if (ratio > kMaxGarmentSizeRatio || ratio < kMinGarmentSizeRatio) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3g", ratio);
    return "the garment is " + metres(garment_size) + " across and the body " + metres(body_size) + " (ratio " + buf +
           "): they are not in the same units";
  }
  return std::nullopt;
}

std::optional<std::string> garment_placement_problem(const MatrixX3dR& V_body, const MatrixX3dR& V_garment) {
  if (V_body.rows() == 0 || V_garment.rows() == 0) return std::nullopt;
  const Eigen::AlignedBox3d body = box_of(V_body), garment = box_of(V_garment);
  const double body_size = body.diagonal().norm();
  Eigen::AlignedBox3d grown = body;
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(0.25 * body_size);
  grown.min() -= margin;
  grown.max() += margin;
  if (!grown.intersects(garment))
    return "the garment's bounding box lies " + metres(body.exteriorDistance(garment.center())) +
           " from the body's, away from it: it is not placed on this body (another origin or other units?)";
  // At most 256 garment vertices against at most 4096 body vertices (every
  // k-th): about a million distances whatever the meshes' sizes.
  const Eigen::Index n = V_garment.rows(), nb = V_body.rows();
  const Eigen::Index step = std::max<Eigen::Index>(1, n / 256), body_step = std::max<Eigen::Index>(1, nb / 4096);
  std::vector<double> nearest;
  for (Eigen::Index i = 0; i < n; i += step) {
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < nb; j += body_step)
      best = std::min(best, (V_body.row(j) - V_garment.row(i)).squaredNorm());
    nearest.push_back(best);
  }
  const auto mid = nearest.begin() + static_cast<std::ptrdiff_t>(nearest.size() / 2);
  std::nth_element(nearest.begin(), mid, nearest.end());
  const double median = std::sqrt(*mid);
  if (median > kMaxMedianDistanceRatio * body_size)
    return "half of the garment's vertices are more than " + metres(median) + " from the body (whose size is " +
           metres(body_size) + "): it does not sit on this body";
  return std::nullopt;
}

void check_garment_on_body(const MatrixX3dR& V_body, const MatrixX3dR& V_garment, const std::string& body_name,
                           const std::string& garment_name) {
  std::optional<std::string> problem = garment_scale_problem(V_body, V_garment);
  if (!problem) problem = garment_placement_problem(V_body, V_garment);
  if (problem)
    throw InvalidInput(garment_name + " on " + body_name + ": " + *problem +
                       ". Check the units (--scale, --body-scale, --garment-scale) and that the garment was made "
                       "for this body; no verdict is given for such a pair");
}

}  // namespace tryon::verify
