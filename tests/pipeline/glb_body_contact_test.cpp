// animation.glb carries the body contact (issue 18): where the body contact
// moved skin on a frame, the glb's body (glTF skinning of its base shape
// plus that frame's sparse morph target) lands on the body as verified
// (the run's exported frame), and without the morph target it would not.
#include "report/report_checks.h"
#include "support/test_support.h"

#include "tryon/core/atomic_file.h"
#include "tryon/io/mesh_io.h"

#include <catch2/catch.hpp>
#include <tiny_gltf.h>

#include <Eigen/Geometry>

using namespace tryon;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

template <typename T>
const T* view_data(const tinygltf::Model& m, int view, std::size_t offset = 0) {
  const tinygltf::BufferView& v = m.bufferViews[static_cast<std::size_t>(view)];
  return reinterpret_cast<const T*>(m.buffers[static_cast<std::size_t>(v.buffer)].data.data() + v.byteOffset + offset);
}

// A float VEC3 accessor's values, dense or sparse over zeros (glTF 2.0 5.1.7).
std::vector<Eigen::Vector3d> vec3s(const tinygltf::Model& m, int accessor) {
  const tinygltf::Accessor& a = m.accessors[static_cast<std::size_t>(accessor)];
  std::vector<Eigen::Vector3d> out(a.count, Eigen::Vector3d::Zero());
  if (a.bufferView >= 0) {
    const float* p = view_data<float>(m, a.bufferView, a.byteOffset);
    for (std::size_t i = 0; i < a.count; ++i) out[i] = Eigen::Vector3f(p[3 * i], p[3 * i + 1], p[3 * i + 2]).cast<double>();
  }
  if (a.sparse.isSparse) {
    REQUIRE(a.sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
    const auto* idx = view_data<std::uint32_t>(m, a.sparse.indices.bufferView, static_cast<std::size_t>(a.sparse.indices.byteOffset));
    const float* val = view_data<float>(m, a.sparse.values.bufferView, static_cast<std::size_t>(a.sparse.values.byteOffset));
    for (int s = 0; s < a.sparse.count; ++s)
      out[idx[s]] = Eigen::Vector3f(val[3 * s], val[3 * s + 1], val[3 * s + 2]).cast<double>();
  }
  return out;
}

// glTF linear-blend skinning of `positions` (the body's glTF vertices) at
// animation key `key`: node TRS from the channels, times the inverse bind matrices.
std::vector<Eigen::Vector3d> skin_at_key(const tinygltf::Model& m, const std::vector<Eigen::Vector3d>& positions,
                                         std::size_t key) {
  const tinygltf::Skin& skin = m.skins.at(0);
  const std::size_t nodes = m.nodes.size();
  std::vector<Eigen::Matrix4d> local(nodes, Eigen::Matrix4d::Identity());
  std::vector<Eigen::Quaterniond> rotation(nodes, Eigen::Quaterniond::Identity());
  std::vector<Eigen::Vector3d> translation(nodes, Eigen::Vector3d::Zero());
  for (std::size_t n = 0; n < nodes; ++n) {
    if (m.nodes[n].translation.size() == 3)
      translation[n] = Eigen::Vector3d(m.nodes[n].translation[0], m.nodes[n].translation[1], m.nodes[n].translation[2]);
    if (m.nodes[n].rotation.size() == 4)
      rotation[n] = Eigen::Quaterniond(m.nodes[n].rotation[3], m.nodes[n].rotation[0], m.nodes[n].rotation[1], m.nodes[n].rotation[2]);
  }
  for (const auto& c : m.animations[0].channels) {
    const auto& sampler = m.animations[0].samplers[static_cast<std::size_t>(c.sampler)];
    const tinygltf::Accessor& out = m.accessors[static_cast<std::size_t>(sampler.output)];
    const float* v = view_data<float>(m, out.bufferView, out.byteOffset);
    const auto n = static_cast<std::size_t>(c.target_node);
    if (c.target_path == "rotation") rotation[n] = Eigen::Quaterniond(v[4 * key + 3], v[4 * key], v[4 * key + 1], v[4 * key + 2]);
    if (c.target_path == "translation") translation[n] = Eigen::Vector3f(v[3 * key], v[3 * key + 1], v[3 * key + 2]).cast<double>();
  }
  std::vector<int> parent(nodes, -1);
  for (std::size_t n = 0; n < nodes; ++n)
    for (int child : m.nodes[n].children) parent[static_cast<std::size_t>(child)] = static_cast<int>(n);
  std::vector<Eigen::Matrix4d> global(nodes);
  std::vector<bool> done(nodes, false);
  std::function<const Eigen::Matrix4d&(std::size_t)> world = [&](std::size_t n) -> const Eigen::Matrix4d& {
    if (!done[n]) {
      Eigen::Matrix4d l = Eigen::Matrix4d::Identity();
      l.topLeftCorner<3, 3>() = rotation[n].normalized().toRotationMatrix();
      l.topRightCorner<3, 1>() = translation[n];
      global[n] = parent[n] < 0 ? l : Eigen::Matrix4d(world(static_cast<std::size_t>(parent[n])) * l);
      done[n] = true;
    }
    return global[n];
  };
  const tinygltf::Primitive& body = m.meshes[0].primitives.at(0);
  const tinygltf::Accessor& ibm_a = m.accessors[static_cast<std::size_t>(skin.inverseBindMatrices)];
  const float* ibm = view_data<float>(m, ibm_a.bufferView, ibm_a.byteOffset);
  const tinygltf::Accessor& ja = m.accessors[static_cast<std::size_t>(body.attributes.at("JOINTS_0"))];
  const tinygltf::Accessor& wa = m.accessors[static_cast<std::size_t>(body.attributes.at("WEIGHTS_0"))];
  REQUIRE(ja.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE);
  const auto* joints = view_data<std::uint8_t>(m, ja.bufferView, ja.byteOffset);
  const float* weights = view_data<float>(m, wa.bufferView, wa.byteOffset);
  std::vector<Eigen::Vector3d> out(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    Eigen::Vector4d x = Eigen::Vector4d::Zero();
    for (int k = 0; k < 4; ++k) {
      const std::size_t j = joints[4 * i + k];
      const Eigen::Matrix4d inverse_bind = Eigen::Map<const Eigen::Matrix4f>(ibm + 16 * j).cast<double>();
      x += weights[4 * i + k] * world(static_cast<std::size_t>(skin.joints[j])) * inverse_bind *
           positions[i].homogeneous();
    }
    out[i] = x.head<3>();
  }
  return out;
}

}  // namespace

TEST_CASE("animation.glb's body carries the body contact: skinned base plus morph target is the verified body",
          "[pipeline][gltf][contact]") {
  test::ScratchDir dir;
  REQUIRE(test::run_tryon({"demo", "--quick", "--out", (dir / "demo").string()}).exit_code == 0);
  json config = test::read_json(dir / "demo" / "config.json");
  config["output"]["frames"] = "ply";
  config["output"]["pictures"] = false;
  config["output"]["viewer"] = false;
  config["output"]["glb_fps"] = config["motion"]["fps"];  // every frame a morph target
  write_file_atomically(dir / "config.json", config.dump(2));
  const fs::path out = dir / "out";
  const test::CommandResult r =
      test::run_tryon({"animate", "--config", (dir / "config.json").string(), "--out", out.string(), "--no-fail"});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const json report = test::read_json(out / "report.json");
  tinygltf::Model m;
  test::load_glb(read_file_to_string(out / "animation.glb"), m);
  const tinygltf::Primitive& body = m.meshes[0].primitives.at(0);
  const int keys = report.at("glb").at("frames");
  REQUIRE(static_cast<int>(body.targets.size()) == keys);
  const std::vector<Eigen::Vector3d> base = vec3s(m, body.attributes.at("POSITION"));
  int frames_checked = 0;
  for (int k = 0; k < keys; ++k) {
    const json& f = report.at("frames")[static_cast<std::size_t>(k)];  // glb key k is output frame k here
    if (!f.contains("body_contact") || f.at("body_contact").at("moved_vertices") == 0) continue;
    const TriangleMesh verified = io::read_mesh(out / "frames" / ("body_" + std::to_string(k) + ".ply"));
    REQUIRE(static_cast<std::size_t>(verified.num_vertices()) == base.size());  // no seams on the mannequin
    const std::vector<Eigen::Vector3d> morph = vec3s(m, body.targets[static_cast<std::size_t>(k)].at("POSITION"));
    std::vector<Eigen::Vector3d> displaced = base;
    std::vector<std::size_t> moved;
    for (std::size_t i = 0; i < base.size(); ++i)
      if (morph[i].squaredNorm() > 0) displaced[i] += morph[i], moved.push_back(i);
    REQUIRE_FALSE(moved.empty());
    const std::vector<Eigen::Vector3d> with = skin_at_key(m, displaced, static_cast<std::size_t>(k));
    const std::vector<Eigen::Vector3d> without = skin_at_key(m, base, static_cast<std::size_t>(k));
    double error = 0, shift = 0;
    for (std::size_t i = 0; i < base.size(); ++i) {
      const Eigen::Vector3d v = verified.V.row(static_cast<Eigen::Index>(i)).transpose();
      error = std::max(error, (with[i] - v).norm());
      shift = std::max(shift, (without[i] - v).norm());
    }
    INFO("frame " << k << ": " << moved.size() << " displaced vertices");
    CHECK(error < 2e-5);  // float positions, rotations and weights
    CHECK(shift > 1e-3);  // the contact moved skin by more than a millimetre: without the morph, the glb misses it
    ++frames_checked;
  }
  CHECK(frames_checked > 0);
}
