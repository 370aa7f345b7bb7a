// The feasibility predictor on a known Gaussian population.
#include "support/test_support.h"

#include "tryon/body/population.h"
#include "tryon/core/errors.h"
#include "tryon/reshape/feasibility.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

using namespace tryon;
using namespace tryon::reshape;

namespace {
// Correlated parameters: everything follows the height, waist follows the chest.
Eigen::MatrixXd population(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> z(0, 1);  // same engine and library in both calls: fine for a test
  Eigen::MatrixXd P(kNumParameters, n);
  for (int j = 0; j < n; ++j) {
    const double h = 1.72 + 0.09 * z(rng), c = 0.55 * h + 0.06 * z(rng);
    P.col(j) << h, 0.22 * h + 0.01 * z(rng), c, 0.85 * c + 0.03 * z(rng), 0.56 * h + 0.04 * z(rng),
        0.32 * h + 0.01 * z(rng), 0.47 * h + 0.01 * z(rng);
  }
  return P;
}

// The range a refusal's first reason states for parameter i alone ("with the
// other six unchanged, lo to hi m is accepted"), checked against the verdict:
// inside (rounded to mm) accepted, `outside` beyond either end refused.
void require_stated_range_holds(const FeasibilityModel& m, ParameterVector p, int i, const std::string& reason,
                                double outside) {
  INFO(reason);
  REQUIRE(reason.rfind(parameter_names()[i], 0) == 0);
  const std::string key = "with the other six unchanged, ";
  const auto at = reason.find(key);
  REQUIRE(at != std::string::npos);
  double lo = 0, hi = 0;
  REQUIRE(std::sscanf(reason.c_str() + at + key.size(), "%lf to %lf m", &lo, &hi) == 2);
  REQUIRE(lo < hi);
  for (const double w : {lo + 0.001, 0.5 * (lo + hi), hi - 0.001}) {
    p[i] = w;
    REQUIRE(check_feasibility(m, p).is_feasible);
  }
  for (const double w : {lo - outside, hi + outside}) {
    p[i] = w;
    REQUIRE_FALSE(check_feasibility(m, p).is_feasible);
  }
}
}  // namespace

TEST_CASE("feasibility accepts held-out bodies of the training distribution", "[reshape][feasibility]") {
  const FeasibilityModel m = fit_feasibility(population(600, 1));
  const Eigen::MatrixXd held_out = population(400, 2);
  int accepted = 0;
  for (int j = 0; j < held_out.cols(); ++j) accepted += check_feasibility(m, held_out.col(j)).is_feasible;
  REQUIRE(accepted >= 0.95 * held_out.cols());
  const Feasibility mean = check_feasibility(m, m.mean);
  REQUIRE(mean.is_feasible);
  REQUIRE(mean.mahalanobis == Approx(0.0).margin(1e-9));
  REQUIRE(mean.reasons.empty());
}

TEST_CASE("feasibility refuses out-of-range values and implausible combinations with reasons",
          "[reshape][feasibility]") {
  const FeasibilityModel m = fit_feasibility(population(600, 1));
  // One value outside the range: named, with the distance to the range.
  ParameterVector p = m.mean;
  p[0] = 2.6;
  Feasibility f = check_feasibility(m, p);
  REQUIRE_FALSE(f.is_feasible);
  REQUIRE_THAT(f.reasons.front(), Catch::StartsWith("height = 2.600 m is") && Catch::Contains("above the accepted range"));
  // Every value within its range, but leg length 3 cm longer than the height
  // allows (conditional sd 1.7 cm): refused, naming leg_length (or height).
  p = m.mean;
  p[6] += 0.08;
  f = check_feasibility(m, p);
  REQUIRE_FALSE(f.is_feasible);
  for (int i = 0; i < kNumParameters; ++i) {
    REQUIRE(p[i] >= m.min[i]);
    REQUIRE(p[i] <= m.max[i]);
  }
  REQUIRE_THAT(f.reasons.front(), Catch::StartsWith("leg_length = ") && Catch::Contains("above what the other six"));
  REQUIRE_THAT(f.reasons.back(), Catch::Contains("Mahalanobis"));
  // Waist much larger than chest.
  p = m.mean;
  p[3] = p[2] * 1.25;
  REQUIRE_FALSE(check_feasibility(m, p).is_feasible);
}

TEST_CASE("feasibility with one Gaussian per group: each group's bodies pass, a mix of the two does not",
          "[reshape][feasibility]") {
  // Two groups that differ in the chest : hip ratio (as men and women do).
  auto two_groups = [](int n, std::uint64_t seed, std::vector<std::string>& names) {
    Eigen::MatrixXd P = population(n, seed);
    names.assign(static_cast<std::size_t>(n), "a");
    for (int j = 0; j < n; j += 2) {
      P(2, j) *= 0.80;  // group b: smaller chest and waist, larger hip
      P(3, j) *= 0.80;
      P(4, j) *= 1.20;
      names[static_cast<std::size_t>(j)] = "b";
    }
    return P;
  };
  std::vector<std::string> names, held_names;
  const Eigen::MatrixXd P = two_groups(600, 1, names);
  const FeasibilityModel m = fit_feasibility(P, {}, names);
  REQUIRE(m.groups.size() == 2);
  REQUIRE(m.groups[0].name == "a");
  REQUIRE(m.groups[1].name == "b");
  const Eigen::MatrixXd held_out = two_groups(400, 2, held_names);
  int accepted = 0, right_group = 0;
  for (int j = 0; j < held_out.cols(); ++j) {
    const Feasibility f = check_feasibility(m, held_out.col(j));
    accepted += f.is_feasible;
    right_group += f.group == held_names[static_cast<std::size_t>(j)];
  }
  REQUIRE(accepted >= 0.95 * held_out.cols());
  REQUIRE(right_group >= 0.85 * held_out.cols());  // the groups overlap; a wrong fit gives about half
  // Group a's mean with group b's waist: refused by both groups.
  ParameterVector p = m.groups[0].mean;
  p[3] = m.groups[1].mean[3];
  const Feasibility mixed = check_feasibility(m, p);
  REQUIRE_FALSE(mixed.is_feasible);
  REQUIRE_THAT(mixed.reasons.back(), Catch::Contains("nearest group"));
  // Groups too small for their own covariance: the pooled Gaussian alone.
  std::vector<std::string> few(40, "a");
  for (int j = 0; j < 10; ++j) few[static_cast<std::size_t>(j)] = "b";
  REQUIRE(fit_feasibility(population(40, 3), {}, few).groups.empty());
  REQUIRE_THROWS_WITH(fit_feasibility(P, {}, std::vector<std::string>(5, "a")), Catch::Contains("group names"));
}

TEST_CASE("parameter values must be finite and positive", "[reshape][feasibility]") {
  ParameterVector p = ParameterVector::Constant(1.0);
  REQUIRE_NOTHROW(check_parameter_values(p));
  p[4] = -0.1;
  REQUIRE_THROWS_WITH(check_parameter_values(p), Catch::Contains("hip_girth"));
  p[4] = std::numeric_limits<double>::infinity();
  REQUIRE_THROWS_WITH(check_parameter_values(p), Catch::Contains("hip_girth is not a finite number"));
  REQUIRE_THROWS_AS(fit_feasibility(Eigen::MatrixXd::Ones(7, 5)), InvalidInput);
  REQUIRE_THROWS_AS(fit_feasibility(Eigen::MatrixXd::Ones(7, 50)), InvalidInput);  // singular covariance
}

TEST_CASE("a refusal says which range of the named value would be accepted", "[reshape][feasibility]") {
  const FeasibilityModel m = fit_feasibility(population(600, 1));
  ParameterVector p = m.mean;
  p[3] *= 1.2;  // the waist far above what the others predict, inside its range
  const Feasibility f = check_feasibility(m, p);
  REQUIRE_FALSE(f.is_feasible);
  require_stated_range_holds(m, p, 3, f.reasons.at(0), 0.003);
  // Two values each 6 conditional sd off: no value of one alone is enough.
  ParameterVector q = m.mean;
  q[1] += 6 / std::sqrt(m.covariance_inverse(1, 1));
  q[5] += 6 / std::sqrt(m.covariance_inverse(5, 5));
  const Feasibility g = check_feasibility(m, q);
  REQUIRE_FALSE(g.is_feasible);
  bool none = false;
  for (const std::string& r : g.reasons) none |= r.find("no value of it alone") != std::string::npos;
  REQUIRE(none);
}

TEST_CASE("a limit on each value's conditional deviation refuses one-value mistakes inside the distance",
          "[reshape][feasibility]") {
  FeasibilityOptions o;
  o.max_conditional_z = 3.4;
  const FeasibilityModel plain = fit_feasibility(population(600, 1));
  const FeasibilityModel m = fit_feasibility(population(600, 1), o);
  REQUIRE(m.max_conditional_z == 3.4);
  REQUIRE(m.threshold == plain.threshold);
  // The mean body with the waist 3.7 conditional sd up: distance 3.7, inside
  // the threshold (about 4.5), so only the limit refuses it.
  ParameterVector p = m.mean;
  p[3] += 3.7 / std::sqrt(m.covariance_inverse(3, 3));
  REQUIRE(check_feasibility(plain, p).is_feasible);
  const Feasibility f = check_feasibility(m, p);
  REQUIRE_FALSE(f.is_feasible);
  REQUIRE(f.mahalanobis < m.threshold);
  REQUIRE(f.reasons.back().find("conditional sd from what the others predict (accepted up to 3.4)") !=
          std::string::npos);
  require_stated_range_holds(m, p, 3, f.reasons.at(0), 0.002);
  // A value that is not a number is refused with that reason (a NaN passes
  // every comparison, so it must be caught before them).
  ParameterVector q = m.mean;
  q[4] = std::nan("");
  const Feasibility nan = check_feasibility(m, q);
  REQUIRE_FALSE(nan.is_feasible);
  REQUIRE(nan.reasons.at(0) == "hip_girth is not a finite number");
  o.max_conditional_z = -1;
  REQUIRE_THROWS_AS(fit_feasibility(population(600, 1), o), InvalidInput);
  o.max_conditional_z = std::nan("");
  REQUIRE_THROWS_AS(fit_feasibility(population(600, 1), o), InvalidInput);
}

TEST_CASE("survey deviation: adults are near, a forced absurd body is far, with the value that disagrees most",
          "[reshape][feasibility]") {
  // 2,000 survey adults (both sexes, tails kept): none beyond the line tryon refit draws (8).
  std::vector<double> distances;
  for (const body::SurveyMember& m : body::sample_survey(2000, 11))
    distances.push_back(reshape::survey_deviation(reshape::to_vector(m.values)).mahalanobis);
  std::sort(distances.begin(), distances.end());
  INFO("median " << distances[1000] << ", 99th percentile " << distances[1980] << ", largest " << distances.back());
  REQUIRE(distances[1980] < 5.5);
  REQUIRE(distances.back() < 8.0);
  // A 1.50 m body with a 1.40 m waist (issue 28's forced body).
  reshape::ParameterVector absurd;
  absurd << 1.50, 0.36, 1.00, 1.40, 1.10, 0.50, 0.68;
  const reshape::SurveyDeviation d = reshape::survey_deviation(absurd);
  REQUIRE(d.mahalanobis > 8.0);
  REQUIRE(reshape::parameter_names()[d.parameter] == "waist_girth");
  REQUIRE(d.z > 5.0);
  REQUIRE(d.expected < 1.10);
  REQUIRE_THAT(d.sentence(), Catch::Contains("waist_girth 1.400 m") && Catch::Contains("above what the other six"));
  // The expected value is what the other six predict: the distance is smallest there.
  reshape::ParameterVector at_expected = absurd;
  at_expected[d.parameter] = d.expected;
  const double least = reshape::survey_deviation(at_expected).mahalanobis;
  REQUIRE(least < d.mahalanobis);
  for (double step : {-0.01, 0.01}) {
    reshape::ParameterVector moved = at_expected;
    moved[d.parameter] += step;
    REQUIRE(reshape::survey_deviation(moved).mahalanobis > least);
  }
  // Not a number: infinitely far.
  reshape::ParameterVector nan = absurd;
  nan[2] = std::numeric_limits<double>::quiet_NaN();
  const reshape::SurveyDeviation n = reshape::survey_deviation(nan);
  REQUIRE(std::isinf(n.mahalanobis));
  REQUIRE(reshape::parameter_names()[n.parameter] == "chest_girth");
  REQUIRE(n.sentence() == "chest_girth is not a number");
}
