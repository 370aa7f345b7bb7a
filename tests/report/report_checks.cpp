#include "report/report_checks.h"

#include "support/test_support.h"

#include "tryon/report/report_html.h"

#include <catch2/catch.hpp>
#include <tiny_gltf.h>

#include <array>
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
    WARN("skipping: node or gltf-validator missing (npm install --prefix /opt/tryon-tools gltf-validator)");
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
