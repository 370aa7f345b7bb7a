// Real people's measurements: the survey law, MakeHuman bodies fitted to it,
// and the anthropometric MakeHuman model that accepts and reshapes them
// (issue 21; docs/reshape.md, "Population" and "Feasibility").
#include "reshape/reshape_fixtures.h"
#include "support/test_support.h"

#include "tryon/body/population.h"
#include "tryon/core/errors.h"
#include "tryon/reshape/feasibility.h"
#include "tryon/reshape/makehuman_fit.h"
#include "tryon/reshape/shape_model.h"
#include "tryon/validate/intersections.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>

using namespace tryon;
using namespace tryon::reshape;

namespace {

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

// The two adults of the issue, survey definitions, metres.
ParameterVector issue_woman() {
  ParameterVector p;
  p << 1.62, 0.37, 0.88, 0.72, 0.96, 0.53, 0.74;
  return p;
}
ParameterVector issue_man() {
  ParameterVector p;
  p << 1.74, 0.43, 0.98, 0.86, 0.99, 0.58, 0.81;
  return p;
}

const BodyMeasurer& makehuman_measurer(const MakehumanData& data) {
  static const BodyMeasurer m(builtin_measure_definition("makehuman"), data.F_body);
  return m;
}

/// The 550-body anthropometric model, trained once (about 20 s on 2 cores).
const ShapeModel& anthropometric_model(const MakehumanData& data) {
  static const ShapeModel m = fit_shape_model(makehuman_training_set(data, 550, 1));
  return m;
}

}  // namespace

TEST_CASE("the survey law: deterministic, both sexes, the ANSUR II means", "[reshape][anthropometry]") {
  const auto a = body::sample_survey(4000, 5), b = body::sample_survey(10, 5);
  for (int i = 0; i < 10; ++i) {
    REQUIRE(a[i].is_male == b[i].is_male);
    REQUIRE(to_vector(a[i].values) == to_vector(b[i].values));  // a prefix of the same stream
  }
  // Per-sex means within 4 standard errors of the law's (men: stature 1,756 mm,
  // biacromial 416; women 1,629 and 366), and every value finite and positive.
  double n[2] = {0, 0}, stature[2] = {0, 0}, shoulder[2] = {0, 0};
  for (const auto& m : a) {
    const ParameterVector v = to_vector(m.values);
    REQUIRE(v.allFinite());
    REQUIRE(v.minCoeff() > 0);
    n[m.is_male] += 1;
    stature[m.is_male] += v[0];
    shoulder[m.is_male] += v[1];
  }
  REQUIRE(std::abs(n[1] / 4000 - 0.5) < 4 * std::sqrt(0.25 / 4000));
  REQUIRE(std::abs(stature[1] / n[1] - 1.756) < 4 * 0.0686 / std::sqrt(n[1]));
  REQUIRE(std::abs(stature[0] / n[0] - 1.629) < 4 * 0.0642 / std::sqrt(n[0]));
  REQUIRE(std::abs(shoulder[1] / n[1] - 0.416) < 4 * 0.0194 / std::sqrt(n[1]));
  REQUIRE(std::abs(shoulder[0] / n[0] - 0.366) < 4 * 0.018 / std::sqrt(n[0]));
  REQUIRE_THROWS_AS(body::sample_survey(0, 1), InvalidInput);
}

TEST_CASE("MakeHuman's modifiers fitted to a person's measurements", "[reshape][anthropometry][makehuman]") {
  TRYON_REQUIRE_MAKEHUMAN(data);
  const BodyMeasurer& measurer = makehuman_measurer(data);
  for (const auto& [target, gender] : {std::pair{issue_woman(), 0.0}, std::pair{issue_man(), 1.0}}) {
    MakehumanShape start;
    start.gender = gender;
    const MakehumanFit fit = fit_makehuman_shape(data, measurer, start, target);
    INFO("gender " << gender << ", max error " << fit.max_error);
    REQUIRE(fit.max_error <= 0.0005);
    REQUIRE(fit.at_bound.empty());
    // The fit reports what the tape measure gives on the body it returns.
    const ParameterVector again =
        measurer.measure_values(makehuman_body_mesh(data, makehuman_vertices(data, fit.shape)).V);
    REQUIRE((again - fit.measured).cwiseAbs().maxCoeff() == 0.0);
  }
  // A waist no MakeHuman slider reaches: the best body, the variables at their bounds, no throw.
  ParameterVector absurd = issue_woman();
  absurd[3] = 1.6;
  MakehumanShape start;
  start.gender = 0;
  const MakehumanFit far = fit_makehuman_shape(data, measurer, start, absurd);
  REQUIRE(far.max_error > 0.1);
  REQUIRE(!far.at_bound.empty());
  ParameterVector bad = issue_man();
  bad[2] = std::nan("");
  REQUIRE_THROWS_AS(fit_makehuman_shape(data, measurer, start, bad), InvalidInput);
}

TEST_CASE("the anthropometric MakeHuman population does not depend on the thread count",
          "[reshape][anthropometry][makehuman]") {
  TRYON_REQUIRE_MAKEHUMAN(data);
  const BodyMeasurer& measurer = makehuman_measurer(data);
  std::vector<AnthropometricMakehumanShape> one;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = sample_anthropometric_makehuman_shapes(data, measurer, 24, 3);
  }
  const auto two = sample_anthropometric_makehuman_shapes(data, measurer, 24, 3);
  int reached = 0;
  for (std::size_t j = 0; j < one.size(); ++j) {
    REQUIRE(one[j].is_male == two[j].is_male);
    REQUIRE(one[j].fit.measured == two[j].fit.measured);
    REQUIRE(one[j].fit.shape.measures == two[j].fit.shape.measures);
    REQUIRE(((one[j].fit.shape.gender > 0.5) == one[j].is_male));
    reached += one[j].fit.max_error <= 0.002;
  }
  REQUIRE(reached >= 20);  // about 97% of the survey's adults are within MakeHuman's sliders
}

TEST_CASE("real people's measurements are accepted and reshaped as asked (1,000 held-out adults)",
          "[reshape][anthropometry][makehuman]") {
  TRYON_REQUIRE_MAKEHUMAN(data);
  const ShapeModel& model = anthropometric_model(data);
  REQUIRE(model.feasibility.groups.size() == 2);
  // The issue's two people, refused before: accepted and made within 0.2 mm.
  for (const ParameterVector& p : {issue_woman(), issue_man()}) {
    const ReshapeResult r = reshape_body(model, p);
    REQUIRE(r.feasibility.is_feasible);
    REQUIRE((r.measured - p).cwiseAbs().maxCoeff() <= 2e-4 + 1e-9);
  }
  // 1,000 adults of the survey law never seen in training (another seed).
  const auto people = body::sample_survey(1000, 2);
  int accepted = 0;
  std::vector<std::vector<double>> error(kNumParameters);
  for (const auto& person : people) {
    const ParameterVector p = to_vector(person.values);
    const Feasibility f = check_feasibility(model.feasibility, p);
    if (!f.is_feasible) {
      REQUIRE(!f.reasons.empty());
      continue;
    }
    ++accepted;
    const ReshapeResult r = reshape_body(model, p);  // throws if self-intersections remain
    REQUIRE(r.self_intersections.is_checked);
    REQUIRE(r.self_intersections.pairs_remaining == 0);
    for (int i = 0; i < kNumParameters; ++i)
      error[static_cast<std::size_t>(i)].push_back(std::abs(r.measured[i] - p[i]) / (i == 0 ? p[0] : 1.0));
  }
  INFO("accepted " << accepted << " of 1000");
  REQUIRE(accepted >= 990);
  REQUIRE(quantile(error[0], 0.95) <= 0.003);  // height: 0.3%
  for (int i = 1; i < kNumParameters; ++i) {
    INFO(parameter_names()[i]);
    REQUIRE(quantile(error[static_cast<std::size_t>(i)], 0.95) <= 0.005);
  }
  // The exact self-intersection test, run again on two outputs by itself.
  for (int j : {0, 1}) {
    const ReshapeResult r = reshape_body(model, to_vector(people[static_cast<std::size_t>(j)].values),
                                         ReshapeOptions{6, 2e-4, true, true, 60});
    REQUIRE(validate::self_intersecting_face_pairs(r.body).empty());
  }
}

TEST_CASE("the mannequin model accepts real people's measurements too", "[reshape][anthropometry]") {
  // The mannequin's tape measure reports the survey's definitions
  // (data/measure/mannequin.json, to_standard), so the values a person's tape
  // gives are what its model expects.
  const ShapeModel model = fit_shape_model(mannequin_training_set(550, 1));
  for (const ParameterVector& p : {issue_woman(), issue_man()}) {
    const ReshapeResult r = reshape_body(model, p);
    REQUIRE((r.measured - p).cwiseAbs().maxCoeff() <= 2e-4 + 1e-9);
  }
  int accepted = 0;
  for (const auto& person : body::sample_survey(1000, 2))
    accepted += check_feasibility(model.feasibility, to_vector(person.values)).is_feasible;
  // 914 of 1000 (204 before the tape measure reported the survey's
  // definitions). Not 99%: the generator moves the arm's surface inward as
  // the chest grows (its shoulder width falls by about 2.5 cm per 10 cm of chest),
  // so broad shoulders on a large chest, common in people, are rare among
  // mannequins (docs/reshape.md, "Where the mannequin definitions approximate").
  INFO("accepted " << accepted << " of 1000");
  REQUIRE(accepted >= 900);
}
