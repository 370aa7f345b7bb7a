#pragma once
// Tape-measure quantities of a body mesh: horizontal slices and their girth,
// the way the mannequin's parameters are defined.
#include "tryon/core/mesh.h"

namespace tryon::body {

struct HorizontalSlice {
  int num_points = 0;   ///< edge crossings of the plane (one per crossed edge)
  int num_loops = 0;    ///< connected curves of the cross-section
  /// Perimeter of the convex hull of the cross-section (a tape measure
  /// around the section), metres; 0 if the plane misses the mesh.
  double hull_perimeter = 0;
  double min_x = 0, max_x = 0;  ///< x extent of the cross-section
};

/// The cross-section of `mesh` by the plane y = `y` (metres). A vertex exactly
/// on the plane counts as above it. Linear time.
/// @pre check_mesh(mesh) passes; loops are meaningful for a 2-manifold mesh
HorizontalSlice slice_horizontal(const TriangleMesh& mesh, double y);

/// Shorthand: slice_horizontal(mesh, y).hull_perimeter.
double horizontal_girth(const TriangleMesh& mesh, double y);

/// max y - min y over the vertices (the standing height of a body on y = 0).
/// @pre mesh.num_vertices() > 0
double mesh_height(const TriangleMesh& mesh);

}  // namespace tryon::body
