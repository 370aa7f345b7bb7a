#pragma once
// The one canonical mesh type of the project: indexed triangles in double
// precision (libigl's V and F), with optional per-face group labels and
// per-vertex normals. Every module takes and returns this type; CGAL, Embree
// and OpenMesh see it only through the adapters in this module and in io.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

namespace tryon {

/// #V by 3 positions (row major, so a row is a contiguous xyz triple).
using MatrixX3dR = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// #F by 3 vertex indices, counter-clockwise seen from outside.
using MatrixX3iR = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct TriangleMesh {
  MatrixX3dR V;  ///< #V by 3 vertex positions, metres, y-up unless stated otherwise
  MatrixX3iR F;  ///< #F by 3 vertex indices, 0-based
  /// Empty, or #F entries: face f belongs to group_names[face_group[f]].
  std::vector<int> face_group;
  std::vector<std::string> group_names;
  /// Empty, or #V by 3 unit vertex normals.
  MatrixX3dR N;

  int num_vertices() const { return static_cast<int>(V.rows()); }
  int num_faces() const { return static_cast<int>(F.rows()); }
  bool has_groups() const { return !face_group.empty(); }
  bool has_normals() const { return N.rows() > 0; }
  bool is_empty() const { return V.rows() == 0 || F.rows() == 0; }
};

/// Checks the invariants of the type: indices in range, finite coordinates,
/// group and normal arrays of the right size. Throws InvalidInput naming the
/// first offending element; `what` names the mesh in the message.
void check_mesh(const TriangleMesh& mesh, const std::string& what = "mesh");

/// Axis-aligned bounding box of the vertices (all of them, referenced or not).
/// @pre mesh.num_vertices() > 0
Eigen::AlignedBox3d bounding_box(const TriangleMesh& mesh);

/// A fingerprint of the faces alone, which no reshaping changes: FNV-1a over
/// each face's vertex indices sorted (four little-endian bytes each), the
/// faces sorted (their order and the rotation of their corners do not matter;
/// their triangulation does).
std::uint64_t face_set_fingerprint(const MatrixX3iR& F);

/// Removes vertices no face uses and renumbers the faces; keeps the order of
/// the remaining vertices. Returns old-to-new indices (-1 for removed ones).
std::vector<int> remove_unreferenced_vertices(TriangleMesh& mesh);

/// The faces whose group is one of `groups`, with their vertices compacted
/// (vertex order kept). Throws InvalidInput if a group does not exist.
/// @pre mesh.has_groups()
TriangleMesh select_groups(const TriangleMesh& mesh, const std::vector<std::string>& groups);

/// A unit icosphere subdivided `subdivisions` times: closed, genus 0, outward,
/// 20 * 4^s faces. Used as the built-in mesh and in tests.
TriangleMesh make_icosphere(int subdivisions, double radius = 1.0);

}  // namespace tryon
