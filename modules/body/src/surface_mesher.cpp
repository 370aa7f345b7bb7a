#include "surface_mesher.h"

#include "tryon/core/cgal_adapter.h"
#include "tryon/core/errors.h"

#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_map>

namespace tryon::body::internal {

namespace {

using Eigen::Vector3d;

// The 12 even permutations of (0, 1, 2, 3).
const std::array<std::array<int, 4>, 12>& even_permutations() {
  static const std::array<std::array<int, 4>, 12> perms = [] {
    std::array<std::array<int, 4>, 12> out{};
    std::array<int, 4> p = {0, 1, 2, 3};
    int n = 0;
    do {
      int inversions = 0;
      for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j) inversions += p[i] > p[j];
      if (inversions % 2 == 0) out[n++] = p;
    } while (std::next_permutation(p.begin(), p.end()));
    return out;
  }();
  return perms;
}

// Kuhn subdivision of the unit cube into 6 positively oriented tetrahedra;
// corners are numbered by bits (x = 1, y = 2, z = 4).
const std::array<std::array<int, 4>, 6>& kuhn_tetrahedra() {
  static const std::array<std::array<int, 4>, 6> tets = [] {
    std::array<std::array<int, 4>, 6> out{};
    std::array<int, 3> axes = {0, 1, 2};
    int n = 0;
    do {
      std::array<int, 4> t = {0, 1 << axes[0], (1 << axes[0]) | (1 << axes[1]), 7};
      auto corner = [](int c) { return Vector3d(c & 1, (c >> 1) & 1, (c >> 2) & 1); };
      const double det = (corner(t[1]) - corner(t[0]))
                             .cross(corner(t[2]) - corner(t[0]))
                             .dot(corner(t[3]) - corner(t[0]));
      if (det < 0) std::swap(t[2], t[3]);
      out[n++] = t;
    } while (std::next_permutation(axes.begin(), axes.end()));
    return out;
  }();
  return tets;
}

}  // namespace

TriangleMesh marching_tetrahedra(const ScalarField& field, const Eigen::AlignedBox3d& box, double h) {
  TRYON_ASSERT(h > 0, "marching_tetrahedra: grid spacing must be positive");
  const Vector3d size = box.sizes();
  const int nx = static_cast<int>(std::ceil(size.x() / h)) + 1;
  const int ny = static_cast<int>(std::ceil(size.y() / h)) + 1;
  const int nz = static_cast<int>(std::ceil(size.z() / h)) + 1;
  TRYON_ASSERT(static_cast<double>(nx) * ny * nz < 4.0e8, "marching_tetrahedra: grid too large");
  const Vector3d origin = box.min();
  auto grid_point = [&](int i, int j, int k) { return Vector3d(origin.x() + i * h, origin.y() + j * h, origin.z() + k * h); };
  auto index = [&](int i, int j, int k) { return static_cast<std::int64_t>(i) + nx * (static_cast<std::int64_t>(j) + static_cast<std::int64_t>(ny) * k); };

  std::vector<float> values(static_cast<std::size_t>(nx) * ny * nz);
  const double min_abs = 1e-3 * h;
  tbb::parallel_for(0, nz, [&](int k) {
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        double v = field(grid_point(i, j, k));
        if (std::abs(v) < min_abs) v = v < 0 ? -min_abs : min_abs;
        values[index(i, j, k)] = static_cast<float>(v);
      }
  });

  TriangleMesh out;
  std::vector<Vector3d> points;
  std::vector<std::array<int, 3>> faces;
  std::unordered_map<std::uint64_t, int> edge_vertex;
  auto vertex_on_edge = [&](std::int64_t a, std::int64_t b, const Vector3d& pa, const Vector3d& pb) {
    const std::int64_t lo = std::min(a, b), hi = std::max(a, b);
    const std::uint64_t key = static_cast<std::uint64_t>(lo) * 0x100000000ull + static_cast<std::uint64_t>(hi);
    auto it = edge_vertex.find(key);
    if (it != edge_vertex.end()) return it->second;
    const double va = values[a], vb = values[b];
    const double t = va / (va - vb);
    points.push_back(pa + t * (pb - pa));
    const int id = static_cast<int>(points.size()) - 1;
    edge_vertex.emplace(key, id);
    return id;
  };

  const auto& tets = kuhn_tetrahedra();
  const auto& perms = even_permutations();
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        std::array<std::int64_t, 8> id{};
        int negatives = 0;
        for (int c = 0; c < 8; ++c) {
          id[c] = index(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
          negatives += values[id[c]] < 0;
        }
        if (negatives == 0 || negatives == 8) continue;
        std::array<Vector3d, 8> pos;
        for (int c = 0; c < 8; ++c) pos[c] = grid_point(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
        for (const auto& t : tets) {
          std::array<bool, 4> neg{};
          int n = 0;
          for (int q = 0; q < 4; ++q) n += (neg[q] = values[id[t[q]]] < 0);
          if (n == 0 || n == 4) continue;
          auto e = [&](int q0, int q1) { return vertex_on_edge(id[t[q0]], id[t[q1]], pos[t[q0]], pos[t[q1]]); };
          for (const auto& p : perms) {
            if (n == 1 && neg[p[0]]) {  // one inside: normal away from it
              faces.push_back({e(p[0], p[1]), e(p[0], p[2]), e(p[0], p[3])});
              break;
            }
            if (n == 3 && !neg[p[0]]) {  // one outside: normal toward it
              faces.push_back({e(p[0], p[1]), e(p[0], p[3]), e(p[0], p[2])});
              break;
            }
            if (n == 2 && neg[p[0]] && neg[p[1]]) {
              const int ac = e(p[0], p[2]), ad = e(p[0], p[3]), bd = e(p[1], p[3]), bc = e(p[1], p[2]);
              faces.push_back({ac, ad, bd});
              faces.push_back({ac, bd, bc});
              break;
            }
          }
        }
      }
  out.V.resize(static_cast<Eigen::Index>(points.size()), 3);
  for (std::size_t v = 0; v < points.size(); ++v) out.V.row(static_cast<Eigen::Index>(v)) = points[v].transpose();
  out.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int c = 0; c < 3; ++c) out.F(static_cast<Eigen::Index>(f), c) = faces[f][c];
  return out;
}

TriangleMesh cut_by_plane(const TriangleMesh& mesh, const Vector3d& a, double b) {
  const int nv = mesh.num_vertices();
  std::vector<double> d(nv);
  for (int attempt = 0;; ++attempt) {
    bool near = false;
    for (int v = 0; v < nv; ++v) {
      d[v] = a.dot(mesh.V.row(v).transpose()) + b;
      near = near || std::abs(d[v]) < 1e-9;
    }
    if (!near) break;
    TRYON_ASSERT(attempt < 10, "cut_by_plane: cannot move the plane off the vertices");
    b += 1e-7;
  }
  std::vector<Vector3d> points;
  std::vector<int> old_to_new(nv, -1);
  for (int v = 0; v < nv; ++v)
    if (d[v] < 0) {
      old_to_new[v] = static_cast<int>(points.size());
      points.push_back(mesh.V.row(v).transpose());
    }
  std::unordered_map<std::uint64_t, int> edge_vertex;
  auto on_edge = [&](int p, int q) {
    const std::uint64_t key = static_cast<std::uint64_t>(std::min(p, q)) * 0x100000000ull + static_cast<std::uint64_t>(std::max(p, q));
    auto it = edge_vertex.find(key);
    if (it != edge_vertex.end()) return it->second;
    const double t = d[p] / (d[p] - d[q]);
    points.push_back(mesh.V.row(p).transpose() + t * (mesh.V.row(q) - mesh.V.row(p)).transpose());
    const int id = static_cast<int>(points.size()) - 1;
    edge_vertex.emplace(key, id);
    return id;
  };
  std::vector<std::array<int, 3>> faces;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    std::array<int, 3> v = {mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2)};
    const int inside = (d[v[0]] < 0) + (d[v[1]] < 0) + (d[v[2]] < 0);
    if (inside == 0) continue;
    if (inside == 3) {
      faces.push_back({old_to_new[v[0]], old_to_new[v[1]], old_to_new[v[2]]});
      continue;
    }
    // Rotate (keeping orientation) so that v[0] is the odd one out.
    const bool lone_inside = inside == 1;
    while ((d[v[0]] < 0) != lone_inside || (d[v[1]] < 0) == lone_inside || (d[v[2]] < 0) == lone_inside)
      std::rotate(v.begin(), v.begin() + 1, v.end());
    if (lone_inside) {
      faces.push_back({old_to_new[v[0]], on_edge(v[0], v[1]), on_edge(v[2], v[0])});
    } else {  // v[0] outside, v[1] and v[2] inside
      const int e01 = on_edge(v[0], v[1]), e20 = on_edge(v[2], v[0]);
      faces.push_back({e01, old_to_new[v[1]], old_to_new[v[2]]});
      faces.push_back({e01, old_to_new[v[2]], e20});
    }
  }
  TriangleMesh out;
  out.V.resize(static_cast<Eigen::Index>(points.size()), 3);
  for (std::size_t v = 0; v < points.size(); ++v) out.V.row(static_cast<Eigen::Index>(v)) = points[v].transpose();
  out.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int c = 0; c < 3; ++c) out.F(static_cast<Eigen::Index>(f), c) = faces[f][c];
  remove_unreferenced_vertices(out);
  return out;
}

TriangleMesh largest_component(const TriangleMesh& mesh) {
  const int nv = mesh.num_vertices();
  std::vector<int> parent(nv);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int c = 1; c < 3; ++c) {
      const int r0 = find(mesh.F(f, 0)), r1 = find(mesh.F(f, c));
      if (r0 != r1) parent[std::max(r0, r1)] = std::min(r0, r1);
    }
  std::vector<int> count(nv, 0);
  for (int f = 0; f < mesh.num_faces(); ++f) ++count[find(mesh.F(f, 0))];
  const int best = static_cast<int>(std::max_element(count.begin(), count.end()) - count.begin());
  TriangleMesh out;
  out.V = mesh.V;
  std::vector<int> keep;
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (find(mesh.F(f, 0)) == best) keep.push_back(f);
  out.F.resize(static_cast<Eigen::Index>(keep.size()), 3);
  for (std::size_t i = 0; i < keep.size(); ++i) out.F.row(static_cast<Eigen::Index>(i)) = mesh.F.row(keep[i]);
  remove_unreferenced_vertices(out);
  return out;
}

double surface_area(const TriangleMesh& mesh) {
  double area = 0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Vector3d p0 = mesh.V.row(mesh.F(f, 0)), p1 = mesh.V.row(mesh.F(f, 1)), p2 = mesh.V.row(mesh.F(f, 2));
    area += 0.5 * (p1 - p0).cross(p2 - p0).norm();
  }
  return area;
}

std::vector<bool> boundary_vertices(const TriangleMesh& mesh) {
  std::unordered_map<std::uint64_t, int> edge_count;
  edge_count.reserve(static_cast<std::size_t>(mesh.num_faces()) * 3);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int p = mesh.F(f, c), q = mesh.F(f, (c + 1) % 3);
      ++edge_count[static_cast<std::uint64_t>(std::min(p, q)) * 0x100000000ull + static_cast<std::uint64_t>(std::max(p, q))];
    }
  std::vector<bool> on_boundary(mesh.num_vertices(), false);
  for (const auto& [key, n] : edge_count)
    if (n == 1) {
      on_boundary[static_cast<std::size_t>(key >> 32)] = true;
      on_boundary[static_cast<std::size_t>(key & 0xffffffffull)] = true;
    }
  return on_boundary;
}

namespace {

// Splits edges, longest first, at their midpoints until the mesh has at least
// `target_faces` faces: an interior edge split adds two faces, a boundary edge
// split one. Splitting at the midpoint leaves the surface unchanged (the new
// vertex is on the old edge), so no fold or intersection can appear; each
// batch splits edges that share no face.
void split_longest_edges(TriangleMesh& mesh, int target_faces) {
  while (mesh.num_faces() < target_faces) {
    struct Edge {
      int a, b;
      double length;
    };
    std::unordered_map<std::uint64_t, std::array<int, 2>> edge_faces;
    for (int f = 0; f < mesh.num_faces(); ++f)
      for (int c = 0; c < 3; ++c) {
        const int p = mesh.F(f, c), q = mesh.F(f, (c + 1) % 3);
        const std::uint64_t key = static_cast<std::uint64_t>(std::min(p, q)) * 0x100000000ull + static_cast<std::uint64_t>(std::max(p, q));
        auto it = edge_faces.find(key);
        if (it == edge_faces.end())
          edge_faces.emplace(key, std::array<int, 2>{f, -1});
        else
          it->second[1] = f;
      }
    std::vector<std::pair<std::uint64_t, double>> edges;
    edges.reserve(edge_faces.size());
    for (const auto& [key, faces] : edge_faces) {
      const int a = static_cast<int>(key >> 32), b = static_cast<int>(key & 0xffffffffull);
      edges.emplace_back(key, (mesh.V.row(a) - mesh.V.row(b)).norm());
    }
    std::sort(edges.begin(), edges.end(), [](const auto& x, const auto& y) {
      return x.second > y.second || (x.second == y.second && x.first < y.first);
    });
    std::vector<bool> face_used(mesh.num_faces(), false);
    std::vector<std::array<int, 3>> new_faces;
    std::vector<Eigen::Vector3d> new_points;
    int faces_now = mesh.num_faces();
    const int nv = mesh.num_vertices();
    for (const auto& [key, length] : edges) {
      if (faces_now >= target_faces) break;
      const std::array<int, 2> fs = edge_faces[key];
      if (face_used[fs[0]] || (fs[1] >= 0 && face_used[fs[1]])) continue;
      const int a = static_cast<int>(key >> 32), b = static_cast<int>(key & 0xffffffffull);
      const int m = nv + static_cast<int>(new_points.size());
      new_points.push_back(0.5 * (mesh.V.row(a) + mesh.V.row(b)).transpose());
      for (const int f : fs) {
        if (f < 0) continue;
        face_used[f] = true;
        // Rotate the face so that it reads (p, q, r) with {p, q} = {a, b}.
        std::array<int, 3> v = {mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2)};
        while (!((v[0] == a && v[1] == b) || (v[0] == b && v[1] == a))) std::rotate(v.begin(), v.begin() + 1, v.end());
        new_faces.push_back({v[0], m, v[2]});
        new_faces.push_back({m, v[1], v[2]});
        ++faces_now;
      }
    }
    TRYON_ASSERT(!new_points.empty(), "split_longest_edges: no edge to split");
    std::vector<std::array<int, 3>> faces;
    for (int f = 0; f < mesh.num_faces(); ++f)
      if (!face_used[f]) faces.push_back({mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2)});
    faces.insert(faces.end(), new_faces.begin(), new_faces.end());
    mesh.V.conservativeResize(nv + static_cast<int>(new_points.size()), 3);
    for (std::size_t i = 0; i < new_points.size(); ++i) mesh.V.row(nv + static_cast<int>(i)) = new_points[i].transpose();
    mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
    for (std::size_t f = 0; f < faces.size(); ++f)
      for (int c = 0; c < 3; ++c) mesh.F(static_cast<Eigen::Index>(f), c) = faces[f][c];
  }
}

}  // namespace

TriangleMesh remesh_to_face_count(const TriangleMesh& mesh, int target_faces,
                                  const std::function<void(TriangleMesh&, const std::vector<bool>&)>& project) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  TRYON_ASSERT(target_faces > 0, "remesh_to_face_count: target must be positive");
  // Remesh to a little below the target (isotropic remeshing leaves edges
  // somewhat shorter than asked: 1.1 x the equilateral estimate, aiming at
  // 96%), remeshing again with longer edges while above it; then split the
  // longest edges up to the exact count.
  const double aim = 0.96 * target_faces;
  const double area = surface_area(mesh);
  double length = 1.1 * std::sqrt(4.0 * area / (std::sqrt(3.0) * aim));
  TriangleMesh current = mesh;
  for (int pass = 0; pass < 6; ++pass) {
    cgal::SurfaceMesh sm = cgal::to_surface_mesh(current);
    PMP::isotropic_remeshing(faces(sm), length, sm, CGAL::parameters::number_of_iterations(pass == 0 ? 3 : 2));
    current = cgal::from_surface_mesh(sm);
    project(current, boundary_vertices(current));
    if (current.num_faces() <= target_faces) break;
    length *= 1.05 * std::sqrt(static_cast<double>(current.num_faces()) / aim);
  }
  TRYON_ASSERT(current.num_faces() <= target_faces, "remesh_to_face_count: cannot get below the target");
  split_longest_edges(current, target_faces);
  return current;
}

}  // namespace tryon::body::internal
