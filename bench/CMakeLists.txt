# Google Benchmark programs, one per concept. Results as JSON:
#   build/bench/<name> --benchmark_out=<name>.json --benchmark_out_format=json
# Data paths come from TRYON_DATA_DIR (environment) or the CMake option.
function(tryon_benchmark name)
  cmake_parse_arguments(B "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_DEPS} benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE TRYON_DEFAULT_DATA_DIR="${TRYON_DATA_DIR}")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  tryon_warnings(${name})
endfunction()

tryon_benchmark(mesh_io_bench SOURCES mesh_io_bench.cpp DEPS tryon::io)
tryon_benchmark(verify_bench SOURCES verify_bench.cpp DEPS tryon::io tryon::verify TBB::tbb)
tryon_benchmark(continuous_bench SOURCES continuous_bench.cpp DEPS tryon::io tryon::verify TBB::tbb CGAL::CGAL)
tryon_benchmark(bvh_bench SOURCES bvh_bench.cpp DEPS tryon::motion)
tryon_benchmark(bind_bench SOURCES bind_bench.cpp DEPS tryon::io tryon::bind TBB::tbb)
tryon_benchmark(refit_bench SOURCES refit_bench.cpp DEPS tryon::io tryon::body tryon::refit tryon::reshape tryon::validate TBB::tbb)
# The sweep of reshaped MakeHuman bodies is shared with the tests (tests/support/makehuman_sweep.h).
target_include_directories(refit_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
tryon_benchmark(render_bench SOURCES render_bench.cpp DEPS tryon::body tryon::render tryon::report TBB::tbb)
tryon_benchmark(bone_heat_bench SOURCES bone_heat_bench.cpp DEPS tryon::io tryon::rig TBB::tbb)
tryon_benchmark(skinning_bench SOURCES skinning_bench.cpp DEPS tryon::io tryon::rig TBB::tbb)
tryon_benchmark(embed_skeleton_bench SOURCES embed_skeleton_bench.cpp DEPS tryon::io tryon::body tryon::rig)
tryon_benchmark(animate_bench SOURCES animate_bench.cpp DEPS tryon::body tryon::bind tryon::rig tryon::verify TBB::tbb CGAL::CGAL)
tryon_benchmark(reshape_bench SOURCES reshape_bench.cpp DEPS tryon::reshape)
tryon_benchmark(batch_bench SOURCES batch_bench.cpp DEPS tryon::batch tryon::io)
target_compile_definitions(batch_bench PRIVATE TRYON_CLI_PATH="$<TARGET_FILE:tryon>"
                                               TRYON_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(batch_bench tryon)
