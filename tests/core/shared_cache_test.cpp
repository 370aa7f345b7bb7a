#include "support/test_support.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/file_lock.h"
#include "tryon/core/shared_cache.h"

#include <string>

using namespace tryon;
namespace fs = std::filesystem;

TEST_CASE("a file lock excludes every other holder, in this process too, until it is released", "[core][cache]") {
  test::ScratchDir dir;
  const fs::path path = dir / "x.lock";
  {
    const FileLock held(path);
    REQUIRE(FileLock::try_lock(path) == nullptr);  // another open file of the same process
  }
  const auto again = FileLock::try_lock(path);
  REQUIRE(again != nullptr);
  REQUIRE(FileLock::try_lock(path) == nullptr);
  REQUIRE_THROWS_AS(FileLock(dir / "no" / "such" / "x.lock"), IoError);
}

TEST_CASE("cached_in_file makes a value once, reads it back, and makes it again when the file is damaged",
          "[core][cache]") {
  test::ScratchDir dir;
  const fs::path path = dir / "sub" / "value.txt";
  int made = 0;
  const std::function<std::string(const fs::path&)> read = [](const fs::path& p) {
    const std::string s = read_file_to_string(p);
    if (s.rfind("value:", 0) != 0) throw InvalidInput(p.string() + ": damaged");
    return s.substr(6);
  };
  const std::function<std::string()> make = [&] {
    ++made;
    return std::string("forty-two");
  };
  const std::function<void(const fs::path&, const std::string&)> write = [](const fs::path& p, const std::string& v) {
    write_file_atomically(p, "value:" + v);
  };
  REQUIRE(cached_in_file(path, read, make, write) == "forty-two");
  REQUIRE(made == 1);
  REQUIRE(read_file_to_string(path) == "value:forty-two");
  REQUIRE(cached_in_file(path, read, make, write) == "forty-two");
  REQUIRE(made == 1);  // read back
  test::write_text(path, "valu");
  REQUIRE(cached_in_file(path, read, make, write) == "forty-two");
  REQUIRE(made == 2);  // damaged: made again and replaced
  REQUIRE(read_file_to_string(path) == "value:forty-two");
  // No cache (an empty path), or a folder that cannot be made: made here.
  REQUIRE(cached_in_file(fs::path(), read, make, write) == "forty-two");
  test::write_text(dir / "file", "");
  REQUIRE(cached_in_file(dir / "file" / "value.txt", read, make, write) == "forty-two");
  REQUIRE(made == 4);
}
