#include "tryon/rig/skin_weights_io.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/binary_file.h"
#include "tryon/core/errors.h"

namespace tryon::rig {

namespace {

constexpr char kMagic[8] = {'T', 'R', 'Y', 'O', 'N', 'S', 'K', 'W'};
constexpr std::uint32_t kVersion = 1;

}  // namespace

void save_skin_weights(const std::filesystem::path& path, const SkinWeights& w) {
  check_skin_weights(w, path.string());
  BinaryFileWriter out(kMagic, kVersion);
  out.put(static_cast<std::int32_t>(w.body.num_vertices));
  out.put(static_cast<std::int32_t>(w.body.num_faces));
  out.put(w.body.topology);
  out.put(w.body.positions);
  out.put(static_cast<std::int32_t>(w.num_joints()));
  for (const std::string& name : w.joint_names) out.put_string(name);
  out.put(static_cast<std::int32_t>(w.max_influences()));
  for (Eigen::Index i = 0; i < w.joint.size(); ++i) out.put(static_cast<std::int32_t>(w.joint.data()[i]));
  for (Eigen::Index i = 0; i < w.weight.size(); ++i) out.put(w.weight.data()[i]);
  out.put(static_cast<std::int32_t>(w.fallback_vertices.size()));
  for (int v : w.fallback_vertices) out.put(static_cast<std::int32_t>(v));
  out.write(path);
}

SkinWeights load_skin_weights(const std::filesystem::path& path) {
  return parse_skin_weights(read_file_to_string(path), path.string());
}

SkinWeights parse_skin_weights(std::string bytes, const std::string& file) {
  BinaryFileReader r(std::move(bytes), file, kMagic, kVersion, "skin weights");
  const std::string& name = r.name();
  SkinWeights w;
  w.body.num_vertices = r.get<std::int32_t>("body vertex count");
  w.body.num_faces = r.get<std::int32_t>("body face count");
  w.body.topology = r.get<std::uint64_t>("body topology checksum");
  w.body.positions = r.get<std::uint64_t>("body position checksum");
  const int nj = r.get<std::int32_t>("joint count");
  if (w.body.num_vertices < 0 || w.body.num_faces < 0 || nj < 1 || static_cast<std::size_t>(nj) * 4 > r.remaining())
    throw InvalidInput(name + ": inconsistent counts in the skin weights header");
  w.joint_names.resize(nj);
  for (std::string& joint_name : w.joint_names) joint_name = r.get_string("joint name");
  const int k = r.get<std::int32_t>("influence count k");
  const long double slots = static_cast<long double>(w.body.num_vertices) * k;
  if (k < 1 || k > 64 || slots * 12 > r.remaining())
    throw InvalidInput(name + ": inconsistent influence count k = " + std::to_string(k));
  w.joint.resize(w.body.num_vertices, k);
  w.weight.resize(w.body.num_vertices, k);
  for (Eigen::Index i = 0; i < w.joint.size(); ++i) w.joint.data()[i] = r.get<std::int32_t>("joint indices");
  for (Eigen::Index i = 0; i < w.weight.size(); ++i) w.weight.data()[i] = r.get<double>("weights");
  const int nf = r.get<std::int32_t>("fallback count");
  if (nf < 0 || static_cast<std::size_t>(nf) * 4 != r.remaining())
    throw InvalidInput(name + ": inconsistent fallback vertex count " + std::to_string(nf));
  w.fallback_vertices.resize(nf);
  for (int& v : w.fallback_vertices) v = r.get<std::int32_t>("fallback vertices");
  check_skin_weights(w, name);
  return w;
}

}  // namespace tryon::rig
