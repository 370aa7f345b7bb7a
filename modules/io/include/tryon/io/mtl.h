#pragma once
// Wavefront material libraries (.mtl), read for what a material looks like:
// `newmtl name`, `Kd r g b` (the diffuse colour, sRGB) and `map_Kd [options]
// file` (its texture; the last word is the file, resolved against the
// library's folder). Every other statement is read and ignored. A `Kd`
// that is not three finite numbers in [0, 1], or a statement before the
// first `newmtl` that sets one, is an InvalidInput naming "file:line".
#include "tryon/core/mesh.h"

#include <filesystem>
#include <map>
#include <string>
#include <string_view>

namespace tryon::io {

/// The looks of the library's materials by name; `name` is used in messages
/// and `folder` resolves texture paths.
std::map<std::string, MaterialLook> parse_mtl(std::string_view text, const std::string& name,
                                              const std::filesystem::path& folder);

std::map<std::string, MaterialLook> read_mtl(const std::filesystem::path& path);

}  // namespace tryon::io
