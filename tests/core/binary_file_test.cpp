#include "support/test_support.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/binary_file.h"
#include "tryon/core/errors.h"

using namespace tryon;

namespace {
constexpr char kMagic[8] = {'T', 'R', 'Y', 'O', 'N', 'T', 'S', 'T'};
}

TEST_CASE("a binary file reads back what was written and refuses damaged copies", "[core][binary_file]") {
  test::ScratchDir dir;
  const auto path = dir / "x.bin";
  BinaryFileWriter w(kMagic, 3);
  w.put(std::int32_t{-7});
  w.put(0.125);
  w.put_string("left elbow");
  w.write(path);

  BinaryFileReader r(path, kMagic, 3, "test");
  CHECK(r.get<std::int32_t>("a") == -7);
  CHECK(r.get<double>("b") == 0.125);
  CHECK(r.get_string("c") == "left elbow");
  CHECK(r.remaining() == 0);
  CHECK_NOTHROW(r.expect_end());
  CHECK_THROWS_WITH(r.get<std::int32_t>("d"), Catch::Contains("truncated test file") && Catch::Contains("reading d"));

  // Unread payload is an error when the reader expects the end.
  BinaryFileReader partial(path, kMagic, 3, "test");
  partial.get<std::int32_t>("a");
  CHECK_THROWS_WITH(partial.expect_end(), Catch::Contains("trailing bytes after the test data"));

  CHECK_THROWS_WITH(BinaryFileReader(path, kMagic, 4, "test"),
                    Catch::Contains("test format version 3, this tryon reads version 4"));
  // A format whose older versions are still read (the shape model's).
  const std::string written = read_file_to_string(path);
  CHECK(BinaryFileReader(written, "x.bin", kMagic, 1, 3, "test").version() == 3);
  CHECK(BinaryFileReader(written, "x.bin", kMagic, 3, 5, "test").version() == 3);
  CHECK_THROWS_WITH(BinaryFileReader(written, "x.bin", kMagic, 4, 6, "test"),
                    Catch::Contains("test format version 3, this tryon reads version 4 to 6"));
  constexpr char other[8] = {'T', 'R', 'Y', 'O', 'N', 'O', 'T', 'H'};
  CHECK_THROWS_WITH(BinaryFileReader(path, other, 3, "test"), Catch::Contains("not a tryon test file (no TRYONOTH header)"));

  std::string bytes = read_file_to_string(path);
  bytes[14] ^= 1;  // one payload bit
  write_file_atomically(dir / "flipped.bin", bytes);
  CHECK_THROWS_WITH(BinaryFileReader(dir / "flipped.bin", kMagic, 3, "test"), Catch::Contains("checksum mismatch"));
  write_file_atomically(dir / "short.bin", bytes.substr(0, 15));
  CHECK_THROWS_AS(BinaryFileReader(dir / "short.bin", kMagic, 3, "test"), InvalidInput);
  write_file_atomically(dir / "tiny.bin", bytes.substr(0, 10));
  CHECK_THROWS_WITH(BinaryFileReader(dir / "tiny.bin", kMagic, 3, "test"), Catch::Contains("truncated test file"));
}
