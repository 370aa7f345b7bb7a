#include "tryon/core/cgal_adapter.h"

#include "tryon/core/errors.h"

#include <CGAL/boost/graph/helpers.h>

#include <vector>

namespace tryon::cgal {

SurfaceMesh to_surface_mesh(const TriangleMesh& mesh) {
  SurfaceMesh sm;
  sm.reserve(mesh.num_vertices(), 3 * mesh.num_faces() / 2, mesh.num_faces());
  std::vector<SurfaceMesh::Vertex_index> vertices;
  vertices.reserve(mesh.num_vertices());
  for (int v = 0; v < mesh.num_vertices(); ++v) vertices.push_back(sm.add_vertex(point(mesh, v)));
  for (int f = 0; f < mesh.num_faces(); ++f) {
    if (mesh.F(f, 0) == mesh.F(f, 1) || mesh.F(f, 1) == mesh.F(f, 2) || mesh.F(f, 2) == mesh.F(f, 0))
      throw TopologyError("face " + std::to_string(f) + " repeats a vertex (" +
                          std::to_string(mesh.F(f, 0)) + ", " + std::to_string(mesh.F(f, 1)) + ", " +
                          std::to_string(mesh.F(f, 2)) + ")");
    const auto face = sm.add_face(vertices[mesh.F(f, 0)], vertices[mesh.F(f, 1)], vertices[mesh.F(f, 2)]);
    if (face == SurfaceMesh::null_face())
      throw TopologyError("face " + std::to_string(f) + " (" + std::to_string(mesh.F(f, 0)) + ", " +
                          std::to_string(mesh.F(f, 1)) + ", " + std::to_string(mesh.F(f, 2)) +
                          ") cannot join a manifold, consistently oriented mesh "
                          "(non-manifold edge or vertex, flipped neighbour, or repeated vertex)");
  }
  return sm;
}

TriangleMesh from_surface_mesh(const SurfaceMesh& sm) {
  TRYON_ASSERT(CGAL::is_triangle_mesh(sm), "from_surface_mesh needs a triangle mesh");
  TriangleMesh mesh;
  mesh.V.resize(static_cast<int>(sm.number_of_vertices()), 3);
  std::vector<int> index(sm.num_vertices(), -1);
  int next = 0;
  for (const auto v : sm.vertices()) {
    const Point& p = sm.point(v);
    mesh.V.row(next) << p.x(), p.y(), p.z();
    index[v.idx()] = next++;
  }
  mesh.F.resize(static_cast<int>(sm.number_of_faces()), 3);
  int f = 0;
  for (const auto face : sm.faces()) {
    int k = 0;
    for (const auto v : CGAL::vertices_around_face(sm.halfedge(face), sm)) mesh.F(f, k++) = index[v.idx()];
    ++f;
  }
  return mesh;
}

}  // namespace tryon::cgal
