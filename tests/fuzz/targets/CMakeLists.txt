# One libFuzzer target per entry of tests/fuzz/fuzz_entries.h, in the fuzz
# build (TRYON_FUZZ_TARGETS, clang): fuzz_<entry>. tests/fuzz/run_fuzzers.sh
# configures, builds and runs them.
set(fuzz_dir ${PROJECT_SOURCE_DIR}/tests/fuzz)
add_library(tryon_fuzz_entries STATIC ${fuzz_dir}/fuzz_entries.cpp)
target_include_directories(tryon_fuzz_entries PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(tryon_fuzz_entries PUBLIC
  tryon::io tryon::motion tryon::bind tryon::rig tryon::reshape tryon::pipeline tryon::batch nlohmann_json::nlohmann_json)

set(TRYON_FUZZ_ENTRIES obj ply off stl mtl mhclo bvh json skeleton pipeline_config bind_config mapping
    measure_definition manifest_json manifest_yaml binding skin_weights shape_model)
foreach(entry ${TRYON_FUZZ_ENTRIES})
  add_executable(fuzz_${entry} ${fuzz_dir}/fuzz_target.cpp)
  target_compile_definitions(fuzz_${entry} PRIVATE TRYON_FUZZ_ENTRY="${entry}")
  target_link_libraries(fuzz_${entry} PRIVATE tryon_fuzz_entries)
  target_link_options(fuzz_${entry} PRIVATE -fsanitize=fuzzer)
endforeach()
