#include "tryon/io/mtl.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"

#include "resolve_path.h"
#include "text_scan.h"

#include <cmath>

namespace tryon::io {

using internal::next_token;
using internal::quoted;
using internal::trim;

std::map<std::string, MaterialLook> parse_mtl(std::string_view text, const std::string& name,
                                              const std::filesystem::path& folder) {
  std::map<std::string, MaterialLook> looks;
  MaterialLook* current = nullptr;
  internal::LineCursor lines(text);
  const auto fail = [&](const std::string& what) {
    throw InvalidInput(name + ":" + std::to_string(lines.number()) + ": " + what);
  };
  std::string_view line;
  while (lines.next_content(line, '#')) {
    std::string_view rest = line;
    const std::string_view keyword = next_token(rest);
    if (keyword == "newmtl") {
      const std::string_view material = trim(rest);
      if (material.empty()) fail("newmtl names no material");
      current = &looks[std::string(material)];
    } else if (keyword == "Kd" || keyword == "map_Kd") {
      if (!current) fail(std::string(keyword) + " before the first newmtl");
      if (keyword == "map_Kd") {
        // Options (-s u v w, -bm 1 ...) come first; the file is the last word.
        std::string_view file;
        for (std::string_view t = next_token(rest); !t.empty(); t = next_token(rest)) file = t;
        if (file.empty()) fail("map_Kd names no file");
        current->texture = internal::resolved_beside(file, folder);
        continue;
      }
      for (int k = 0; k < 3; ++k) {
        const std::string_view t = next_token(rest);
        double value = 0;
        if (t.empty() || !internal::parse_number(t, value))
          fail("Kd needs three numbers" + (t.empty() ? std::string() : ", got " + quoted(t)));
        if (!std::isfinite(value) || value < 0 || value > 1)
          fail("Kd value " + quoted(t) + " is not in [0, 1]");
        current->colour[k] = value;
      }
      current->has_colour = true;
    }
  }
  return looks;
}

std::map<std::string, MaterialLook> read_mtl(const std::filesystem::path& path) {
  return parse_mtl(read_file_to_string(path), path.string(), path.parent_path());
}

}  // namespace tryon::io
