#include "cli_common.h"

#include <iostream>
#include <sstream>

namespace tryon::app {

void MeshInputOptions::add_to(CLI::App& cmd) {
  cmd.add_option("--group", groups,
                 "Keep only the faces of this OBJ group (repeatable, or comma-separated), e.g. --group body")
      ->delimiter(',');
  cmd.add_option("--scale", scale, "Multiply every coordinate on load, e.g. 0.1 for decimetres to metres")
      ->check(CLI::PositiveNumber);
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

nlohmann::json mesh_report_to_json(const validate::MeshReport& r) {
  using nlohmann::json;
  json components = json::array();
  for (const auto& c : r.components) {
    components.push_back({{"faces", c.num_faces},
                          {"vertices", c.num_vertices},
                          {"edges", c.num_edges},
                          {"boundary_edges", c.num_boundary_edges},
                          {"closed", c.is_closed},
                          {"manifold", c.is_manifold},
                          {"oriented", c.is_oriented},
                          {"euler_characteristic", c.euler_characteristic},
                          {"genus", c.genus < 0 ? json(nullptr) : json(c.genus)},
                          {"signed_volume", c.signed_volume},
                          {"outward", c.is_outward},
                          {"first_face", c.first_face}});
  }
  json j = {{"vertices", r.num_vertices},
            {"faces", r.num_faces},
            {"edges", r.num_edges},
            {"unreferenced_vertices", r.num_unreferenced_vertices},
            {"closed", r.is_closed()},
            {"manifold", r.is_manifold()},
            {"oriented", r.is_oriented()},
            {"orientable", r.is_orientable},
            {"outward", r.is_outward()},
            {"genus", r.genus() < 0 ? json(nullptr) : json(r.genus())},
            {"components", components},
            {"boundary_loops", r.boundary_loops},
            {"non_manifold_edges", r.non_manifold_edges},
            {"non_manifold_vertices", r.non_manifold_vertices},
            {"inconsistent_edges", r.inconsistent_edges},
            {"degenerate_faces", r.degenerate_faces},
            {"duplicate_faces", r.duplicate_faces}};
  if (r.self_intersections_checked)
    j["self_intersections"] = r.self_intersections;
  else
    j["self_intersections"] = nullptr;
  return j;
}

nlohmann::json read_info_to_json(const io::MeshReadInfo& info) {
  nlohmann::json groups = nlohmann::json::array();
  for (const auto& [name, count] : info.groups) groups.push_back({{"name", name}, {"polygons", count}});
  return {{"source_vertices", info.source_vertices},
          {"source_faces", info.source_faces},
          {"source_triangles", info.source_triangles},
          {"polygons_triangulated", info.polygons_triangulated},
          {"groups", groups}};
}

}  // namespace tryon::app
