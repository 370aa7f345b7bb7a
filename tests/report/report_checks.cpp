#include "report/report_checks.h"

#include "support/test_support.h"

#include "tryon/report/report_html.h"

#include <catch2/catch.hpp>
#include <tiny_gltf.h>

#include <Eigen/Geometry>

#include <array>
#include <functional>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <regex>

namespace tryon::test {

namespace fs = std::filesystem;
using nlohmann::json;

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::pair<int, std::string> run_shell(const std::string& command) {
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  REQUIRE(p != nullptr);
  std::string out;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : fallback;
}

GltfValidation validate_gltf_file(const fs::path& file) {
  GltfValidation v;
  const std::string node = env_or("TRYON_NODE", TRYON_NODE_PATH);
  const std::string validator = env_or("TRYON_GLTF_VALIDATOR", TRYON_GLTF_VALIDATOR_DIR);
  const bool has_node = !node.empty() && fs::exists(node);
  const bool has_validator = fs::exists(fs::path(validator) / "package.json");
  if (!has_node || !has_validator) {
    if (is_ci())
      FAIL("CI=true and the glTF validator cannot run (node: '" << node << "', gltf-validator: '" << validator
                                                                << "'): bash .ci/deps installs both");
    skip_test("node or gltf-validator missing (npm install --prefix /opt/tryon-tools gltf-validator)");
    return v;
  }
  const auto [rc, out] = run_shell(shell_quote(node) + " " +
                                   shell_quote(std::string(TRYON_SOURCE_DIR) + "/tests/tools/validate_gltf.js") + " " +
                                   shell_quote(validator) + " " + shell_quote(file.string()));
  v.ran = true;
  v.exit_code = rc;
  v.output = out;
  if (rc == 0 || rc == 1) v.report = json::parse(out);
  return v;
}

void load_glb(const std::string& bytes, tinygltf::Model& model) {
  tinygltf::TinyGLTF loader;
  // Images are checked as bytes (the embedded file itself), not decoded.
  loader.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int,
                           void*) { return true; },
                        nullptr);
  std::string err, warn;
  const bool ok = loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                              static_cast<unsigned>(bytes.size()));
  INFO(err << warn);
  REQUIRE(ok);
}

namespace {
std::string unescape(std::string s) {
  const std::pair<const char*, const char*> entities[] = {
      {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&#39;", "'"}, {"&amp;", "&"}};
  for (const auto& [from, to] : entities)
    for (auto p = s.find(from); p != std::string::npos; p = s.find(from, p + 1)) s.replace(p, std::strlen(from), to);
  return s;
}
}  // namespace

namespace {

template <typename T>
const T* view_data(const tinygltf::Model& m, int view, std::size_t offset = 0) {
  const tinygltf::BufferView& v = m.bufferViews[static_cast<std::size_t>(view)];
  return reinterpret_cast<const T*>(m.buffers[static_cast<std::size_t>(v.buffer)].data.data() + v.byteOffset + offset);
}

}  // namespace

// A float VEC3 accessor's values, dense or sparse over zeros (glTF 2.0 5.1.7).
std::vector<Eigen::Vector3d> gltf_vec3s(const tinygltf::Model& m, int accessor) {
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
std::vector<Eigen::Vector3d> gltf_skinned(const tinygltf::Model& m, const std::vector<Eigen::Vector3d>& positions,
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


std::string page_status(const std::string& html) {
  const auto at = html.find("data-status=\"");
  REQUIRE(at != std::string::npos);
  return html.substr(at + 13, html.find('"', at + 13) - at - 13);
}

std::set<std::string> check_report_html_fields(const json& report, const std::string& html, int* plots) {
  REQUIRE(html.rfind("<!DOCTYPE html>", 0) == 0);
  // Cells and paragraphs: <tag ... data-field="ptr" [data-value="v"]>text</tag>: the
  // text is the value, or shows data-value formatted and data-value is the value.
  const std::regex cell("<(td|p|span|h1)((?: [a-z-]+=\"[^\"]*\")*)>([^<]*)</\\1>");
  const std::regex field_attribute(" data-field=\"([^\"]*)\""), value_attribute(" data-value=\"([^\"]*)\"");
  std::set<std::string> shown;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), cell); it != std::sregex_iterator(); ++it) {
    const std::string attributes = (*it)[2].str();
    std::smatch f, v;
    if (!std::regex_search(attributes, f, field_attribute)) continue;
    const std::string ptr = unescape(f[1].str());
    INFO(ptr);
    REQUIRE(report.contains(json::json_pointer(ptr)));
    const std::string value =
        std::regex_search(attributes, v, value_attribute) ? unescape(v[1].str()) : unescape((*it)[3].str());
    REQUIRE(value == report::report_value_text(report.at(json::json_pointer(ptr))));
    shown.insert(ptr);
  }
  // Plots and pictures: their pointers (with * for every element) exist too.
  const std::regex any_field("data-field=\"([^\"]*)\"");
  int count = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), any_field); it != std::sregex_iterator(); ++it) {
    const std::string ptr = unescape((*it)[1].str());
    INFO(ptr);
    const auto star = ptr.find("/*/");
    if (star != std::string::npos) {
      ++count;
      const std::string array = ptr.substr(0, star), field = ptr.substr(star + 2);
      bool somewhere = false;
      for (const json& e : report.at(json::json_pointer(array))) somewhere |= e.contains(json::json_pointer(field));
      REQUIRE(somewhere);
    } else {
      REQUIRE(report.contains(json::json_pointer(ptr)));
    }
  }
  if (plots) *plots = count;
  return shown;
}

}  // namespace tryon::test
