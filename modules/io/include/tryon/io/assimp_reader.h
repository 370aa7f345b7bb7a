#pragma once
// glTF 2.0 (.gltf, .glb), FBX (.fbx) and Collada (.dae, zipped .zae) meshes, read with
// Assimp (Debian's libassimp-dev), a well-kept library for formats whose
// readers we do not write ourselves (OBJ and PLY stay ours: exact error
// lines, double precision).
//
// What the mesh holds: every triangle or polygon of every mesh of the scene,
// placed by its nodes' transforms (a mesh used by two nodes twice), one
// group per placed mesh (the node's name, or the mesh's, made unique).
// Vertices the file splits at seams (glTF and FBX give each corner its own
// vertex) are welded by exact position within a placed mesh, so the surface
// is connected as the artist made it; their texture coordinates (the first
// set, per corner), normal slots (the file's vertices) and materials (by
// name) are kept as the mesh's PolygonFaces, so an OBJ written from it has
// them. Units: metres: glTF's own; FBX's UnitScaleFactor (centimetres per
// unit; 1, the centimetre, where absent) applied; Collada's <unit> (Assimp
// applies it). Axes as the file has them (Assimp turns Collada's Z_UP to y
// up; FBX's axis settings are not applied). Lines and points are not
// surfaces: counted in MeshReadInfo::lines_and_points_skipped. Errors
// (Assimp's own messages, a warning of Assimp's that it dropped part of the
// file, an incomplete scene, no triangles, a non-finite coordinate) are
// InvalidInput naming the file and, where one is at fault, the mesh and
// vertex. Skeletons, skin weights and animations are not read yet.
#include "tryon/io/mesh_io.h"

namespace tryon::io {

/// Whether `extension` (lower case, no dot) is one read_assimp reads.
bool is_assimp_extension(const std::string& extension);

TriangleMesh read_assimp(const std::filesystem::path& path, const MeshReadOptions& options = {},
                         MeshReadInfo* info = nullptr);

}  // namespace tryon::io
