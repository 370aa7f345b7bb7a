#pragma once
// A population of mannequins in correspondence: parameter sets sampled around
// an adult distribution, every one accepted by check_body_parameters.
#include "tryon/body/mannequin.h"

#include <array>
#include <cstdint>
#include <vector>

namespace tryon::body {

struct PopulationMember {
  BodyParameters parameters;
  std::uint64_t seed = 0;  ///< the member's MannequinOptions::seed (secondary shape)
  bool is_male = false;    ///< which sex's statistics it was drawn from
};

/// One adult of the anthropometric survey law: the seven values as the survey
/// defines them (metres: stature, biacromial breadth, chest, waist (omphalion)
/// and buttock circumference, acromion-radiale + radiale-stylion length,
/// crotch height), not scaled to any template's definitions.
struct SurveyMember {
  BodyParameters values;
  bool is_male = false;
};

/// The survey law's per-sex means and standard deviations (metres, survey
/// definitions) and the within-sex correlations (docs/body.md), in the order
/// of body_parameter_fields().
struct SurveyLaw {
  BodyParameters mean, sd;
  std::array<std::array<double, 7>, 7> correlation{};
};
SurveyLaw survey_law(bool is_male);

/// The factors from the survey's definitions to the mannequin generator's:
/// shoulder width, arm length and leg length are joint-to-joint distances on
/// the mannequin (mannequin.h), each the survey value times the ratio of the
/// mannequin's default proportion to the ANSUR II men's mean proportion;
/// 1 for height and the girths. sample_population draws survey values times
/// these; the mannequin's tape measure divides by them (data/measure/mannequin.json).
BodyParameters survey_to_mannequin_factors();

/// `count` adults from the survey law of sample_population (sex 50/50, then
/// that sex's multivariate normal law; docs/body.md, "Population"), with no
/// range test: every draw is kept, tails included. Deterministic in `seed`.
/// Throws InvalidInput unless 1 <= count <= 100000.
std::vector<SurveyMember> sample_survey(int count, std::uint64_t seed);

/// `count` members, deterministic in `seed` (portable: raw mt19937_64 output,
/// own normal deviates). Adult anthropometry (docs/body.md, "Population"):
/// sex 50/50, then the seven values from that sex's multivariate normal law,
/// means and standard deviations of the ANSUR II survey and within-sex
/// correlations (stature with arm length and crotch height, the three girths
/// with each other), the joint-to-joint lengths scaled to the mannequin's
/// definitions; a draw outside check_body_parameters' ranges is drawn again.
/// Throws InvalidInput unless 1 <= count <= 10000.
std::vector<PopulationMember> sample_population(int count, std::uint64_t seed);

}  // namespace tryon::body
