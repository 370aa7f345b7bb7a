#include "cli_common.h"

#include "tryon/core/errors.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>

namespace tryon::app {

namespace fs = std::filesystem;

namespace {

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// `rule` reads after "must be a finite number " ("> 0", "in [1, 8]").
CLI::Validator number_rule(std::function<bool(double)> ok, const std::string& rule) {
  return CLI::Validator(
      [ok, rule](std::string& text) -> std::string {
        errno = 0;
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool parsed = end != text.c_str() && *end == '\0';
        // "010" would be 10 here but 8 to CLI11's integer conversion (octal).
        const std::size_t digits = text.find_first_not_of("+-");
        const bool leading_zero = digits != std::string::npos && digits + 1 < text.size() && text[digits] == '0' &&
                                  std::isdigit(static_cast<unsigned char>(text[digits + 1]));
        if (leading_zero) return "must be written without leading zeros, got '" + text.substr(0, 40) + "'";
        if (parsed && std::isfinite(v) && ok(v)) return {};
        return "must be a finite number " + rule + ", got '" + text.substr(0, 40) + "'";
      },
      "x " + rule, "");
}

}  // namespace

CLI::Validator number_above(double lo) {
  return number_rule([lo](double x) { return x > lo; }, "> " + number_text(lo));
}
CLI::Validator number_at_least(double lo) {
  return number_rule([lo](double x) { return x >= lo; }, ">= " + number_text(lo));
}
CLI::Validator number_in(double lo, double hi) {
  return number_rule([lo, hi](double x) { return x >= lo && x <= hi; },
                     "in [" + number_text(lo) + ", " + number_text(hi) + "]");
}
CLI::Validator number_above_at_most(double lo, double hi) {
  return number_rule([lo, hi](double x) { return x > lo && x <= hi; },
                     "in (" + number_text(lo) + ", " + number_text(hi) + "]");
}

void MeshInputOptions::add_to(CLI::App& cmd) {
  cmd.add_option("--group", groups,
                 "Keep only the faces of this OBJ group (repeatable, or comma-separated), e.g. --group body")
      ->delimiter(',');
  cmd.add_option("--scale", scale, "Multiply every coordinate on load, e.g. 0.1 for decimetres to metres")
      ->check(number_above(0));
}

void PairScaleOptions::add_to(CLI::App& cmd, const std::string& body_name, bool body_only) {
  scale_is_body_only = body_only;
  cmd.add_option("--scale", scale,
                 "Multiply every coordinate of the " + body_name + (body_only ? "" : " and the garment") +
                     " on load (0.1: decimetres)")
      ->check(number_above(0));
  cmd.add_option("--body-scale", body_scale, "Scale of the " + body_name + " alone (overrides --scale)")
      ->check(number_above(0));
  cmd.add_option("--garment-scale", garment_scale, "Scale of the garment alone (overrides --scale)")
      ->check(number_above(0));
}

// ---------------------------------------------------------------- paths

namespace {

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  return fs::weakly_canonical(fs::absolute(a), ec) == fs::weakly_canonical(fs::absolute(b), ec);
}

fs::path folder_of(const fs::path& p) { return p.has_parent_path() ? p.parent_path() : fs::path("."); }

[[noreturn]] void refuse(const std::string& option, const std::string& path, const std::string& what) {
  throw InvalidInput(option + " " + path + ": " + what);
}

}  // namespace

PathChecks& PathChecks::input(const std::string& option, const std::string& path) {
  if (path.empty()) return *this;
  std::error_code ec;
  if (!fs::exists(path, ec)) refuse(option, path, "no such file");
  if (fs::is_directory(path, ec)) refuse(option, path, "is a folder, not a file");
  inputs_.push_back({option, path});
  return *this;
}

PathChecks& PathChecks::input_folder(const std::string& option, const std::string& path) {
  if (path.empty()) return *this;
  std::error_code ec;
  if (!fs::exists(path, ec)) refuse(option, path, "no such folder");
  if (!fs::is_directory(path, ec)) refuse(option, path, "is not a folder");
  inputs_.push_back({option, path});
  return *this;
}

PathChecks& PathChecks::input_file_or_folder(const std::string& option, const std::string& path) {
  if (path.empty()) return *this;
  std::error_code ec;
  if (!fs::exists(path, ec)) refuse(option, path, "no such file or folder");
  inputs_.push_back({option, path});
  return *this;
}

PathChecks& PathChecks::output(const std::string& option, const std::string& path, std::vector<std::string> extensions) {
  if (path.empty()) return *this;
  std::error_code ec;
  if (fs::is_directory(path, ec)) refuse(option, path, "is a folder; give a file name");
  const fs::path folder = folder_of(path);
  if (!fs::is_directory(folder, ec)) refuse(option, path, "the folder " + folder.string() + " does not exist");
  if (::access(folder.c_str(), W_OK) != 0) refuse(option, path, "cannot write into the folder " + folder.string());
  if (!extensions.empty()) {
    const std::string ext = io::extension_of(path);
    if (std::find(extensions.begin(), extensions.end(), ext) == extensions.end()) {
      std::string list;
      for (const std::string& e : extensions) list += (list.empty() ? "." : ", .") + e;
      refuse(option, path, "cannot write '." + ext + "' files (writable: " + list + ")");
    }
  }
  outputs_.push_back({option, path});
  return *this;
}

PathChecks& PathChecks::output_folder(const std::string& option, const std::string& path) {
  if (path.empty()) return *this;
  std::error_code ec;
  if (fs::exists(path, ec) && !fs::is_directory(path, ec)) refuse(option, path, "exists and is not a folder");
  fs::path existing = fs::absolute(path, ec);
  while (!fs::exists(existing, ec) && existing.has_parent_path() && existing != existing.parent_path())
    existing = existing.parent_path();
  if (!fs::is_directory(existing, ec)) refuse(option, path, existing.string() + " is not a folder");
  if (::access(existing.c_str(), W_OK) != 0) refuse(option, path, "cannot write into " + existing.string());
  outputs_.push_back({option, path});
  return *this;
}

PathChecks& PathChecks::written(const std::string& option, const std::string& path) {
  if (!path.empty()) written_.push_back({option, path});
  return *this;
}

void PathChecks::check() const {
  for (const Entry& w : written_)
    for (const Entry& in : inputs_)
      if (same_file(w.path, in.path))
        refuse(in.option, in.path,
               "is also the input " + in.option + " and the command writes " + w.path + " (into " + w.option +
                   "): choose another output folder; inputs are never overwritten");
  for (std::size_t o = 0; o < outputs_.size(); ++o) {
    for (const Entry& in : inputs_)
      if (same_file(outputs_[o].path, in.path))
        refuse(outputs_[o].option, outputs_[o].path,
               "is also the input " + in.option + " (" + in.path + "): choose another output path; inputs are never "
               "overwritten");
    for (std::size_t p = 0; p < o; ++p)
      if (same_file(outputs_[o].path, outputs_[p].path))
        refuse(outputs_[o].option, outputs_[o].path, "is also the output " + outputs_[p].option + ": give two paths");
  }
}

const std::vector<std::string>& mesh_output_extensions() {
  static const std::vector<std::string> e = {"obj", "ply"};
  return e;
}

void warn_if_implausible_body_height(const TriangleMesh& body, const std::string& name) {
  if (body.num_vertices() == 0) return;
  const double height = body.V.col(1).maxCoeff() - body.V.col(1).minCoeff();
  if (height >= 0.5 && height <= 2.6) return;
  std::ostringstream s;
  s << name << ": the body is " << height << " m tall, outside 0.5-2.6 m; is its unit right? (coordinates are read as "
    << "metres: --scale 0.1 reads decimetres such as MakeHuman's base.obj, 0.01 centimetres, 0.001 millimetres)";
  log_warning(s.str());
}

io::MeshReadOptions MeshInputOptions::read_options() const {
  io::MeshReadOptions o;
  o.groups = groups;
  o.scale = scale;
  return o;
}

void log_info(const GlobalOptions& global, const std::string& message) {
  if (!global.quiet) std::cerr << "tryon: " << message << std::endl;
}

void log_warning(const std::string& message) { std::cerr << "tryon: warning: " << message << std::endl; }


nlohmann::json read_info_to_json(const io::MeshReadInfo& info) {
  nlohmann::json groups = nlohmann::json::array();
  for (const auto& [name, count] : info.groups) groups.push_back({{"name", name}, {"polygons", count}});
  return {{"source_vertices", info.source_vertices},
          {"source_faces", info.source_faces},
          {"source_triangles", info.source_triangles},
          {"polygons_triangulated", info.polygons_triangulated},
          {"lines_and_points_skipped", info.lines_and_points_skipped},
          {"groups", groups}};
}

}  // namespace tryon::app
