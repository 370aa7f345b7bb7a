// One libFuzzer target per reader: this file compiled with
// -DTRYON_FUZZ_ENTRY="<entry name>" (tests/fuzz/CMakeLists.txt, fuzz build
// of tests/fuzz/run_fuzzers.sh). What an entry checks: fuzz_entries.h.
#include "fuzz/fuzz_entries.h"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const tryon::fuzz::Entry& entry = tryon::fuzz::entry(TRYON_FUZZ_ENTRY);
  entry.run(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
