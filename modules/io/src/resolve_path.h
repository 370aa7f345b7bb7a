#pragma once
// A file a mesh file refers to (a material library, a texture), found the
// way viewers find it: beside the referring file.
#include <filesystem>
#include <string>
#include <string_view>

namespace tryon::io::internal {

/// `written` resolved against `folder`: the absolute, normalised path where
/// that file exists, else `written` as it is (so that nothing is lost).
inline std::string resolved_beside(std::string_view written, const std::filesystem::path& folder) {
  const std::filesystem::path candidate = folder / std::string(written);
  std::error_code ec;
  if (std::filesystem::is_regular_file(candidate, ec))
    return std::filesystem::absolute(candidate, ec).lexically_normal().string();
  return std::string(written);
}

}  // namespace tryon::io::internal
