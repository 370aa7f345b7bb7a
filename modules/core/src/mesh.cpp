#include "tryon/core/mesh.h"

#include "tryon/core/checksum.h"
#include "tryon/core/errors.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>

namespace tryon {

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
