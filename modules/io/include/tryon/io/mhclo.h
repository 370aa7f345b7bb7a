#pragma once
// MakeHuman's garment fitting files (.mhclo): how MakeHuman places each
// garment vertex on the base mesh. Row k of the `verts` section,
// `a b c w1 w2 w3 d1 d2 d3`, places garment vertex k at
//   p = w1 V[a] + w2 V[b] + w3 V[c] + (s_x d1, s_y d2, s_z d3),
// V being base.obj's vertices (0-based, all groups), and
//   s_axis = |V[i][axis] - V[j][axis]| / ref   from the line `axis_scale i j ref`
// (1 when the line is absent). A row with a single index places the vertex on
// that base vertex.
#include "tryon/core/mesh.h"

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace tryon::io {

struct MhcloFitting {
  std::string source;    ///< the file read (for messages)
  std::string name;
  std::string obj_file;  ///< the garment OBJ named by the file, relative to it
  std::string basemesh;  ///< the base mesh it was made for ("hm08"), empty if the file does not say
  struct Row {
    std::array<int, 3> vertex = {0, 0, 0};
    std::array<double, 3> weight = {1, 0, 0};
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< base-mesh units (decimetres)
    int line = 0;                                      ///< in `source`
  };
  std::vector<Row> rows;  ///< one per garment vertex
  struct AxisScale {
    bool is_given = false;
    int i = 0, j = 0;
    double reference = 1;
    int line = 0;  ///< in `source`
  };
  std::array<AxisScale, 3> scale;  ///< x, y, z
  std::vector<int> delete_verts;   ///< base vertices MakeHuman hides under the garment
};

/// Throws IoError or InvalidInput ("file:line: ..."): malformed rows, vertex
/// indices that are not non-negative integers below 2^31, non-finite weights,
/// offsets or scale references.
MhcloFitting read_mhclo(const std::filesystem::path& path);
/// The same from the file's text (`name` in messages).
MhcloFitting parse_mhclo(std::string_view text, const std::string& name);

/// Vertices of the base meshes .mhclo files name (`basemesh hm08`: MakeHuman's
/// base.obj, 19,158 vertices, helpers included).
int known_basemesh_vertices(const std::string& basemesh);

/// Throws InvalidInput when the fitting names a known base mesh and the base
/// has another vertex count (a proxy mesh, or the body group alone): placing
/// on it would read other vertices and shred the garment.
void check_mhclo_base(const MhcloFitting& fitting, int base_vertices, const std::string& base_name);

/// The same, and, for a known base mesh, that the base has its faces
/// (face_set_fingerprint, which no reshaping changes): another mesh with the
/// same vertex count, or a copy whose faces were changed, is refused too,
/// naming both fingerprints. Vertex positions are not compared, so any
/// reshaped copy (`tryon reshape --base-out`) passes.
void check_mhclo_base(const MhcloFitting& fitting, const TriangleMesh& base, const std::string& base_name);

/// Garment vertex positions on a base mesh (#V_base by 3, base.obj's full
/// vertex list in its own units). Throws InvalidInput naming the .mhclo file
/// and line if a row names a vertex the base does not have, or as
/// check_mhclo_base.
MatrixX3dR place_mhclo_garment(const MhcloFitting& fitting, const MatrixX3dR& V_base);

}  // namespace tryon::io
