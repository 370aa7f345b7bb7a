// tryon generate: the embedded default body (mannequin), its joints and a
// garment made for it. tryon population: N mannequins in correspondence.
#include "cli_common.h"

#include "tryon/body/garment.h"
#include "tryon/body/mannequin.h"
#include "tryon/body/population.h"
#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

namespace tryon::app {

namespace {
namespace fs = std::filesystem;

void add_body_options(CLI::App& cmd, body::BodyParameters& p) {
  // The ranges and ratios between the values are checked together (body::check_body_parameters).
  cmd.add_option("--height", p.height, "Standing height, metres [1.40, 2.10]")->check(number_above(0))->capture_default_str();
  cmd.add_option("--shoulder", p.shoulder_width, "Distance between the shoulder joints, metres")
      ->check(number_above(0))
      ->capture_default_str();
  cmd.add_option("--chest", p.chest_girth, "Chest girth, metres")->check(number_above(0))->capture_default_str();
  cmd.add_option("--waist", p.waist_girth, "Waist girth, metres")->check(number_above(0))->capture_default_str();
  cmd.add_option("--hip", p.hip_girth, "Hip girth, metres")->check(number_above(0))->capture_default_str();
  cmd.add_option("--arm", p.arm_length, "Arm length shoulder-elbow-wrist, metres")->check(number_above(0))->capture_default_str();
  cmd.add_option("--leg", p.leg_length, "Leg length hip-knee-ankle, metres")->check(number_above(0))->capture_default_str();
}

struct GenerateOptions {
  std::string body_out, garment, garment_out, joints_out;
  body::BodyParameters parameters;
  int faces = 12894;
  std::uint64_t seed = 0;
  double ease = 0.015;
  int garment_faces = 0;
};

int run_generate(const GenerateOptions& o, const GlobalOptions& global) {
  if (!o.garment.empty() && o.garment_out.empty()) throw InvalidInput("--garment needs --garment-out FILE");
  if (o.garment.empty() && !o.garment_out.empty()) throw InvalidInput("--garment-out needs --garment shirt|trousers|suit");
  PathChecks()
      .output("--body", o.body_out, mesh_output_extensions())
      .output("--garment-out", o.garment_out, mesh_output_extensions())
      .output("--joints", o.joints_out, {"json"})
      .check();
  body::check_body_parameters(o.parameters);
  if (o.faces < 1000 || o.faces > 600000)
    throw InvalidInput("--faces " + std::to_string(o.faces) + " is outside the accepted range [1000, 600000]");
  // Everything is computed (and every input checked) before anything is written.
  std::optional<body::GarmentType> type;
  if (!o.garment.empty()) type = body::parse_garment_type(o.garment);
  body::GarmentOptions go;
  go.ease = o.ease;
  go.target_faces = o.garment_faces;
  if (type) body::check_garment_options(*type, go);
  body::MannequinOptions mo;
  mo.target_faces = o.faces;
  mo.seed = o.seed;
  log_info(global, "generating the mannequin (" + std::to_string(o.faces) + " faces)");
  const body::Mannequin m = body::generate_mannequin(o.parameters, mo);
  body::Garment garment;
  if (type) {
    log_info(global, std::string("fitting the ") + body::to_string(*type));
    garment = body::generate_garment(m, *type, go);
  }
  io::write_mesh(o.body_out, m.mesh);
  log_info(global, "wrote " + o.body_out + ": " + std::to_string(m.mesh.num_vertices()) + " vertices, " +
                       std::to_string(m.mesh.num_faces()) + " triangles");
  if (type) {
    io::write_mesh(o.garment_out, garment.mesh);
    log_info(global, "wrote " + o.garment_out + ": " + std::to_string(garment.mesh.num_vertices()) + " vertices, " +
                         std::to_string(garment.mesh.num_faces()) + " triangles");
  }
  if (!o.joints_out.empty()) {
    const std::string text = body::joints_to_json(m);
    write_file_atomically(o.joints_out, [&](std::ostream& s) { s << text; });
    log_info(global, "wrote " + o.joints_out);
  }
  return 0;
}

struct PopulationOptions {
  int count = 0;
  std::uint64_t seed = 0;
  std::string out;
  int faces = 12894;
};

int run_population(const PopulationOptions& o, const GlobalOptions& global) {
  PathChecks().output_folder("--out", o.out).check();
  const std::vector<body::PopulationMember> members = body::sample_population(o.count, o.seed);
  if (o.faces < 1000 || o.faces > 600000)
    throw InvalidInput("--faces " + std::to_string(o.faces) + " is outside the accepted range [1000, 600000]");
  fs::create_directories(o.out);
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < members.size(); ++i) {
    const auto& mem = members[i];
    body::MannequinOptions mo;
    mo.target_faces = o.faces;
    mo.seed = mem.seed;
    const body::Mannequin m = body::generate_mannequin(mem.parameters, mo);
    char name[32];
    std::snprintf(name, sizeof name, "body_%04zu.obj", i);
    io::write_mesh(fs::path(o.out) / name, m.mesh);
    const auto& p = mem.parameters;
    nlohmann::ordered_json e;
    e["file"] = name;
    e["seed"] = mem.seed;
    e["height"] = p.height;
    e["shoulder_width"] = p.shoulder_width;
    e["chest_girth"] = p.chest_girth;
    e["waist_girth"] = p.waist_girth;
    e["hip_girth"] = p.hip_girth;
    e["arm_length"] = p.arm_length;
    e["leg_length"] = p.leg_length;
    nlohmann::ordered_json joints;
    for (const body::Joint& j : m.joints) joints[j.name] = {j.position.x(), j.position.y(), j.position.z()};
    e["joints"] = joints;
    list.push_back(e);
    log_info(global, "wrote " + (fs::path(o.out) / name).string());
  }
  nlohmann::ordered_json j;
  j["count"] = o.count;
  j["seed"] = o.seed;
  j["faces"] = o.faces;
  j["units"] = "metres; y up; facing +z; left is +x; T-pose";
  j["bodies"] = list;
  const std::string text = j.dump(2) + "\n";
  write_file_atomically(fs::path(o.out) / "parameters.json", [&](std::ostream& s) { s << text; });
  log_info(global, "wrote " + (fs::path(o.out) / "parameters.json").string());
  return 0;
}

}  // namespace

Subcommand register_generate(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<GenerateOptions>();
  CLI::App* cmd = app.add_subcommand("generate", "Generate the embedded default body (a mannequin in T-pose with "
                                                 "ground-truth joints) and optionally a garment made for it");
  cmd->add_option("--body", o->body_out, "Output body mesh (.obj or .ply)")->required();
  cmd->add_option("--garment", o->garment, "Garment to fit: shirt, trousers or suit");
  cmd->add_option("--garment-out", o->garment_out, "Output garment mesh");
  add_body_options(*cmd, o->parameters);
  cmd->add_option("--faces", o->faces, "Body triangles")->check(number_in(1000, 600000))->capture_default_str();
  cmd->add_option("--seed", o->seed, "Secondary shape (0: neutral)")->capture_default_str();
  cmd->add_option("--ease", o->ease, "Garment distance from the skin, metres")->check(number_in(0.005, 0.03))->capture_default_str();
  cmd->add_option("--garment-faces", o->garment_faces, "Garment triangles (0: 5973, suit 18890)")
      ->check(number_in(0, 1e7))
      ->capture_default_str();
  cmd->add_option("--joints", o->joints_out, "Output joints (skeleton file, JSON)");
  return {cmd, [o, &global]() { return run_generate(*o, global); }};
}

Subcommand register_population(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<PopulationOptions>();
  CLI::App* cmd = app.add_subcommand("population", "Write N mannequins in correspondence (same faces) with their "
                                                   "parameters (parameters.json)");
  cmd->add_option("--count", o->count, "Number of bodies")->required()->check(number_in(1, 10000));
  cmd->add_option("--seed", o->seed, "Random seed")->capture_default_str();
  cmd->add_option("--out", o->out, "Output folder (created if missing)")->required();
  cmd->add_option("--faces", o->faces, "Triangles per body")->check(number_in(1000, 600000))->capture_default_str();
  return {cmd, [o, &global]() { return run_population(*o, global); }};
}

}  // namespace tryon::app
