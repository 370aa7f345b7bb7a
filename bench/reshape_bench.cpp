// Reshaping (issue 6): training time on 550 bodies, reshape and measurement
// time, accuracy on 100 held-out feasible parameter sets, feasibility rates on
// held-out bodies and on implausible requests; real people (issue 21): 1,000
// adults of the survey law accepted and reshaped, per sex and percentile band. Figures are Google Benchmark
// counters (docs/bench/reshape_bench.json, table in docs/benchmarks.md).
//
//   build/bench/reshape_bench --benchmark_out=docs/bench/reshape_bench.json --benchmark_out_format=json
#include "bench_support.h"

#include "tryon/body/population.h"
#include "tryon/reshape/shape_model.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

using namespace tryon;
using namespace tryon::reshape;
namespace fs = std::filesystem;

namespace {

using bench::data_dir;

constexpr int kTrainingBodies = 550;
constexpr std::uint64_t kTrainingSeed = 1, kHeldOutSeed = 2;

struct Context {
  std::string name;
  TrainingSet held_out;  // 300 bodies of another seed
  ShapeModel model;
  double training_seconds = 0, sampling_seconds = 0;
};

/// Trains once per data set (timed), plus the held-out bodies.
const Context* context(const std::string& which) {
  static std::unique_ptr<Context> mh, mq;
  std::unique_ptr<Context>& c = which == "makehuman" ? mh : mq;
  if (c) return c.get();
  std::optional<MakehumanData> data;
  if (which == "makehuman") {
    if (!fs::exists(data_dir() / "makehuman/base.obj")) return nullptr;
    data = read_makehuman_data(data_dir() / "makehuman");
  }
  c = std::make_unique<Context>();
  c->name = which;
  const auto t0 = std::chrono::steady_clock::now();
  const TrainingSet t = data ? makehuman_training_set(*data, kTrainingBodies, kTrainingSeed)
                             : mannequin_training_set(kTrainingBodies, kTrainingSeed);
  const auto t1 = std::chrono::steady_clock::now();
  c->model = fit_shape_model(t);
  const auto t2 = std::chrono::steady_clock::now();
  c->sampling_seconds = std::chrono::duration<double>(t1 - t0).count();
  c->training_seconds = std::chrono::duration<double>(t2 - t0).count();
  c->held_out = data ? makehuman_training_set(*data, 300, kHeldOutSeed) : mannequin_training_set(300, kHeldOutSeed);
  return c.get();
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

void BM_Train550(benchmark::State& state, const std::string& which) {
  const Context* c = nullptr;
  for (auto _ : state) c = context(which);
  if (!c) return state.SkipWithError("MakeHuman data not found (set TRYON_DATA_DIR)");
  state.counters["training_s"] = c->training_seconds;
  state.counters["sample_and_measure_s"] = c->sampling_seconds;
  state.counters["components"] = static_cast<double>(c->model.basis.cols());
  state.counters["threshold"] = c->model.feasibility.threshold;
}

void BM_PredictLinear(benchmark::State& state, const std::string& which) {
  const Context* c = context(which);
  if (!c) return state.SkipWithError("MakeHuman data not found");
  const ParameterVector p = c->held_out.parameters.col(0);
  for (auto _ : state) benchmark::DoNotOptimize(predict_vertices(c->model, p));
}

/// Reshape with the correction; state.range(0) = 1 with the exact
/// self-intersection test and the separation (the default), 0 without.
void BM_ReshapeCorrected(benchmark::State& state, const std::string& which) {
  const Context* c = context(which);
  if (!c) return state.SkipWithError("MakeHuman data not found");
  ReshapeOptions o;
  o.is_forced = true;
  o.remove_self_intersections = state.range(0) != 0;
  int j = 0;
  double iterations = 0, runs = 0, repaired = 0, check_s = 0, check_s_clean = 0, clean = 0;
  for (auto _ : state) {
    const ReshapeResult r = reshape_body(c->model, c->held_out.parameters.col(j++ % 100), o);
    iterations += r.iterations;
    ++runs;
    repaired += r.self_intersections.pairs_found > 0;
    check_s += r.self_intersections.seconds;
    if (r.self_intersections.is_checked && r.self_intersections.pairs_found == 0) {
      ++clean;
      check_s_clean += r.self_intersections.seconds;
    }
  }
  state.counters["iterations"] = iterations / runs;
  state.counters["repaired_fraction"] = repaired / runs;
  state.counters["self_intersection_ms"] = 1000 * check_s / runs;
  state.counters["self_intersection_test_ms_when_clean"] = clean > 0 ? 1000 * check_s_clean / clean : 0;
}

void BM_Measure(benchmark::State& state, const std::string& which) {
  const Context* c = context(which);
  if (!c) return state.SkipWithError("MakeHuman data not found");
  const MatrixX3dR V = predict_vertices(c->model, c->held_out.parameters.col(0));
  TriangleMesh body;
  body.V.resize(static_cast<Eigen::Index>(c->model.shape_template.body_vertices.size()), 3);
  for (std::size_t i = 0; i < c->model.shape_template.body_vertices.size(); ++i)
    body.V.row(static_cast<Eigen::Index>(i)) = V.row(c->model.shape_template.body_vertices[i]);
  for (auto _ : state) benchmark::DoNotOptimize(c->model.measurer->measure(body.V));
}

void BM_Feasibility(benchmark::State& state, const std::string& which) {
  const Context* c = context(which);
  if (!c) return state.SkipWithError("MakeHuman data not found");
  int j = 0;
  for (auto _ : state) benchmark::DoNotOptimize(check_feasibility(c->model.feasibility, c->held_out.parameters.col(j++ % 300)));
}

/// 100 held-out feasible parameter sets (the first 100 accepted of the
/// held-out bodies): |measured - requested| per parameter, median and p95,
/// linear prediction and with the correction.
void BM_Accuracy(benchmark::State& state, const std::string& which) {
  const Context* c = nullptr;
  for (auto _ : state) c = context(which);
  if (!c) return state.SkipWithError("MakeHuman data not found");
  std::vector<std::vector<double>> lin(kNumParameters), cor(kNumParameters);
  std::vector<double> rel_height;
  int used = 0, repaired = 0, remaining = 0;
  double max_displacement = 0, repair_s = 0;
  for (int j = 0; j < c->held_out.parameters.cols() && used < 100; ++j) {
    const ParameterVector p = c->held_out.parameters.col(j);
    if (!check_feasibility(c->model.feasibility, p).is_feasible) continue;
    ++used;
    ReshapeOptions o0;
    o0.correction_iterations = 0;
    const ReshapeResult r0 = reshape_body(c->model, p, o0);
    const ReshapeResult r = reshape_body(c->model, p);
    if (r.self_intersections.pairs_found > 0) {
      ++repaired;
      repair_s += r.self_intersections.seconds;
    }
    remaining += r.self_intersections.pairs_remaining;
    max_displacement = std::max(max_displacement, r.self_intersections.max_displacement);
    for (int i = 0; i < kNumParameters; ++i) {
      lin[i].push_back(std::abs(r0.measured[i] - p[i]));
      cor[i].push_back(std::abs(r.measured[i] - p[i]));
    }
    rel_height.push_back(std::abs(r.measured[0] - p[0]) / p[0]);
  }
  state.counters["sets"] = used;
  state.counters["self_intersecting_before_repair"] = repaired;
  state.counters["self_intersecting_pairs_remaining"] = remaining;
  state.counters["repair_max_displacement_mm"] = 1000 * max_displacement;
  state.counters["repair_ms_when_needed"] = repaired > 0 ? 1000 * repair_s / repaired : 0;
  for (int i = 0; i < kNumParameters; ++i) {
    const std::string& n = parameter_names()[i];
    state.counters[n + "_linear_median_mm"] = 1000 * quantile(lin[i], 0.5);
    state.counters[n + "_linear_p95_mm"] = 1000 * quantile(lin[i], 0.95);
    state.counters[n + "_median_mm"] = 1000 * quantile(cor[i], 0.5);
    state.counters[n + "_p95_mm"] = 1000 * quantile(cor[i], 0.95);
  }
  state.counters["height_p95_percent"] = 100 * quantile(rel_height, 0.95);
}

/// Feasibility: acceptance of all 300 held-out bodies, and refusal of the
/// implausible set: each of the first 100 held-out bodies with one parameter
/// at a time scaled by 1 + s and by 1 - s (1,400 requests per s), for
/// s = 10%, 15%, 20%, 25%, plus a fixed list of absurd requests.
void BM_FeasibilityRates(benchmark::State& state, const std::string& which) {
  const Context* c = nullptr;
  for (auto _ : state) c = context(which);
  if (!c) return state.SkipWithError("MakeHuman data not found");
  const FeasibilityModel& f = c->model.feasibility;
  int accepted = 0;
  for (int j = 0; j < c->held_out.parameters.cols(); ++j) accepted += check_feasibility(f, c->held_out.parameters.col(j)).is_feasible;
  state.counters["held_out_accepted_percent"] = 100.0 * accepted / static_cast<double>(c->held_out.parameters.cols());
  for (const int s : {10, 15, 20, 25}) {
    int refused = 0, total = 0, without_reason = 0;
    for (int j = 0; j < 100; ++j)
      for (int i = 0; i < kNumParameters; ++i)
        for (const double sign : {1.0, -1.0}) {
          ParameterVector p = c->held_out.parameters.col(j);
          p[i] *= 1 + sign * s / 100.0;
          const Feasibility r = check_feasibility(f, p);
          ++total;
          refused += !r.is_feasible;
          without_reason += !r.is_feasible && r.reasons.empty();
        }
    state.counters["implausible_" + std::to_string(s) + "pct_refused_percent"] = 100.0 * refused / total;
    if (s == 25)
      for (int i = 0; i < kNumParameters; ++i) {
        int refused_i = 0;
        for (int j = 0; j < 100; ++j)
          for (const double sign : {1.0, -1.0}) {
            ParameterVector p = c->held_out.parameters.col(j);
            p[i] *= 1 + sign * s / 100.0;
            refused_i += !check_feasibility(f, p).is_feasible;
          }
        state.counters["implausible_25pct_" + parameter_names()[i] + "_refused_percent"] = refused_i / 2.0;
      }
    state.counters["implausible_" + std::to_string(s) + "pct_without_reason"] = without_reason;
  }
  // Each of the first 100 held-out bodies with one parameter at a time moved
  // by 6 conditional standard deviations (given the other six; under a normal
  // law a 1e-9 event) up and down: 1,400 requests.
  {
    int refused = 0, total = 0;
    for (int j = 0; j < 100; ++j)
      for (int i = 0; i < kNumParameters; ++i)
        for (const double sign : {1.0, -1.0}) {
          ParameterVector p = c->held_out.parameters.col(j);
          p[i] += sign * 6 / std::sqrt(f.covariance_inverse(i, i));
          ++total;
          refused += !check_feasibility(f, p).is_feasible;
        }
    state.counters["implausible_6sd_refused_percent"] = 100.0 * refused / total;
  }
  // Absurd requests, relative to the training mean m: a giant, a dwarf, waist
  // above chest and hip by 30%, legs 60% of the height, arms 45%, shoulders 35%.
  std::vector<ParameterVector> absurd;
  const ParameterVector m = f.mean;
  ParameterVector p = m;
  p[0] = 2.6;
  absurd.push_back(p);
  p = m;
  p[0] = 1.0;
  absurd.push_back(p);
  p = m;
  p[3] = 1.3 * std::max(m[2], m[4]);
  absurd.push_back(p);
  p = m;
  p[6] = 0.60 * m[0];
  absurd.push_back(p);
  p = m;
  p[5] = 0.45 * m[0];
  absurd.push_back(p);
  p = m;
  p[1] = 0.35 * m[0];
  absurd.push_back(p);
  int refused = 0;
  for (const ParameterVector& q : absurd) refused += !check_feasibility(f, q).is_feasible;
  state.counters["absurd_refused"] = refused;
  state.counters["absurd_total"] = static_cast<double>(absurd.size());
}

}  // namespace

/// Real people (issue 21): 1,000 adults of the survey law (seed 2, never in
/// training), per sex and band of their most extreme value (the largest
/// |z| of the seven under their sex's law: within 1 sd, 1-2 sd, 2-2.33 sd,
/// beyond 2.33 sd = outside the 1st-99th percentile on at least one value):
/// accepted share, and for the accepted the 95th percentile of the largest
/// girth or length error and of the relative height error after reshaping
/// (with the self-intersection guarantee). Also the share a model trained on
/// MakeHuman's slider sampling accepts.
void BM_SurveyPeople(benchmark::State& state) {
  const Context* c = nullptr;
  for (auto _ : state) c = context("makehuman");
  if (!c) return state.SkipWithError("MakeHuman data not found (set TRYON_DATA_DIR)");
  const auto people = body::sample_survey(1000, kHeldOutSeed);
  const char* const sexes[] = {"female", "male"};
  const char* const bands[] = {"within_1sd", "1_to_2sd", "2_to_2.33sd", "beyond_2.33sd"};
  int n[2][4] = {}, accepted[2][4] = {}, remaining = 0;
  std::vector<double> length_error[2][4], height_error[2][4];
  double reshape_s = 0;
  for (const body::SurveyMember& person : people) {
    const ParameterVector p = to_vector(person.values);
    const body::SurveyLaw law = body::survey_law(person.is_male);
    const ParameterVector z = (p - to_vector(law.mean)).cwiseQuotient(to_vector(law.sd));
    const double zmax = z.cwiseAbs().maxCoeff();
    const int b = zmax < 1 ? 0 : zmax < 2 ? 1 : zmax < 2.33 ? 2 : 3;
    const int s = person.is_male ? 1 : 0;
    ++n[s][b];
    if (!check_feasibility(c->model.feasibility, p).is_feasible) continue;
    ++accepted[s][b];
    const auto t0 = std::chrono::steady_clock::now();
    const ReshapeResult r = reshape_body(c->model, p);
    reshape_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    remaining += r.self_intersections.pairs_remaining;
    length_error[s][b].push_back((r.measured - p).tail(kNumParameters - 1).cwiseAbs().maxCoeff());
    height_error[s][b].push_back(std::abs(r.measured[0] - p[0]) / p[0]);
  }
  int total_accepted = 0;
  for (int s = 0; s < 2; ++s) {
    std::vector<double> all_length, all_height;
    int ns = 0, as = 0;
    for (int b = 0; b < 4; ++b) {
      const std::string key = std::string(sexes[s]) + "_" + bands[b];
      state.counters[key + "_n"] = n[s][b];
      state.counters[key + "_accepted_percent"] = n[s][b] ? 100.0 * accepted[s][b] / n[s][b] : 0;
      if (!length_error[s][b].empty()) {
        state.counters[key + "_length_p95_mm"] = 1000 * quantile(length_error[s][b], 0.95);
        state.counters[key + "_height_p95_percent"] = 100 * quantile(height_error[s][b], 0.95);
      }
      all_length.insert(all_length.end(), length_error[s][b].begin(), length_error[s][b].end());
      all_height.insert(all_height.end(), height_error[s][b].begin(), height_error[s][b].end());
      ns += n[s][b];
      as += accepted[s][b];
    }
    state.counters[std::string(sexes[s]) + "_accepted_percent"] = 100.0 * as / ns;
    state.counters[std::string(sexes[s]) + "_length_p95_mm"] = 1000 * quantile(all_length, 0.95);
    state.counters[std::string(sexes[s]) + "_height_p95_percent"] = 100 * quantile(all_height, 0.95);
    total_accepted += as;
  }
  state.counters["accepted_percent"] = total_accepted / 10.0;
  state.counters["self_intersecting_pairs_remaining"] = remaining;
  state.counters["reshape_ms"] = 1000 * reshape_s / total_accepted;
  // The same people against a model of MakeHuman's slider sampling.
  const MakehumanData data = read_makehuman_data(data_dir() / "makehuman");
  const ShapeModel sliders =
      fit_shape_model(makehuman_training_set(data, kTrainingBodies, kTrainingSeed, MakehumanPopulation::sliders));
  int slider_accepted = 0;
  for (const body::SurveyMember& person : people)
    slider_accepted += check_feasibility(sliders.feasibility, to_vector(person.values)).is_feasible;
  state.counters["slider_model_accepted_percent"] = slider_accepted / 10.0;
}

#define TRYON_RESHAPE_BENCH(which)                                                                         \
  BENCHMARK_CAPTURE(BM_Train550, which, #which)->Iterations(1)->Unit(benchmark::kSecond);                  \
  BENCHMARK_CAPTURE(BM_PredictLinear, which, #which)->Unit(benchmark::kMillisecond);                       \
  BENCHMARK_CAPTURE(BM_ReshapeCorrected, which, #which)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);    \
  BENCHMARK_CAPTURE(BM_Measure, which, #which)->Unit(benchmark::kMillisecond);                             \
  BENCHMARK_CAPTURE(BM_Feasibility, which, #which)->Unit(benchmark::kMicrosecond);                         \
  BENCHMARK_CAPTURE(BM_Accuracy, which, #which)->Iterations(1)->Unit(benchmark::kSecond);                  \
  BENCHMARK_CAPTURE(BM_FeasibilityRates, which, #which)->Iterations(1)->Unit(benchmark::kSecond)

TRYON_RESHAPE_BENCH(makehuman);
TRYON_RESHAPE_BENCH(mannequin);

BENCHMARK(BM_SurveyPeople)->Iterations(1)->Unit(benchmark::kSecond);

BENCHMARK_MAIN();
