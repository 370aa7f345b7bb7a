#include "tryon/io/mesh_io.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/io/assimp_reader.h"
#include "tryon/io/obj.h"
#include "tryon/io/off.h"
#include "tryon/io/ply.h"
#include "tryon/io/stl.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace tryon::io {
namespace fs = std::filesystem;

namespace {

// A missing file or a folder is refused before any reader runs.
void check_readable_file(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError(path.string() + ": no such file");
  if (fs::is_directory(path, ec)) throw IoError(path.string() + ": is a folder, not a mesh file");
}

void refuse_groups(const fs::path& path, const MeshReadOptions& options, const std::string& ext) {
  if (!options.groups.empty())
    throw InvalidInput(path.string() + ": groups exist only in OBJ files; cannot select group '" +
                       options.groups.front() + "' from a ." + ext + " file");
}

}  // namespace

void check_read_options(const MeshReadOptions& options) {
  if (!(options.scale > 0) || !std::isfinite(options.scale))
    throw InvalidInput("scale must be a finite number > 0, got " + std::to_string(options.scale));
}

TriangleMesh select_read_groups(TriangleMesh mesh, const MeshReadOptions& options, const std::string& file) {
  if (options.groups.empty()) return mesh;
  try {
    return select_groups(mesh, options.groups);
  } catch (const InvalidInput& e) {
    throw InvalidInput(file + ": " + e.what());
  }
}

std::string extension_of(const fs::path& path) {
  std::string ext = path.extension().string();
  if (!ext.empty() && ext.front() == '.') ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool is_readable_mesh_extension(const std::string& extension) {
  return extension == "obj" || extension == "ply" || extension == "off" || extension == "stl" ||
         is_assimp_extension(extension);
}

TriangleMesh read_mesh(const fs::path& path, const MeshReadOptions& options, MeshReadInfo* info) {
  check_read_options(options);
  check_readable_file(path);
  const std::string ext = extension_of(path);
  if (!is_readable_mesh_extension(ext))
    throw InvalidInput(path.string() + ": unsupported mesh format '." + ext +
                       "' (readable: .obj, .ply, .off, .stl, .gltf, .glb, .fbx, .dae, .zae)");
  if (ext == "obj") return read_obj(path, options, info);
  if (is_assimp_extension(ext)) return read_assimp(path, options, info);
  refuse_groups(path, options, ext);  // PLY, OFF and STL have none
  if (ext == "ply") return read_ply(path, options, info);
  if (ext == "off") return read_off(path, options, info);
  return read_stl(path, options, info);
}

void write_mesh(const fs::path& path, const TriangleMesh& mesh) {
  check_mesh(mesh, path.string());
  const std::string ext = extension_of(path);
  if (ext == "obj") {
    write_file_atomically(path, [&](std::ostream& out) { write_obj(out, mesh, path.parent_path()); });
  } else if (ext == "ply") {
    write_file_atomically(path, [&](std::ostream& out) { write_ply(out, mesh); });
  } else {
    throw InvalidInput(path.string() + ": unsupported output format '." + ext + "' (writable: .obj, .ply)");
  }
}

}  // namespace tryon::io
