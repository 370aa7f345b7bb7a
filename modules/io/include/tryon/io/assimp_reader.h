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
// applies it). Axes: ours, y up, +z front, +x side: glTF's own; Collada's
// Z_UP turned by Assimp; FBX's UpAxis, FrontAxis and CoordAxis applied by us
// (a left-handed FBX is refused). Lines and points are not
// surfaces: counted in MeshReadInfo::lines_and_points_skipped. Errors
// (Assimp's own messages, a warning of Assimp's that it dropped part of the
// file, an incomplete scene, no triangles, a non-finite coordinate) are
// InvalidInput naming the file and, where one is at fault, the mesh and
// vertex. Skeletons and skin weights are read on request (MeshSkin);
// animations are not read.
#include "tryon/io/mesh_io.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tryon::io {

/// A joint of a rigged file's skeleton: a node that is a bone of a skinned
/// mesh, or a node between such bones (so that the joints form one tree).
struct SkinJoint {
  std::string name;  ///< the node's name (unique among the joints)
  int parent = -1;   ///< index into MeshSkin::joints, parents first; -1 for the one root
  /// The joint's frame at the bind pose, in the frame of the mesh read (metres):
  /// for a bone, the placed mesh's node transform times the inverse of its
  /// inverse bind matrix; for a node between bones, its transform in the file.
  /// Rigid: a scale on joint frames changes nothing they move (skinning uses
  /// posed * bind^-1), so only the rotation's orthonormal polar factor is kept.
  Eigen::Isometry3d bind = Eigen::Isometry3d::Identity();
  bool is_bone = false;  ///< false: a node between bones, which moves no vertex itself
};

/// The skeleton and skin weights of a rigged file, on the vertices of the mesh
/// read (after welding and group selection). A vertex welded from file
/// vertices with different weights gets their mean. A mesh without bones that
/// hangs below a joint's node moves rigidly with that joint (weight 1), as the
/// formats say; a vertex of a mesh that is neither is refused (InvalidInput
/// naming the mesh), as are weights that are negative or not finite, a vertex
/// of a skinned mesh without weights, two meshes that disagree on a bone's bind
/// pose, and a bind matrix that is not a rotation times a uniform scale.
struct MeshSkin {
  std::vector<SkinJoint> joints;  ///< empty: the file has no skin
  /// #V by k: per vertex the joints that move it, strongest first (ties: lower
  /// index first), -1 in the unused slots after the used ones; and their
  /// weights, > 0 and summing to 1 (0 in unused slots).
  Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> joint;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> weight;
  int renormalised_vertices = 0;  ///< vertices whose file weights summed to 1 +- 1e-3 not
  int averaged_vertices = 0;      ///< welded vertices whose file copies had different weights
  int rigid_vertices = 0;         ///< vertices of meshes without bones, bound to their node's joint

  bool empty() const { return joints.empty(); }
  int num_joints() const { return static_cast<int>(joints.size()); }
  /// Index of the joint with this name, -1 if none.
  int find(const std::string& name) const;
};

/// Whether `extension` (lower case, no dot) is one read_assimp reads.
bool is_assimp_extension(const std::string& extension);

/// The mesh (as read_mesh gives it); with `skin`, also the file's skeleton and
/// weights on its vertices (skin->empty() when the file has none).
TriangleMesh read_assimp(const std::filesystem::path& path, const MeshReadOptions& options = {},
                         MeshReadInfo* info = nullptr, MeshSkin* skin = nullptr);

}  // namespace tryon::io
