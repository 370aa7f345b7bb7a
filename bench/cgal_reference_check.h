#pragma once
// The plain CGAL check of one frame that issue 25 compares the frame loop
// with (animate_bench, continuous_bench): what a user would write with CGAL
// alone, one thread. An AABB tree of the body, do_intersect per garment
// triangle, Side_of_triangle_mesh per garment vertex. It decides less than
// the verifier (ray parity, not the winding number; no contact rule; no
// lists of pairs or vertices) and is timed only for the ratio.
#include "tryon/core/cgal_adapter.h"
#include "tryon/core/mesh.h"

#include <CGAL/Side_of_triangle_mesh.h>

namespace tryon::bench {

/// True when no garment triangle meets the body and no garment vertex is
/// inside it or on it.
inline bool cgal_reference_is_clean(const TriangleMesh& body, const TriangleMesh& garment) {
  const cgal::SurfaceMesh sm = cgal::to_surface_mesh(body);
  cgal::FaceTree tree;
  cgal::build_face_tree(tree, body);
  bool clean = true;
  for (int g = 0; g < garment.num_faces(); ++g)
    if (tree.do_intersect(cgal::triangle(garment, g))) clean = false;
  const CGAL::Side_of_triangle_mesh<cgal::SurfaceMesh, cgal::Kernel> side(sm);
  for (int v = 0; v < garment.num_vertices(); ++v)
    if (side(cgal::point(garment, v)) != CGAL::ON_UNBOUNDED_SIDE) clean = false;
  return clean;
}

}  // namespace tryon::bench
