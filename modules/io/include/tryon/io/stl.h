#pragma once
// STL (stereolithography), our own reader, ASCII and binary. A binary file is
// recognised by its size (84 + 50 x facet count bytes: its header may begin
// with "solid" too); otherwise the text must start with "solid". ASCII files
// may hold several solids. Every facet becomes one triangle, in file order:
// none is dropped, also not when it is degenerate or makes an edge
// non-manifold (validate reports those). Corners at the same position (exact
// equality) become one vertex, so the triangles are connected. Errors name
// "file:line" (ASCII) or the facet and byte (binary).
#include "tryon/io/mesh_io.h"

#include <string_view>

namespace tryon::io {

TriangleMesh parse_stl(std::string_view data, const std::string& name, const MeshReadOptions& options = {},
                       MeshReadInfo* info = nullptr);

TriangleMesh read_stl(const std::filesystem::path& path, const MeshReadOptions& options = {},
                      MeshReadInfo* info = nullptr);

}  // namespace tryon::io
