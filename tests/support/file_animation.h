#pragma once
// A rigged file's own skinning, computed from Assimp's scene directly (the
// reference the tests hold our skin reader and our glb writer to), per file
// vertex of every skinned mesh, before any welding or unit conversion:
//   v(t) = sum_b w_b G_b(t) offset_b v_mesh / sum_b w_b
// with G_b the bone node's world transform at time t of the file's first
// animation (keys interpolated linearly, rotations by slerp, held outside
// them) and offset_b its inverse bind matrix in mesh space: glTF 2.0's
// section 3.7.3, and FBX's linear skinning with normalised weights.
#include <Eigen/Core>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace tryon::test {

struct FileSkinning {
  std::vector<Eigen::Vector3d> rest;   ///< per file vertex: placed by its mesh's node, times `metres`
  std::vector<Eigen::Vector3d> posed;  ///< per file vertex at the time asked for, times `metres`
  double duration_s = 0;               ///< of the first animation
};

/// Fails the test if the file has no animation or no skinned mesh.
/// `seconds`: animation time (the file's ticks per second applied; 1 tick = 1 s when it gives none).
FileSkinning skin_with_file_animation(const std::filesystem::path& path, double seconds, double metres);

/// Every node's world transform (file units) at animation time `seconds`, by node name.
std::map<std::string, Eigen::Matrix4d> file_node_worlds(const std::filesystem::path& path, double seconds);

/// Names of the bones of the file's skinned meshes (each once, file order).
std::vector<std::string> file_bone_names(const std::filesystem::path& path);

}  // namespace tryon::test
