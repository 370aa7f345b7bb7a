# Every dependency comes from a Debian 12 package. A missing one stops the
# configuration with the package to install, instead of a CMake backtrace.

function(tryon_require found_var what debian_package)
  if(NOT ${found_var})
    message(FATAL_ERROR
      "${what} was not found. Install it with:\n"
      "    apt-get install -y ${debian_package}\n"
      "(or run: bash .ci/deps, which installs every package the project needs)")
  endif()
endfunction()

# CGAL ships Find modules (FindEigen3, FindOpenMesh) that shadow the packages'
# own configs, so Eigen is asked for in config mode before CGAL is loaded (and
# OpenMesh would be too: no module uses it since the OFF and STL readers are
# ours).
find_package(Eigen3 3.3 QUIET NO_MODULE)
tryon_require(Eigen3_FOUND "Eigen 3.3+" libeigen3-dev)

find_package(TBB QUIET CONFIG)
tryon_require(TBB_FOUND "oneTBB" libtbb-dev)

find_package(CGAL 5.5 QUIET CONFIG)
tryon_require(CGAL_FOUND "CGAL 5.5+" libcgal-dev)

find_package(embree 3 QUIET CONFIG)
tryon_require(embree_FOUND "Embree 3" libembree-dev)

find_package(nlohmann_json 3.10 QUIET CONFIG)
tryon_require(nlohmann_json_FOUND "nlohmann-json" nlohmann-json3-dev)

find_package(CLI11 2 QUIET CONFIG)
tryon_require(CLI11_FOUND "CLI11" libcli11-dev)

# viewer.bin (report.html's 3D view) is zlib-compressed; libpng needs zlib too.
find_package(ZLIB QUIET)
tryon_require(ZLIB_FOUND "zlib" zlib1g-dev)

find_package(PNG 1.6 QUIET)
tryon_require(PNG_FOUND "libpng 1.6" libpng-dev)

# Debian ships TinyGLTF as a shared library with a CMake config (README.Debian).
find_package(TinyGLTF 2.7 QUIET CONFIG)
tryon_require(TinyGLTF_FOUND "TinyGLTF 2.7+" libtinygltf-dev)

# SHA-256 checksums of the inputs (reports, batch job ids).
find_package(OpenSSL 3 QUIET COMPONENTS Crypto)
tryon_require(OpenSSL_FOUND "OpenSSL 3 (libcrypto)" libssl-dev)

# YAML batch manifests (libyaml's event parser, for the line of every value).
find_path(YAML_INCLUDE_DIR yaml.h)
find_library(YAML_LIBRARY yaml)
if(YAML_INCLUDE_DIR AND YAML_LIBRARY)
  set(YAML_FOUND TRUE)
endif()
tryon_require(YAML_FOUND "libyaml" libyaml-dev)

# glTF 2.0, FBX and Collada meshes (io's Assimp reader).
find_package(assimp 5 QUIET CONFIG)
tryon_require(assimp_FOUND "Assimp 5" libassimp-dev)
# Debian's libdraco, which libassimp needs, exports its own copy of TinyGLTF
# (another version's). Assimp's CMake target puts libdraco on our programs'
# link lines, where it came before libtinygltf, so the glb code called
# draco's TinyGLTF functions on our TinyGLTF types (a re-read glb with an
# image crashed in ~Model). Linked as the bare libassimp.so, draco is only
# libassimp's own dependency, searched after every library a program needs
# itself (the dynamic linker's breadth-first order), libtinygltf included.
find_library(TRYON_ASSIMP_LIBRARY NAMES assimp)
get_target_property(TRYON_ASSIMP_INCLUDES assimp::assimp INTERFACE_INCLUDE_DIRECTORIES)
add_library(tryon_assimp INTERFACE)
# io links it privately, so a static tryon::io's users link it too.
set_target_properties(tryon_assimp PROPERTIES EXPORT_NAME assimp_library)
install(TARGETS tryon_assimp EXPORT tryonTargets)
target_link_libraries(tryon_assimp INTERFACE ${TRYON_ASSIMP_LIBRARY})
target_include_directories(tryon_assimp INTERFACE ${TRYON_ASSIMP_INCLUDES})

if(TRYON_BUILD_TESTS)
  find_package(Catch2 2 QUIET CONFIG)
  tryon_require(Catch2_FOUND "Catch2 v2" catch2)
endif()
if(TRYON_BUILD_BENCHMARKS)
  find_package(benchmark QUIET CONFIG)
  tryon_require(benchmark_FOUND "Google Benchmark" libbenchmark-dev)
endif()
