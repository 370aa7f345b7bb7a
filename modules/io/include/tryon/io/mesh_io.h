#pragma once
// Mesh files in and out. Our own readers for OBJ (we need its groups), PLY
// (OpenMesh 9 rounds PLY coordinates to single precision), OFF and STL
// (OpenMesh drops faces it cannot add to a manifold half-edge mesh and stops
// on some malformed OFF files): each keeps every face of the file and names
// the file and line (or byte) of what it refuses. glTF, FBX and Collada come
// through Assimp (assimp_reader.h), refused where Assimp drops any part.
#include "tryon/core/mesh.h"

#include <filesystem>
#include <string>
#include <vector>

namespace tryon::io {

struct MeshReadOptions {
  /// Keep only the faces of these groups (OBJ `g` names), vertices compacted in
  /// file order. Empty: keep every face and every vertex.
  std::vector<std::string> groups;
  /// Every coordinate is multiplied by this on load, e.g. 0.1 for MakeHuman's
  /// decimetres to metres. Must be finite and > 0.
  double scale = 1.0;
};

/// Throws InvalidInput unless options.scale is finite and > 0 (every reader calls it).
void check_read_options(const MeshReadOptions& options);

/// What the file held before triangulation and selection.
struct MeshReadInfo {
  int source_vertices = 0;   ///< `v` lines (OBJ) or vertices in the file
  int source_faces = 0;      ///< polygons in the file, before triangulation
  int source_triangles = 0;  ///< triangles after fan triangulation, before selection
  int polygons_triangulated = 0;  ///< faces with more than 3 corners
  /// Group names in order of first appearance, with their polygon counts.
  std::vector<std::pair<std::string, int>> groups;
  /// Line and point primitives of the file, which are not surfaces (Assimp formats).
  int lines_and_points_skipped = 0;
};

/// Reads OBJ, PLY, OFF or STL, or glTF, FBX and Collada through Assimp
/// (assimp_reader.h), by extension, case-insensitive. Groups exist for OBJ
/// (its `g`) and the Assimp formats (one per placed mesh): asking for a group
/// in PLY, OFF or STL is an InvalidInput.
/// Throws IoError (cannot open) or InvalidInput (malformed: the message names
/// the file, the line where there is one, and what is wrong).
TriangleMesh read_mesh(const std::filesystem::path& path, const MeshReadOptions& options = {},
                       MeshReadInfo* info = nullptr);

/// Whether read_mesh reads files of this extension (lower case, no dot).
bool is_readable_mesh_extension(const std::string& extension);

/// Writes OBJ or PLY (by extension) atomically: a temporary file, then rename.
/// Coordinates round-trip exactly: OBJ with shortest round-trip decimals
/// (and its groups), PLY as binary little-endian doubles.
void write_mesh(const std::filesystem::path& path, const TriangleMesh& mesh);

/// The faces of options.groups (every face when empty), as select_groups; an
/// unknown group is an InvalidInput naming `file`. The readers with groups
/// end with it.
TriangleMesh select_read_groups(TriangleMesh mesh, const MeshReadOptions& options, const std::string& file);

/// Lower-case extension without the dot ("obj").
std::string extension_of(const std::filesystem::path& path);

}  // namespace tryon::io
