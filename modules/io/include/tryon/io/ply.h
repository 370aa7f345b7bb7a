#pragma once
// Stanford PLY, our own reader and writer. OpenMesh 9 (Debian 12) reads and
// writes PLY coordinates through single precision, which breaks the exact
// round trip we promise, so PLY is handled here in double precision.
//
// Reader: ascii, binary_little_endian and binary_big_endian; any scalar type
// for x, y, z (char ... double); the face list `vertex_indices` or
// `vertex_index` with any count and index type; polygons fan-triangulated
// and kept (TriangleMesh::polygons) where one has more than 3 corners or the
// face element has MeshLab's per-corner `texcoord` list (u v per corner);
// other elements and properties skipped. Errors name "file:line" in the
// header and in ASCII data, and the element and byte offset in binary data.
// Writer: binary little endian, `double` coordinates, `int` indices; a mesh
// with polygons is written as its polygons, with their texture coordinates
// as a `double` `texcoord` list. PLY has no groups, materials or normal
// slots: those are OBJ's alone.
#include "tryon/io/mesh_io.h"

#include <iosfwd>
#include <string_view>

namespace tryon::io {

TriangleMesh parse_ply(std::string_view data, const std::string& name, const MeshReadOptions& options = {},
                       MeshReadInfo* info = nullptr);

TriangleMesh read_ply(const std::filesystem::path& path, const MeshReadOptions& options = {},
                      MeshReadInfo* info = nullptr);

void write_ply(std::ostream& out, const TriangleMesh& mesh);

}  // namespace tryon::io
