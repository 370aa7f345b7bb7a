// tryon mhclo-place: put a MakeHuman garment where MakeHuman puts it.
#include "cli_common.h"

#include "tryon/core/errors.h"
#include "tryon/io/mhclo.h"

#include <memory>

namespace tryon::app {

namespace {

struct MhcloOptions {
  std::string base, mhclo, garment, out;
  double scale = 1.0;
};

int run_mhclo_place(const MhcloOptions& o, const GlobalOptions& global) {
  PathChecks()
      .input("--base", o.base)
      .input("--mhclo", o.mhclo)
      .input("--garment", o.garment)
      .output("-o", o.out, mesh_output_extensions())
      .check();
  // The fitting refers to base.obj's full vertex list, in its own units: the
  // base is read whole and unscaled, the result scaled at the end.
  const TriangleMesh base = io::read_mesh(o.base);
  const io::MhcloFitting fit = io::read_mhclo(o.mhclo);
  io::check_mhclo_base(fit, base, o.base);
  TriangleMesh garment = io::read_mesh(o.garment);
  if (static_cast<int>(fit.rows.size()) != garment.num_vertices())
    throw InvalidInput(o.mhclo + " places " + std::to_string(fit.rows.size()) + " vertices but " + o.garment +
                       " has " + std::to_string(garment.num_vertices()));
  garment.V = io::place_mhclo_garment(fit, base.V) * o.scale;
  io::write_mesh(o.out, garment);
  log_info(global, "placed " + std::to_string(garment.num_vertices()) + " vertices of " + fit.name + " on " + o.base +
                       ", wrote " + o.out);
  return 0;
}

}  // namespace

Subcommand register_mhclo_place(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<MhcloOptions>();
  CLI::App* cmd = app.add_subcommand("mhclo-place", "Place a MakeHuman garment on a base mesh by its .mhclo fitting "
                                                    "(each vertex from three base vertices, weights and an offset)");
  cmd->add_option("--base", o->base, "MakeHuman base mesh (all groups, e.g. base.obj or a reshaped copy)")->required();
  cmd->add_option("--mhclo", o->mhclo, "The garment's .mhclo file")->required();
  cmd->add_option("--garment", o->garment, "The garment's .obj (its faces are kept)")->required();
  cmd->add_option("-o,--out", o->out, "Output mesh")->required();
  cmd->add_option("--scale", o->scale, "Multiply the placed coordinates (0.1: decimetres to metres)")
      ->check(number_above(0));
  return {cmd, [o, &global]() { return run_mhclo_place(*o, global); }};
}

}  // namespace tryon::app
