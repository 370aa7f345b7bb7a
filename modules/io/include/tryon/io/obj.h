#pragma once
// Wavefront OBJ, our own reader and writer.
//
// Reader: `v x y z [w | r g b]`, `f` with `v`, `v/vt`, `v//vn`, `v/vt/vn`
// corners, 1-based and negative (relative) indices, polygons of any size fan-
// triangulated (corner 0, k, k+1), `g` groups (faces before the first `g` are
// in group "default"), CRLF line ends, `#` comments. Where the file has more
// than triangles (a polygon of 4 or more corners, `vt` or `vn` references,
// `usemtl`, `mtllib`, `s` or `o`), the mesh keeps its PolygonFaces: the
// polygons, texture coordinates per corner (`vt u [v [w]]`: w is not kept),
// normal slots, materials, smoothing groups, objects and material libraries
// (resolved against the file's folder). `vp`, `l`, `p` and the free-form
// statements are read and ignored (their syntax is not checked). Any other
// statement, a NUL byte, a non-finite or unparsable number, a face with fewer
// than 3 corners or an index (vertex, texture coordinate, normal) out of
// range is an InvalidInput naming "file:line".
#include "tryon/io/mesh_io.h"

#include <iosfwd>
#include <string_view>

namespace tryon::io {

/// Parses OBJ text; `name` is used in error messages ("name:line: ...").
TriangleMesh parse_obj(std::string_view text, const std::string& name, const MeshReadOptions& options = {},
                       MeshReadInfo* info = nullptr);

TriangleMesh read_obj(const std::filesystem::path& path, const MeshReadOptions& options = {},
                      MeshReadInfo* info = nullptr);

/// Writes `v` lines with shortest round-trip decimals, then faces, with a `g`
/// line wherever the face group changes. A mesh with PolygonFaces is written
/// as the file it came from: `mtllib` (relative to `directory`, the folder
/// the file goes to, where the reader resolved the library), `vt` as kept,
/// one `vn` per normal slot recomputed from the positions (slot_normals),
/// and the polygons with their corners' references and their `o`, `g`,
/// `usemtl` and `s` wherever one changes. Reading the written file gives the
/// same mesh again, bit for bit.
void write_obj(std::ostream& out, const TriangleMesh& mesh, const std::filesystem::path& directory = {});

}  // namespace tryon::io
