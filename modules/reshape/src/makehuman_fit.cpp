// MakeHuman modifier values fitted to measurements (docs/reshape.md, "Population").
#include "tryon/reshape/makehuman_fit.h"

#include "tryon/body/population.h"
#include "tryon/core/errors.h"
#include "tryon/core/random.h"
#include "tryon/reshape/feasibility.h"

#include <Eigen/QR>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace tryon::reshape {

namespace {

constexpr int kNumVariables = 10;
using Jacobian = Eigen::Matrix<double, kNumParameters, kNumVariables>;
using VariableVector = Eigen::Matrix<double, kNumVariables, 1>;  // makehuman_fit_variables() order

constexpr double kDifferenceStep = 0.1;  // slider units, for the starting Jacobian

// The two measurement modifiers that move together for the arm and the leg.
constexpr const char* kArmModifiers[] = {"upperarm-length", "lowerarm-length"};
constexpr const char* kLegModifiers[] = {"upperleg-height", "lowerleg-height"};

// The macros (height, weight, muscle, proportions) are in [0, 1], the modifiers in [-1, 1].
double lower_bound(int i) { return i == 0 || i >= 7 ? 0.0 : -1.0; }
double upper_bound(int) { return 1.0; }

VariableVector variables_of(const MakehumanShape& s) {
  const auto m = [&](const char* name) {
    const auto it = s.measures.find(name);
    return it == s.measures.end() ? 0.0 : it->second;
  };
  VariableVector x;
  x << s.height, m("shoulder-dist"), m("bust-circ"), m("waist-circ"), m("hips-circ"), m(kArmModifiers[0]),
      m(kLegModifiers[0]), s.weight, s.muscle, s.proportions;
  return x;
}

MakehumanShape with_variables(MakehumanShape s, const VariableVector& x) {
  s.height = x[0];
  s.measures["shoulder-dist"] = x[1];
  s.measures["bust-circ"] = x[2];
  s.measures["waist-circ"] = x[3];
  s.measures["hips-circ"] = x[4];
  for (const char* m : kArmModifiers) s.measures[m] = x[5];
  for (const char* m : kLegModifiers) s.measures[m] = x[6];
  s.weight = x[7];
  s.muscle = x[8];
  s.proportions = x[9];
  return s;
}

ParameterVector measure_shape(const MakehumanData& data, const BodyMeasurer& measurer, const MakehumanShape& s) {
  return measurer.measure_values(makehuman_body_mesh(data, makehuman_vertices(data, s)).V);
}

// Forward differences, each step taken towards the inside of the range.
Jacobian difference_jacobian(const MakehumanData& data, const BodyMeasurer& measurer, const MakehumanShape& shape,
                             const VariableVector& x, const ParameterVector& m0) {
  Jacobian J;
  for (int i = 0; i < kNumVariables; ++i) {
    VariableVector xi = x;
    const double h = x[i] + kDifferenceStep <= upper_bound(i) ? kDifferenceStep : -kDifferenceStep;
    xi[i] += h;
    J.col(i) = (measure_shape(data, measurer, with_variables(shape, xi)) - m0) / h;
  }
  return J;
}

// The Newton step J dx = r inside the box: a variable the full step would
// take out of its range is held at the bound it crosses, and the others are
// solved again (least squares) for what remains; repeated until none leaves.
VariableVector bounded_step(const Jacobian& J, const VariableVector& x, const ParameterVector& r,
                            std::array<bool, kNumVariables>& held) {
  held = {};
  VariableVector dx = VariableVector::Zero();
  for (int pass = 0; pass < kNumVariables; ++pass) {
    std::vector<int> free;
    ParameterVector rhs = r;
    for (int i = 0; i < kNumVariables; ++i) {
      if (held[static_cast<std::size_t>(i)])
        rhs -= J.col(i) * dx[i];
      else
        free.push_back(i);
    }
    if (free.empty()) break;
    Eigen::MatrixXd Jf(kNumParameters, static_cast<Eigen::Index>(free.size()));
    for (std::size_t k = 0; k < free.size(); ++k) Jf.col(static_cast<Eigen::Index>(k)) = J.col(free[k]);
    // The smallest step that solves it (more variables than values).
    const Eigen::VectorXd step = Jf.completeOrthogonalDecomposition().solve(rhs);
    bool changed = false;
    for (std::size_t k = 0; k < free.size(); ++k) {
      const int i = free[k];
      dx[i] = step[static_cast<Eigen::Index>(k)];
      const double to = std::clamp(x[i] + dx[i], lower_bound(i), upper_bound(i));
      if (to != x[i] + dx[i]) {
        dx[i] = to - x[i];
        held[static_cast<std::size_t>(i)] = true;
        changed = true;
      }
    }
    if (!changed) break;
  }
  return dx;
}

}  // namespace

const std::array<std::string, 10>& makehuman_fit_variables() {
  static const std::array<std::string, 10> names = {
      "height", "shoulder-dist", "bust-circ", "waist-circ", "hips-circ",
      "upperarm-length + lowerarm-length", "upperleg-height + lowerleg-height", "weight", "muscle", "proportions"};
  return names;
}

MakehumanFit fit_makehuman_shape(const MakehumanData& data, const BodyMeasurer& measurer, const MakehumanShape& start,
                                 const ParameterVector& target, const MakehumanFitOptions& options) {
  check_parameter_values(target);
  if (!(options.tolerance > 0) || options.max_evaluations < 1)
    throw InvalidInput("MakeHuman fit: tolerance must be > 0 and max_evaluations >= 1");
  VariableVector x = variables_of(start);
  for (int i = 0; i < kNumVariables; ++i) x[i] = std::clamp(x[i], lower_bound(i), upper_bound(i));
  MakehumanFit best;
  best.target = target;
  best.shape = with_variables(start, x);
  ParameterVector m = measure_shape(data, measurer, best.shape);
  best.measured = m;
  best.max_error = (m - target).cwiseAbs().maxCoeff();
  best.evaluations = 1;
  Jacobian J;
  bool has_jacobian = false;
  std::array<bool, kNumVariables> ever_held{};
  while (best.evaluations < options.max_evaluations && best.max_error > options.tolerance) {
    if (!has_jacobian) {
      J = difference_jacobian(data, measurer, start, x, m);
      has_jacobian = true;
    }
    std::array<bool, kNumVariables> held;
    const VariableVector dx = bounded_step(J, x, target - m, held);
    for (int i = 0; i < kNumVariables; ++i) ever_held[static_cast<std::size_t>(i)] |= held[static_cast<std::size_t>(i)];
    if (dx.cwiseAbs().maxCoeff() < 1e-9) break;  // every useful direction is at a bound
    const VariableVector x_next = x + dx;
    const MakehumanShape shape = with_variables(start, x_next);
    const ParameterVector m_next = measure_shape(data, measurer, shape);
    ++best.evaluations;
    // Broyden's rank-one update: the Jacobian that maps this step onto the change it made.
    J += ((m_next - m) - J * dx) * dx.transpose() / dx.squaredNorm();
    x = x_next;
    m = m_next;
    const double error = (m - target).cwiseAbs().maxCoeff();
    if (error < best.max_error) {
      best.shape = shape;
      best.measured = m;
      best.max_error = error;
    }
  }
  const VariableVector xb = variables_of(best.shape);
  for (int i = 0; i < kNumVariables; ++i)
    if (ever_held[static_cast<std::size_t>(i)] && (xb[i] <= lower_bound(i) || xb[i] >= upper_bound(i)))
      best.at_bound.push_back(i);
  return best;
}

std::vector<AnthropometricMakehumanShape> sample_anthropometric_makehuman_shapes(const MakehumanData& data,
                                                                                 const BodyMeasurer& measurer,
                                                                                 int count, std::uint64_t seed) {
  if (count < 1 || count > 100000)
    throw InvalidInput("MakeHuman population count " + std::to_string(count) + " is outside [1, 100000]");
  const std::vector<body::SurveyMember> people = body::sample_survey(count, seed);
  // The starts come from their own stream, drawn in order before the
  // parallel fits, so that the population does not depend on the threads.
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  std::vector<MakehumanShape> starts;
  starts.reserve(people.size());
  for (const body::SurveyMember& p : people) {
    MakehumanShape s = random_makehuman_adult(rng);
    if ((s.gender > 0.5) != p.is_male) s.gender = 1 - s.gender;
    VariableVector x0 = VariableVector::Zero();
    x0[0] = 0.5;
    x0[7] = s.weight;
    x0[8] = s.muscle;
    x0[9] = s.proportions;
    starts.push_back(with_variables(s, x0));
  }
  std::vector<AnthropometricMakehumanShape> out(people.size());
  tbb::parallel_for(0, count, [&](int j) {
    const auto k = static_cast<std::size_t>(j);
    out[k].is_male = people[k].is_male;
    out[k].fit = fit_makehuman_shape(data, measurer, starts[k], to_vector(people[k].values));
  });
  return out;
}

}  // namespace tryon::reshape
