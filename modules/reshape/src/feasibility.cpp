// The feasibility predictor (docs/reshape.md, "Feasibility").
#include "tryon/reshape/feasibility.h"

#include "tryon/core/errors.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

namespace tryon::reshape {

namespace {
std::string fmt(const char* format, double a, double b = 0, double c = 0, double d = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, a, b, c, d);
  return buf;
}
}  // namespace

void check_parameter_values(const ParameterVector& p) {
  for (int i = 0; i < kNumParameters; ++i) {
    if (!std::isfinite(p[i])) throw InvalidInput(parameter_names()[i] + " is not a finite number");
    if (p[i] <= 0) throw InvalidInput(parameter_names()[i] + " = " + std::to_string(p[i]) + " must be > 0 (metres)");
  }
}

namespace {

using Matrix7 = Eigen::Matrix<double, kNumParameters, kNumParameters>;

// Mean, inverse covariance and threshold (the threshold_quantile of the
// bodies' own Mahalanobis distances) of the columns `cols` of P.
void fit_gaussian(const Eigen::MatrixXd& P, const std::vector<Eigen::Index>& cols, const FeasibilityOptions& o,
                  ParameterVector& mean, Matrix7& inverse, double& threshold, const std::string& what) {
  const Eigen::Index n = static_cast<Eigen::Index>(cols.size());
  if (n < kNumParameters + 1) throw InvalidInput("feasibility needs 7 parameters for at least 8 bodies" + what);
  mean.setZero();
  for (const Eigen::Index j : cols) mean += P.col(j);
  mean /= static_cast<double>(n);
  Matrix7 S = Matrix7::Zero();
  for (const Eigen::Index j : cols) S += (P.col(j) - mean) * (P.col(j) - mean).transpose();
  S /= static_cast<double>(n - 1);
  Eigen::LDLT<Matrix7> ldlt(S);
  if (ldlt.info() != Eigen::Success || ldlt.vectorD().minCoeff() <= 1e-14)
    throw InvalidInput("the training parameters' covariance is singular (parameters not independent)" + what);
  inverse = ldlt.solve(Matrix7::Identity());
  std::vector<double> d;
  d.reserve(cols.size());
  for (const Eigen::Index j : cols) {
    const ParameterVector x = P.col(j) - mean;
    d.push_back(std::sqrt(x.dot(inverse * x)));
  }
  std::sort(d.begin(), d.end());
  const std::size_t k = std::min(d.size() - 1, static_cast<std::size_t>(std::ceil(o.threshold_quantile * (d.size() - 1))));
  threshold = o.threshold_scale * d[k];
}

// The reasons of a combination beyond `threshold` under (mean, inverse):
// conditional z-scores (header), then the distance.
// With the other six fixed, d^2 as a function of p_i is d^2 - z_i^2 +
// (p_i - E_i)^2 (S^-1)_ii (a parabola around the conditional mean E_i), so
// the values of p_i alone that are accepted are E_i +- sd sqrt(t^2 - d^2 + z_i^2)
// within the range [lo, hi]; empty when none is.
std::string accepted_alone(double expected, double sd, double d, double z, double threshold, double lo, double hi) {
  const double slack = threshold * threshold - d * d + z * z;
  const double a = std::max(lo, expected - sd * std::sqrt(std::max(0.0, slack)));
  const double b = std::min(hi, expected + sd * std::sqrt(std::max(0.0, slack)));
  if (slack <= 0 || a > b) return "; no value of it alone makes the combination reasonable";
  return fmt("; with the other six unchanged, %.3f to %.3f m is accepted", a, b);
}

void combination_reasons(const ParameterVector& mean, const Matrix7& inverse, double threshold,
                         const std::string& under, const ParameterVector& lo, const ParameterVector& hi,
                         const ParameterVector& p, const FeasibilityOptions& o, std::vector<std::string>& reasons) {
  const auto& names = parameter_names();
  const ParameterVector g = inverse * (p - mean);
  const double d = std::sqrt(std::max(0.0, (p - mean).dot(g)));
  std::array<int, kNumParameters> order;
  std::array<double, kNumParameters> z;
  for (int i = 0; i < kNumParameters; ++i) {
    order[i] = i;
    z[i] = g[i] / std::sqrt(inverse(i, i));
  }
  std::sort(order.begin(), order.end(), [&](int a, int b) { return std::abs(z[a]) > std::abs(z[b]); });
  for (int k = 0; k < kNumParameters; ++k) {
    const int i = order[k];
    if (k > 0 && std::abs(z[i]) < o.reason_z) break;
    const double sd = 1 / std::sqrt(inverse(i, i));
    const double expected = p[i] - g[i] / inverse(i, i);
    const std::string dir = p[i] > expected ? " above " : " below ";
    reasons.push_back(names[i] + fmt(" = %.3f m is %.3f m", p[i], std::abs(p[i] - expected)) + dir +
                      fmt("what the other six values predict (%.3f m, conditional sd %.3f m: %.1f sd)", expected, sd,
                          std::abs(z[i])) +
                      under + accepted_alone(expected, sd, d, z[i], threshold, lo[i], hi[i]));
  }
  reasons.push_back(fmt("the combination is %.2f Mahalanobis units from the training bodies' mean", d) + under +
                    fmt(" (accepted up to %.2f)", threshold));
}

}  // namespace

FeasibilityModel fit_feasibility(const Eigen::MatrixXd& P, const FeasibilityOptions& o,
                                 const std::vector<std::string>& groups) {
  if (P.rows() != kNumParameters || P.cols() < kNumParameters + 1)
    throw InvalidInput("feasibility needs 7 parameters for at least 8 bodies");
  if (!groups.empty() && static_cast<Eigen::Index>(groups.size()) != P.cols())
    throw InvalidInput("feasibility: " + std::to_string(groups.size()) + " group names for " +
                       std::to_string(P.cols()) + " bodies");
  FeasibilityModel m;
  std::vector<Eigen::Index> all(static_cast<std::size_t>(P.cols()));
  for (Eigen::Index j = 0; j < P.cols(); ++j) all[static_cast<std::size_t>(j)] = j;
  fit_gaussian(P, all, o, m.mean, m.covariance_inverse, m.threshold, "");
  const ParameterVector lo = P.rowwise().minCoeff(), hi = P.rowwise().maxCoeff();
  m.min = lo - o.range_margin * (hi - lo);
  m.max = hi + o.range_margin * (hi - lo);
  std::vector<std::string> names = groups;
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  // Groups are used only when each has enough bodies for its own covariance
  // (a small population, e.g. 12 bodies, keeps the pooled Gaussian).
  bool enough = names.size() > 1;
  for (const std::string& name : names)
    enough = enough && std::count(groups.begin(), groups.end(), name) >= 2 * (kNumParameters + 1);
  if (enough)
    for (const std::string& name : names) {
      std::vector<Eigen::Index> cols;
      for (Eigen::Index j = 0; j < P.cols(); ++j)
        if (groups[static_cast<std::size_t>(j)] == name) cols.push_back(j);
      FeasibilityGroup g;
      g.name = name;
      fit_gaussian(P, cols, o, g.mean, g.covariance_inverse, g.threshold, " (group \"" + name + "\")");
      m.groups.push_back(std::move(g));
    }
  return m;
}

Feasibility check_feasibility(const FeasibilityModel& m, const ParameterVector& p, const FeasibilityOptions& o) {
  Feasibility r;
  const auto& names = parameter_names();
  for (int i = 0; i < kNumParameters; ++i) {
    if (p[i] < m.min[i])
      r.reasons.push_back(names[i] + fmt(" = %.3f m is %.3f m below the accepted range [%.3f, %.3f] m", p[i],
                                         m.min[i] - p[i], m.min[i], m.max[i]));
    else if (p[i] > m.max[i])
      r.reasons.push_back(names[i] + fmt(" = %.3f m is %.3f m above the accepted range [%.3f, %.3f] m", p[i],
                                         p[i] - m.max[i], m.min[i], m.max[i]));
  }
  if (m.groups.empty()) {
    const ParameterVector x = p - m.mean;
    r.mahalanobis = std::sqrt(std::max(0.0, x.dot(m.covariance_inverse * x)));
    if (r.mahalanobis > m.threshold)
      combination_reasons(m.mean, m.covariance_inverse, m.threshold, "", m.min, m.max, p, o, r.reasons);
  } else {
    // The nearest group relative to its own threshold decides (a body is
    // reasonable if it is a reasonable member of some group).
    std::size_t best = 0;
    double best_ratio = 0;
    for (std::size_t k = 0; k < m.groups.size(); ++k) {
      const FeasibilityGroup& g = m.groups[k];
      const ParameterVector x = p - g.mean;
      const double d = std::sqrt(std::max(0.0, x.dot(g.covariance_inverse * x)));
      if (k == 0 || d / g.threshold < best_ratio) {
        best = k;
        best_ratio = d / g.threshold;
        r.mahalanobis = d;
      }
    }
    const FeasibilityGroup& g = m.groups[best];
    r.group = g.name;
    if (best_ratio > 1)
      combination_reasons(g.mean, g.covariance_inverse, g.threshold, " (nearest group \"" + g.name + "\")", m.min,
                          m.max, p, o, r.reasons);
  }
  r.is_feasible = r.reasons.empty();
  return r;
}

}  // namespace tryon::reshape
