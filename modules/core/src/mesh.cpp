#include "tryon/core/mesh.h"

#include "tryon/core/checksum.h"
#include "tryon/core/errors.h"
#include "tryon/core/geometry.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>

namespace tryon {

namespace {

void check_label(const PolygonLabel& label, int polygons, const std::string& what, const char* kind) {
  if (label.empty()) return;
  if (static_cast<int>(label.of_polygon.size()) != polygons)
    throw InvalidInput(what + ": " + std::to_string(label.of_polygon.size()) + " " + kind + " entries for " +
                       std::to_string(polygons) + " polygons");
  for (std::size_t p = 0; p < label.of_polygon.size(); ++p) {
    const int l = label.of_polygon[p];
    if (l < -1 || l >= static_cast<int>(label.names.size()))
      throw InvalidInput(what + ": polygon " + std::to_string(p) + " has " + kind + " " + std::to_string(l) +
                         ", there are " + std::to_string(label.names.size()));
  }
}

void check_corner_indices(const std::vector<int>& index, int corners, int count, const std::string& what,
                          const char* kind) {
  if (index.empty()) return;
  if (static_cast<int>(index.size()) != corners)
    throw InvalidInput(what + ": " + std::to_string(index.size()) + " " + kind + " indices for " +
                       std::to_string(corners) + " corners");
  for (std::size_t c = 0; c < index.size(); ++c)
    if (index[c] < -1 || index[c] >= count)
      throw InvalidInput(what + ": polygon corner " + std::to_string(c) + " uses " + kind + " " +
                         std::to_string(index[c]) + ", there are " + std::to_string(count));
}

// The polygons must be exactly what F triangulates, corner for corner: every
// writer relies on it to give back the file's faces for the mesh's triangles.
void check_polygons(const TriangleMesh& mesh, const std::string& what) {
  const PolygonFaces& P = *mesh.polygons;
  const int np = P.num_polygons();
  if (P.start.empty() || P.start.front() != 0 || P.start.back() != P.num_corners())
    throw InvalidInput(what + ": polygon offsets do not cover the " + std::to_string(P.num_corners()) + " corners");
  for (int p = 0; p < np; ++p)
    if (P.corners_of(p) < 3)
      throw InvalidInput(what + ": polygon " + std::to_string(p) + " has " + std::to_string(P.corners_of(p)) +
                         " corners, needs at least 3");
  if (P.num_triangles() != mesh.num_faces())
    throw InvalidInput(what + ": its " + std::to_string(np) + " polygons make " + std::to_string(P.num_triangles()) +
                       " triangles, the mesh has " + std::to_string(mesh.num_faces()) + " faces");
  int f = 0;
  for (int p = 0; p < np; ++p) {
    const int* c = P.vertex.data() + P.start[p];
    for (int k = 1; k + 1 < P.corners_of(p); ++k, ++f) {
      if (mesh.F(f, 0) != c[0] || mesh.F(f, 1) != c[k] || mesh.F(f, 2) != c[k + 1])
        throw InvalidInput(what + ": face " + std::to_string(f) + " is not triangle " + std::to_string(k) +
                           " of polygon " + std::to_string(p) + "'s fan");
      if (mesh.has_groups() && k > 1 && mesh.face_group[f] != mesh.face_group[f - 1])
        throw InvalidInput(what + ": polygon " + std::to_string(p) + " has triangles in two groups");
    }
  }
  check_corner_indices(P.uv, P.num_corners(), static_cast<int>(P.UV.rows()), what, "texture coordinate");
  check_corner_indices(P.normal, P.num_corners(), P.normal_slots, what, "normal slot");
  for (Eigen::Index t = 0; t < P.UV.rows(); ++t)
    if (!std::isfinite(P.UV(t, 0)) || !std::isfinite(P.UV(t, 1)))
      throw InvalidInput(what + ": texture coordinate " + std::to_string(t) + " is not finite");
  check_label(P.material, np, what, "material");
  if (!P.material_looks.empty() && P.material_looks.size() != P.material.names.size())
    throw InvalidInput(what + ": " + std::to_string(P.material_looks.size()) + " material looks for " +
                       std::to_string(P.material.names.size()) + " materials");
  check_label(P.smoothing, np, what, "smoothing group");
  check_label(P.object, np, what, "object");
}

}  // namespace

int PolygonFaces::num_triangles() const {
  int n = 0;
  for (int p = 0; p < num_polygons(); ++p) n += corners_of(p) - 2;
  return n;
}

MatrixX3iR fan_triangulation(const PolygonFaces& P) {
  MatrixX3iR F(P.num_triangles(), 3);
  int f = 0;
  for (int p = 0; p < P.num_polygons(); ++p) {
    const int* c = P.vertex.data() + P.start[p];
    for (int k = 1; k + 1 < P.corners_of(p); ++k) F.row(f++) << c[0], c[k], c[k + 1];
  }
  return F;
}

std::vector<int> polygon_of_triangle(const PolygonFaces& P) {
  std::vector<int> of;
  of.reserve(static_cast<std::size_t>(P.num_triangles()));
  for (int p = 0; p < P.num_polygons(); ++p) of.insert(of.end(), static_cast<std::size_t>(P.corners_of(p) - 2), p);
  return of;
}

MatrixX3dR vertex_normals(const MatrixX3dR& V, const MatrixX3iR& F, NormalWeighting weighting) {
  MatrixX3dR N = MatrixX3dR::Zero(V.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d x[3] = {V.row(F(f, 0)).transpose(), V.row(F(f, 1)).transpose(), V.row(F(f, 2)).transpose()};
    if (weighting == NormalWeighting::Area) {
      const Eigen::RowVector3d n = ((x[1] - x[0]).cross(x[2] - x[0])).transpose();  // |n| = twice the area
      for (int k = 0; k < 3; ++k) N.row(F(f, k)) += n;
      continue;
    }
    const Eigen::Vector3d n = triangle_normal(x[0], x[1], x[2]);
    if (n.squaredNorm() == 0) continue;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = x[(k + 1) % 3] - x[k], b = x[(k + 2) % 3] - x[k];
      const double angle = std::atan2(a.cross(b).norm(), a.dot(b));
      N.row(F(f, k)) += angle * n.transpose();
    }
  }
  for (Eigen::Index v = 0; v < N.rows(); ++v) {
    const double len = N.row(v).norm();
    if (len > 0) N.row(v) /= len;
  }
  return N;
}

MatrixX3dR slot_normals(const PolygonFaces& P, const MatrixX3dR& V) {
  MatrixX3dR N = MatrixX3dR::Zero(P.normal_slots, 3);
  if (!P.has_normals()) return N;
  for (int p = 0; p < P.num_polygons(); ++p) {
    const int s = P.start[p];
    for (int k = 1; k + 1 < P.corners_of(p); ++k) {
      const int corner[3] = {s, s + k, s + k + 1};
      const Eigen::Vector3d a = V.row(P.vertex[corner[0]]).transpose(), b = V.row(P.vertex[corner[1]]).transpose(),
                            c = V.row(P.vertex[corner[2]]).transpose();
      const Eigen::Vector3d twice_area_normal = (b - a).cross(c - a);
      for (int i : corner)
        if (P.normal[i] >= 0) N.row(P.normal[i]) += twice_area_normal.transpose();
    }
  }
  for (Eigen::Index i = 0; i < N.rows(); ++i) {
    const double length = N.row(i).norm();
    if (length > 0 && std::isfinite(length)) N.row(i) /= length;
    else N.row(i).setZero();
  }
  return N;
}

void check_mesh(const TriangleMesh& mesh, const std::string& what) {
  const int nv = mesh.num_vertices();
  for (int i = 0; i < nv; ++i) {
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(mesh.V(i, k))) {
        std::ostringstream msg;
        msg << what << ": vertex " << i << " has a non-finite coordinate (" << mesh.V(i, 0) << ", "
            << mesh.V(i, 1) << ", " << mesh.V(i, 2) << ")";
        throw InvalidInput(msg.str());
      }
    }
  }
  for (int f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.F(f, k);
      if (v < 0 || v >= nv) {
        std::ostringstream msg;
        msg << what << ": face " << f << " uses vertex " << v << ", mesh has " << nv << " vertices";
        throw InvalidInput(msg.str());
      }
    }
  }
  if (!mesh.face_group.empty()) {
    if (static_cast<int>(mesh.face_group.size()) != mesh.num_faces())
      throw InvalidInput(what + ": face_group has " + std::to_string(mesh.face_group.size()) +
                         " entries for " + std::to_string(mesh.num_faces()) + " faces");
    for (std::size_t f = 0; f < mesh.face_group.size(); ++f) {
      const int g = mesh.face_group[f];
      if (g < 0 || g >= static_cast<int>(mesh.group_names.size()))
        throw InvalidInput(what + ": face " + std::to_string(f) + " has group " + std::to_string(g) +
                           ", mesh has " + std::to_string(mesh.group_names.size()) + " groups");
    }
  }
  if (mesh.N.rows() != 0 && mesh.N.rows() != nv)
    throw InvalidInput(what + ": " + std::to_string(mesh.N.rows()) + " normals for " +
                       std::to_string(nv) + " vertices");
  if (mesh.has_polygons()) check_polygons(mesh, what);
}

std::uint64_t face_set_fingerprint(const MatrixX3iR& F) {
  std::vector<std::array<int, 3>> faces(static_cast<std::size_t>(F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    faces[f] = {F(f, 0), F(f, 1), F(f, 2)};
    std::sort(faces[f].begin(), faces[f].end());
  }
  std::sort(faces.begin(), faces.end());
  // Each index as four little-endian bytes, so the value is the same on any machine.
  std::vector<unsigned char> bytes;
  bytes.reserve(faces.size() * 12);
  for (const auto& face : faces)
    for (int v : face)
      for (int b = 0; b < 4; ++b) bytes.push_back(static_cast<unsigned char>((static_cast<std::uint32_t>(v) >> (8 * b)) & 0xFF));
  return fnv1a64_bytes(bytes.data(), bytes.size());
}

Eigen::AlignedBox3d bounding_box(const TriangleMesh& mesh) {
  TRYON_ASSERT(mesh.num_vertices() > 0, "bounding_box of a mesh without vertices");
  return Eigen::AlignedBox3d(mesh.V.colwise().minCoeff().transpose(),
                             mesh.V.colwise().maxCoeff().transpose());
}

namespace {

// Whether each polygon's triangles are in a wanted group (a polygon's
// triangles share one group: check_polygons).
std::vector<char> polygons_in_groups(const PolygonFaces& P, const std::vector<int>& face_group,
                                     const std::vector<char>& wanted) {
  std::vector<char> keep(static_cast<std::size_t>(P.num_polygons()), 0);
  int f = 0;
  for (int p = 0; p < P.num_polygons(); ++p) {
    keep[p] = wanted[face_group[f]];
    f += P.corners_of(p) - 2;
  }
  return keep;
}

void select_label(const PolygonLabel& in, const std::vector<char>& keep, PolygonLabel& out) {
  out.names = in.names;
  if (in.empty()) return;
  for (std::size_t p = 0; p < keep.size(); ++p)
    if (keep[p]) out.of_polygon.push_back(in.of_polygon[p]);
}

// Renumbers the rows a kept corner uses, in order of first use: `map` from
// old rows to new ones (-1: unused), returns the new index of `old_index`.
int renumbered(int old_index, std::vector<int>& map, int& used) {
  if (old_index < 0) return -1;
  if (map[old_index] < 0) map[old_index] = used++;
  return map[old_index];
}

// The kept polygons, with the texture coordinates and normal slots they use
// renumbered in order of first use (the vertex indices stay;
// remove_unreferenced_vertices maps them).
PolygonFaces select_polygons(const PolygonFaces& P, const std::vector<char>& keep) {
  PolygonFaces out;
  out.material_libraries = P.material_libraries;
  out.material_looks = P.material_looks;
  out.start.push_back(0);
  std::vector<int> uv_map(static_cast<std::size_t>(P.UV.rows()), -1), normal_map(P.normal_slots, -1);
  int uvs = 0;
  for (int p = 0; p < P.num_polygons(); ++p) {
    if (!keep[p]) continue;
    for (int c = P.start[p]; c < P.start[p + 1]; ++c) {
      out.vertex.push_back(P.vertex[c]);
      if (P.has_normals()) out.normal.push_back(renumbered(P.normal[c], normal_map, out.normal_slots));
      if (P.has_uvs()) out.uv.push_back(renumbered(P.uv[c], uv_map, uvs));
    }
    out.start.push_back(out.num_corners());
  }
  out.UV.resize(uvs, 2);
  for (std::size_t t = 0; t < uv_map.size(); ++t)
    if (uv_map[t] >= 0) out.UV.row(uv_map[t]) = P.UV.row(static_cast<Eigen::Index>(t));
  select_label(P.material, keep, out.material);
  select_label(P.smoothing, keep, out.smoothing);
  select_label(P.object, keep, out.object);
  return out;
}

}  // namespace

std::vector<int> remove_unreferenced_vertices(TriangleMesh& mesh) {
  const int nv = mesh.num_vertices();
  std::vector<int> old_to_new(nv, -1);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) old_to_new[mesh.F(f, k)] = 0;
  int next = 0;
  for (int v = 0; v < nv; ++v)
    if (old_to_new[v] == 0) old_to_new[v] = next++;
  MatrixX3dR V(next, 3);
  MatrixX3dR N(mesh.has_normals() ? next : 0, 3);
  for (int v = 0; v < nv; ++v) {
    if (old_to_new[v] < 0) continue;
    V.row(old_to_new[v]) = mesh.V.row(v);
    if (mesh.has_normals()) N.row(old_to_new[v]) = mesh.N.row(v);
  }
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) mesh.F(f, k) = old_to_new[mesh.F(f, k)];
  mesh.V = std::move(V);
  mesh.N = std::move(N);
  if (mesh.has_polygons() && next < nv) {
    auto polygons = std::make_shared<PolygonFaces>(*mesh.polygons);
    for (int& v : polygons->vertex) v = old_to_new[v];
    mesh.polygons = std::move(polygons);
  }
  return old_to_new;
}

TriangleMesh select_groups(const TriangleMesh& mesh, const std::vector<std::string>& groups) {
  std::vector<char> wanted(mesh.group_names.size(), 0);
  for (const std::string& name : groups) {
    const auto it = std::find(mesh.group_names.begin(), mesh.group_names.end(), name);
    if (it == mesh.group_names.end()) {
      std::ostringstream msg;
      msg << "no group named '" << name << "'; the mesh has " << mesh.group_names.size()
          << " groups";
      const std::size_t shown = std::min<std::size_t>(mesh.group_names.size(), 12);
      if (shown > 0) msg << ":";
      for (std::size_t i = 0; i < shown; ++i) msg << " " << mesh.group_names[i];
      if (shown < mesh.group_names.size()) msg << " ...";
      throw InvalidInput(msg.str());
    }
    wanted[it - mesh.group_names.begin()] = 1;
  }
  TriangleMesh out;
  out.V = mesh.V;
  out.N = mesh.N;
  // Group indices are renumbered to the selected groups, in the mesh's order.
  std::vector<int> new_group(mesh.group_names.size(), -1);
  for (std::size_t g = 0; g < mesh.group_names.size(); ++g) {
    if (!wanted[g]) continue;
    new_group[g] = static_cast<int>(out.group_names.size());
    out.group_names.push_back(mesh.group_names[g]);
  }
  int count = 0;
  for (int f = 0; f < mesh.num_faces(); ++f) count += wanted[mesh.face_group[f]];
  out.F.resize(count, 3);
  out.face_group.reserve(count);
  int next = 0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    if (!wanted[mesh.face_group[f]]) continue;
    out.F.row(next++) = mesh.F.row(f);
    out.face_group.push_back(new_group[mesh.face_group[f]]);
  }
  if (mesh.has_polygons()) {
    check_polygons(mesh, "mesh");
    out.polygons = std::make_shared<const PolygonFaces>(
        select_polygons(*mesh.polygons, polygons_in_groups(*mesh.polygons, mesh.face_group, wanted)));
  }
  remove_unreferenced_vertices(out);
  return out;
}

TriangleMesh make_icosphere(int subdivisions, double radius) {
  if (subdivisions < 0 || subdivisions > 8)
    throw InvalidInput("icosphere subdivisions must be in [0, 8], got " + std::to_string(subdivisions));
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> V = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<Eigen::Vector3i> F = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& v : V) v.normalize();
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      V.push_back((V[a] + V[b]).normalized());
      const int id = static_cast<int>(V.size()) - 1;
      midpoint.emplace(key, id);
      return id;
    };
    std::vector<Eigen::Vector3i> next;
    next.reserve(F.size() * 4);
    for (const auto& f : F) {
      const int ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
      next.push_back({f[0], ab, ca});
      next.push_back({f[1], bc, ab});
      next.push_back({f[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    F = std::move(next);
  }
  TriangleMesh mesh;
  mesh.V.resize(static_cast<int>(V.size()), 3);
  mesh.F.resize(static_cast<int>(F.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i) mesh.V.row(i) = radius * V[i].transpose();
  for (std::size_t i = 0; i < F.size(); ++i) mesh.F.row(i) = F[i].transpose();
  return mesh;
}

}  // namespace tryon
