#pragma once
// Small meshes with known topology, for the validation tests.
#include "tryon/core/mesh.h"
#include "tryon/validate/mesh_report.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

namespace tryon::test {

/// Torus with n x m quads split in triangles: closed, genus 1, outward.
inline TriangleMesh make_torus(int n, int m, double R = 2.0, double r = 0.5) {
  TriangleMesh t;
  t.V.resize(n * m, 3);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double u = 2 * M_PI * i / n, v = 2 * M_PI * j / m;
      t.V.row(i * m + j) << (R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v);
    }
  t.F.resize(2 * n * m, 3);
  int f = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const int a = i * m + j, b = ((i + 1) % n) * m + j, c = ((i + 1) % n) * m + (j + 1) % m,
                d = i * m + (j + 1) % m;
      t.F.row(f++) << a, b, c;
      t.F.row(f++) << a, c, d;
    }
  return t;
}

/// Keeps all faces except those listed (as triangles: the file's polygons go).
inline TriangleMesh without_faces(const TriangleMesh& m, const std::vector<int>& removed) {
  TriangleMesh out = m;
  out.polygons.reset();
  std::vector<char> drop(m.num_faces(), 0);
  for (int f : removed) drop[f] = 1;
  int k = 0;
  for (int f = 0; f < m.num_faces(); ++f)
    if (!drop[f]) out.F.row(k++) = m.F.row(f);
  out.F.conservativeResize(k, 3);
  out.face_group.clear();
  return out;
}

/// Concatenation of two meshes (the second's indices shifted).
inline TriangleMesh concatenate(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh out;
  out.V.resize(a.num_vertices() + b.num_vertices(), 3);
  out.V << a.V, b.V;
  out.F.resize(a.num_faces() + b.num_faces(), 3);
  out.F << a.F, (b.F.array() + a.num_vertices()).matrix();
  return out;
}

/// What every body must be: one closed, 2-manifold, outward, genus-0
/// component without degenerate faces or self-intersections (exact test).
inline void require_valid_closed_body(const TriangleMesh& mesh) {
  const validate::MeshReport r = validate::analyse_mesh(mesh);
  REQUIRE(r.components.size() == 1);
  REQUIRE(r.is_closed());
  REQUIRE(r.is_manifold());
  REQUIRE(r.is_oriented());
  REQUIRE(r.is_outward());
  REQUIRE(r.genus() == 0);
  REQUIRE(r.degenerate_faces.empty());
  REQUIRE(r.self_intersections_checked);
  REQUIRE(r.self_intersections.empty());
}

}  // namespace tryon::test
