// Reading the MakeHuman base mesh (1.7 MB OBJ): target well under 100 ms.
#include "bench_support.h"

#include "tryon/io/mesh_io.h"

#include <benchmark/benchmark.h>

namespace {

void BM_read_makehuman_base_obj(benchmark::State& state) {
  const auto path = tryon::bench::data_dir() / "makehuman/base.obj";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("makehuman/base.obj not found (set TRYON_DATA_DIR)");
    return;
  }
  tryon::io::MeshReadOptions options;
  if (state.range(0) == 1) options.groups = {"body"};
  for (auto _ : state) {
    tryon::TriangleMesh mesh = tryon::io::read_mesh(path, options);
    benchmark::DoNotOptimize(mesh.V.data());
  }
  state.SetLabel(state.range(0) == 1 ? "group body" : "all groups");
}
BENCHMARK(BM_read_makehuman_base_obj)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
