// Every input the fuzzers found (tests/fuzz/regressions/<entry>/), run through
// its entry in the default test run: each must now be refused with a
// tryon::Error or read, and nothing else (fuzz_entries.h). Also the seeds, so
// a reader change that breaks one of them is seen without a fuzzer.
#include "support/test_support.h"

#include "fuzz/fuzz_entries.h"
#include "tryon/core/atomic_file.h"

using namespace tryon;
namespace fs = std::filesystem;

namespace {

int run_folder(const fs::path& folder) {
  int files = 0;
  for (const fuzz::Entry& e : fuzz::entries()) {
    const fs::path dir = folder / e.name;
    if (!fs::is_directory(dir)) continue;
    for (const auto& file : fs::directory_iterator(dir)) {
      if (!file.is_regular_file()) continue;
      INFO(e.name << ": " << file.path());
      REQUIRE_NOTHROW(e.run(read_file_to_string(file.path())));
      ++files;
    }
  }
  return files;
}

}  // namespace

TEST_CASE("every input the fuzzers found is refused or read, and nothing worse", "[fuzz][io]") {
  REQUIRE(run_folder(fs::path(TRYON_SOURCE_DIR) / "tests" / "fuzz" / "regressions") >= 10);
}

TEST_CASE("every fuzz seed runs through its entry", "[fuzz][io]") {
  REQUIRE(run_folder(fs::path(TRYON_SOURCE_DIR) / "tests" / "fuzz" / "seeds") >= 16);
}

TEST_CASE("every reader has a fuzz entry with seeds", "[fuzz][io]") {
  for (const fuzz::Entry& e : fuzz::entries()) {
    INFO(e.name);
    const fs::path dir = fs::path(TRYON_SOURCE_DIR) / "tests" / "fuzz" / "seeds" / e.name;
    REQUIRE(fs::is_directory(dir));
    REQUIRE_FALSE(fs::is_empty(dir));
  }
}
