// tryon bind / tryon deform: coat-to-mesh binding as two separate steps.
#include "cli_common.h"

#include "tryon/bind/binding_io.h"
#include "tryon/bind/garment_binding.h"
#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/core/json_file.h"
#include "tryon/verify/garment_scale.h"

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>

namespace tryon::app {

namespace {
namespace fs = std::filesystem;

struct BindCliOptions {
  std::string body, garment, out, config, backend;
  std::vector<std::string> body_groups, garment_groups;
  PairScaleOptions scale;
  int m = 0;                  // 0: from the config or the default
  double min = -1, max = -1;  // < 0: from the config or the default
  double grid_stride = -1;
  bool json = false;
};

// The configuration file (bind::parse_bind_config), then the flags over it;
// the result obeys the same rules whichever set a value.
bind::BindOptions options_from(const BindCliOptions& o) {
  bind::BindOptions b;
  if (!o.config.empty()) b = bind::parse_bind_config(read_json_file(o.config), o.config);
  if (o.m != 0) b.max_triangles = o.m;
  if (o.min >= 0) b.min_distance = o.min;
  if (o.max >= 0) b.max_distance = o.max;
  if (!o.backend.empty()) b.spatial.backend = spatial::parse_backend(o.backend);
  if (o.grid_stride >= 0) b.spatial.grid_stride = o.grid_stride;
  bind::check_bind_options(b);
  return b;
}

int run_bind(const BindCliOptions& o, const GlobalOptions& global) {
  PathChecks()
      .input("--body", o.body)
      .input("--garment", o.garment)
      .input("--config", o.config)
      .output("-o", o.out)
      .check();
  const bind::BindOptions options = options_from(o);
  io::MeshReadOptions read_body, read_garment;
  read_body.groups = o.body_groups;
  read_body.scale = o.scale.body();
  read_garment.groups = o.garment_groups;
  read_garment.scale = o.scale.garment();
  log_info(global, "reading " + o.body + " and " + o.garment);
  const TriangleMesh body = io::read_mesh(o.body, read_body);
  const TriangleMesh garment = io::read_mesh(o.garment, read_garment);
  warn_if_implausible_body_height(body, o.body);
  verify::check_garment_on_body(body.V, garment.V, o.body, o.garment);
  bind::BindReport report;
  const bind::GarmentBinding binding = bind::bind_garment_to_body(body, garment, options, &report);
  bind::save_binding(o.out, binding);
  if (o.json) {
    std::cout << nlohmann::json{{"body", o.body},
                                {"garment", o.garment},
                                {"binding", o.out},
                                {"backend", spatial::to_string(options.spatial.backend)},
                                {"m", options.max_triangles},
                                {"min", options.min_distance},
                                {"max", options.max_distance},
                                {"body_vertices", body.num_vertices()},
                                {"body_faces", body.num_faces()},
                                {"garment_vertices", report.vertices},
                                {"terms", report.terms},
                                {"fell_back_to_nearest", report.fell_back_to_nearest},
                                {"on_surface", report.on_surface},
                                {"degenerate_body_faces", report.degenerate_body_faces},
                                {"build_ms", report.build_ms},
                                {"query_ms", report.query_ms}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << "bound " << report.vertices << " garment vertices to " << body.num_faces() << " body triangles ("
              << spatial::to_string(options.spatial.backend) << ", m " << options.max_triangles << ", range ["
              << options.min_distance << ", " << options.max_distance << "] m): " << report.terms << " terms, "
              << report.fell_back_to_nearest << " vertices fell back to their nearest triangle, "
              << report.degenerate_body_faces << " zero-area body faces skipped; build " << report.build_ms
              << " ms, query " << report.query_ms << " ms\n";
  }
  return 0;
}

struct DeformCliOptions {
  std::string binding;
  std::vector<std::string> bodies;
  std::string out;
  std::string garment;
  std::vector<std::string> garment_groups;
  MeshInputOptions input;
};

// The faces each output is written with: the bound garment's own file
// (polygons, texture coordinates, groups, materials) where --garment names
// it, else the binding's triangles.
TriangleMesh garment_faces_to_write(const DeformCliOptions& o, const bind::GarmentBinding& binding,
                                    const GlobalOptions& global) {
  TriangleMesh garment;
  if (o.garment.empty()) {
    garment.F = binding.garment_faces;
    log_info(global, "writing the binding's triangles (--garment FILE keeps the garment's polygons, texture "
                     "coordinates, groups and materials)");
    return garment;
  }
  io::MeshReadOptions read;
  read.groups = o.garment_groups;
  garment = io::read_mesh(o.garment, read);
  if (garment.num_vertices() != binding.num_garment_vertices() || garment.F != binding.garment_faces)
    throw InvalidInput(o.garment + ": not the garment of " + o.binding + " (" + std::to_string(garment.num_vertices()) +
                       " vertices and " + std::to_string(garment.num_faces()) + " triangles; the binding has " +
                       std::to_string(binding.num_garment_vertices()) + " and " +
                       std::to_string(binding.garment_faces.rows()) + ", or other faces)");
  garment.N.resize(0, 3);
  return garment;
}

int run_deform(const DeformCliOptions& o, const GlobalOptions& global) {
  PathChecks paths;
  paths.input("--binding", o.binding);
  paths.input("--garment", o.garment);
  for (const std::string& b : o.bodies) paths.input_file_or_folder("--body", b);
  paths.check();
  const bind::GarmentBinding binding = bind::load_binding(o.binding);
  TriangleMesh garment = garment_faces_to_write(o, binding, global);
  // Inputs: body files, or one folder of them (sorted by name).
  std::vector<fs::path> inputs;
  for (const std::string& b : o.bodies) {
    if (fs::is_directory(b)) {
      std::vector<fs::path> in_dir;
      for (const auto& e : fs::directory_iterator(b))
        if (e.is_regular_file()) {
          if (io::is_readable_mesh_extension(io::extension_of(e.path()))) in_dir.push_back(e.path());
        }
      std::sort(in_dir.begin(), in_dir.end());
      inputs.insert(inputs.end(), in_dir.begin(), in_dir.end());
    } else {
      inputs.emplace_back(b);
    }
  }
  if (inputs.empty()) throw InvalidInput("no body frames given");
  const bool sequence = inputs.size() > 1 || fs::is_directory(o.out);
  if (sequence && !fs::is_directory(o.out))
    throw InvalidInput("several bodies: -o must be an existing folder, got " + o.out);
  // Every output is known before the first is written: none may be an input.
  std::vector<fs::path> outputs;
  PathChecks out_paths;
  for (const fs::path& in : inputs) out_paths.input("--body", in.string());
  out_paths.input("--binding", o.binding);
  out_paths.input("--garment", o.garment);
  for (const fs::path& in : inputs) {
    outputs.push_back(sequence ? fs::path(o.out) / (in.stem().string() + "_garment.obj") : fs::path(o.out));
    out_paths.output("-o", outputs.back().string(), mesh_output_extensions());
  }
  out_paths.check();
  std::unique_ptr<bind::GarmentDeformer> deformer;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const TriangleMesh body = io::read_mesh(inputs[i], o.input.read_options());
    bind::check_body_matches(binding, body, inputs[i].string());
    if (!deformer) deformer = std::make_unique<bind::GarmentDeformer>(binding, body.F);
    deformer->deform(body.V, garment.V);
    io::write_mesh(outputs[i], garment);
    if ((i + 1) % 25 == 0) log_info(global, "deformed " + std::to_string(i + 1) + "/" + std::to_string(inputs.size()));
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  log_info(global, "deformed " + std::to_string(inputs.size()) + " frame(s) in " + std::to_string(ms) + " ms (I/O included)");
  return 0;
}

}  // namespace

Subcommand register_bind(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<BindCliOptions>();
  CLI::App* cmd = app.add_subcommand("bind", "Bind a garment to a body (coat-to-mesh): each garment vertex to its m "
                                             "nearest body triangles, stored in a binding file");
  cmd->add_option("--body", o->body, "Rest-pose body mesh")->required();
  cmd->add_option("--garment", o->garment, "Garment mesh on that body")->required();
  cmd->add_option("-o,--out", o->out, "Binding file to write")->required();
  cmd->add_option("--config", o->config, "JSON file with m, min, max, backend, grid_stride (the flags override it)");
  cmd->add_option("--backend", o->backend, "Spatial search: aabb (default), grid (the paper's), brute");
  cmd->add_option("--m", o->m, "Triangles per garment vertex (default 8)")->check(number_in(1, 64));
  cmd->add_option("--min", o->min, "Minimum triangle distance in metres (default 0)")->check(number_in(0, 10));
  cmd->add_option("--max", o->max, "Maximum triangle distance in metres (default 0.05); the nearest is always kept")
      ->check(number_in(0, 10));
  cmd->add_option("--grid-stride", o->grid_stride, "Grid cell size in metres (default 0: mean triangle size)")
      ->check(number_in(0, 10));
  cmd->add_option("--group", o->body_groups, "Keep only these OBJ groups of the body (repeatable, or comma-separated)")
      ->delimiter(',');
  cmd->add_option("--garment-group", o->garment_groups, "Keep only these OBJ groups of the garment (--group is the body's)")
      ->delimiter(',');
  o->scale.add_to(*cmd);
  cmd->add_flag("--json", o->json, "Print the report as JSON");
  return {cmd, [o, &global]() { return run_bind(*o, global); }};
}

Subcommand register_deform(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<DeformCliOptions>();
  CLI::App* cmd = app.add_subcommand("deform", "Rebuild a bound garment on deformed bodies (equation 1 of the paper)");
  cmd->add_option("--binding", o->binding, "Binding file from tryon bind")->required();
  cmd->add_option("--body", o->bodies, "Deformed body mesh(es), or a folder of them (repeatable)")->required();
  cmd->add_option("-o,--out", o->out, "Output garment mesh, or a folder for several bodies")->required();
  cmd->add_option("--garment", o->garment, "The bound garment's file: its polygons, texture coordinates, groups and "
                                           "materials are written with every output (default: triangles only)");
  cmd->add_option("--garment-group", o->garment_groups, "The garment groups tryon bind kept (as its --garment-group)")
      ->delimiter(',');
  o->input.add_to(*cmd);
  return {cmd, [o, &global]() { return run_deform(*o, global); }};
}

}  // namespace tryon::app
