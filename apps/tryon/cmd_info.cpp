// tryon info: the validation report of one mesh, optionally repaired.
#include "cli_common.h"

#include "tryon/body/mannequin.h"
#include "tryon/core/errors.h"
#include "tryon/validate/repair.h"

#include <Eigen/Geometry>

#include <chrono>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

namespace tryon::app {

namespace {

struct InfoOptions {
  std::string path;
  std::string builtin;
  MeshInputOptions input;
  bool json = false;
  bool skip_self_intersections = false;
  std::string repair_out;
  double merge_tolerance = 0.0;
};

TriangleMesh builtin_mesh(const std::string& name) {
  if (name == "icosphere") return make_icosphere(3);
  if (name == "mannequin") return body::generate_mannequin(body::default_body_parameters()).mesh;
  throw InvalidInput("unknown built-in mesh '" + name + "' (available: icosphere, mannequin)");
}

std::string yes_no(bool b) { return b ? "yes" : "no"; }

template <class List>
std::string first_few(const List& list, std::size_t n = 5) {
  std::ostringstream s;
  for (std::size_t i = 0; i < list.size() && i < n; ++i) {
    if (i) s << ", ";
    if constexpr (std::is_same_v<typename List::value_type, int>)
      s << list[i];
    else
      s << "(" << list[i][0] << ", " << list[i][1] << ")";
  }
  if (list.size() > n) s << ", ...";
  return s.str();
}

void print_report(std::ostream& out, const validate::MeshReport& r, const TriangleMesh& mesh) {
  out << "  vertices " << r.num_vertices << ", faces " << r.num_faces << ", edges " << r.num_edges;
  if (r.num_unreferenced_vertices) out << ", unreferenced vertices " << r.num_unreferenced_vertices;
  out << "\n";
  const Eigen::AlignedBox3d box = bounding_box(mesh);
  out << std::setprecision(6) << "  bounding box (" << box.min().transpose() << ") to (" << box.max().transpose()
      << "), size " << box.sizes().transpose() << "\n";
  out << "  components " << r.components.size() << "; closed " << yes_no(r.is_closed()) << "; 2-manifold "
      << yes_no(r.is_manifold()) << "; consistently oriented " << yes_no(r.is_oriented()) << "; outward "
      << yes_no(r.is_outward()) << "; genus ";
  if (r.genus() >= 0)
    out << r.genus();
  else
    out << "undefined";
  out << "\n";
  for (std::size_t c = 0; c < r.components.size() && c < 10; ++c) {
    const auto& comp = r.components[c];
    out << "    component " << c << ": " << comp.num_faces << " faces, " << comp.num_vertices << " vertices, "
        << (comp.is_closed ? "closed" : std::to_string(comp.num_boundary_edges) + " boundary edges");
    if (comp.genus >= 0) out << ", genus " << comp.genus;
    if (comp.is_closed) out << ", volume " << comp.signed_volume << (comp.is_outward ? " (outward)" : " (inward)");
    out << "\n";
  }
  if (r.components.size() > 10) out << "    ... " << r.components.size() - 10 << " more components\n";
  out << "  boundary loops " << r.boundary_loops.size();
  for (std::size_t i = 0; i < r.boundary_loops.size() && i < 5; ++i)
    out << (i ? ", " : ": ") << r.boundary_loops[i].size() << " vertices from vertex " << r.boundary_loops[i][0];
  if (r.boundary_loops.size() > 5) out << ", ...";
  out << "\n";
  out << "  non-manifold edges " << r.non_manifold_edges.size()
      << (r.non_manifold_edges.empty() ? "" : ": " + first_few(r.non_manifold_edges)) << "\n";
  out << "  non-manifold vertices " << r.non_manifold_vertices.size()
      << (r.non_manifold_vertices.empty() ? "" : ": " + first_few(r.non_manifold_vertices)) << "\n";
  out << "  inconsistently oriented edges " << r.inconsistent_edges.size()
      << (r.inconsistent_edges.empty() ? "" : ": " + first_few(r.inconsistent_edges))
      << (r.is_orientable ? "" : " (not orientable)") << "\n";
  out << "  degenerate faces " << r.degenerate_faces.size()
      << (r.degenerate_faces.empty() ? "" : ": " + first_few(r.degenerate_faces)) << "\n";
  out << "  duplicate faces " << r.duplicate_faces.size()
      << (r.duplicate_faces.empty() ? "" : ": " + first_few(r.duplicate_faces)) << "\n";
  if (r.self_intersections_checked)
    out << "  self-intersecting face pairs " << r.self_intersections.size() << " (exact predicates)"
        << (r.self_intersections.empty() ? "" : ": " + first_few(r.self_intersections)) << "\n";
  else
    out << "  self-intersections not checked\n";
}

// What the mesh keeps of the file beyond its triangles (TriangleMesh::polygons),
// null where nothing: what every output written from it will have again.
nlohmann::json kept_faces_to_json(const TriangleMesh& mesh) {
  if (!mesh.has_polygons()) return nullptr;
  const PolygonFaces& P = *mesh.polygons;
  int quads = 0, larger = 0;
  for (int p = 0; p < P.num_polygons(); ++p) {
    quads += P.corners_of(p) == 4;
    larger += P.corners_of(p) > 4;
  }
  nlohmann::json textures = nlohmann::json::array();
  for (const MaterialLook& look : P.material_looks)
    if (!look.texture.empty()) textures.push_back(look.texture);
  return {{"polygons", P.num_polygons()},
          {"quads", quads},
          {"polygons_over_4_corners", larger},
          {"texture_coordinates", P.UV.rows()},
          {"normal_slots", P.normal_slots},
          {"materials", P.material.names},
          {"material_libraries", P.material_libraries},
          {"textures", textures}};
}

void print_kept_faces(std::ostream& out, const nlohmann::json& kept) {
  if (kept.is_null()) return;
  out << "  kept for output: " << kept["polygons"] << " polygons (" << kept["quads"] << " quads), "
      << kept["texture_coordinates"] << " texture coordinates, " << kept["normal_slots"] << " normal slots, "
      << kept["materials"].size() << " materials";
  for (const auto& m : kept["materials"]) out << " " << m.get<std::string>();
  out << "\n";
}

int run_info(const InfoOptions& o, const GlobalOptions& global) {
  if (o.path.empty() == o.builtin.empty()) throw InvalidInput("give either a MESH file or --builtin NAME");
  PathChecks().input("MESH", o.path).output("--repair", o.repair_out, mesh_output_extensions()).check();
  TriangleMesh mesh;
  io::MeshReadInfo read_info;
  std::string name;
  const auto t0 = std::chrono::steady_clock::now();
  if (!o.builtin.empty()) {
    mesh = builtin_mesh(o.builtin);
    if (o.input.scale != 1.0) mesh.V *= o.input.scale;
    name = "builtin:" + o.builtin;
    read_info.source_vertices = mesh.num_vertices();
    read_info.source_faces = read_info.source_triangles = mesh.num_faces();
  } else {
    log_info(global, "reading " + o.path);
    mesh = io::read_mesh(o.path, o.input.read_options(), &read_info);
    name = o.path;
  }
  const auto t1 = std::chrono::steady_clock::now();
  validate::MeshAnalysisOptions analysis;
  analysis.check_self_intersections = !o.skip_self_intersections;
  log_info(global, "analysing " + std::to_string(mesh.num_faces()) + " triangles");
  validate::MeshReport report = validate::analyse_mesh(mesh, analysis);
  const auto t2 = std::chrono::steady_clock::now();

  nlohmann::json repair_json;
  validate::MeshReport repaired_report;
  TriangleMesh repaired;
  if (!o.repair_out.empty()) {
    log_info(global, "repairing");
    repaired = mesh;
    const bool polygons_dropped = repaired.has_polygons();
    if (polygons_dropped)
      log_warning("the repaired mesh is written as triangles, without the input's polygons, texture coordinates and "
                  "materials (repairing changes the faces)");
    const int merged = validate::merge_duplicate_vertices(repaired, o.merge_tolerance);
    const validate::OrientationResult oriented = validate::orient_outward(repaired);
    validate::HoleFillingResult holes;
    const validate::MeshReport mid = validate::analyse_mesh(repaired, {false});
    if (mid.is_manifold() && mid.is_oriented())
      holes = validate::fill_holes(repaired);
    else
      log_warning("hole filling skipped: the mesh is still non-manifold after merging and orienting");
    repaired_report = validate::analyse_mesh(repaired, analysis);
    io::write_mesh(o.repair_out, repaired);
    repair_json = {{"output", o.repair_out},
                   {"polygons_dropped", polygons_dropped},
                   {"vertices_merged", merged},
                   {"orientation_was_consistent", oriented.was_consistent},
                   {"vertices_duplicated_to_orient", oriented.vertices_duplicated},
                   {"components_reversed", oriented.components_reversed},
                   {"holes_found", holes.holes_found},
                   {"holes_filled", holes.holes_filled},
                   {"vertices_added", holes.vertices_added},
                   {"faces_added", holes.faces_added},
                   {"report", validate::mesh_report_to_json(repaired_report)}};
  }

  const double read_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  const double analyse_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
  if (o.json) {
    nlohmann::json j = {{"mesh", name},
                        {"groups_selected", o.input.groups},
                        {"scale", o.input.scale},
                        {"source", read_info_to_json(read_info)},
                        {"kept", kept_faces_to_json(mesh)},
                        {"report", validate::mesh_report_to_json(report)},
                        {"timings_ms", {{"read", read_ms}, {"analyse", analyse_ms}}}};
    if (!o.repair_out.empty()) j["repair"] = repair_json;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << name;
    if (!o.input.groups.empty()) {
      std::cout << " (group";
      for (const auto& g : o.input.groups) std::cout << " " << g;
      std::cout << ")";
    }
    std::cout << "\n  source: " << read_info.source_vertices << " vertices, " << read_info.source_faces
              << " faces (" << read_info.polygons_triangulated << " polygons triangulated), "
              << read_info.groups.size() << " groups\n";
    if (read_info.lines_and_points_skipped > 0)
      std::cout << "  " << read_info.lines_and_points_skipped << " lines and points skipped (not surfaces)\n";
    print_kept_faces(std::cout, kept_faces_to_json(mesh));
    print_report(std::cout, report, mesh);
    if (!o.repair_out.empty()) {
      std::cout << "repaired, written to " << o.repair_out << ": merged " << repair_json["vertices_merged"]
                << " vertices, reversed " << repair_json["components_reversed"] << " components, filled "
                << repair_json["holes_filled"] << " of " << repair_json["holes_found"] << " holes\n";
      print_report(std::cout, repaired_report, repaired);
    }
  }
  return 0;
}

}  // namespace

Subcommand register_info(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<InfoOptions>();
  CLI::App* cmd = app.add_subcommand("info", "Validation report of a mesh: counts, components, boundary loops, "
                                             "manifoldness, orientation, genus, degenerate faces, self-intersections");
  cmd->add_option("MESH", o->path, "Mesh file (.obj, .ply, .off, .stl, .gltf, .glb, .fbx, .dae)");
  cmd->add_option("--builtin", o->builtin, "Report on a built-in mesh instead of a file (icosphere, mannequin)");
  o->input.add_to(*cmd);
  cmd->add_flag("--json", o->json, "Print the report as JSON on stdout");
  cmd->add_flag("--no-self-intersections", o->skip_self_intersections, "Skip the exact self-intersection test");
  cmd->add_option("--repair", o->repair_out,
                  "Merge duplicate vertices, orient outward, fill holes (CGAL refine and fair) and write the "
                  "result to this file");
  cmd->add_option("--merge-tolerance", o->merge_tolerance,
                  "Distance below which --repair merges vertices (default 0: identical positions only)")
      ->check(number_in(0, 1e6));
  return {cmd, [o, &global]() { return run_info(*o, global); }};
}

}  // namespace tryon::app
