// Per-frame cost of the animation loop at the paper's sizes (issue 9): the
// generated mannequin (6,449 vertices, 12,894 triangles), its generated suit
// (9,701 vertices), the bone-heat weights of the mannequin's ground-truth
// skeleton, the generated walk. Stages, each timed over the same frames:
//   BM_frame_skin          linear blend skinning of the body
//   BM_frame_skin_dqs      dual quaternion skinning
//   BM_frame_deform        coat-to-mesh deformation of the suit (m = 8)
//   BM_frame_verify        the exact per-frame proof (clearance statistics off)
//   BM_frame_verify_clearance  the same with clearance statistics (the pipeline's setting)
//   BM_frame_all           skin + deform + verify with clearance, one frame
//   BM_frame_interval      the continuous-time proof of the interval from the previous frame
//   BM_frame_loop/T        the whole loop of one frame on T threads (1, 2): skin, deform,
//                          verify with clearance, the interval from the previous frame
//   BM_frame_cgal_reference  a plain CGAL check of the same frame, one thread: an AABB
//                          tree of the body, do_intersect per garment triangle,
//                          Side_of_triangle_mesh per garment vertex (issue 25's ratio)
// Targets: skin + deform <= 1 ms on two cores; with verification <= 15 ms;
// the whole loop <= 3.3 ms on two cores (issue 25, not met yet).
#include "cgal_reference_check.h"

#include "tryon/bind/garment_binding.h"
#include "tryon/body/garment.h"
#include "tryon/body/mannequin.h"
#include "tryon/motion/procedural_walk.h"
#include "tryon/rig/bone_heat.h"
#include "tryon/rig/skinning.h"
#include "tryon/verify/continuous_verifier.h"
#include "tryon/verify/frame_verifier.h"

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <memory>

namespace {

using namespace tryon;

struct Scene {
  body::Mannequin body;
  TriangleMesh suit;
  motion::Skeleton skeleton;
  rig::SkinWeights weights;
  bind::GarmentBinding binding;
  motion::RetargetedMotion walk;
  std::vector<std::vector<Eigen::Isometry3d>> transforms;  // per frame

  Scene() {
    body = body::generate_mannequin(body::default_body_parameters());
    suit = body::generate_garment(body, body::GarmentType::Suit).mesh;
    skeleton = motion::parse_skeleton_json(body::joints_to_json(body), "mannequin");
    weights = rig::bone_heat_weights(body.mesh, skeleton);
    binding = bind::bind_garment_to_body(body.mesh, suit);
    walk = motion::generate_walk(skeleton);
    const motion::SkeletonPoses poses = motion::pose_skeleton(walk);
    transforms.resize(walk.num_frames);
    for (int f = 0; f < walk.num_frames; ++f) rig::skinning_transforms(skeleton, poses, f, transforms[f]);
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

void label(benchmark::State& state, const Scene& s) {
  state.counters["body_vertices"] = s.body.mesh.num_vertices();
  state.counters["garment_vertices"] = s.suit.num_vertices();
  state.SetItemsProcessed(state.iterations());  // frames
}

void BM_frame_skin(benchmark::State& state) {
  const Scene& s = scene();
  const rig::LinearBlendSkinning lbs(s.body.mesh.V, s.weights);
  MatrixX3dR V(s.body.mesh.num_vertices(), 3);
  int f = 0;
  for (auto _ : state) {
    lbs.apply(s.transforms[f], V);
    benchmark::DoNotOptimize(V.data());
    f = (f + 1) % s.walk.num_frames;
  }
  label(state, s);
}

void BM_frame_skin_dqs(benchmark::State& state) {
  const Scene& s = scene();
  rig::DualQuaternionSkinning dqs(s.body.mesh.V, s.weights);
  MatrixX3dR V(s.body.mesh.num_vertices(), 3);
  int f = 0;
  for (auto _ : state) {
    dqs.apply(s.transforms[f], V);
    benchmark::DoNotOptimize(V.data());
    f = (f + 1) % s.walk.num_frames;
  }
  label(state, s);
}

// The skinned body of every frame, computed once (deform and verify read them).
const std::vector<MatrixX3dR>& skinned_bodies() {
  static const std::vector<MatrixX3dR> bodies = [] {
    const Scene& s = scene();
    const rig::LinearBlendSkinning lbs(s.body.mesh.V, s.weights);
    std::vector<MatrixX3dR> out(s.walk.num_frames, MatrixX3dR(s.body.mesh.num_vertices(), 3));
    for (int f = 0; f < s.walk.num_frames; ++f) lbs.apply(s.transforms[f], out[f]);
    return out;
  }();
  return bodies;
}

const std::vector<MatrixX3dR>& deformed_suits() {
  static const std::vector<MatrixX3dR> suits = [] {
    const Scene& s = scene();
    bind::GarmentDeformer deformer(s.binding, s.body.mesh.F);
    std::vector<MatrixX3dR> out(s.walk.num_frames);
    for (int f = 0; f < s.walk.num_frames; ++f) deformer.deform(skinned_bodies()[f], out[f]);
    return out;
  }();
  return suits;
}

void BM_frame_deform(benchmark::State& state) {
  const Scene& s = scene();
  const auto& bodies = skinned_bodies();
  bind::GarmentDeformer deformer(s.binding, s.body.mesh.F);
  MatrixX3dR G;
  int f = 0;
  for (auto _ : state) {
    deformer.deform(bodies[f], G);
    benchmark::DoNotOptimize(G.data());
    f = (f + 1) % s.walk.num_frames;
  }
  label(state, s);
}

void verify_loop(benchmark::State& state, bool clearance) {
  const Scene& s = scene();
  const auto& bodies = skinned_bodies();
  const auto& suits = deformed_suits();
  verify::VerifyOptions o;
  o.compute_clearance = clearance;
  verify::SequenceVerifier verifier(s.body.mesh, s.suit, o);
  int f = 0, clean = 0, frames = 0;
  verify::FrameReport::Timings sum;
  for (auto _ : state) {
    const verify::FrameReport r = verifier.verify(bodies[f], suits[f]);
    clean += r.status == verify::FrameStatus::Clean ? 1 : 0;
    ++frames;
    sum.body_check_ms += r.timings.body_check_ms;
    sum.pairs_ms += r.timings.pairs_ms;
    sum.inside_ms += r.timings.inside_ms;
    sum.clearance_ms += r.timings.clearance_ms;
    f = (f + 1) % s.walk.num_frames;
  }
  label(state, s);
  const double per_frame = frames ? 1.0 / frames : 0.0;
  state.counters["clean_fraction"] = clean * per_frame;
  // Where a frame's time goes (the verifier's own stage timings).
  state.counters["body_check_ms"] = sum.body_check_ms * per_frame;
  state.counters["pairs_ms"] = sum.pairs_ms * per_frame;
  state.counters["inside_ms"] = sum.inside_ms * per_frame;
  state.counters["clearance_ms"] = sum.clearance_ms * per_frame;
}

void BM_frame_verify(benchmark::State& state) { verify_loop(state, false); }
void BM_frame_verify_clearance(benchmark::State& state) { verify_loop(state, true); }

void BM_frame_all(benchmark::State& state) {
  const Scene& s = scene();
  const rig::LinearBlendSkinning lbs(s.body.mesh.V, s.weights);
  bind::GarmentDeformer deformer(s.binding, s.body.mesh.F);
  verify::SequenceVerifier verifier(s.body.mesh, s.suit);
  MatrixX3dR V(s.body.mesh.num_vertices(), 3), G;
  int f = 0;
  for (auto _ : state) {
    lbs.apply(s.transforms[f], V);
    deformer.deform(V, G);
    benchmark::DoNotOptimize(verifier.verify(V, G).status);
    f = (f + 1) % s.walk.num_frames;
  }
  label(state, s);
}

void BM_frame_interval(benchmark::State& state) {
  const Scene& s = scene();
  const auto& bodies = skinned_bodies();
  const auto& suits = deformed_suits();
  const verify::ContinuousVerifier continuous(s.body.mesh, s.suit);
  int f = 1, clean = 0, intervals = 0;
  double broad = 0, narrow = 0;
  for (auto _ : state) {
    const verify::IntervalReport r =
        continuous.verify(bodies[f - 1], suits[f - 1], bodies[f], suits[f], verify::FrameStatus::Clean);
    clean += r.status == verify::IntervalStatus::Clean ? 1 : 0;
    broad += r.timings.broad_ms;
    narrow += r.timings.narrow_ms;
    ++intervals;
    f = f + 1 < s.walk.num_frames ? f + 1 : 1;
  }
  label(state, s);
  state.counters["clean_fraction"] = intervals ? static_cast<double>(clean) / intervals : 0.0;
  state.counters["broad_ms"] = intervals ? broad / intervals : 0.0;
  state.counters["narrow_ms"] = intervals ? narrow / intervals : 0.0;
}

// The loop as the pipeline runs it for a clean frame, on state.range(0)
// threads: the frame's proof with its statistics, and the interval's.
void BM_frame_loop(benchmark::State& state) {
  const tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(state.range(0)));
  const Scene& s = scene();
  const rig::LinearBlendSkinning lbs(s.body.mesh.V, s.weights);
  bind::GarmentDeformer deformer(s.binding, s.body.mesh.F);
  verify::SequenceVerifier verifier(s.body.mesh, s.suit);
  const verify::ContinuousVerifier continuous(s.body.mesh, s.suit);
  MatrixX3dR V(s.body.mesh.num_vertices(), 3), G, V_before(s.body.mesh.num_vertices(), 3), G_before;
  lbs.apply(s.transforms[0], V_before);
  deformer.deform(V_before, G_before);
  int f = 1, clean = 0, frames = 0;
  for (auto _ : state) {
    lbs.apply(s.transforms[f], V);
    deformer.deform(V, G);
    const verify::FrameReport r = verifier.verify(V, G);
    const verify::IntervalReport i = continuous.verify(V_before, G_before, V, G, verify::FrameStatus::Clean);
    clean += r.status == verify::FrameStatus::Clean && i.status == verify::IntervalStatus::Clean ? 1 : 0;
    ++frames;
    std::swap(V, V_before);
    std::swap(G, G_before);
    f = f + 1 < s.walk.num_frames ? f + 1 : 1;
  }
  label(state, s);
  state.counters["threads"] = static_cast<double>(state.range(0));
  state.counters["clean_fraction"] = frames ? static_cast<double>(clean) / frames : 0.0;
}

// The plain CGAL check of a frame that the issue compares with
// (cgal_reference_check.h).
void BM_frame_cgal_reference(benchmark::State& state) {
  const Scene& s = scene();
  const auto& bodies = skinned_bodies();
  const auto& suits = deformed_suits();
  int f = 0, clean = 0, frames = 0;
  for (auto _ : state) {
    TriangleMesh body = s.body.mesh, garment = s.suit;
    body.V = bodies[f];
    garment.V = suits[f];
    const bool penetrating = !bench::cgal_reference_is_clean(body, garment);
    clean += penetrating ? 0 : 1;
    ++frames;
    f = (f + 1) % s.walk.num_frames;
  }
  label(state, s);
  state.counters["clean_fraction"] = frames ? static_cast<double>(clean) / frames : 0.0;
}

BENCHMARK(BM_frame_skin)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_frame_skin_dqs)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_frame_deform)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_frame_verify)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_frame_verify_clearance)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_frame_all)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_frame_interval)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_frame_loop)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_frame_cgal_reference)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
