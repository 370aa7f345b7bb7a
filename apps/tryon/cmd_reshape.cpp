// tryon train-model: fit the linear shape model (MakeHuman or mannequin
// population). tryon reshape: a body from seven parameters. tryon measure:
// the tape measure on a body (docs/reshape.md).
#include "cli_common.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/reshape/shape_model.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

namespace tryon::app {

namespace {
namespace fs = std::filesystem;
using reshape::kNumParameters;
using reshape::parameter_names;
using reshape::ParameterVector;

std::string metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", v);
  return buf;
}

// ---------------------------------------------------------------- train-model
struct TrainOptions {
  std::string makehuman_dir, out, population_out;
  int mannequin_count = 0;
  int count = 550;
  std::uint64_t seed = 1;
  std::string sampling = "anthropometric";
  bool sampling_given = false;
};

int run_train(const TrainOptions& o, const GlobalOptions& global) {
  const bool has_mh = !o.makehuman_dir.empty(), has_mq = o.mannequin_count > 0;
  if (has_mh == has_mq) throw InvalidInput("give exactly one of --makehuman DIR and --mannequin N");
  if (has_mh && (o.count < 10 || o.count > 100000))
    throw InvalidInput("--count " + std::to_string(o.count) + " is outside [10, 100000]");
  if (has_mq && (o.mannequin_count < 10 || o.mannequin_count > 10000))
    throw InvalidInput("--mannequin " + std::to_string(o.mannequin_count) + " is outside [10, 10000]");
  if (has_mq && o.sampling_given)
    throw InvalidInput("--sampling chooses MakeHuman bodies; the mannequin population is always anthropometric");
  // Training takes seconds to minutes: the paths are checked first.
  PathChecks()
      .input_folder("--makehuman", o.makehuman_dir)
      .output("-o", o.out)
      .output("--population", o.population_out, {"json"})
      .check();
  const auto t0 = std::chrono::steady_clock::now();
  reshape::TrainingSet training;
  if (has_mh) {
    log_info(global, "reading MakeHuman data from " + o.makehuman_dir);
    const reshape::MakehumanData data = reshape::read_makehuman_data(o.makehuman_dir);
    const bool sliders = o.sampling == "sliders";
    log_info(global, sliders ? "sampling and measuring " + std::to_string(o.count) + " MakeHuman bodies (slider sampling)"
                             : "fitting " + std::to_string(o.count) +
                                   " MakeHuman bodies to adults of the anthropometric survey law, and measuring them");
    training = reshape::makehuman_training_set(
        data, o.count, o.seed,
        sliders ? reshape::MakehumanPopulation::sliders : reshape::MakehumanPopulation::anthropometric);
  } else {
    log_info(global, "generating and measuring " + std::to_string(o.mannequin_count) + " mannequins");
    training = reshape::mannequin_training_set(o.mannequin_count, o.seed);
  }
  const reshape::ShapeModel model = reshape::fit_shape_model(training);
  std::string population;
  if (!o.population_out.empty()) {
    nlohmann::ordered_json bodies = nlohmann::ordered_json::array();
    for (Eigen::Index j = 0; j < training.parameters.cols(); ++j) {
      nlohmann::ordered_json b, src, measured;
      for (const auto& [name, v] : training.sources[static_cast<std::size_t>(j)]) src[name] = v;
      for (int i = 0; i < kNumParameters; ++i) measured[parameter_names()[i]] = training.parameters(i, j);
      b["source"] = src;
      b["measured"] = measured;
      const auto k = static_cast<std::size_t>(j);
      if (!training.groups.empty()) b["group"] = training.groups[k];
      if (!training.in_feasibility.empty()) b["in_feasibility"] = static_cast<bool>(training.in_feasibility[k]);
      bodies.push_back(b);
    }
    nlohmann::ordered_json pj;
    pj["template"] = model.shape_template.name;
    pj["seed"] = o.seed;
    if (has_mh) pj["sampling"] = o.sampling;
    pj["units"] = "measured values in metres";
    pj["bodies"] = bodies;
    population = pj.dump(1) + "\n";
  }
  reshape::write_shape_model(o.out, model);
  if (!o.population_out.empty()) {
    write_file_atomically(o.population_out, [&](std::ostream& s) { s << population; });
    log_info(global, "wrote " + o.population_out);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  log_info(global, "wrote " + o.out + ": template " + model.shape_template.name + ", " +
                       std::to_string(model.num_training_bodies) + " bodies, " +
                       std::to_string(model.basis.cols()) + " PCA components, feasibility " +
                       reshape::threshold_summary(model.feasibility) + ", " +
                       metres(seconds) + " s");
  return 0;
}

// -------------------------------------------------------------------- reshape
struct ReshapeCliOptions {
  std::string model, params, out, report, template_name, base_out, makehuman_dir;
  std::array<std::optional<double>, kNumParameters> values;
  bool force = false;
  bool no_correction = false;
  bool no_self_intersection_check = false;
};

nlohmann::ordered_json report_json(const reshape::ReshapeResult& r) {
  nlohmann::ordered_json j, p;
  for (int i = 0; i < kNumParameters; ++i) {
    nlohmann::ordered_json e;
    e["requested"] = r.requested[i];
    e["measured"] = r.measured[i];
    p[parameter_names()[i]] = e;
  }
  j["parameters"] = p;
  j["feasible"] = r.feasibility.is_feasible;
  j["reasons"] = r.feasibility.reasons;
  if (r.self_intersections.is_checked) {
    // What the exact self-intersection test found and the separation did (no
    // timing: the report is deterministic).
    nlohmann::ordered_json si;
    si["found"] = r.self_intersections.pairs_found;
    si["remaining"] = r.self_intersections.pairs_remaining;
    si["repair_iterations"] = r.self_intersections.iterations;
    si["vertices_moved"] = r.self_intersections.vertices_moved;
    si["max_displacement"] = r.self_intersections.max_displacement;
    j["self_intersections"] = si;
  } else {
    j["self_intersections"] = nullptr;  // not checked (--no-self-intersection-check)
  }
  return j;
}

// The reshaped body with base.obj's own faces for its body group: its
// polygons, texture coordinates and materials (the model keeps triangles only).
TriangleMesh with_base_faces(const TriangleMesh& reshaped, const TriangleMesh& base) {
  TriangleMesh body = select_groups(base, {"body"});
  if (body.F != reshaped.F || body.num_vertices() != reshaped.num_vertices())
    throw InvalidInput("base.obj's body group is not the model's body (other faces)");
  body.V = reshaped.V;
  body.N.resize(0, 3);
  return body;
}

int run_reshape(const ReshapeCliOptions& o, const GlobalOptions& global) {
  // Every input is checked and the body computed before anything is written.
  ParameterVector p;
  bool any_flag = false;
  for (const auto& v : o.values) any_flag = any_flag || v.has_value();
  if (!o.params.empty()) {
    if (any_flag) throw InvalidInput("give either --params FILE or the seven values, not both");
    p = reshape::read_parameters_json(o.params);
  } else {
    const char* flags[kNumParameters] = {"--height", "--shoulder", "--chest", "--waist", "--hip", "--arm", "--leg"};
    for (int i = 0; i < kNumParameters; ++i) {
      if (!o.values[i]) throw InvalidInput(std::string("missing ") + flags[i] + " (or give --params FILE)");
      p[i] = *o.values[i];
    }
  }
  reshape::check_parameter_values(p);
  PathChecks()
      .input("--model", o.model)
      .input("--params", o.params)
      .input_folder("--makehuman", o.makehuman_dir)
      .output("-o", o.out, mesh_output_extensions())
      .output("--report", o.report, {"json"})
      .output("--base-out", o.base_out, mesh_output_extensions())
      .check();
  const reshape::ShapeModel model = reshape::read_shape_model(o.model);
  if (!o.template_name.empty() && model.shape_template.name != o.template_name)
    throw InvalidInput(o.model + ": the model is of template \"" + model.shape_template.name + "\", not \"" +
                       o.template_name + "\"");
  if (!o.base_out.empty() && o.makehuman_dir.empty()) throw InvalidInput("--base-out needs --makehuman DIR");
  std::optional<TriangleMesh> base;
  if (!o.makehuman_dir.empty()) {
    // base.obj: the -o body's own polygons, texture coordinates and
    // materials, and with --base-out a reshaped copy of every vertex, face
    // and group, metres.
    if (model.shape_template.name != "makehuman")
      throw InvalidInput("--makehuman needs a MakeHuman model, " + o.model + " is of template \"" +
                         model.shape_template.name + "\"");
    io::MeshReadOptions mo;
    mo.scale = 0.1;
    base = io::read_mesh(fs::path(o.makehuman_dir) / "base.obj", mo);
    if (base->num_vertices() != model.shape_template.num_vertices)
      throw InvalidInput(o.makehuman_dir + "/base.obj has " + std::to_string(base->num_vertices()) +
                         " vertices, the model " + std::to_string(model.shape_template.num_vertices));
  }
  reshape::ReshapeOptions ro;
  ro.is_forced = o.force;
  if (o.no_correction) ro.correction_iterations = 0;
  ro.remove_self_intersections = !o.no_self_intersection_check;
  const reshape::ReshapeResult r = reshape::reshape_body(model, p, ro);
  if (!r.feasibility.is_feasible)
    for (const std::string& s : r.feasibility.reasons) log_warning("not reasonable (forced): " + s);
  const reshape::SelfIntersectionRepair& si = r.self_intersections;
  if (si.pairs_found > 0)
    log_info(global, "separated " + std::to_string(si.pairs_found) + " self-intersecting face pairs: " +
                         std::to_string(si.iterations) + " steps, " + std::to_string(si.vertices_moved) +
                         " vertices moved by at most " + metres(si.max_displacement) + " m, " +
                         std::to_string(static_cast<int>(std::lround(1000 * si.seconds))) + " ms");
  if (si.pairs_remaining > 0)
    log_warning(std::to_string(si.pairs_remaining) + " self-intersecting face pairs remain (forced request)");
  const std::string report = report_json(r).dump(2) + "\n";
  io::write_mesh(o.out, base ? with_base_faces(r.body, *base) : r.body);
  log_info(global, "wrote " + o.out + ": " + std::to_string(r.body.num_vertices()) + " vertices, " +
                       std::to_string(r.body.num_faces()) + " triangles");
  if (!o.base_out.empty()) {
    base->V = r.V_all;
    io::write_mesh(o.base_out, *base);
    log_info(global, "wrote " + o.base_out + ": all " + std::to_string(base->num_vertices()) +
                         " base.obj vertices and groups, metres (tryon mhclo-place --base " + o.base_out + ")");
  }
  if (!o.report.empty()) {
    write_file_atomically(o.report, [&](std::ostream& s) { s << report; });
    log_info(global, "wrote " + o.report);
  }
  for (int i = 0; i < kNumParameters; ++i)
    log_info(global, parameter_names()[i] + ": requested " + metres(r.requested[i]) + " m, measured " +
                         metres(r.measured[i]) + " m");
  return 0;
}

// -------------------------------------------------------------------- measure
struct MeasureCliOptions {
  std::string body, template_name, definition, svg;
  bool json = false;
  MeshInputOptions input;
};

int run_measure(const MeasureCliOptions& o, const GlobalOptions& global) {
  if (!o.template_name.empty() && !o.definition.empty()) throw InvalidInput("give --template or --definition, not both");
  PathChecks().input("BODY", o.body).input("--definition", o.definition).output("--svg", o.svg, {"svg"}).check();
  TriangleMesh mesh = io::read_mesh(o.body, o.input.read_options());
  std::optional<reshape::MeasureDefinition> def;
  if (!o.definition.empty())
    def = reshape::read_measure_definition(o.definition);
  else if (!o.template_name.empty())
    def = reshape::builtin_measure_definition(o.template_name);
  else {
    def = reshape::recognise_template(mesh.num_vertices(), mesh.num_faces());
    // A whole MakeHuman base.obj: measure its body group.
    if (!def && mesh.has_groups() && o.input.groups.empty() &&
        std::find(mesh.group_names.begin(), mesh.group_names.end(), "body") != mesh.group_names.end()) {
      TriangleMesh b = select_groups(mesh, {"body"});
      def = reshape::recognise_template(b.num_vertices(), b.num_faces());
      if (def) mesh = std::move(b);
    }
  }
  if (!def)
    throw InvalidInput(o.body + ": " + std::to_string(mesh.num_vertices()) + " vertices, " +
                       std::to_string(mesh.num_faces()) +
                       " triangles: not a known template (makehuman body: 13380 / 26756, mannequin: 6449 / 12894); "
                       "give --template or --definition");
  if (mesh.num_vertices() != def->num_vertices || mesh.num_faces() != def->num_faces)
    throw InvalidInput(o.body + ": " + std::to_string(mesh.num_vertices()) + " vertices and " +
                       std::to_string(mesh.num_faces()) + " triangles, template \"" + def->name + "\" has " +
                       std::to_string(def->num_vertices) + " and " + std::to_string(def->num_faces));
  warn_if_implausible_body_height(mesh, o.body);
  const reshape::BodyMeasurements m = reshape::measure_body(mesh, *def);
  std::string svg;
  if (!o.svg.empty()) svg = reshape::measurement_svg(mesh, m, "tape measure, template " + def->name);
  if (o.json) {
    nlohmann::ordered_json j, p;
    j["file"] = o.body;
    j["template"] = def->name;
    for (int i = 0; i < kNumParameters; ++i) p[parameter_names()[i]] = m.values[i];
    j["parameters"] = p;
    j["levels"] = {{"floor", m.floor_y}, {"chest", m.chest.y}, {"waist", m.waist.y}, {"hip", m.hip.y}};
    j["loops"] = {{"chest", m.chest.num_loops}, {"waist", m.waist.num_loops}, {"hip", m.hip.num_loops}};
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%s (template %s), metres\n", o.body.c_str(), def->name.c_str());
    for (int i = 0; i < kNumParameters; ++i) std::printf("  %-15s %.4f\n", parameter_names()[i].c_str(), m.values[i]);
  }
  if (!o.svg.empty()) {
    write_file_atomically(o.svg, [&](std::ostream& s) { s << svg; });
    log_info(global, "wrote " + o.svg);
  }
  return 0;
}

}  // namespace

Subcommand register_train_model(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<TrainOptions>();
  CLI::App* cmd = app.add_subcommand("train-model", "Fit the linear shape model (PCA + least squares, Chu et al.) "
                                                    "on a sampled, measured population and save it");
  cmd->add_option("--makehuman", o->makehuman_dir, "MakeHuman data folder (base.obj, targets/)");
  cmd->add_option("--mannequin", o->mannequin_count, "Train on N generated mannequins instead")->check(number_in(10, 10000));
  cmd->add_option("--count", o->count, "MakeHuman bodies to sample")->check(number_in(10, 100000))->capture_default_str();
  cmd->add_option("--seed", o->seed, "Population seed")->capture_default_str();
  cmd->add_option_function<std::string>(
         "--sampling",
         [o](const std::string& v) {
           o->sampling = v;
           o->sampling_given = true;
         },
         "MakeHuman population: anthropometric (adults of the ANSUR II survey law, MakeHuman's modifiers fitted to "
         "each; default) or sliders (MakeHuman's slider sampling)")
      ->check(CLI::IsMember({"anthropometric", "sliders"}));
  cmd->add_option("-o,--out", o->out, "Output model file")->required();
  cmd->add_option("--population", o->population_out,
                  "Also write the training bodies: what generated each one and its measured values (JSON)");
  return {cmd, [o, &global]() { return run_train(*o, global); }};
}

Subcommand register_reshape(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<ReshapeCliOptions>();
  CLI::App* cmd = app.add_subcommand("reshape", "A body from seven parameters (metres) with a trained shape model; "
                                                "an unreasonable request is refused unless --force");
  cmd->add_option("--model", o->model, "Shape model (tryon train-model)")->required();
  const char* flags[kNumParameters] = {"--height", "--shoulder", "--chest", "--waist", "--hip", "--arm", "--leg"};
  // The standards' names (docs/reshape.md, "Measurements"), as a person's tape gives them.
  const char* help[kNumParameters] = {
      "Stature: floor to the top of the head",
      "Biacromial breadth: between the two acromia (shoulder tips)",
      "Chest or bust girth at nipple level",
      "Waist girth at the navel (omphalion)",
      "Hip (buttock) girth at the greatest protrusion of the buttocks",
      "Arm length: shoulder over the elbow to the wrist, arm straight",
      "Crotch height (inside leg): crotch to the floor"};
  for (int i = 0; i < kNumParameters; ++i)
    cmd->add_option_function<double>(
           flags[i], [o, i](const double& v) { o->values[i] = v; }, std::string(help[i]) + ", metres")
        ->check(number_above(0));
  cmd->add_option("--params", o->params,
                  "Parameters JSON file (height, shoulder_width, chest_girth, waist_girth, hip_girth, arm_length, "
                  "leg_length) instead of the seven flags");
  cmd->add_option("-o,--out", o->out, "Output body mesh (.obj or .ply)")->required();
  cmd->add_option("--report", o->report, "Write requested versus measured values and the feasibility (JSON)");
  cmd->add_option("--template", o->template_name, "Refuse a model of another template (makehuman, mannequin)");
  cmd->add_option("--base-out", o->base_out,
                  "Also write the reshaped MakeHuman base mesh: every base.obj vertex (helpers moved with the skin), "
                  "face and group, metres; for tryon mhclo-place --base (needs --makehuman)");
  cmd->add_option("--makehuman", o->makehuman_dir, "MakeHuman data folder: -o keeps base.obj's polygons, texture coordinates and "
                                               "materials; --base-out writes all of base.obj reshaped");
  cmd->add_flag("--force", o->force, "Reshape even an unreasonable request");
  cmd->add_flag("--no-correction", o->no_correction, "Linear prediction only (no measurement correction)");
  cmd->add_flag("--no-self-intersection-check", o->no_self_intersection_check,
                "Skip the exact self-intersection test and the separation of intersecting faces");
  return {cmd, [o, &global]() { return run_reshape(*o, global); }};
}

Subcommand register_measure(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<MeasureCliOptions>();
  CLI::App* cmd = app.add_subcommand("measure", "The tape measure: the seven parameters of a body of a known "
                                                "template (recognised by its vertex and face counts)");
  cmd->add_option("body", o->body, "Body mesh (metres; --scale 0.1 for MakeHuman's base.obj)")->required();
  o->input.add_to(*cmd);
  cmd->add_option("--template", o->template_name, "Built-in definition: makehuman or mannequin");
  cmd->add_option("--definition", o->definition, "Measure definition JSON file (format of data/measure/*.json)");
  cmd->add_option("--svg", o->svg, "Write a picture of the planes and landmarks (SVG)");
  cmd->add_flag("--json", o->json, "Print JSON");
  return {cmd, [o, &global]() { return run_measure(*o, global); }};
}

}  // namespace tryon::app
