// tryon convert: read any supported mesh, write OBJ or PLY.
#include "cli_common.h"

#include <iostream>
#include <memory>

namespace tryon::app {

namespace {

struct ConvertOptions {
  std::string in, out;
  MeshInputOptions input;
};

int run_convert(const ConvertOptions& o, const GlobalOptions& global) {
  PathChecks().input("IN", o.in).output("OUT", o.out, mesh_output_extensions()).check();
  io::MeshReadInfo info;
  log_info(global, "reading " + o.in);
  const TriangleMesh mesh = io::read_mesh(o.in, o.input.read_options(), &info);
  io::write_mesh(o.out, mesh);
  log_info(global, "wrote " + o.out + ": " + std::to_string(mesh.num_vertices()) + " vertices, " +
                       std::to_string(mesh.num_faces()) + " triangles");
  return 0;
}

}  // namespace

Subcommand register_convert(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<ConvertOptions>();
  CLI::App* cmd = app.add_subcommand("convert", "Convert a mesh (.obj, .ply, .off, .stl, .gltf, .glb, .fbx, .dae) to .obj or .ply, "
                                                "optionally selecting groups and scaling");
  cmd->add_option("IN", o->in, "Input mesh")->required();
  cmd->add_option("OUT", o->out, "Output mesh (.obj keeps groups; .ply)")->required();
  o->input.add_to(*cmd);
  return {cmd, [o, &global]() { return run_convert(*o, global); }};
}

}  // namespace tryon::app
