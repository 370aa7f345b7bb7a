#include "tryon/validate/mesh_report.h"

#include <nlohmann/json.hpp>

#include "tryon/core/errors.h"
#include "tryon/core/geometry.h"
#include "tryon/validate/intersections.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>

namespace tryon::validate {

namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// One use of an undirected edge by a face: the face runs from `from` to `to`.
struct EdgeUse {
  int lo, hi;  // the edge, lo < hi
  int face;
  int from, to;
  bool operator<(const EdgeUse& o) const {
    return lo != o.lo ? lo < o.lo : hi != o.hi ? hi < o.hi : face < o.face;
  }
};

bool has_repeated_index(const TriangleMesh& mesh, int f) {
  return mesh.F(f, 0) == mesh.F(f, 1) || mesh.F(f, 1) == mesh.F(f, 2) || mesh.F(f, 2) == mesh.F(f, 0);
}

int corner_of(const TriangleMesh& mesh, int f, int v) {
  for (int k = 0; k < 3; ++k)
    if (mesh.F(f, k) == v) return 3 * f + k;
  TRYON_ASSERT(false, "vertex not in face");
}

// Boundary edges chained into vertex cycles. A walk follows the faces'
// direction where it can and any unused boundary edge at a vertex otherwise,
// so inconsistent orientation or pinched boundaries still give closed cycles.
std::vector<std::vector<int>> chain_boundary_loops(const std::vector<std::array<int, 2>>& boundary, int nv) {
  std::vector<std::vector<int>> incident(nv);
  for (std::size_t e = 0; e < boundary.size(); ++e) {
    incident[boundary[e][0]].push_back(static_cast<int>(e));
    incident[boundary[e][1]].push_back(static_cast<int>(e));
  }
  std::vector<char> used(boundary.size(), 0);
  std::vector<std::vector<int>> loops;
  for (std::size_t start = 0; start < boundary.size(); ++start) {
    if (used[start]) continue;
    used[start] = 1;
    std::vector<int> loop = {boundary[start][0]};
    int current = boundary[start][1];
    while (current != loop.front()) {
      loop.push_back(current);
      int next_edge = -1;
      // Prefer an edge leaving `current` in the faces' direction.
      for (int e : incident[current])
        if (!used[e] && boundary[e][0] == current) {
          next_edge = e;
          break;
        }
      if (next_edge < 0)
        for (int e : incident[current])
          if (!used[e]) {
            next_edge = e;
            break;
          }
      if (next_edge < 0) break;  // open chain (cannot happen for edge-count reasons, kept safe)
      used[next_edge] = 1;
      current = boundary[next_edge][0] == current ? boundary[next_edge][1] : boundary[next_edge][0];
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

}  // namespace

bool MeshReport::is_closed() const {
  return !components.empty() &&
         std::all_of(components.begin(), components.end(), [](const ComponentReport& c) { return c.is_closed; });
}
bool MeshReport::is_manifold() const { return non_manifold_edges.empty() && non_manifold_vertices.empty(); }
bool MeshReport::is_oriented() const { return inconsistent_edges.empty() && is_orientable; }
bool MeshReport::is_outward() const {
  return !components.empty() &&
         std::all_of(components.begin(), components.end(), [](const ComponentReport& c) { return c.is_outward; });
}
int MeshReport::genus() const {
  int total = 0;
  for (const ComponentReport& c : components) {
    if (c.genus < 0) return -1;
    total += c.genus;
  }
  return components.empty() ? -1 : total;
}

MeshReport analyse_mesh(const TriangleMesh& mesh, const MeshAnalysisOptions& options) {
  check_mesh(mesh);
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  MeshReport report;
  report.num_vertices = nv;
  report.num_faces = nf;

  // Degenerate and duplicate faces.
  for (int f = 0; f < nf; ++f)
    if (is_degenerate_face(mesh, f)) report.degenerate_faces.push_back(f);
  {
    std::vector<std::pair<std::array<int, 3>, int>> keys(nf);
    for (int f = 0; f < nf; ++f) {
      std::array<int, 3> k = {mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2)};
      std::sort(k.begin(), k.end());
      keys[f] = {k, f};
    }
    std::sort(keys.begin(), keys.end());
    for (int i = 1; i < nf; ++i) {
      int j = i - 1;
      while (j > 0 && keys[j - 1].first == keys[i].first) --j;  // pair with the first of the run
      if (keys[j].first == keys[i].first) report.duplicate_faces.push_back({keys[j].second, keys[i].second});
    }
    std::sort(report.duplicate_faces.begin(), report.duplicate_faces.end());
  }

  // Edge uses. Faces with a repeated index have no well-defined edges; they
  // are reported as degenerate and left out of the topology.
  std::vector<EdgeUse> uses;
  uses.reserve(3 * static_cast<std::size_t>(nf));
  std::vector<char> referenced(nv, 0);
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) referenced[mesh.F(f, k)] = 1;
    if (has_repeated_index(mesh, f)) continue;
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      uses.push_back({std::min(a, b), std::max(a, b), f, a, b});
    }
  }
  std::sort(uses.begin(), uses.end());
  report.num_unreferenced_vertices = static_cast<int>(std::count(referenced.begin(), referenced.end(), 0));

  UnionFind vertex_sets(nv);
  for (int f = 0; f < nf; ++f) {
    vertex_sets.unite(mesh.F(f, 0), mesh.F(f, 1));
    vertex_sets.unite(mesh.F(f, 1), mesh.F(f, 2));
  }
  UnionFind corner_sets(3 * nf);
  // Face adjacency through manifold edges, with "same direction" flags, for
  // the orientability search.
  std::vector<std::vector<std::pair<int, bool>>> face_neighbours(nf);
  std::vector<std::array<int, 2>> boundary;  // directed as in their face
  std::vector<char> on_non_manifold_edge(nv, 0);
  std::vector<int> edge_root;  // vertex root of each edge, for per-component counts
  std::vector<int> boundary_root, non_manifold_root, inconsistent_root;

  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    while (j < uses.size() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi) ++j;
    const int count = static_cast<int>(j - i);
    const int root = vertex_sets.find(uses[i].lo);
    edge_root.push_back(root);
    if (count == 1) {
      boundary.push_back({uses[i].from, uses[i].to});
      boundary_root.push_back(root);
    } else if (count == 2) {
      const EdgeUse &u = uses[i], &w = uses[i + 1];
      const bool same_direction = u.from == w.from;
      if (same_direction) {
        report.inconsistent_edges.push_back({u.lo, u.hi});
        inconsistent_root.push_back(root);
      }
      face_neighbours[u.face].push_back({w.face, same_direction});
      face_neighbours[w.face].push_back({u.face, same_direction});
      corner_sets.unite(corner_of(mesh, u.face, u.lo), corner_of(mesh, w.face, u.lo));
      corner_sets.unite(corner_of(mesh, u.face, u.hi), corner_of(mesh, w.face, u.hi));
    } else {
      report.non_manifold_edges.push_back({uses[i].lo, uses[i].hi});
      non_manifold_root.push_back(root);
      on_non_manifold_edge[uses[i].lo] = on_non_manifold_edge[uses[i].hi] = 1;
    }
    i = j;
  }
  report.num_edges = static_cast<int>(edge_root.size());

  // Non-manifold vertices: more than one fan of faces around the vertex
  // (vertices on non-manifold edges are already reported through the edges).
  {
    std::vector<int> fans(nv, 0);
    std::vector<int> first_root(nv, -1);
    std::vector<char> counted_second(nv, 0);
    for (int f = 0; f < nf; ++f) {
      if (has_repeated_index(mesh, f)) continue;
      for (int k = 0; k < 3; ++k) {
        const int v = mesh.F(f, k);
        const int r = corner_sets.find(3 * f + k);
        if (first_root[v] < 0) {
          first_root[v] = r;
          fans[v] = 1;
        } else if (r != first_root[v] && !counted_second[v]) {
          counted_second[v] = 1;
          fans[v] = 2;
        }
      }
    }
    for (int v = 0; v < nv; ++v)
      if (fans[v] > 1 && !on_non_manifold_edge[v]) report.non_manifold_vertices.push_back(v);
  }

  // Orientability: propagate a flip flag through manifold edges.
  {
    std::vector<signed char> flip(nf, -1);
    for (int seed = 0; seed < nf && report.is_orientable; ++seed) {
      if (flip[seed] >= 0) continue;
      flip[seed] = 0;
      std::queue<int> queue;
      queue.push(seed);
      while (!queue.empty() && report.is_orientable) {
        const int f = queue.front();
        queue.pop();
        for (const auto& [g, same] : face_neighbours[f]) {
          const signed char want = static_cast<signed char>(flip[f] ^ (same ? 1 : 0));
          if (flip[g] < 0) {
            flip[g] = want;
            queue.push(g);
          } else if (flip[g] != want) {
            report.is_orientable = false;
            break;
          }
        }
      }
    }
  }

  report.boundary_loops = chain_boundary_loops(boundary, nv);

  // Components, ordered by their first face.
  std::vector<int> component_of_root(nv, -1);
  for (int f = 0; f < nf; ++f) {
    const int root = vertex_sets.find(mesh.F(f, 0));
    if (component_of_root[root] < 0) {
      component_of_root[root] = static_cast<int>(report.components.size());
      report.components.emplace_back();
      report.components.back().first_face = f;
    }
    report.components[component_of_root[root]].num_faces++;
  }
  report.face_component.resize(nf);
  for (int f = 0; f < nf; ++f) report.face_component[f] = component_of_root[vertex_sets.find(mesh.F(f, 0))];
  for (int v = 0; v < nv; ++v)
    if (referenced[v]) report.components[component_of_root[vertex_sets.find(v)]].num_vertices++;
  for (int root : edge_root) report.components[component_of_root[root]].num_edges++;
  for (int root : boundary_root) report.components[component_of_root[root]].num_boundary_edges++;
  std::vector<int> bad_edges(report.components.size(), 0), bad_orientation(report.components.size(), 0),
      bad_vertices(report.components.size(), 0);
  for (int root : non_manifold_root) bad_edges[component_of_root[root]]++;
  for (int root : inconsistent_root) bad_orientation[component_of_root[root]]++;
  for (int v : report.non_manifold_vertices) bad_vertices[component_of_root[vertex_sets.find(v)]]++;

  // Signed volume relative to a vertex of the component (smaller round-off),
  // on coordinates rescaled by a power of two (exact) to unit size, so the
  // orientation does not depend on the mesh's scale (core/geometry.h).
  const int exponent = unit_scale_exponent(mesh.V);
  const double unit = std::ldexp(1.0, -exponent);
  std::vector<double> volume(report.components.size(), 0.0);
  for (int f = 0; f < nf; ++f) {
    const int c = report.face_component[f];
    const Eigen::Vector3d o = mesh.V.row(mesh.F(report.components[c].first_face, 0)).transpose();
    const Eigen::Vector3d a = (mesh.V.row(mesh.F(f, 0)).transpose() - o) * unit;
    const Eigen::Vector3d b = (mesh.V.row(mesh.F(f, 1)).transpose() - o) * unit;
    const Eigen::Vector3d d = (mesh.V.row(mesh.F(f, 2)).transpose() - o) * unit;
    volume[c] += a.dot(b.cross(d)) / 6.0;
  }
  for (std::size_t c = 0; c < report.components.size(); ++c) {
    ComponentReport& comp = report.components[c];
    comp.is_closed = comp.num_boundary_edges == 0 && bad_edges[c] == 0;
    comp.is_manifold = bad_edges[c] == 0 && bad_vertices[c] == 0;
    comp.is_oriented = bad_orientation[c] == 0 && report.is_orientable;
    comp.euler_characteristic = comp.num_vertices - comp.num_edges + comp.num_faces;
    if (comp.is_closed && comp.is_manifold && comp.is_oriented && comp.euler_characteristic % 2 == 0)
      comp.genus = (2 - comp.euler_characteristic) / 2;
    comp.signed_volume = std::ldexp(volume[c], 3 * exponent);  // may underflow to 0 for tiny meshes
    comp.is_outward = comp.is_closed && comp.is_oriented && volume[c] > 0;
  }

  if (options.check_self_intersections) {
    report.self_intersections = self_intersecting_face_pairs(mesh);
    report.self_intersections_checked = true;
  }
  return report;
}

nlohmann::json mesh_report_to_json(const MeshReport& r) {
  using nlohmann::json;
  json components = json::array();
  for (const auto& c : r.components) {
    components.push_back({{"faces", c.num_faces},
                          {"vertices", c.num_vertices},
                          {"edges", c.num_edges},
                          {"boundary_edges", c.num_boundary_edges},
                          {"closed", c.is_closed},
                          {"manifold", c.is_manifold},
                          {"oriented", c.is_oriented},
                          {"euler_characteristic", c.euler_characteristic},
                          {"genus", c.genus < 0 ? json(nullptr) : json(c.genus)},
                          {"signed_volume", c.signed_volume},
                          {"outward", c.is_outward},
                          {"first_face", c.first_face}});
  }
  json j = {{"vertices", r.num_vertices},
            {"faces", r.num_faces},
            {"edges", r.num_edges},
            {"unreferenced_vertices", r.num_unreferenced_vertices},
            {"closed", r.is_closed()},
            {"manifold", r.is_manifold()},
            {"oriented", r.is_oriented()},
            {"orientable", r.is_orientable},
            {"outward", r.is_outward()},
            {"genus", r.genus() < 0 ? json(nullptr) : json(r.genus())},
            {"components", components},
            {"boundary_loops", r.boundary_loops},
            {"non_manifold_edges", r.non_manifold_edges},
            {"non_manifold_vertices", r.non_manifold_vertices},
            {"inconsistent_edges", r.inconsistent_edges},
            {"degenerate_faces", r.degenerate_faces},
            {"duplicate_faces", r.duplicate_faces}};
  if (r.self_intersections_checked)
    j["self_intersections"] = r.self_intersections;
  else
    j["self_intersections"] = nullptr;
  return j;
}

}  // namespace tryon::validate
