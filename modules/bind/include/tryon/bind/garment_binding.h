#pragma once
// Coat-to-mesh binding (the paper's section 4): each garment vertex is bound
// to its m nearest body triangles and rebuilt on a deformed body by
//   p_i = l1 x1 + l2 x2 + l3 x3 + sqrt(A / A0) d n          (equation 1)
//   p   = sum_i w_i p_i,  w_i = (1 / dist_i) / sum_j (1 / dist_j)
// where (l1, l2, l3) are the barycentric coordinates of p's projection on the
// triangle's plane (negative when it falls outside the triangle), d the
// signed distance along the unit normal n = (x2 - x1) x (x3 - x2) / |.|, A0
// and A the rest and deformed areas, dist_i the true distance from p to the
// closed triangle.
#include "tryon/core/mesh.h"
#include "tryon/spatial/nearest_triangles.h"

#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace tryon::bind {

struct BindOptions {
  /// At most this many triangles per garment vertex (m >= 1).
  int max_triangles = 8;
  /// Keep only triangles whose distance lies in [min_distance, max_distance]
  /// (metres); the nearest triangle is always kept whatever its distance.
  double min_distance = 0.0;
  double max_distance = 0.05;
  spatial::SpatialOptions spatial;
};

/// Throws InvalidInput unless m is in [1, 64], the distances are finite with
/// 0 <= min <= max, and the grid stride is finite and >= 0.
void check_bind_options(const BindOptions& options);

/// A binding configuration file's object, {"m": 8, "min": 0.0, "max": 0.05,
/// "backend": "aabb", "grid_stride": 0.0}, every key optional, over
/// `defaults`; an unknown key, a wrong type or a value out of range is an
/// InvalidInput naming `name` and the key.
BindOptions parse_bind_config(const nlohmann::json& j, const std::string& name, BindOptions defaults = {});

/// One (garment vertex, body triangle) term of the sum.
struct BoundTriangle {
  int face = -1;
  double l1 = 0, l2 = 0, l3 = 0;  ///< barycentrics of the projection
  double d = 0;                   ///< signed normal offset, metres
  double area0 = 0;               ///< rest area A0, square metres
  double weight = 0;              ///< normalised inverse distance
};

/// A binding, built once on the rest pose and applied to every frame.
/// Terms of garment vertex v: terms[offsets[v] .. offsets[v + 1]).
struct GarmentBinding {
  BindOptions options;
  int body_vertices = 0;
  int body_faces = 0;
  std::uint64_t body_rest_checksum = 0;      ///< positions and faces of the rest body
  std::uint64_t body_topology_checksum = 0;  ///< faces only: a deformed body must match it
  MatrixX3iR garment_faces;                  ///< so that deform can write a mesh
  std::vector<int> offsets;                  ///< #garment vertices + 1
  std::vector<BoundTriangle> terms;

  int num_garment_vertices() const { return offsets.empty() ? 0 : static_cast<int>(offsets.size()) - 1; }
};

struct BindReport {
  double build_ms = 0;   ///< spatial index construction
  double query_ms = 0;   ///< nearest-triangle queries and coefficients
  int vertices = 0;
  int terms = 0;
  /// Vertices with no triangle within max_distance: bound to their nearest.
  int fell_back_to_nearest = 0;
  int on_surface = 0;    ///< vertices at distance 0: one triangle, weight 1
  int degenerate_body_faces = 0;  ///< zero-area faces never used
};

/// Binds every garment vertex (parallel over vertices, bit-identical for any
/// thread count). Throws InvalidInput for empty meshes, NaN coordinates,
/// m < 1, min > max or negative distances, or a body with only zero-area faces.
GarmentBinding bind_garment_to_body(const TriangleMesh& body, const TriangleMesh& garment, const BindOptions& options = {},
                                    BindReport* report = nullptr);

/// Rebuilds garment positions on a deformed body (same topology as at
/// binding time), equation 1. Allocates; see GarmentDeformer for a frame
/// loop without allocation. Throws InvalidInput if the body does not match.
MatrixX3dR apply_binding(const GarmentBinding& binding, const TriangleMesh& deformed_body);

/// The frame loop form: per-face normals and areas are computed once per
/// frame for the faces the binding uses, buffers are reused, the garment
/// vertices are evaluated in parallel. Not thread-safe (one per thread).
class GarmentDeformer {
 public:
  /// `F_body`: the body's faces, which must be those the binding was made on
  /// (topology checksum; else InvalidInput).
  GarmentDeformer(const GarmentBinding& binding, const MatrixX3iR& F_body);
  /// @pre V_body.rows() == binding.body_vertices (else InvalidInput).
  /// V_garment is resized only when its size is wrong.
  void deform(const MatrixX3dR& V_body, MatrixX3dR& V_garment);

 private:
  int body_vertices_ = 0;
  std::vector<int> offsets_;
  std::vector<Eigen::Vector3i> used_faces_;     // corners of the faces the terms use
  std::vector<Eigen::Vector3d> scaled_normal_;  // sqrt(A) n per used face, this frame
  // Per term, weight and scale folded in (equation 1 rearranged):
  // p = sum (wl1 x1 + wl2 x2 + wl3 x3 + wc sqrt(A) n), wc = w d / sqrt(A0).
  struct Coefficients {
    int slot;  // index into used_faces_
    double wl1, wl2, wl3, wc;
  };
  std::vector<Coefficients> coefficients_;
};

/// FNV-1a over the bytes of V (and F): the checksums stored in a binding.
std::uint64_t mesh_checksum(const MatrixX3dR* V, const MatrixX3iR& F);

}  // namespace tryon::bind
