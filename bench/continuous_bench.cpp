// The continuous-time proof (verify/continuous_verifier.h) on the intervals
// of an exported animation: a folder written by
//   tryon animate ... --export-frames ply
// (rest_body, rest_garment, body_<k>, garment_<k>), named by the environment
// variable TRYON_CONTINUOUS_FRAMES (docs/benchmarks.md gives the command for
// the demo's). Per interval: time, and the counters of the proof: the share
// decided by the broad phase alone, the narrow phase's candidates before
// subdivision. Target (issue 19): <= 5 ms per interval on 2 cores.
#include "bench_support.h"

#include "tryon/io/mesh_io.h"
#include "tryon/verify/continuous_verifier.h"

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>

namespace {
using namespace tryon;
namespace fs = std::filesystem;

struct Frames {
  TriangleMesh body, garment;
  std::vector<MatrixX3dR> bodies, garments;
};

const std::optional<Frames>& frames() {
  static const std::optional<Frames> f = []() -> std::optional<Frames> {
    const char* dir = std::getenv("TRYON_CONTINUOUS_FRAMES");
    if (!dir || !fs::exists(fs::path(dir) / "rest_body.ply")) return std::nullopt;
    Frames s;
    s.body = io::read_mesh(fs::path(dir) / "rest_body.ply");
    s.garment = io::read_mesh(fs::path(dir) / "rest_garment.ply");
    for (int k = 0;; ++k) {
      const fs::path b = fs::path(dir) / ("body_" + std::to_string(k) + ".ply");
      const fs::path g = fs::path(dir) / ("garment_" + std::to_string(k) + ".ply");
      if (!fs::exists(b) || !fs::exists(g)) break;
      s.bodies.push_back(io::read_mesh(b).V);
      s.garments.push_back(io::read_mesh(g).V);
    }
    if (s.bodies.size() < 2) return std::nullopt;
    return s;
  }();
  return f;
}

void BM_continuous_interval(benchmark::State& state) {
  const auto& f = frames();
  if (!f) {
    state.SkipWithError("set TRYON_CONTINUOUS_FRAMES to a folder of exported frames (docs/benchmarks.md)");
    return;
  }
  const verify::ContinuousVerifier verifier(f->body, f->garment);
  const int intervals = static_cast<int>(f->bodies.size()) - 1;
  double broad_ms = 0, narrow_ms = 0;
  long pairs = 0, separated = 0, queries = 0, past_first = 0, contacts = 0, broad_only = 0, clean = 0, done = 0;
  int k = 0;
  for (auto _ : state) {
    const verify::IntervalReport r = verifier.verify(f->bodies[k], f->garments[k], f->bodies[k + 1], f->garments[k + 1],
                                                     verify::FrameStatus::Clean);
    broad_ms += r.timings.broad_ms;
    narrow_ms += r.timings.narrow_ms;
    pairs += r.candidate_face_pairs;
    separated += r.separated_face_pairs;
    queries += r.primitive_queries;
    past_first += r.queries_past_first_box;
    contacts += r.contact_queries;
    broad_only += r.decided_by_broad_phase;
    clean += r.status == verify::IntervalStatus::Clean;
    ++done;
    k = (k + 1) % intervals;
  }
  state.SetItemsProcessed(done);
  state.counters["intervals"] = intervals;
  state.counters["clean_fraction"] = static_cast<double>(clean) / done;
  state.counters["broad_phase_only_fraction"] = static_cast<double>(broad_only) / done;
  state.counters["broad_ms"] = broad_ms / done;
  state.counters["narrow_ms"] = narrow_ms / done;
  state.counters["face_pairs"] = static_cast<double>(pairs) / done;
  state.counters["separated_fraction"] = pairs ? static_cast<double>(separated) / pairs : 0.0;
  state.counters["queries"] = static_cast<double>(queries) / done;
  state.counters["false_positive_rate_before_subdivision"] =
      queries ? static_cast<double>(past_first - contacts) / queries : 0.0;
}
BENCHMARK(BM_continuous_interval)->Unit(benchmark::kMillisecond)->MinTime(5.0);

}  // namespace

BENCHMARK_MAIN();
