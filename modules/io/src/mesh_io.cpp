#include "tryon/io/mesh_io.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/io/obj.h"
#include "tryon/io/ply.h"

// OpenMesh stays inside this file.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>

namespace tryon::io {
namespace fs = std::filesystem;

namespace {

struct DoubleTraits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
};
using OpenMeshPoly = OpenMesh::PolyMesh_ArrayKernelT<DoubleTraits>;

// OFF headers declare element counts that readers use to allocate
// memory: a corrupt count (assimp's OutOfMemory.off declares 353535235358
// vertices) must be refused before any reader sees it. Every element needs at
// least two bytes per number, in text or binary form.
void check_declared_counts(const fs::path& path, const std::string& ext) {
  std::error_code ec;
  const auto file_size = static_cast<long double>(fs::file_size(path, ec));
  if (ec) throw IoError("cannot open " + path.string() + ": " + ec.message());
  if (file_size == 0) throw InvalidInput(path.string() + ": file is empty");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open " + path.string());
  std::string line;
  long double vertices = 0, faces = 0;
  int line_number = 0;
  auto refuse = [&](const std::string& what) {
    throw InvalidInput(path.string() + ":" + std::to_string(line_number) + ": " + what);
  };
  if (ext == "off") {
    // "OFF" (possibly with prefixes such as NOFF) then "nv nf ne", or both on one line.
    std::string header_rest;
    while (std::getline(in, line)) {
      ++line_number;
      const std::size_t hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      std::istringstream tokens(line);
      std::string first;
      if (!(tokens >> first)) continue;
      if (line_number == 1 || first.find("OFF") != std::string::npos) {
        if (first.find("OFF") == std::string::npos) refuse("expected an OFF header, found '" + first.substr(0, 20) + "'");
        std::getline(tokens, header_rest);
        if (header_rest.find_first_not_of(" \t\r") == std::string::npos) continue;
        line = header_rest;
      }
      std::istringstream counts(line);
      if (!(counts >> vertices >> faces) || vertices < 0 || faces < 0)
        refuse("expected the vertex and face counts of the OFF header");
      break;
    }
  } else {
    return;
  }
  const long double needed = vertices * 6 + faces * 8;
  if (needed > file_size) {
    std::ostringstream msg;
    msg.precision(15);
    msg << "the header declares " << vertices << " vertices and " << faces << " faces, which need at least "
        << needed << " bytes, but the file has " << file_size << " bytes";
    refuse(msg.str());
  }
}

TriangleMesh read_with_openmesh(const fs::path& path, const MeshReadOptions& options, MeshReadInfo* info) {
  const std::string ext = extension_of(path);
  check_declared_counts(path, ext);
  OpenMeshPoly om;
  OpenMesh::IO::Options opt = OpenMesh::IO::Options::Default;
  bool ok = false;
  try {
    ok = OpenMesh::IO::read_mesh(om, path.string(), opt);
  } catch (const std::bad_alloc&) {
    throw InvalidInput(path.string() + ": the file declares more data than fits in memory");
  } catch (const std::exception& e) {
    throw InvalidInput(path.string() + ": the " + ext + " reader failed: " + e.what());
  }
  if (!ok)
    throw InvalidInput(path.string() + ": not a readable " + ext +
                       " file (OpenMesh's reader refused it; see its message above)");
  if (om.n_vertices() == 0)
    throw InvalidInput(path.string() + ": OpenMesh's " + ext + " reader found no vertices in the file");
  if (om.n_faces() == 0) throw InvalidInput(path.string() + ": OpenMesh's " + ext + " reader found no faces in the file");

  TriangleMesh mesh;
  mesh.V.resize(static_cast<int>(om.n_vertices()), 3);
  for (const auto vh : om.vertices()) {
    const auto& p = om.point(vh);
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(p[k]))
        throw InvalidInput(path.string() + ": vertex " + std::to_string(vh.idx()) +
                           " has a non-finite coordinate");
      mesh.V(vh.idx(), k) = p[k] * options.scale;
    }
  }
  std::vector<int> corners;
  int polygons_triangulated = 0;
  std::vector<int> polygon;
  for (const auto fh : om.faces()) {
    polygon.clear();
    for (const auto vh : om.fv_range(fh)) polygon.push_back(vh.idx());
    if (polygon.size() > 3) ++polygons_triangulated;
    for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
      corners.push_back(polygon[0]);
      corners.push_back(polygon[k]);
      corners.push_back(polygon[k + 1]);
    }
  }
  mesh.F = Eigen::Map<const MatrixX3iR>(corners.data(), static_cast<int>(corners.size() / 3), 3);
  if (info) {
    info->source_vertices = static_cast<int>(om.n_vertices());
    info->source_faces = static_cast<int>(om.n_faces());
    info->source_triangles = mesh.num_faces();
    info->polygons_triangulated = polygons_triangulated;
    info->groups.clear();
  }
  return mesh;
}

}  // namespace

void check_read_options(const MeshReadOptions& options) {
  if (!(options.scale > 0) || !std::isfinite(options.scale))
    throw InvalidInput("scale must be a finite number > 0, got " + std::to_string(options.scale));
}

std::string extension_of(const fs::path& path) {
  std::string ext = path.extension().string();
  if (!ext.empty() && ext.front() == '.') ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

TriangleMesh read_mesh(const fs::path& path, const MeshReadOptions& options, MeshReadInfo* info) {
  check_read_options(options);
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError(path.string() + ": no such file");
  const std::string ext = extension_of(path);
  if (ext == "obj") return read_obj(path, options, info);
  if (ext == "ply") {
    if (!options.groups.empty())
      throw InvalidInput(path.string() + ": groups exist only in OBJ files; cannot select group '" +
                         options.groups.front() + "' from a .ply file");
    return read_ply(path, options, info);
  }
  if (ext == "off" || ext == "stl") {
    if (!options.groups.empty())
      throw InvalidInput(path.string() + ": groups exist only in OBJ files; cannot select group '" +
                         options.groups.front() + "' from a ." + ext + " file");
    return read_with_openmesh(path, options, info);
  }
  throw InvalidInput(path.string() + ": unsupported mesh format '." + ext +
                     "' (readable: .obj, .ply, .off, .stl)");
}

void write_mesh(const fs::path& path, const TriangleMesh& mesh) {
  check_mesh(mesh, path.string());
  const std::string ext = extension_of(path);
  if (ext == "obj") {
    write_file_atomically(path, [&](std::ostream& out) { write_obj(out, mesh); });
  } else if (ext == "ply") {
    write_file_atomically(path, [&](std::ostream& out) { write_ply(out, mesh); });
  } else {
    throw InvalidInput(path.string() + ": unsupported output format '." + ext + "' (writable: .obj, .ply)");
  }
}

}  // namespace tryon::io
