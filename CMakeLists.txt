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
set(TRYON_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Third-party data (MakeHuman, CMU BVH); the TRYON_DATA_DIR environment variable overrides it at run time")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(TryonDependencies)
include(TryonModule)

add_subdirectory(modules)
add_subdirectory(apps)

if(TRYON_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TRYON_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
