#pragma once
// "Are these seven values a reasonable body?" in microseconds, with reasons
// (docs/reshape.md, "Feasibility").
//
// Tests against the training parameters: each value within the training
// range widened by a margin, the Mahalanobis distance under the training
// parameters' mean and covariance (per group, e.g. per sex, when given)
// below a threshold, and optionally each value's conditional z-score
// z_i = (S^-1 (p - mu))_i / sqrt((S^-1)_ii), the number of conditional
// standard deviations p_i is from E[p_i | the others], below a limit. When
// a combination is refused, the reasons name the parameters that disagree
// most with the other six, with that expected value and the values of each
// alone that would be accepted.
#include "tryon/reshape/measure.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace tryon::reshape {

/// The Gaussian of one group of the training bodies (e.g. one sex).
struct FeasibilityGroup {
  std::string name;
  ParameterVector mean = ParameterVector::Zero();
  Eigen::Matrix<double, kNumParameters, kNumParameters> covariance_inverse =
      Eigen::Matrix<double, kNumParameters, kNumParameters>::Identity();
  double threshold = 0;  ///< largest accepted Mahalanobis distance under this group
};

struct FeasibilityModel {
  /// The pooled Gaussian of all training bodies; it decides when `groups` is empty.
  ParameterVector mean = ParameterVector::Zero();
  Eigen::Matrix<double, kNumParameters, kNumParameters> covariance_inverse =
      Eigen::Matrix<double, kNumParameters, kNumParameters>::Identity();
  ParameterVector min = ParameterVector::Zero();  ///< training minimum minus the margin, metres
  ParameterVector max = ParameterVector::Zero();  ///< training maximum plus the margin, metres
  double threshold = 0;  ///< largest accepted Mahalanobis distance
  /// Largest accepted conditional z-score of any one value (0: no such test);
  /// FeasibilityOptions::max_conditional_z at the fit.
  double max_conditional_z = 0;
  /// One Gaussian per group (sorted by name). When not empty the combination
  /// is accepted if it is within some group's threshold, and the reasons are
  /// given under the nearest group (smallest distance / threshold).
  std::vector<FeasibilityGroup> groups;
};

struct FeasibilityOptions {
  /// Margin on each side of the training range, as a fraction of that range. Default 0.05.
  double range_margin = 0.05;
  /// Threshold: this quantile of the training bodies' Mahalanobis distances,
  /// times `threshold_scale`. Defaults 0.995 and 1.0 (docs/reshape.md has the
  /// resulting false accept / false reject rates).
  double threshold_quantile = 0.995;
  double threshold_scale = 1.0;
  /// Conditional z-score from which a parameter is named as a reason. Default 3.
  double reason_z = 3.0;
  /// Also refuse when one value is more than this many conditional standard
  /// deviations from what the other six predict (|z_i| above it), even within
  /// the distance threshold: the distance spreads its power over every
  /// direction, this test puts it on one value at a time, the usual mistake.
  /// 0 (the default) turns it off. docs/reshape.md, "Feasibility".
  double max_conditional_z = 0;
};

/// From the training parameters (7 by #bodies, metres) and optionally each
/// body's group name (e.g. "female" / "male": one Gaussian per group, for a
/// population that is a mixture; used when there are at least two groups of
/// at least 16 bodies each, else the pooled Gaussian alone). Throws
/// InvalidInput for fewer than 8 bodies, a group list of another length, or
/// a singular covariance.
FeasibilityModel fit_feasibility(const Eigen::MatrixXd& parameters, const FeasibilityOptions& options = {},
                                 const std::vector<std::string>& groups = {});

struct Feasibility {
  bool is_feasible = true;
  double mahalanobis = 0;  ///< under the pooled Gaussian, or the nearest group's when the model has groups
  std::string group;       ///< the nearest group's name (empty without groups)
  /// One sentence per problem, naming the parameter (or the combination) and by how much.
  std::vector<std::string> reasons;
};

/// Allocation-free apart from the reason strings. A value that is not finite
/// is refused with that reason (and an infinite distance).
Feasibility check_feasibility(const FeasibilityModel& model, const ParameterVector& p,
                              const FeasibilityOptions& options = {});

/// "threshold 4.7233", or with groups "thresholds female 4.4307, male 4.5677"
/// (what the command line and the benchmarks print of a model).
std::string threshold_summary(const FeasibilityModel& model);

/// Throws InvalidInput naming the first parameter that is NaN, infinite,
/// zero or negative (checked before anything else is computed).
void check_parameter_values(const ParameterVector& p);

/// Beyond this many Mahalanobis units a body is not a person's shape (the
/// line `tryon refit` and `tryon animate` warn at; chosen from the figures
/// below: 4.8 for the farthest survey adult, 6.8 for MakeHuman's default).
constexpr double kNotAPersonMahalanobis = 8.0;

/// How far a body's seven values (survey definitions, metres) are from real
/// adults, without a trained model: the Mahalanobis distance under the survey
/// law of both sexes pooled (body::survey_law: half each, the within-sex
/// correlations, the spread of the two means added), so that a body between
/// the sexes (MakeHuman's default human) is not far; and the value farthest
/// from what the other six predict (its conditional z). Of 2,000 survey
/// adults the largest is 4.8 (tested; MakeHuman's default human, its
/// shoulders wide for its girths, is at 6.8); `tryon refit` and `tryon
/// animate` call a body beyond 8 not a person's shape (a unit or modelling
/// mistake, a forced reshape). A value that is not finite: infinitely far, naming it.
struct SurveyDeviation {
  double mahalanobis = 0;
  int parameter = 0;  ///< index into parameter_names(): the largest |conditional z|
  double value = 0, expected = 0, conditional_sd = 0, z = 0;  ///< z signed
  /// "9.8 Mahalanobis units from the survey's adults; most of all waist_girth 1.400 m, ...".
  std::string sentence() const;
  /// Farther than kNotAPersonMahalanobis, or not finite.
  bool beyond_people() const { return !(mahalanobis <= kNotAPersonMahalanobis); }
};
SurveyDeviation survey_deviation(const ParameterVector& values);

}  // namespace tryon::reshape
