#pragma once
// Checks shared by the report tests and the pipeline tests: the Khronos glTF
// validator, re-reading a glb, and "every value report.html shows is the JSON
// field its data-field attribute names".
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace tinygltf {
class Model;
}

namespace tryon::test {

/// Single-quoted for /bin/sh.
std::string shell_quote(const std::string& s);
/// Runs a shell command line; (exit status, stdout and stderr).
std::pair<int, std::string> run_shell(const std::string& command);
/// $name, or `fallback` when unset or empty.
std::string env_or(const char* name, const std::string& fallback);

struct GltfValidation {
  bool ran = false;        ///< false: node or gltf-validator missing (a failure under CI=true)
  int exit_code = -1;      ///< 0 no errors, 1 errors, 2 the validator could not run
  nlohmann::json report;   ///< the validator's report (when it ran)
  std::string output;      ///< what it printed
};
/// Runs tests/tools/validate_gltf.js on `file` with the machine's Node.js
/// (TRYON_NODE, TRYON_GLTF_VALIDATOR override the CMake defaults). Missing
/// tools: FAIL under CI=true, else WARN and ran = false.
GltfValidation validate_gltf_file(const std::filesystem::path& file);

/// Parses glb bytes with TinyGLTF (REQUIREs success).
void load_glb(const std::string& bytes, tinygltf::Model& model);

/// A float VEC3 accessor's values, dense or sparse over zeros (glTF 2.0 5.1.7).
std::vector<Eigen::Vector3d> gltf_vec3s(const tinygltf::Model& m, int accessor);

/// glTF's linear-blend skinning of `positions` (the glTF vertices of mesh 0,
/// skin 0) at animation key `key`: node TRS, overridden by the animation's
/// channels at that key, composed along the node tree, times the inverse
/// bind matrices (JOINTS_0 as unsigned bytes).
std::vector<Eigen::Vector3d> gltf_skinned(const tinygltf::Model& m, const std::vector<Eigen::Vector3d>& positions,
                                          std::size_t key);

/// The data-status of a report page's verdict banner ("clean", "penetrating", ...).
std::string page_status(const std::string& html);

/// REQUIREs that every data-field of `html` names a field of `report` (cells
/// and paragraphs show exactly that field's text; plots "/a/*/b" a field of
/// some element of array /a). Returns the pointers of the scalar fields shown;
/// `plots` counts the plots.
std::set<std::string> check_report_html_fields(const nlohmann::json& report, const std::string& html, int* plots = nullptr);

}  // namespace tryon::test
