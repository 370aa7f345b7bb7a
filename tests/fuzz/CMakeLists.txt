# The BVH reader's libFuzzer target. libFuzzer comes with clang, so this target
# is built by clang++-14 (whatever compiler builds the rest) through a custom
# command: the reader's sources with -fsanitize=fuzzer,address,undefined.
# ON by default where clang++-14 can link a libFuzzer program (Debian: clang-14
# and libclang-rt-14-dev, installed by .ci/deps). The ctest test `bvh_fuzz`
# runs it for 20 seconds from the seeds in tests/fuzz/seeds/bvh. Every reader's
# target, built with the whole project instrumented, is run by
# tests/fuzz/run_fuzzers.sh (not in the default test run).
find_program(TRYON_CLANGXX_14 NAMES clang++-14)
set(tryon_fuzz_default OFF)
if(TRYON_CLANGXX_14)
  set(probe ${CMAKE_CURRENT_BINARY_DIR}/libfuzzer_probe.cpp)
  file(WRITE ${probe} "#include <cstddef>\n#include <cstdint>\n"
                      "extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
  execute_process(COMMAND ${TRYON_CLANGXX_14} -fsanitize=fuzzer,address ${probe} -o ${CMAKE_CURRENT_BINARY_DIR}/libfuzzer_probe
                  RESULT_VARIABLE probe_rc OUTPUT_QUIET ERROR_QUIET)
  if(probe_rc EQUAL 0)
    set(tryon_fuzz_default ON)
  endif()
endif()
option(TRYON_BUILD_FUZZERS "Build the libFuzzer targets with clang++-14 and run them briefly in ctest"
       ${tryon_fuzz_default})
if(NOT TRYON_BUILD_FUZZERS)
  message(STATUS "Fuzz targets off (needs clang++-14 and libFuzzer: apt-get install -y clang-14 libclang-rt-14-dev)")
  return()
endif()
if(NOT TRYON_CLANGXX_14)
  message(FATAL_ERROR "TRYON_BUILD_FUZZERS is ON but clang++-14 was not found. Install it with:\n"
                      "    apt-get install -y clang-14 libclang-rt-14-dev")
endif()

get_target_property(tryon_eigen_include Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
set(src ${PROJECT_SOURCE_DIR})
set(fuzz_sources
    ${CMAKE_CURRENT_SOURCE_DIR}/bvh_fuzz.cpp
    ${src}/modules/motion/src/bvh.cpp
    ${src}/modules/motion/src/rotation.cpp
    ${src}/modules/motion/src/kinematics.cpp
    ${src}/modules/core/src/errors.cpp
    ${src}/modules/core/src/atomic_file.cpp)
file(GLOB fuzz_headers ${src}/modules/motion/include/tryon/motion/*.h ${src}/modules/core/include/tryon/core/*.h)
set(include_flags)
foreach(dir ${src}/modules/motion/include ${src}/modules/core/include ${tryon_eigen_include})
  list(APPEND include_flags -I${dir})
endforeach()
set(fuzzer ${CMAKE_CURRENT_BINARY_DIR}/bvh_fuzz)
add_custom_command(
  OUTPUT ${fuzzer}
  COMMAND ${TRYON_CLANGXX_14} -std=c++17 -O1 -g -fno-omit-frame-pointer
          -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
          ${include_flags} ${fuzz_sources} -ltbb -o ${fuzzer}
  DEPENDS ${fuzz_sources} ${fuzz_headers}
  COMMENT "Building the BVH fuzz target with clang++-14 (libFuzzer, ASan, UBSan)"
  VERBATIM)
add_custom_target(bvh_fuzz ALL DEPENDS ${fuzzer})

# libFuzzer adds what it finds to the first folder (in the build tree); the seeds stay untouched.
set(work_corpus ${CMAKE_CURRENT_BINARY_DIR}/bvh_corpus)
file(MAKE_DIRECTORY ${work_corpus})
add_test(NAME bvh_fuzz
         COMMAND ${fuzzer} -seed=1 -max_total_time=20 -max_len=4096 -timeout=10 -rss_limit_mb=2048
                 -dict=${CMAKE_CURRENT_SOURCE_DIR}/bvh.dict -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/
                 ${work_corpus} ${CMAKE_CURRENT_SOURCE_DIR}/seeds/bvh)
set_tests_properties(bvh_fuzz PROPERTIES TIMEOUT 120 LABELS fuzz)
