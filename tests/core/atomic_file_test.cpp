#include "support/test_support.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"

#include <fstream>
#include <ostream>

using namespace tryon;
namespace fs = std::filesystem;

namespace {
int count_files(const fs::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}
}  // namespace

TEST_CASE("atomic write replaces the file only when complete", "[core][io]") {
  test::ScratchDir dir;
  const fs::path target = dir / "out.txt";
  write_file_atomically(target, [](std::ostream& out) { out << "first"; });
  REQUIRE(read_file_to_string(target) == "first");

  // A writer that fails half-way leaves the old content and no temporary.
  REQUIRE_THROWS_AS(write_file_atomically(target,
                                          [](std::ostream& out) {
                                            out << "partial";
                                            throw InvalidInput("stop");
                                          }),
                    InvalidInput);
  REQUIRE(read_file_to_string(target) == "first");
  REQUIRE(count_files(dir.path()) == 1);

  // A missing folder is an IoError naming the path; nothing is created.
  REQUIRE_THROWS_WITH(write_file_atomically(dir / "missing/out.txt", [](std::ostream&) {}),
                      Catch::Contains("missing"));
  REQUIRE(count_files(dir.path()) == 1);
}

TEST_CASE("read_file_to_string names the missing file", "[core][io]") {
  REQUIRE_THROWS_AS(read_file_to_string("/nonexistent/x.obj"), IoError);
  REQUIRE_THROWS_WITH(read_file_to_string("/nonexistent/x.obj"), Catch::Contains("/nonexistent/x.obj"));
}
