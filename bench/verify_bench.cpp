// The verifier on the MakeHuman body (26,756 triangles) with male_casualsuit01
// (16,672 triangles) placed by its .mhclo and pushed out along the body
// normals to at least 3 mm (a clean frame), and as MakeHuman places it
// (penetrating). Targets (issue 10): clean frame <= 10 ms, 100 frames <= 1 s,
// penetrating frame with full lists <= 50 ms.
#include "bench_support.h"

#include "tryon/core/embree_scene.h"
#include "tryon/core/geometry.h"
#include "tryon/io/mesh_io.h"
#include "tryon/io/mhclo.h"
#include "tryon/verify/frame_verifier.h"

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <iostream>
#include <optional>

namespace {

using namespace tryon;

struct Scene {
  TriangleMesh body, garment_placed, garment_clean;
};

// Moves every garment vertex to at least `clearance` outside the body along
// the normal of its closest body face (repeated: moving one vertex can leave
// a face crossing near a crease).
MatrixX3dR push_out(const TriangleMesh& body, MatrixX3dR V, double clearance) {
  const EmbreeScene scene(body);
  for (int v = 0; v < V.rows(); ++v) {
    const Eigen::Vector3d p = V.row(v).transpose();
    const ClosestSurfacePoint c = scene.closest_point(p);
    const Eigen::Vector3d n = triangle_normal(body.V.row(body.F(c.face, 0)).transpose(), body.V.row(body.F(c.face, 1)).transpose(),
                                              body.V.row(body.F(c.face, 2)).transpose());
    const double s = (p - c.point).dot(n);
    if (s < clearance) V.row(v) = (p + (clearance - s) * n).transpose();
  }
  return V;
}

const std::optional<Scene>& scene() {
  static const std::optional<Scene> s = []() -> std::optional<Scene> {
    const auto dir = bench::data_dir() / "makehuman";
    if (!std::filesystem::exists(dir / "base.obj")) return std::nullopt;
    Scene sc;
    const TriangleMesh base = io::read_mesh(dir / "base.obj");
    io::MeshReadOptions body_only;
    body_only.groups = {"body"};
    body_only.scale = 0.1;
    sc.body = io::read_mesh(dir / "base.obj", body_only);
    const auto g = dir / "clothes/male_casualsuit01";
    sc.garment_placed = io::read_mesh(g / "male_casualsuit01.obj");
    sc.garment_placed.V = io::place_mhclo_garment(io::read_mhclo(g / "male_casualsuit01.mhclo"), base.V) * 0.1;
    sc.garment_clean = sc.garment_placed;
    sc.garment_clean.V = push_out(sc.body, sc.garment_clean.V, 0.003);
    // Faces that still cross the body (across creases) get their corners
    // pushed further, until the verifier proves the garment clean.
    std::vector<double> extra(sc.garment_clean.num_vertices(), 0.003);
    for (int round = 0; round < 30; ++round) {
      verify::VerifyOptions quick;
      quick.compute_clearance = false;
      quick.check_body_self_intersections = false;
      const verify::FrameReport r = verify::verify_frame(sc.body, sc.garment_clean, quick);
      if (r.status == verify::FrameStatus::Clean) return sc;
      for (const auto& pair : r.intersecting_pairs)
        for (int k = 0; k < 3; ++k) extra[sc.garment_clean.F(pair[0], k)] += 0.002;
      MatrixX3dR V = sc.garment_placed.V;
      const EmbreeScene body_scene(sc.body);
      for (int v = 0; v < V.rows(); ++v) {
        const Eigen::Vector3d p = V.row(v).transpose();
        const ClosestSurfacePoint c = body_scene.closest_point(p);
        const Eigen::Vector3d n = triangle_normal(sc.body.V.row(sc.body.F(c.face, 0)).transpose(),
                                                  sc.body.V.row(sc.body.F(c.face, 1)).transpose(),
                                                  sc.body.V.row(sc.body.F(c.face, 2)).transpose());
        const double d = (p - c.point).dot(n);
        if (d < extra[v]) V.row(v) = (p + (extra[v] - d) * n).transpose();
      }
      sc.garment_clean.V = V;
    }
    std::cerr << "could not make a clean garment by pushing out\n";
    return std::nullopt;
  }();
  return s;
}

// A frame and the same frame moved by 0.1 mm (body and garment together),
// verified in turn: each call is a new frame, as in a sequence, so nothing
// the verifier carries from its last call (docs/verify.md, "Sequences")
// makes the repeated frame free.
struct TwoFrames {
  MatrixX3dR body[2], garment[2];
  TwoFrames(const MatrixX3dR& B, const MatrixX3dR& G) {
    const Eigen::RowVector3d shift(1e-4, 0, 0);
    body[0] = B, garment[0] = G;
    body[1] = B.rowwise() + shift, garment[1] = G.rowwise() + shift;
  }
};

void report_timings(benchmark::State& state, const verify::FrameReport& r) {
  state.counters["pairs_ms"] = r.timings.pairs_ms;
  state.counters["inside_ms"] = r.timings.inside_ms;
  state.counters["clearance_ms"] = r.timings.clearance_ms;
  state.counters["intersecting_pairs"] = static_cast<double>(r.intersecting_pairs.size());
  state.counters["inside_vertices"] = static_cast<double>(r.inside_vertices.size());
}

// Arg 0: threads; arg 1: 1 = with clearance statistics.
void BM_verify_clean_frame(benchmark::State& state) {
  const auto& s = scene();
  if (!s) return state.SkipWithError("MakeHuman data not found (set TRYON_DATA_DIR)");
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(state.range(0)));
  verify::VerifyOptions o;
  o.compute_clearance = state.range(1) == 1;
  verify::SequenceVerifier verifier(s->body, s->garment_clean, o);
  const TwoFrames frames(s->body.V, s->garment_clean.V);
  verifier.verify(frames.body[1], frames.garment[1]);  // first frame: body self-intersection check, not timed
  verify::FrameReport r;
  int k = 0;
  for (auto _ : state) {
    r = verifier.verify(frames.body[k], frames.garment[k]);
    if (r.status != verify::FrameStatus::Clean) return state.SkipWithError("frame not clean");
    k = 1 - k;
  }
  report_timings(state, r);
}
BENCHMARK(BM_verify_clean_frame)->ArgsProduct({{1, 2}, {0, 1}})->Unit(benchmark::kMillisecond);

void BM_verify_100_clean_frames(benchmark::State& state) {
  const auto& s = scene();
  if (!s) return state.SkipWithError("MakeHuman data not found (set TRYON_DATA_DIR)");
  verify::VerifyOptions o;
  o.compute_clearance = false;
  const TwoFrames frames(s->body.V, s->garment_clean.V);
  for (auto _ : state) {
    verify::SequenceVerifier verifier(s->body, s->garment_clean, o);
    for (int frame = 0; frame < 100; ++frame)
      benchmark::DoNotOptimize(verifier.verify(frames.body[frame % 2], frames.garment[frame % 2]));
  }
}
BENCHMARK(BM_verify_100_clean_frames)->Unit(benchmark::kMillisecond);

void BM_verify_penetrating_frame(benchmark::State& state) {
  const auto& s = scene();
  if (!s) return state.SkipWithError("MakeHuman data not found (set TRYON_DATA_DIR)");
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(state.range(0)));
  verify::VerifyOptions o;
  verify::SequenceVerifier verifier(s->body, s->garment_placed, o);
  const TwoFrames frames(s->body.V, s->garment_placed.V);
  verifier.verify(frames.body[1], frames.garment[1]);
  verify::FrameReport r;
  int k = 0;
  for (auto _ : state) {
    r = verifier.verify(frames.body[k], frames.garment[k]);
    k = 1 - k;
  }
  if (r.status != verify::FrameStatus::Penetrating) return state.SkipWithError("frame not penetrating");
  report_timings(state, r);
}
BENCHMARK(BM_verify_penetrating_frame)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_body_self_intersection_check(benchmark::State& state) {
  const auto& s = scene();
  if (!s) return state.SkipWithError("MakeHuman data not found (set TRYON_DATA_DIR)");
  verify::VerifyOptions o;
  o.compute_clearance = false;
  o.body_self_intersections_every_frame = true;
  verify::SequenceVerifier verifier(s->body, s->garment_clean, o);
  const TwoFrames frames(s->body.V, s->garment_clean.V);
  verify::FrameReport r;
  int k = 0;
  for (auto _ : state) {
    r = verifier.verify(frames.body[k], frames.garment[k]);
    k = 1 - k;
  }
  state.counters["body_check_ms"] = r.timings.body_check_ms;
}
BENCHMARK(BM_body_self_intersection_check)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
