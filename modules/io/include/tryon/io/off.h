#pragma once
// Object File Format (Geomview OFF), our own reader: "[ST][C][N]OFF", the
// counts "vertices faces [edges]", one vertex per line (x y z, then any
// normal, colour or texture values, which are skipped), one face per line
// (n i1 ... in, 0-based, then an optional colour); '#' starts a comment.
// Polygons are fan-triangulated. Nothing is dropped or repaired: a face with
// an index out of range, a short line, a count that does not match the data
// or data after the last face is an InvalidInput naming "file:line". Binary
// OFF and four- or n-dimensional variants are refused with that reason.
#include "tryon/io/mesh_io.h"

#include <string_view>

namespace tryon::io {

TriangleMesh parse_off(std::string_view text, const std::string& name, const MeshReadOptions& options = {},
                       MeshReadInfo* info = nullptr);

TriangleMesh read_off(const std::filesystem::path& path, const MeshReadOptions& options = {},
                      MeshReadInfo* info = nullptr);

}  // namespace tryon::io
