#pragma once
// Repairs done by well-kept library code where one exists (CGAL PMP), with
// thin wrappers that keep our mesh type and say what they changed. Each
// changes the triangles, so each drops the file's polygons (mesh.polygons:
// quads, texture coordinates, materials); the caller says so.
#include "tryon/core/mesh.h"

namespace tryon::validate {

/// Merges vertices at identical positions (or within `tolerance`, Euclidean),
/// keeping the first; removes faces that become degenerate (repeated vertex)
/// and vertices no face uses. Returns the number of vertices merged away.
int merge_duplicate_vertices(TriangleMesh& mesh, double tolerance = 0.0);

struct OrientationResult {
  bool was_consistent = true;   ///< no face needed flipping to agree with its neighbours
  int vertices_duplicated = 0;  ///< added where no consistent orientation exists otherwise
  int components_reversed = 0;  ///< closed components turned from inward to outward
};

/// Makes face orientations consistent within each component (CGAL
/// orient_polygon_soup, which duplicates vertices where a consistent
/// orientation needs it, e.g. on a Moebius strip or a non-manifold vertex)
/// and turns every closed component outward (positive signed volume).
/// Face groups are kept; vertex normals are dropped if vertices were added.
OrientationResult orient_outward(TriangleMesh& mesh);

struct HoleFillingResult {
  int holes_found = 0;
  int holes_filled = 0;
  int vertices_added = 0;
  int faces_added = 0;
};

/// Fills every boundary loop with CGAL's triangulate_refine_and_fair_hole
/// (Liepa 2003: minimal-area triangulation, refinement to the surrounding
/// density, fairing). New faces get the group of a neighbouring face.
/// @pre the mesh is manifold and oriented (else TopologyError)
HoleFillingResult fill_holes(TriangleMesh& mesh);

}  // namespace tryon::validate
