#pragma once
// Shared by the tests: where the third-party data is, how to run the tryon
// command, scratch folders.
#include "tryon/core/mesh.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace tryon::test {

/// $TRYON_DATA_DIR, else the CMake option TRYON_DATA_DIR (default ../shared/data).
std::filesystem::path data_dir();

/// True when running under CI (CI=true): missing data is then a failure.
bool is_ci();

/// Marks the running test case skipped and prints why; the case then returns.
/// ctest reports it as skipped, not passed: main.cpp exits with
/// kSkipExitCode (ctest's SKIP_RETURN_CODE) when no check failed and at
/// least one case skipped. A case that skips part of its work is reported
/// skipped as a whole.
void skip_test(const std::string& reason);
/// How many times skip_test was called in this process.
int skipped_test_count();
/// ctest's SKIP_RETURN_CODE for tryon_tests (tests/CMakeLists.txt), as for
/// the browser and Python tests.
constexpr int kSkipExitCode = 77;

/// `relative` under data_dir() if it exists. Otherwise: under CI the test
/// fails with a message; elsewhere it skips (skip_test) and returns nullopt.
std::optional<std::filesystem::path> find_data(const std::string& relative);

/// Same for a file outside the data folder (e.g. Debian's assimp-testmodels).
std::optional<std::filesystem::path> find_system_file(const std::filesystem::path& path, const std::string& package);

/// The output folder of `tryon demo --quick`. Under ctest it is made once per
/// run, by the fixture test "fixture: the quick demo" (tests/CMakeLists.txt),
/// for the cases tagged [quick_demo]; a run outside ctest, a folder without
/// its `.complete` marker (a failed or interrupted fixture) or one older than
/// the tryon program makes its own here, once per process. Read it,
/// never write into it: other cases read it at the same time.
const std::filesystem::path& quick_demo_output();

struct CommandResult {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr together
  std::string out;     ///< stdout only
};

/// Runs the tryon program with these arguments (no shell involved in quoting:
/// each argument is passed as is).
CommandResult run_tryon(const std::vector<std::string>& args);

/// A fresh empty folder under the system temporary folder, removed on destruction.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// Parses a JSON file (a failure names the file).
nlohmann::json read_json(const std::filesystem::path& path);

/// Writes `content` to `path` (test fixtures only; not atomic).
void write_text(const std::filesystem::path& path, const std::string& content);

/// The MakeHuman base mesh's `body` group, in metres; nullopt (or a CI failure) if absent.
std::optional<TriangleMesh> makehuman_body();

/// Places the shared MakeHuman garment `name` (e.g. "male_casualsuit01") on
/// base.obj with `tryon mhclo-place --scale scale`, writing `out`; fails the
/// test if the command fails. @pre the makehuman data folder exists.
void place_makehuman_garment(const std::string& name, const std::filesystem::path& out, double scale = 1.0);

/// Fails the test unless `written` has exactly `source`'s faces: the same
/// triangles and groups, and the same polygons with the same texture
/// coordinates (values too), normal slots, materials, smoothing groups,
/// objects and material libraries. Positions are not compared.
/// @pre source.has_polygons()
void require_same_faces(const TriangleMesh& written, const TriangleMesh& source);

}  // namespace tryon::test

/// Skips (returns from) the current test when the data is missing outside CI.
#define TRYON_REQUIRE_DATA(var, relative)             \
  const auto var##_opt = ::tryon::test::find_data(relative); \
  if (!var##_opt) return;                             \
  const std::filesystem::path var = *var##_opt
