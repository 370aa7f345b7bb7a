#include "tryon/bind/binding_io.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/binary_file.h"
#include "tryon/core/checksum.h"
#include "tryon/core/errors.h"

#include <cmath>

namespace tryon::bind {

namespace {

constexpr char kMagic[8] = {'T', 'R', 'Y', 'O', 'N', 'B', 'N', 'D'};
constexpr std::uint32_t kVersion = 1;

}  // namespace

void save_binding(const std::filesystem::path& path, const GarmentBinding& b) {
  BinaryFileWriter w(kMagic, kVersion);
  w.put(static_cast<std::int32_t>(b.options.max_triangles));
  w.put(b.options.min_distance);
  w.put(b.options.max_distance);
  w.put(static_cast<std::int32_t>(b.options.spatial.backend));
  w.put(static_cast<std::int32_t>(b.body_vertices));
  w.put(static_cast<std::int32_t>(b.body_faces));
  w.put(b.body_rest_checksum);
  w.put(b.body_topology_checksum);
  w.put(static_cast<std::int32_t>(b.num_garment_vertices()));
  w.put(static_cast<std::int32_t>(b.garment_faces.rows()));
  for (int f = 0; f < b.garment_faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) w.put(static_cast<std::int32_t>(b.garment_faces(f, k)));
  for (int o : b.offsets) w.put(static_cast<std::int32_t>(o));
  for (const BoundTriangle& t : b.terms) {
    w.put(static_cast<std::int32_t>(t.face));
    for (double x : {t.l1, t.l2, t.l3, t.d, t.area0, t.weight}) w.put(x);
  }
  w.write(path);
}

GarmentBinding load_binding(const std::filesystem::path& path) {
  return parse_binding(read_file_to_string(path), path.string());
}

GarmentBinding parse_binding(std::string bytes, const std::string& file) {
  BinaryFileReader r(std::move(bytes), file, kMagic, kVersion, "binding");
  const std::string& name = r.name();
  GarmentBinding b;
  b.options.max_triangles = r.get<std::int32_t>("m");
  b.options.min_distance = r.get<double>("min distance");
  b.options.max_distance = r.get<double>("max distance");
  const int backend = r.get<std::int32_t>("backend");
  if (backend < 0 || backend > 2) throw InvalidInput(name + ": unknown backend id " + std::to_string(backend));
  b.options.spatial.backend = static_cast<spatial::Backend>(backend);
  if (b.options.max_triangles < 1 || !(b.options.min_distance >= 0) || !(b.options.max_distance >= b.options.min_distance) ||
      !std::isfinite(b.options.max_distance))
    throw InvalidInput(name + ": invalid binding options (m " + std::to_string(b.options.max_triangles) + ", range [" +
                       std::to_string(b.options.min_distance) + ", " + std::to_string(b.options.max_distance) + "])");
  b.body_vertices = r.get<std::int32_t>("body vertex count");
  b.body_faces = r.get<std::int32_t>("body face count");
  b.body_rest_checksum = r.get<std::uint64_t>("body checksum");
  b.body_topology_checksum = r.get<std::uint64_t>("body topology checksum");
  const int nv = r.get<std::int32_t>("garment vertex count");
  const int nf = r.get<std::int32_t>("garment face count");
  const long double needed = static_cast<long double>(nf) * 12 + (static_cast<long double>(nv) + 1) * 4;
  if (nv < 0 || nf < 0 || b.body_vertices < 0 || b.body_faces < 0 || needed > r.remaining())
    throw InvalidInput(name + ": inconsistent counts in the binding header");
  b.garment_faces.resize(nf, 3);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      b.garment_faces(f, k) = r.get<std::int32_t>("garment faces");
      if (b.garment_faces(f, k) < 0 || b.garment_faces(f, k) >= nv)
        throw InvalidInput(name + ": garment face " + std::to_string(f) + " uses vertex " +
                           std::to_string(b.garment_faces(f, k)));
    }
  b.offsets.resize(nv + 1);
  for (int v = 0; v <= nv; ++v) b.offsets[v] = r.get<std::int32_t>("offsets");
  for (int v = 0; v < nv; ++v)
    if (b.offsets[v + 1] < b.offsets[v]) throw InvalidInput(name + ": decreasing offsets at garment vertex " + std::to_string(v));
  if (b.offsets[0] != 0) throw InvalidInput(name + ": offsets do not start at 0");
  const std::size_t terms = static_cast<std::size_t>(b.offsets[nv]);
  if (static_cast<long double>(terms) * 52 > r.remaining()) throw InvalidInput(name + ": inconsistent term count");
  b.terms.resize(terms);
  for (int v = 0; v < nv; ++v)
    for (int k = b.offsets[v]; k < b.offsets[v + 1]; ++k) {
      BoundTriangle& t = b.terms[static_cast<std::size_t>(k)];
      const std::string where = name + ": garment vertex " + std::to_string(v) + ", term " + std::to_string(k - b.offsets[v]);
      t.face = r.get<std::int32_t>("term face");
      if (t.face < 0 || t.face >= b.body_faces) throw InvalidInput(where + " refers to body face " + std::to_string(t.face));
      t.l1 = r.get<double>("l1");
      t.l2 = r.get<double>("l2");
      t.l3 = r.get<double>("l3");
      t.d = r.get<double>("d");
      t.area0 = r.get<double>("A0");
      t.weight = r.get<double>("weight");
      // A non-finite value would only surface as a non-finite vertex of a
      // deformed garment, blamed on the output file.
      for (const double x : {t.l1, t.l2, t.l3, t.d, t.area0, t.weight})
        if (!std::isfinite(x)) throw InvalidInput(where + " holds a non-finite number");
      if (!(t.weight >= 0) || !(t.area0 >= 0))
        throw InvalidInput(where + " has a negative weight or rest area");
    }
  r.expect_end();
  return b;
}

void check_body_matches(const GarmentBinding& b, const TriangleMesh& body, const std::string& body_name) {
  if (body.num_vertices() != b.body_vertices || body.num_faces() != b.body_faces)
    throw InvalidInput(body_name + " has " + std::to_string(body.num_vertices()) + " vertices and " +
                       std::to_string(body.num_faces()) + " faces; the binding was made on a body with " +
                       std::to_string(b.body_vertices) + " vertices and " + std::to_string(b.body_faces) + " faces");
  if (mesh_checksum(nullptr, body.F) != b.body_topology_checksum)
    throw InvalidInput(body_name + " has the right counts but other faces than the body the binding was made on");
}

}  // namespace tryon::bind
