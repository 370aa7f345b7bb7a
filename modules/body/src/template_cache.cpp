#include "template_cache.h"

#include "tryon/core/binary_file.h"
#include "tryon/core/errors.h"
#include "tryon/core/shared_cache.h"

namespace tryon::body::internal {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'t', 'r', 'y', 'o', 'n', 't', 'p', 'l'};
constexpr std::uint32_t kFormat = 1;

void write_meshes(const fs::path& path, const std::vector<TriangleMesh>& meshes) {
  BinaryFileWriter out(kMagic, kFormat);
  out.put(static_cast<std::uint32_t>(meshes.size()));
  for (const TriangleMesh& m : meshes) {
    out.put(static_cast<std::int32_t>(m.num_vertices()));
    out.put(static_cast<std::int32_t>(m.num_faces()));
    for (int v = 0; v < m.num_vertices(); ++v)
      for (int c = 0; c < 3; ++c) out.put(m.V(v, c));
    for (int f = 0; f < m.num_faces(); ++f)
      for (int c = 0; c < 3; ++c) out.put(static_cast<std::int32_t>(m.F(f, c)));
  }
  out.write(path);
}

std::vector<TriangleMesh> read_meshes(const fs::path& path) {
  BinaryFileReader in(path, kMagic, kFormat, "template");
  const std::uint32_t count = in.get<std::uint32_t>("mesh count");
  std::vector<TriangleMesh> meshes;
  for (std::uint32_t k = 0; k < count; ++k) {
    const std::int32_t nv = in.get<std::int32_t>("vertex count"), nf = in.get<std::int32_t>("face count");
    // Counts checked against the bytes left before anything is allocated.
    if (nv < 0 || nf < 0 || static_cast<std::size_t>(nv) * 24 + static_cast<std::size_t>(nf) * 12 > in.remaining())
      throw InvalidInput(in.name() + ": mesh " + std::to_string(k) + " counts do not fit the file");
    TriangleMesh m;
    m.V.resize(nv, 3);
    m.F.resize(nf, 3);
    for (int v = 0; v < nv; ++v)
      for (int c = 0; c < 3; ++c) m.V(v, c) = in.get<double>("positions");
    for (int f = 0; f < nf; ++f)
      for (int c = 0; c < 3; ++c) {
        const std::int32_t i = in.get<std::int32_t>("faces");
        if (i < 0 || i >= nv) throw InvalidInput(in.name() + ": face " + std::to_string(f) + " has no vertex " + std::to_string(i));
        m.F(f, c) = i;
      }
    meshes.push_back(std::move(m));
  }
  in.expect_end();
  return meshes;
}

}  // namespace

std::vector<TriangleMesh> cached_template_meshes(const fs::path& folder, const std::string& name,
                                                 std::size_t expected_meshes,
                                                 const std::function<std::vector<TriangleMesh>()>& build) {
  using Meshes = std::vector<TriangleMesh>;
  return cached_in_file<Meshes>(
      folder.empty() ? fs::path() : folder / name,
      [&](const fs::path& path) {
        Meshes m = read_meshes(path);
        if (m.size() != expected_meshes) throw InvalidInput(path.string() + ": another number of template meshes");
        return m;
      },
      build, write_meshes);
}

}  // namespace tryon::body::internal
