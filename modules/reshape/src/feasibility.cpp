// The feasibility predictor (docs/reshape.md, "Feasibility").
#include "tryon/reshape/feasibility.h"

#include "tryon/body/population.h"
#include "tryon/core/errors.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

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

// One Gaussian's view of p: the distance, the gradient g = S^-1 (p - mean)
// and the conditional z-scores z_i = g_i / sqrt((S^-1)_ii).
struct GaussianView {
  double d = 0;
  ParameterVector g, z;
  double max_abs_z = 0;
};

GaussianView view(const ParameterVector& mean, const Matrix7& inverse, const ParameterVector& p) {
  GaussianView v;
  v.g = inverse * (p - mean);
  v.d = std::sqrt(std::max(0.0, (p - mean).dot(v.g)));
  for (int i = 0; i < kNumParameters; ++i) v.z[i] = v.g[i] / std::sqrt(inverse(i, i));
  v.max_abs_z = v.z.cwiseAbs().maxCoeff();
  return v;
}

// How far p is beyond what a Gaussian accepts, relative to its limits
// (<= 1: accepted): the larger of d / threshold and max |z_i| / max_z.
double excess(const GaussianView& v, double threshold, double max_z) {
  return std::max(v.d / threshold, max_z > 0 ? v.max_abs_z / max_z : 0.0);
}

// The values of p_i alone (the other six fixed) that this Gaussian accepts,
// as "; with the other six unchanged, a to b m is accepted" or that none is.
// Moving p_i by t changes g by t S^-1 e_i, so d^2(t) = d^2 + 2 t g_i + t^2 (S^-1)_ii
// (a parabola around the conditional mean) and each z_j(t) is affine in t;
// the accepted t are an interval (intersection of intervals), cut to [lo, hi].
std::string accepted_alone(const Matrix7& inverse, const GaussianView& v, int i, double p_i, double threshold,
                           double max_z, double lo, double hi, const std::string& qualifier) {
  const double a = inverse(i, i);
  double t_lo = lo - p_i, t_hi = hi - p_i;
  const double disc = v.g[i] * v.g[i] - a * (v.d * v.d - threshold * threshold);
  bool empty = disc < 0;
  if (!empty) {
    t_lo = std::max(t_lo, (-v.g[i] - std::sqrt(disc)) / a);
    t_hi = std::min(t_hi, (-v.g[i] + std::sqrt(disc)) / a);
  }
  if (max_z > 0)
    for (int j = 0; j < kNumParameters && !empty; ++j) {
      const double s = std::sqrt(inverse(j, j)), b = inverse(j, i);
      if (b == 0) {
        empty = std::abs(v.g[j]) > max_z * s;
        continue;
      }
      const double u = (-max_z * s - v.g[j]) / b, w = (max_z * s - v.g[j]) / b;
      t_lo = std::max(t_lo, std::min(u, w));
      t_hi = std::min(t_hi, std::max(u, w));
    }
  if (empty || t_lo > t_hi) return "; no value of it alone makes the combination reasonable" + qualifier;
  return fmt("; with the other six unchanged, %.3f to %.3f m is accepted", p_i + t_lo, p_i + t_hi) + qualifier;
}

// The reasons of a combination a Gaussian does not accept: the values that
// disagree most with the other six (conditional z-scores, header), each with
// the range of it alone that would be accepted, then the distance.
void combination_reasons(const ParameterVector& mean, const Matrix7& inverse, double threshold, double max_z,
                         const std::string& under, const ParameterVector& lo, const ParameterVector& hi,
                         const ParameterVector& p, const FeasibilityOptions& o, std::vector<std::string>& reasons) {
  const auto& names = parameter_names();
  const GaussianView v = view(mean, inverse, p);
  std::array<int, kNumParameters> order;
  for (int i = 0; i < kNumParameters; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return std::abs(v.z[a]) > std::abs(v.z[b]); });
  const double named_from = max_z > 0 ? std::min(o.reason_z, max_z) : o.reason_z;
  // A range to state for one value holds only if the others are in their
  // ranges, and (with groups) only under the nearest group.
  bool others_in_range = true;
  for (int j = 0; j < kNumParameters; ++j) others_in_range = others_in_range && p[j] >= lo[j] && p[j] <= hi[j];
  const std::string qualifier = under.empty() ? "" : " under that group";
  for (int k = 0; k < kNumParameters; ++k) {
    const int i = order[k];
    if (k > 0 && std::abs(v.z[i]) < named_from) break;
    const double sd = 1 / std::sqrt(inverse(i, i));
    const double expected = p[i] - v.g[i] / inverse(i, i);
    const std::string dir = p[i] > expected ? " above " : " below ";
    reasons.push_back(names[i] + fmt(" = %.3f m is %.3f m", p[i], std::abs(p[i] - expected)) + dir +
                      fmt("what the other six values predict (%.3f m, conditional sd %.3f m: %.1f sd)", expected, sd,
                          std::abs(v.z[i])) +
                      under +
                      (others_in_range ? accepted_alone(inverse, v, i, p[i], threshold, max_z, lo[i], hi[i], qualifier)
                                       : std::string()));
  }
  std::string last = fmt("the combination is %.2f Mahalanobis units from the training bodies' mean", v.d) + under +
                     fmt(" (accepted up to %.2f)", threshold);
  if (max_z > 0 && v.max_abs_z > max_z)
    last += fmt("; one value is %.1f conditional sd from what the others predict (accepted up to %.1f)",
                v.max_abs_z, max_z);
  reasons.push_back(last);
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
  if (!(o.max_conditional_z >= 0) || !std::isfinite(o.max_conditional_z))
    throw InvalidInput("feasibility: max_conditional_z must be finite and >= 0 (0: off)");
  fit_gaussian(P, all, o, m.mean, m.covariance_inverse, m.threshold, "");
  m.max_conditional_z = o.max_conditional_z;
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

std::string threshold_summary(const FeasibilityModel& m) {
  if (m.groups.empty()) return fmt("threshold %.4f", m.threshold);
  std::string s = "thresholds";
  for (std::size_t k = 0; k < m.groups.size(); ++k)
    s += (k == 0 ? " " : ", ") + m.groups[k].name + fmt(" %.4f", m.groups[k].threshold);
  return s;
}

Feasibility check_feasibility(const FeasibilityModel& m, const ParameterVector& p, const FeasibilityOptions& o) {
  Feasibility r;
  const auto& names = parameter_names();
  // A NaN would pass every comparison below: refused first, with the reason.
  for (int i = 0; i < kNumParameters; ++i)
    if (!std::isfinite(p[i])) {
      r.is_feasible = false;
      r.mahalanobis = std::numeric_limits<double>::infinity();
      r.reasons.push_back(names[i] + " is not a finite number");
      return r;
    }
  for (int i = 0; i < kNumParameters; ++i) {
    if (p[i] < m.min[i])
      r.reasons.push_back(names[i] + fmt(" = %.3f m is %.3f m below the accepted range [%.3f, %.3f] m", p[i],
                                         m.min[i] - p[i], m.min[i], m.max[i]));
    else if (p[i] > m.max[i])
      r.reasons.push_back(names[i] + fmt(" = %.3f m is %.3f m above the accepted range [%.3f, %.3f] m", p[i],
                                         p[i] - m.max[i], m.min[i], m.max[i]));
  }
  const double max_z = m.max_conditional_z;
  if (m.groups.empty()) {
    const GaussianView v = view(m.mean, m.covariance_inverse, p);
    r.mahalanobis = v.d;
    if (excess(v, m.threshold, max_z) > 1)
      combination_reasons(m.mean, m.covariance_inverse, m.threshold, max_z, "", m.min, m.max, p, o, r.reasons);
  } else {
    // The nearest group relative to its own limits decides (a body is
    // reasonable if it is a reasonable member of some group).
    std::size_t best = 0;
    double best_excess = 0;
    for (std::size_t k = 0; k < m.groups.size(); ++k) {
      const FeasibilityGroup& g = m.groups[k];
      const GaussianView v = view(g.mean, g.covariance_inverse, p);
      const double e = excess(v, g.threshold, max_z);
      if (k == 0 || e < best_excess) {
        best = k;
        best_excess = e;
        r.mahalanobis = v.d;
      }
    }
    const FeasibilityGroup& g = m.groups[best];
    r.group = g.name;
    if (best_excess > 1)
      combination_reasons(g.mean, g.covariance_inverse, g.threshold, max_z, " (nearest group \"" + g.name + "\")",
                          m.min, m.max, p, o, r.reasons);
  }
  r.is_feasible = r.reasons.empty();
  return r;
}

SurveyDeviation survey_deviation(const ParameterVector& values) {
  // The pooled law of both sexes (half each): mean the average, covariance the
  // average within-sex covariance plus the spread of the two means.
  ParameterVector mean = ParameterVector::Zero();
  Matrix7 covariance = Matrix7::Zero();
  ParameterVector sex_mean[2];
  for (int sex = 0; sex < 2; ++sex) {
    const body::SurveyLaw law = body::survey_law(sex == 1);
    sex_mean[sex] = to_vector(law.mean);
    const ParameterVector sd = to_vector(law.sd);
    for (int i = 0; i < kNumParameters; ++i)
      for (int j = 0; j < kNumParameters; ++j) covariance(i, j) += 0.5 * law.correlation[i][j] * sd[i] * sd[j];
    mean += 0.5 * sex_mean[sex];
  }
  const ParameterVector between = sex_mean[1] - sex_mean[0];
  covariance += 0.25 * between * between.transpose();
  SurveyDeviation d;
  for (int k = 0; k < kNumParameters; ++k)
    if (!std::isfinite(values[k])) {  // not a number: infinitely far, and this is the value
      d.mahalanobis = std::numeric_limits<double>::infinity();
      d.parameter = k;
      d.value = values[k];
      d.z = std::numeric_limits<double>::infinity();
      d.expected = d.conditional_sd = std::numeric_limits<double>::quiet_NaN();
      return d;
    }
  const Matrix7 precision = covariance.inverse();
  const GaussianView v = view(mean, precision, values);
  d.mahalanobis = v.d;
  v.z.cwiseAbs().maxCoeff(&d.parameter);  // the value farthest from what the other six predict
  const int k = d.parameter;
  d.value = values[k];
  d.z = v.z[k];
  d.conditional_sd = 1.0 / std::sqrt(precision(k, k));
  d.expected = values[k] - v.g[k] / precision(k, k);
  return d;
}

std::string SurveyDeviation::sentence() const {
  if (!std::isfinite(value)) return parameter_names()[parameter] + " is not a number";
  char text[320];
  std::snprintf(text, sizeof text,
                "%.1f Mahalanobis units from the survey's adults; most of all %s %.3f m, %.1f sd %s what the other "
                "six predict (%.3f m, sd %.3f m)",
                mahalanobis, parameter_names()[parameter].c_str(), value, std::abs(z), z >= 0 ? "above" : "below",
                expected, conditional_sd);
  return text;
}

}  // namespace tryon::reshape
