cmake_minimum_required(VERSION 3.22)
project(tryon VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the geometry kernels are unusably slow in Debug.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(TRYON_BUILD_TESTS "Build the Catch2 test suite" ON)
option(TRYON_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(TRYON_BUILD_PYTHON "Build the Python package (pybind11; skipped with a message when pybind11 is missing)" ON)
# The Python module links the modules' static libraries into a shared object.
if(TRYON_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()
set(TRYON_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Third-party data (MakeHuman, CMU BVH); the TRYON_DATA_DIR environment variable overrides it at run time")

# The fuzz build of tests/fuzz/run_fuzzers.sh: every module compiled by clang
# with libFuzzer's coverage and the address and undefined-behaviour
# sanitizers, and one libFuzzer target per reader (tests/fuzz/fuzz_entries.h).
option(TRYON_FUZZ_TARGETS "Build the modules instrumented for libFuzzer and one fuzz target per reader (clang only)" OFF)
if(TRYON_FUZZ_TARGETS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TRYON_FUZZ_TARGETS needs clang: configure with -DCMAKE_CXX_COMPILER=clang++-14 "
                        "(tests/fuzz/run_fuzzers.sh does)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(TryonDependencies)
include(TryonModule)

add_subdirectory(modules)
add_subdirectory(apps)
include(TryonInstall)

if(TRYON_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TRYON_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(TRYON_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(TRYON_FUZZ_TARGETS)
  add_subdirectory(tests/fuzz/targets fuzz_targets)
endif()
