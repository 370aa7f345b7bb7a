#include "tryon/validate/repair.h"

#include "tryon/core/cgal_adapter.h"
#include "tryon/core/errors.h"
#include "tryon/validate/mesh_report.h"

#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>

#include <array>
#include <cmath>
#include <map>
#include <unordered_map>

namespace tryon::validate {

namespace PMP = CGAL::Polygon_mesh_processing;

namespace {

struct CellHash {
  std::size_t operator()(const std::array<long long, 3>& c) const {
    return static_cast<std::size_t>(c[0] * 73856093LL ^ c[1] * 19349663LL ^ c[2] * 83492791LL);
  }
};

}  // namespace

int merge_duplicate_vertices(TriangleMesh& mesh, double tolerance) {
  mesh.polygons.reset();  // the faces change: the file's polygons no longer describe them
  if (!(tolerance >= 0) || !std::isfinite(tolerance))
    throw InvalidInput("merge tolerance must be finite and >= 0");
  check_mesh(mesh);
  const int nv = mesh.num_vertices();
  std::vector<int> representative(nv);
  int merged = 0;
  if (tolerance == 0) {
    std::map<std::array<double, 3>, int> first;
    for (int v = 0; v < nv; ++v) {
      const auto [it, inserted] = first.emplace(std::array<double, 3>{mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2)}, v);
      representative[v] = it->second;
      merged += inserted ? 0 : 1;
    }
  } else {
    // Grid of cell size `tolerance`: a vertex within tolerance of a kept one
    // is in one of the 27 cells around it.
    std::unordered_map<std::array<long long, 3>, std::vector<int>, CellHash> cells;
    const double t2 = tolerance * tolerance;
    for (int v = 0; v < nv; ++v) {
      std::array<long long, 3> c;
      for (int k = 0; k < 3; ++k) c[k] = static_cast<long long>(std::floor(mesh.V(v, k) / tolerance));
      int found = -1;
      for (long long dx = -1; dx <= 1 && found < 0; ++dx)
        for (long long dy = -1; dy <= 1 && found < 0; ++dy)
          for (long long dz = -1; dz <= 1 && found < 0; ++dz) {
            const auto it = cells.find({c[0] + dx, c[1] + dy, c[2] + dz});
            if (it == cells.end()) continue;
            for (int w : it->second)
              if ((mesh.V.row(w) - mesh.V.row(v)).squaredNorm() <= t2) {
                found = w;
                break;
              }
          }
      if (found >= 0) {
        representative[v] = found;
        ++merged;
      } else {
        representative[v] = v;
        cells[c].push_back(v);
      }
    }
  }
  // Renumber faces, drop those that collapsed.
  MatrixX3iR F(mesh.num_faces(), 3);
  std::vector<int> groups;
  int kept = 0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const int a = representative[mesh.F(f, 0)], b = representative[mesh.F(f, 1)], c = representative[mesh.F(f, 2)];
    if (a == b || b == c || c == a) continue;
    F.row(kept) << a, b, c;
    if (mesh.has_groups()) groups.push_back(mesh.face_group[f]);
    ++kept;
  }
  mesh.F = F.topRows(kept);
  if (mesh.has_groups()) mesh.face_group = std::move(groups);
  remove_unreferenced_vertices(mesh);
  return merged;
}

OrientationResult orient_outward(TriangleMesh& mesh) {
  check_mesh(mesh);
  mesh.polygons.reset();
  OrientationResult result;
  std::vector<cgal::Point> points;
  points.reserve(mesh.num_vertices());
  for (int v = 0; v < mesh.num_vertices(); ++v) points.push_back(cgal::point(mesh, v));
  std::vector<std::array<std::size_t, 3>> polygons(mesh.num_faces());
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) polygons[f][k] = static_cast<std::size_t>(mesh.F(f, k));
  const std::size_t before = points.size();
  result.was_consistent = PMP::orient_polygon_soup(points, polygons);
  // orient_polygon_soup may also report "not consistent" when it only had to
  // duplicate points; either way the soup is now consistently oriented.
  result.vertices_duplicated = static_cast<int>(points.size() - before);
  if (result.vertices_duplicated > 0) {
    mesh.V.conservativeResize(static_cast<int>(points.size()), 3);
    for (std::size_t v = before; v < points.size(); ++v)
      mesh.V.row(static_cast<int>(v)) << points[v].x(), points[v].y(), points[v].z();
    mesh.N.resize(0, 3);
  }
  TRYON_ASSERT(polygons.size() == static_cast<std::size_t>(mesh.num_faces()),
               "orient_polygon_soup changed the number of faces");
  for (int f = 0; f < mesh.num_faces(); ++f) {
    bool changed = false;
    for (int k = 0; k < 3; ++k) changed |= mesh.F(f, k) != static_cast<int>(polygons[f][k]);
    if (changed) result.was_consistent = false;
    for (int k = 0; k < 3; ++k) mesh.F(f, k) = static_cast<int>(polygons[f][k]);
  }
  // Closed components with negative volume are inside out: reverse them.
  MeshAnalysisOptions quick;
  quick.check_self_intersections = false;
  const MeshReport report = analyse_mesh(mesh, quick);
  std::vector<char> reverse(report.components.size(), 0);
  for (std::size_t c = 0; c < report.components.size(); ++c) {
    const ComponentReport& comp = report.components[c];
    if (comp.is_closed && comp.is_oriented && comp.signed_volume < 0) {
      reverse[c] = 1;
      ++result.components_reversed;
    }
  }
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (reverse[report.face_component[f]]) std::swap(mesh.F(f, 1), mesh.F(f, 2));
  return result;
}

HoleFillingResult fill_holes(TriangleMesh& mesh) {
  check_mesh(mesh);
  cgal::SurfaceMesh sm = cgal::to_surface_mesh(mesh);
  HoleFillingResult result;
  using Halfedge = cgal::SurfaceMesh::Halfedge_index;
  using Face = cgal::SurfaceMesh::Face_index;
  using Vertex = cgal::SurfaceMesh::Vertex_index;

  // One border halfedge per hole, collected before any filling.
  std::vector<Halfedge> holes;
  std::vector<char> seen(sm.num_halfedges(), 0);
  for (const Halfedge h : sm.halfedges()) {
    if (!sm.is_border(h) || seen[h.idx()]) continue;
    for (const Halfedge g : CGAL::halfedges_around_face(h, sm)) seen[g.idx()] = 1;
    holes.push_back(h);
  }
  result.holes_found = static_cast<int>(holes.size());
  const int original_faces = mesh.num_faces();
  std::vector<int> new_face_group;
  for (const Halfedge h : holes) {
    const Face neighbour = sm.face(sm.opposite(h));
    std::vector<Face> faces;
    std::vector<Vertex> vertices;
    PMP::triangulate_refine_and_fair_hole(sm, h, std::back_inserter(faces), std::back_inserter(vertices));
    if (faces.empty()) continue;
    ++result.holes_filled;
    result.faces_added += static_cast<int>(faces.size());
    result.vertices_added += static_cast<int>(vertices.size());
    if (mesh.has_groups())
      new_face_group.insert(new_face_group.end(), faces.size(), mesh.face_group[neighbour.idx()]);
  }
  std::vector<int> groups = mesh.face_group;
  std::vector<std::string> names = mesh.group_names;
  mesh = cgal::from_surface_mesh(sm);
  mesh.group_names = std::move(names);
  if (!groups.empty()) {
    // Surface_mesh appends new faces in creation order, and faces were only added.
    TRYON_ASSERT(mesh.num_faces() == original_faces + result.faces_added, "hole filling removed faces");
    groups.insert(groups.end(), new_face_group.begin(), new_face_group.end());
    mesh.face_group = std::move(groups);
  }
  return result;
}

}  // namespace tryon::validate
