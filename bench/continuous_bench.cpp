// The continuous-time proof (verify/continuous_verifier.h) on the intervals
// of an exported animation: a folder written by
//   tryon animate ... --export-frames ply
// (rest_body, rest_garment, body_<k>, garment_<k>), named by the environment
// variable TRYON_CONTINUOUS_FRAMES (docs/benchmarks.md gives the command for
// the demo's). Per interval: time, and the counters of the proof: the share
// decided by the broad phase alone, the narrow phase's candidates before
// subdivision. Target (issue 19): <= 5 ms per interval on 2 cores.
//
// Issue 25's verification loop on the same frames (BM_frames_verify_loop/T,
// T threads): each frame's exact proof with its clearance statistics, then
// the interval from the previous frame; beside it the plain CGAL check of
// each frame (BM_frames_cgal_reference, one thread: an AABB tree of the
// body, do_intersect per garment triangle, Side_of_triangle_mesh per garment
// vertex). Skinning and deformation are not in it (animate_bench measures
// them: 0.2 ms at the paper's sizes), and the verifiers' setup with the
// first frame (BM_frames_first_frame/T). For the MakeHuman body,
// bench/frame_loop_makehuman.sh writes the frames of each shared garment
// and runs these cases on them.
#include "bench_support.h"
#include "cgal_reference_check.h"

#include "tryon/io/mesh_io.h"
#include "tryon/verify/continuous_verifier.h"
#include "tryon/verify/frame_verifier.h"

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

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

// The frames, or null after marking the benchmark skipped with what to set.
const Frames* frames_or_skip(benchmark::State& state) {
  if (const auto& f = frames()) return &*f;
  state.SkipWithError("set TRYON_CONTINUOUS_FRAMES to a folder of exported frames (docs/benchmarks.md)");
  return nullptr;
}

void BM_continuous_interval(benchmark::State& state) {
  const Frames* f = frames_or_skip(state);
  if (!f) return;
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

// One frame per iteration, in order (the sequence starts again after the
// last frame; the first frame of each pass has no interval before it).
void BM_frames_verify_loop(benchmark::State& state) {
  const Frames* f = frames_or_skip(state);
  if (!f) return;
  const tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(state.range(0)));
  verify::SequenceVerifier frame_verifier(f->body, f->garment);
  const verify::ContinuousVerifier interval_verifier(f->body, f->garment);
  const int n = static_cast<int>(f->bodies.size());
  frame_verifier.verify(f->bodies[n - 1], f->garments[n - 1]);  // the sequence's first frame: the body check, untimed
  verify::FrameStatus before = verify::FrameStatus::Undecided;
  long frames_done = 0, clean_frames = 0, intervals = 0, clean_intervals = 0;
  double proof_ms = 0, clearance_ms = 0, interval_ms = 0;
  int k = 0;
  for (auto _ : state) {
    const verify::FrameReport r = frame_verifier.verify(f->bodies[k], f->garments[k]);
    proof_ms += r.timings.total_ms - r.timings.clearance_ms;
    clearance_ms += r.timings.clearance_ms;
    ++frames_done;
    clean_frames += r.status == verify::FrameStatus::Clean;
    if (k > 0) {
      const verify::IntervalReport i =
          interval_verifier.verify(f->bodies[k - 1], f->garments[k - 1], f->bodies[k], f->garments[k], before);
      interval_ms += i.timings.total_ms;
      ++intervals;
      clean_intervals += i.status == verify::IntervalStatus::Clean;
    }
    before = r.status;
    k = (k + 1) % n;
  }
  state.SetItemsProcessed(frames_done);
  state.counters["threads"] = static_cast<double>(state.range(0));
  state.counters["body_vertices"] = f->body.num_vertices();
  state.counters["garment_vertices"] = f->garment.num_vertices();
  state.counters["clean_frame_fraction"] = static_cast<double>(clean_frames) / frames_done;
  state.counters["clean_interval_fraction"] = intervals ? static_cast<double>(clean_intervals) / intervals : 0.0;
  state.counters["proof_ms"] = proof_ms / frames_done;
  state.counters["clearance_ms"] = clearance_ms / frames_done;
  state.counters["interval_ms"] = intervals ? interval_ms / intervals : 0.0;
}
BENCHMARK(BM_frames_verify_loop)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(5.0);

// The sequence's setup and first frame, timed apart from the loop: new
// verifiers for the rest pose (their trees, the body's Embree scene) and
// the first frame's proof with its statistics, which also checks the body
// for self-intersections.
void BM_frames_first_frame(benchmark::State& state) {
  const Frames* f = frames_or_skip(state);
  if (!f) return;
  const tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(state.range(0)));
  double body_check_ms = 0;
  long iterations = 0;
  for (auto _ : state) {
    verify::SequenceVerifier frame_verifier(f->body, f->garment);
    const verify::ContinuousVerifier interval_verifier(f->body, f->garment);
    const verify::FrameReport r = frame_verifier.verify(f->bodies[0], f->garments[0]);
    benchmark::DoNotOptimize(r.status);
    benchmark::DoNotOptimize(&interval_verifier);
    body_check_ms += r.timings.body_check_ms;
    ++iterations;
  }
  state.counters["threads"] = static_cast<double>(state.range(0));
  state.counters["body_check_ms"] = body_check_ms / iterations;
}
BENCHMARK(BM_frames_first_frame)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

// The plain CGAL check of a frame, for the ratio (cgal_reference_check.h).
void BM_frames_cgal_reference(benchmark::State& state) {
  const Frames* f = frames_or_skip(state);
  if (!f) return;
  const int n = static_cast<int>(f->bodies.size());
  long frames_done = 0, clean_frames = 0;
  int k = 0;
  for (auto _ : state) {
    TriangleMesh body = f->body, garment = f->garment;
    body.V = f->bodies[k];
    garment.V = f->garments[k];
    const bool penetrating = !bench::cgal_reference_is_clean(body, garment);
    clean_frames += penetrating ? 0 : 1;
    ++frames_done;
    k = (k + 1) % n;
  }
  state.SetItemsProcessed(frames_done);
  state.counters["clean_frame_fraction"] = static_cast<double>(clean_frames) / frames_done;
}
BENCHMARK(BM_frames_cgal_reference)->Unit(benchmark::kMillisecond)->MinTime(5.0);

}  // namespace

BENCHMARK_MAIN();
