#pragma once
// The one canonical mesh type of the project: indexed triangles in double
// precision (libigl's V and F), with optional per-face group labels,
// per-vertex normals and the file's own polygons (with texture coordinates,
// normal slots and materials). Every module takes and returns this type;
// CGAL, Embree and OpenMesh see it only through the adapters in this module
// and in io.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace tryon {

/// #V by 3 positions (row major, so a row is a contiguous xyz triple).
using MatrixX3dR = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// #F by 3 vertex indices, counter-clockwise seen from outside.
using MatrixX3iR = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// #UV by 2 texture coordinates (u, v).
using MatrixX2dR = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

/// A name per polygon from a small table (a material, a smoothing group, an
/// object): polygon p has names[of_polygon[p]], or none where that is -1.
struct PolygonLabel {
  std::vector<int> of_polygon;  ///< empty (no polygon has one), or one entry per polygon
  std::vector<std::string> names;
  bool empty() const { return of_polygon.empty(); }
};

/// What a material looks like, where its file says (an OBJ's .mtl: `Kd`,
/// `map_Kd`; a glTF's base colour): for the glb and pictures.
struct MaterialLook {
  bool has_colour = false;
  Eigen::Vector3d colour{0.8, 0.8, 0.8};  ///< sRGB diffuse colour in [0, 1]
  std::string texture;                     ///< the base colour image's path (resolved), or empty
  /// The image's bytes where the file embeds it (glb, FBX; `texture` then
  /// names it, e.g. "avatar.glb *0"), else null. Shared: copies cost nothing.
  std::shared_ptr<const std::string> texture_bytes;
};

/// The faces as the file gave them, kept beside the triangles that geometry
/// uses so that a writer can give them back: polygons of any size (the
/// mesh's F is their fan triangulation, corner 0, k, k+1, polygon after
/// polygon), texture coordinates per corner (so seams stay seams), the
/// file's normal slots per corner (a writer recomputes each slot's normal
/// from the positions, keeping the file's hard edges), and per-polygon
/// materials, smoothing groups and objects. Positions are never here: they
/// are the mesh's V, so every command that moves vertices keeps all this.
struct PolygonFaces {
  std::vector<int> start;   ///< #P+1 offsets: polygon p has corners [start[p], start[p+1])
  std::vector<int> vertex;  ///< per corner: a row of the mesh's V
  std::vector<int> uv;      ///< empty, or per corner: a row of UV, or -1 for none
  MatrixX2dR UV;            ///< texture coordinates
  std::vector<int> normal;  ///< empty, or per corner: a normal slot in [0, normal_slots), or -1
  int normal_slots = 0;     ///< how many normals the file had (OBJ `vn` lines)
  PolygonLabel material;    ///< OBJ `usemtl`
  /// Empty, or one per material.names entry: its colour and texture.
  std::vector<MaterialLook> material_looks;
  PolygonLabel smoothing;   ///< OBJ `s` ("off", "1", ...)
  PolygonLabel object;      ///< OBJ `o`
  /// Material libraries (OBJ `mtllib`) as paths a reader resolved: absolute,
  /// or as written where the file was not found.
  std::vector<std::string> material_libraries;

  int num_polygons() const { return start.empty() ? 0 : static_cast<int>(start.size()) - 1; }
  int num_corners() const { return static_cast<int>(vertex.size()); }
  int corners_of(int p) const { return start[p + 1] - start[p]; }
  bool has_uvs() const { return !uv.empty(); }
  bool has_normals() const { return !normal.empty(); }
  /// Triangles of the fan triangulation: the sum of (corners - 2).
  int num_triangles() const;
};

struct TriangleMesh {
  MatrixX3dR V;  ///< #V by 3 vertex positions, metres, y-up unless stated otherwise
  MatrixX3iR F;  ///< #F by 3 vertex indices, 0-based
  /// Empty, or #F entries: face f belongs to group_names[face_group[f]].
  std::vector<int> face_group;
  std::vector<std::string> group_names;
  /// Empty, or #V by 3 unit vertex normals.
  MatrixX3dR N;
  /// Null, or the polygons F triangulates, with their texture coordinates,
  /// normal slots and materials. Shared and immutable: copies of a mesh whose
  /// positions change (posed frames) share one; an operation that changes
  /// F makes a new one or drops it (and says so).
  std::shared_ptr<const PolygonFaces> polygons;

  int num_vertices() const { return static_cast<int>(V.rows()); }
  int num_faces() const { return static_cast<int>(F.rows()); }
  bool has_groups() const { return !face_group.empty(); }
  bool has_normals() const { return N.rows() > 0; }
  bool has_polygons() const { return polygons != nullptr; }
  bool is_empty() const { return V.rows() == 0 || F.rows() == 0; }
};

/// Checks the invariants of the type: indices in range, finite coordinates,
/// group and normal arrays of the right size. Throws InvalidInput naming the
/// first offending element; `what` names the mesh in the message.
void check_mesh(const TriangleMesh& mesh, const std::string& what = "mesh");

/// The fan triangulation of `polygons` (corner 0, k, k+1 of each polygon, in
/// order): what a mesh's F must be when it carries them.
MatrixX3iR fan_triangulation(const PolygonFaces& polygons);

/// For every face of the fan triangulation, the polygon it belongs to.
std::vector<int> polygon_of_triangle(const PolygonFaces& polygons);

/// How the faces around a vertex weigh in its normal.
enum class NormalWeighting {
  Area,   ///< by face area: the sum of the faces' cross products (libigl's PER_VERTEX_NORMALS_WEIGHTING_TYPE_AREA)
  Angle,  ///< by the face's angle at the vertex (Thuermer and Wuethrich 1998): independent of the triangulation
};

/// Unit vertex normals of the triangles F over V, summed face by face in
/// order (so the result does not depend on the thread count); a vertex no
/// face with area touches gets (0, 0, 0).
MatrixX3dR vertex_normals(const MatrixX3dR& V, const MatrixX3iR& F, NormalWeighting weighting = NormalWeighting::Area);

/// The unit normal of each of the polygons' normal slots, from the positions
/// V: the area-weighted sum of the normals of the triangles with a corner in
/// that slot (so a slot shared across a smooth surface is smooth, and slots
/// the file kept apart stay apart: hard edges). A slot no corner uses, or
/// whose sum vanishes, gets (0, 0, 0).
MatrixX3dR slot_normals(const PolygonFaces& polygons, const MatrixX3dR& V);

/// Axis-aligned bounding box of the vertices (all of them, referenced or not).
/// @pre mesh.num_vertices() > 0
Eigen::AlignedBox3d bounding_box(const TriangleMesh& mesh);

/// A fingerprint of the faces alone, which no reshaping changes: FNV-1a over
/// each face's vertex indices sorted (four little-endian bytes each), the
/// faces sorted (their order and the rotation of their corners do not matter;
/// their triangulation does).
std::uint64_t face_set_fingerprint(const MatrixX3iR& F);

/// Removes vertices no face uses and renumbers the faces (and the polygons'
/// corners); keeps the order of the remaining vertices. Returns old-to-new
/// indices (-1 for removed ones).
std::vector<int> remove_unreferenced_vertices(TriangleMesh& mesh);

/// The faces whose group is one of `groups`, with their vertices compacted
/// (vertex order kept), and the polygons of those faces with the texture
/// coordinates they use (order kept). Throws InvalidInput if a group does not exist.
/// @pre mesh.has_groups()
TriangleMesh select_groups(const TriangleMesh& mesh, const std::vector<std::string>& groups);

/// A unit icosphere subdivided `subdivisions` times: closed, genus 0, outward,
/// 20 * 4^s faces. Used as the built-in mesh and in tests.
TriangleMesh make_icosphere(int subdivisions, double radius = 1.0);

}  // namespace tryon
