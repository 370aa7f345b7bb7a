#pragma once
// MakeHuman bodies that measure like real people: the modifier values that
// bring a body's tape-measured values onto a given measurement vector
// (docs/reshape.md, "Population"). The anthropometric training population
// draws adults from the survey law (body::sample_survey) and fits one
// MakeHuman body to each.
#include "tryon/reshape/makehuman.h"
#include "tryon/reshape/measure.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace tryon::reshape {

/// The ten variables the fit solves for: the height macro, the measurement
/// modifiers of shoulder width, bust, waist and hips, the arm (upper and
/// lower arm length, moved together), the leg (upper and lower leg height,
/// moved together), and the weight, muscle and proportions macros (which
/// move the girths and the shoulders together, as body build does). Every
/// other value of the shape is kept.
const std::array<std::string, 10>& makehuman_fit_variables();

struct MakehumanFitOptions {
  double tolerance = 0.0005;  ///< stop when every value is within this of the target, metres
  /// Iterates built and measured, the start included (the Jacobian's 10
  /// bodies come on top: at most 22 bodies per fit with the default).
  int max_evaluations = 12;
};

struct MakehumanFit {
  MakehumanShape shape;          ///< the best shape found (smallest largest error)
  ParameterVector target = ParameterVector::Zero();
  ParameterVector measured = ParameterVector::Zero();  ///< of `shape`, by the tape measure
  double max_error = 0;          ///< max_i |measured_i - target_i|, metres
  int evaluations = 0;  ///< iterates, the start included (not the Jacobian's bodies)
  /// The variables (makehuman_fit_variables order) that a step had to hold at
  /// a bound of their slider and that end there: the target asks for more
  /// than MakeHuman's range gives.
  std::vector<int> at_bound;
};

/// Fits the ten variables of `start` so that measurer.measure(body(shape))
/// reaches `target`: Newton steps with a Jacobian by finite differences at
/// the start (10 bodies), updated by Broyden's rank-one rule after each step,
/// each step kept inside the sliders' ranges (a variable that would leave its
/// range is held at the bound and the others are solved again without it);
/// the best iterate is returned. Targets outside what the sliders reach end
/// with a larger max_error and the variables in `at_bound`.
/// @pre `measurer` is for the MakeHuman body topology (data.F_body).
MakehumanFit fit_makehuman_shape(const MakehumanData& data, const BodyMeasurer& measurer, const MakehumanShape& start,
                                 const ParameterVector& target, const MakehumanFitOptions& options = {});

/// One adult of the anthropometric MakeHuman population.
struct AnthropometricMakehumanShape {
  bool is_male = false;
  MakehumanFit fit;
};

/// `count` adults drawn from the survey law (body::sample_survey(count,
/// seed): ANSUR II means, standard deviations and within-sex correlations per
/// sex) and a MakeHuman body fitted to each: the start is a random MakeHuman
/// adult of that sex (random_makehuman_adult: gender within 0.15 of 0 or 1,
/// age 25 to 64 years, muscle and weight ~ N(0.5, 0.15) in [0.1, 0.9],
/// proportions ~ N(0.5, 0.2) in [0, 1], ethnicity uniform on the simplex, the
/// 12 measurement modifiers not fitted ~ N(0, 0.15) in +-0.4), with the
/// fitted variables at 0.5 (height) and 0.
/// Deterministic in `seed` whatever the thread count.
/// Throws InvalidInput unless 1 <= count <= 100000.
std::vector<AnthropometricMakehumanShape> sample_anthropometric_makehuman_shapes(const MakehumanData& data,
                                                                                 const BodyMeasurer& measurer,
                                                                                 int count, std::uint64_t seed);

}  // namespace tryon::reshape
