// BVH motion: parsing CMU 01_03 (4,511 frames, 31 joints, 3.4 MB; target <= 100 ms),
// forward kinematics and retargeting onto our skeleton. Run (docs/motion.md has the numbers):
//   build-motion/bench/bvh_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//       --benchmark_out=docs/bench/bvh_bench.json --benchmark_out_format=json
#include "bench_support.h"

#include "tryon/core/atomic_file.h"
#include "tryon/motion/bvh.h"
#include "tryon/motion/joint_mapping.h"
#include "tryon/motion/kinematics.h"
#include "tryon/motion/retarget.h"

#include <benchmark/benchmark.h>

#include <filesystem>

namespace {

const std::filesystem::path kClimb = "/usr/share/assimp/models/BVH/01_03.bvh";

bool have_climb(benchmark::State& state) {
  if (std::filesystem::exists(kClimb)) return true;
  state.SkipWithError("/usr/share/assimp/models/BVH/01_03.bvh not found (apt-get install -y assimp-testmodels)");
  return false;
}

// The whole read: file to string, then parse (what `tryon motion info` does).
void BM_read_bvh_cmu_01_03(benchmark::State& state) {
  if (!have_climb(state)) return;
  for (auto _ : state) {
    tryon::motion::BvhMotion m = tryon::motion::read_bvh(kClimb);
    benchmark::DoNotOptimize(m.values.data());
  }
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(std::filesystem::file_size(kClimb)));
}
BENCHMARK(BM_read_bvh_cmu_01_03)->Unit(benchmark::kMillisecond);

// Parsing alone, the text already in memory.
void BM_parse_bvh_cmu_01_03(benchmark::State& state) {
  if (!have_climb(state)) return;
  const std::string text = tryon::read_file_to_string(kClimb);
  for (auto _ : state) {
    tryon::motion::BvhMotion m = tryon::motion::parse_bvh(text, "01_03.bvh");
    benchmark::DoNotOptimize(m.values.data());
  }
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(text.size()));
}
BENCHMARK(BM_parse_bvh_cmu_01_03)->Unit(benchmark::kMillisecond);

void BM_write_bvh_cmu_01_03(benchmark::State& state) {
  if (!have_climb(state)) return;
  const tryon::motion::BvhMotion m = tryon::motion::read_bvh(kClimb);
  for (auto _ : state) {
    std::string text = tryon::motion::bvh_to_string(m);
    benchmark::DoNotOptimize(text.data());
  }
}
BENCHMARK(BM_write_bvh_cmu_01_03)->Unit(benchmark::kMillisecond);

void BM_forward_kinematics_cmu_01_03(benchmark::State& state) {
  if (!have_climb(state)) return;
  const tryon::motion::BvhMotion m = tryon::motion::read_bvh(kClimb);
  for (auto _ : state) {
    tryon::motion::JointTrajectories fk = tryon::motion::forward_kinematics(m);
    benchmark::DoNotOptimize(fk.p_world.data());
  }
}
BENCHMARK(BM_forward_kinematics_cmu_01_03)->Unit(benchmark::kMillisecond);

// Retargeting onto our skeleton with MakeHuman's bind positions (skeleton built once).
void BM_retarget_cmu_01_03(benchmark::State& state) {
  if (!have_climb(state)) return;
  const auto base = tryon::bench::data_dir() / "makehuman/base.obj";
  if (!std::filesystem::exists(base)) {
    state.SkipWithError("makehuman/base.obj not found (set TRYON_DATA_DIR)");
    return;
  }
  const tryon::motion::BvhMotion m = tryon::motion::read_bvh(kClimb);
  const tryon::motion::Skeleton ours = tryon::motion::skeleton_from_makehuman(base);
  const tryon::motion::JointMapping map = tryon::motion::automatic_joint_mapping(m, ours);
  for (auto _ : state) {
    tryon::motion::RetargetedMotion r = tryon::motion::retarget(m, ours, map);
    benchmark::DoNotOptimize(r.q_local.data());
  }
}
BENCHMARK(BM_retarget_cmu_01_03)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
