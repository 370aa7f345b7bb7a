#include "tryon/body/population.h"

#include "tryon/core/errors.h"
#include "tryon/core/random.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <array>
#include <cmath>
#include <random>

namespace tryon::body {

namespace {

// Adult anthropometry (docs/body.md, "Population"), millimetres, in the order
// stature, biacromial breadth, chest circumference, waist circumference,
// buttock (hip) circumference, arm length (acromion-radiale +
// radiale-stylion), crotch height. Means and standard deviations rounded from
// the ANSUR II summary statistics (Gordon et al. 2014, NATICK/TR-15/007),
// per sex.
constexpr int kN = 7;
using Vec = Eigen::Matrix<double, kN, 1>;
using Mat = Eigen::Matrix<double, kN, kN>;

struct Sex {
  std::array<double, kN> mean, sd;
};
constexpr Sex kMen{{1756, 416, 1059, 942, 1021, 606, 853}, {68.6, 19.4, 84, 113, 76, 28, 48}};
constexpr Sex kWomen{{1629, 366, 915, 819, 1022, 545, 778}, {64.2, 18, 76, 100, 80, 25, 46}};

// Within-sex correlations (rounded to 0.05; the same for both sexes): the
// lengths go together through stature, the three girths through body mass,
// lengths and girths only weakly; biacromial breadth with both.
constexpr double kCorrelation[kN][kN] = {
    // S     B     C     W     H     A     L
    {1.00, 0.45, 0.25, 0.20, 0.35, 0.80, 0.88},  // stature
    {0.45, 1.00, 0.50, 0.35, 0.40, 0.40, 0.35},  // biacromial breadth
    {0.25, 0.50, 1.00, 0.85, 0.80, 0.20, 0.10},  // chest
    {0.20, 0.35, 0.85, 1.00, 0.85, 0.15, 0.05},  // waist
    {0.35, 0.40, 0.80, 0.85, 1.00, 0.25, 0.20},  // hip
    {0.80, 0.40, 0.20, 0.15, 0.25, 1.00, 0.75},  // arm length
    {0.88, 0.35, 0.10, 0.05, 0.20, 0.75, 1.00},  // crotch height
};

// The mannequin's shoulder width, arm length and leg length are joint-to-joint
// distances (mannequin.h), not the surface landmarks of the survey: each is
// the survey value times the ratio of the mannequin's default to the ANSUR II
// men's mean proportion (0.38 / 1.75 vs 416 / 1756; 0.545 / 1.75 vs 606 / 1756;
// 0.84 / 1.75 vs 853 / 1756), so the default body's proportions are the men's
// mean. Height and the three girths are used as measured.
Vec definition_factors() {
  Vec k = Vec::Ones();
  const BodyParameters d = default_body_parameters();
  k[1] = (d.shoulder_width / d.height) / (kMen.mean[1] / kMen.mean[0]);
  k[5] = (d.arm_length / d.height) / (kMen.mean[5] / kMen.mean[0]);
  k[6] = (d.leg_length / d.height) / (kMen.mean[6] / kMen.mean[0]);
  return k;
}

Mat correlation_factor() {
  Mat r;
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) r(i, j) = kCorrelation[i][j];
  const Eigen::LLT<Mat> llt(r);
  TRYON_ASSERT(llt.info() == Eigen::Success, "the population correlation table is not positive definite");
  return llt.matrixL();
}

// One draw of the survey law, survey definitions, millimetres: sex 50/50, then the
// seven values from that sex's multivariate normal law,
// x = mean + sd .* (L z), L L^T the correlation matrix, z ~ N(0, I).
// Returns the values and sets `is_male`.
Vec draw_survey_mm(std::mt19937_64& rng, const Mat& L, bool& is_male) {
  is_male = uniform01(rng) < 0.5;
  const Sex& sex = is_male ? kMen : kWomen;
  Vec z;
  for (int i = 0; i < kN; ++i) z[i] = standard_normal(rng);
  const Vec c = L * z;
  Vec mm;
  for (int i = 0; i < kN; ++i) mm[i] = sex.mean[i] + sex.sd[i] * c[i];
  return mm;
}

}  // namespace

BodyParameters survey_to_mannequin_factors() {
  const Vec k = definition_factors();
  BodyParameters f;
  for (int i = 0; i < kN; ++i) f.*body_parameter_fields()[i].member = k[i];
  return f;
}

SurveyLaw survey_law(bool is_male) {
  const Sex& sex = is_male ? kMen : kWomen;
  SurveyLaw law;
  for (int i = 0; i < kN; ++i) {
    law.mean.*body_parameter_fields()[i].member = sex.mean[i] / 1000.0;
    law.sd.*body_parameter_fields()[i].member = sex.sd[i] / 1000.0;
    for (int j = 0; j < kN; ++j) law.correlation[i][j] = kCorrelation[i][j];
  }
  return law;
}

std::vector<SurveyMember> sample_survey(int count, std::uint64_t seed) {
  if (count < 1 || count > 100000)
    throw InvalidInput("count = " + std::to_string(count) + " is outside the accepted range [1, 100000]");
  const Mat L = correlation_factor();
  std::mt19937_64 rng(seed);
  std::vector<SurveyMember> out;
  out.reserve(count);
  for (int i = 0; i < count; ++i) {
    SurveyMember m;
    const Vec mm = draw_survey_mm(rng, L, m.is_male);
    for (int k = 0; k < kN; ++k) m.values.*body_parameter_fields()[k].member = mm[k] / 1000.0;
    out.push_back(m);
  }
  return out;
}

std::vector<PopulationMember> sample_population(int count, std::uint64_t seed) {
  if (count < 1 || count > 10000)
    throw InvalidInput("count = " + std::to_string(count) + " is outside the accepted range [1, 10000]");
  const Mat L = correlation_factor();
  const Vec k = definition_factors();
  std::mt19937_64 rng(seed);
  std::vector<PopulationMember> out;
  out.reserve(count);
  while (static_cast<int>(out.size()) < count) {
    PopulationMember m;
    BodyParameters& p = m.parameters;
    for (int attempt = 0;; ++attempt) {
      const Vec mm = draw_survey_mm(rng, L, m.is_male);
      for (int i = 0; i < kN; ++i) p.*body_parameter_fields()[i].member = mm[i] * k[i] / 1000.0;
      try {
        check_body_parameters(p);
        break;
      } catch (const InvalidInput&) {
        // A tail draw outside the generator's ranges (about 1 in 100) is drawn again.
        if (attempt > 1000) throw;
      }
    }
    m.seed = rng() | 1u;  // non-zero: every member gets its own secondary shape
    out.push_back(m);
  }
  return out;
}

}  // namespace tryon::body
