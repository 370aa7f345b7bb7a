#pragma once
// Shared by the benchmarks: where the third-party data is.
#include <cstdlib>
#include <filesystem>
#include <string>

namespace tryon::bench {

/// $TRYON_DATA_DIR, else the CMake option TRYON_DATA_DIR (default ../shared/data).
inline std::filesystem::path data_dir() {
  if (const char* env = std::getenv("TRYON_DATA_DIR"); env && *env) return env;
  return TRYON_DEFAULT_DATA_DIR;
}

}  // namespace tryon::bench
