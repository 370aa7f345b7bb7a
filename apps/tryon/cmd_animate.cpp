// tryon animate: the dressed character in motion, end to end.
// tryon demo: the same on the embedded default (generated mannequin and suit).
#include "cli_common.h"
#include "progress.h"

#include "tryon/core/errors.h"
#include "tryon/core/exit_codes.h"
#include "tryon/pipeline/animate.h"
#include "tryon/verify/frame_verifier.h"

#include <iostream>
#include <memory>
#include <sstream>

namespace tryon::app {

namespace {

struct AnimateCliOptions {
  CLI::App* cmd = nullptr;  // what was given on the command line overrides the configuration
  std::string config_file, out, cache;
  std::string body;
  std::string refit_template;
  std::vector<std::string> body_groups;
  PairScaleOptions scale;
  std::vector<std::string> garments, generated;
  std::string motion, reshape, skeleton, skinning, mapping, rig_source, rig_mapping, export_frames;
  bool walk = false, no_refit = false, no_video = false, no_glb = false, no_fail = false, raw = false;
  int first_frame = 0, last_frame = -1, width = 0, height = 0;
  double fps = 0, min_clearance = 0;

  bool given(const std::string& option) const { return cmd->count(option) > 0; }
};

void print_summary(const pipeline::AnimationResult& r, const std::string& out, const GlobalOptions& global) {
  const auto& v = r.report.at("verdict");
  std::ostringstream s;
  s << "verdict: "
    << (r.all_clean       ? "every verified frame is proven clean"
        : r.any_violation ? "penetration found"
                          : "undecided (no proof either way for some frames; report.json says why)")
    << " (" << v.at("frames_clean").get<int>() << " of " << v.at("frames_verified").get<int>() << " frames clean";
  // With contact on, what the paper's method alone gives beside it.
  if (v.contains("raw"))
    s << "; raw, without contact handling: " << v.at("raw").at("frames_clean").get<int>() << " clean, "
      << v.at("raw").at("frames_penetrating").get<int>() << " penetrating";
  if (v.value("frames_unresolved", 0) > 0) s << "; " << v.at("frames_unresolved").get<int>() << " unresolved";
  s << ")\n";
  // The continuous-time proof between consecutive verified frames.
  if (v.contains("intervals") && v.at("intervals").at("mode") != "off") {
    const auto& i = v.at("intervals");
    s << "between frames: " << i.at("clean").get<int>() << " of " << i.at("checked").get<int>() + i.at("unchecked").get<int>()
      << " intervals proven clean";
    if (i.at("penetrating").get<int>() > 0) s << ", " << i.at("penetrating").get<int>() << " penetrating";
    if (i.at("undecided").get<int>() > 0) s << ", " << i.at("undecided").get<int>() << " undecided";
    if (i.at("unchecked").get<int>() > 0)
      s << ", " << i.at("unchecked").get<int>() << " not checked ("
        << i.value("not_checked_because", "verify.continuous_budget spent; verify.continuous 'on' checks all") << ")";
    s << "\n";
  }
  s << "report: " << out << "/report.html";
  if (!global.quiet) std::cerr << s.str() << std::endl;
}

int run_pipeline(const pipeline::PipelineConfig& config, const std::string& out, const std::string& cache,
                 const GlobalOptions& global, bool fail_on_violation) {
  ProgressPrinter printer(global.quiet);
  pipeline::AnimateOptions ao;
  if (!cache.empty()) ao.cache_dir = cache;
  ao.warn = [&](const std::string& message) {
    printer.finish();
    log_warning(message);
  };
  const pipeline::AnimationResult r = pipeline::run_animation(
      config, out, [&](const std::string& stage, int done, int total) { printer.update(stage, done, total); }, ao);
  printer.finish();
  print_summary(r, out, global);
  if (!fail_on_violation) return exit_code::kOk;
  if (r.any_violation) return exit_code::kViolation;
  if (r.any_undecided) return exit_code::kUndecided;
  return exit_code::kOk;
}

int run_animate(const AnimateCliOptions& o, const GlobalOptions& global) {
  PathChecks paths;
  paths.input("--config", o.config_file).input("--body", o.body).input("--motion", o.motion);
  paths.input("--refit-template", o.refit_template);
  for (const std::string& g : o.garments) paths.input("--garment", g);
  paths.input("--reshape", o.reshape).input("--skeleton", o.skeleton).input("--mapping", o.mapping);
  paths.input("--rig-mapping", o.rig_mapping);
  paths.output_folder("--out", o.out).output_folder("--cache", o.cache);
  // The files the run writes into --out may not be inputs either.
  for (const std::string& name : pipeline::output_file_names())
    paths.written("--out", (std::filesystem::path(o.out) / name).string());
  paths.check();
  pipeline::PipelineConfig c =
      o.config_file.empty() ? pipeline::PipelineConfig{} : pipeline::read_pipeline_config(o.config_file);
  // The command line overrides the configuration file.
  // A body named here is read as the options say (scale 1 by default), not
  // with a scale the configuration gave for its own body file.
  if (!o.body.empty()) {
    c.body.file = o.body;
    c.body.groups = o.body_groups;
    c.body.scale = o.scale.body();
  } else if (o.given("--scale") || o.given("--body-scale")) {
    c.body.scale = o.scale.body();
  }
  if (o.given("--garment-scale"))
    for (pipeline::GarmentSource& g : c.garments) g.scale = o.scale.garment();
  if (!o.garments.empty() || !o.generated.empty()) {
    c.garments.clear();
    for (const std::string& g : o.garments) {
      pipeline::GarmentSource s;
      s.file = g;
      s.scale = o.scale.garment();
      c.garments.push_back(s);
    }
    for (const std::string& g : o.generated) {
      pipeline::GarmentSource s;
      s.generate = g;
      c.garments.push_back(s);
    }
  }
  if (!o.motion.empty()) c.motion.bvh = o.motion;
  if (o.walk) c.motion.bvh.clear();
  if (!o.mapping.empty()) c.motion.mapping = o.mapping;
  if (o.given("--first-frame")) c.motion.first_frame = o.first_frame;
  if (o.given("--last-frame")) c.motion.last_frame = o.last_frame;
  if (o.given("--fps")) c.motion.fps = o.fps;
  if (!o.reshape.empty()) c.reshape = pipeline::read_body_parameters(o.reshape, c.body.mannequin);
  if (!o.rig_source.empty()) c.rig.source = o.rig_source;
  if (!o.skeleton.empty()) c.rig.skeleton = o.skeleton;
  if (!o.rig_mapping.empty()) c.rig.mapping = o.rig_mapping;
  if (!o.skinning.empty()) c.rig.skinning = o.skinning;
  if (o.no_refit) c.refit.enabled = false;
  if (o.given("--min-clearance")) c.refit.min_clearance = o.min_clearance;
  if (!o.refit_template.empty()) c.refit.template_body = o.refit_template;
  if (o.given("--width")) c.output.width = o.width;
  if (o.given("--height")) c.output.height = o.height;
  if (o.no_video) c.output.video = false;
  if (o.no_glb) c.output.glb = false;
  if (!o.export_frames.empty()) c.output.frames = o.export_frames;
  if (o.raw) {
    c.rig.contact = "off";
    c.verify.contact_response = "off";
  }
  pipeline::check_pipeline_inputs(c);
  pipeline::check_pipeline_config(c);
  return run_pipeline(c, o.out, o.cache, global, !o.no_fail);
}

}  // namespace

Subcommand register_animate(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<AnimateCliOptions>();
  CLI::App* cmd = o->cmd = app.add_subcommand(
      "animate",
      "Reshape, refit, rig, bind, retarget and animate a dressed body, verifying every frame; writes report.html, "
      "report.json, animation.glb, pictures and a video into --out. Exit 3 if a verified frame penetrates, 5 if "
      "one is undecided.");
  cmd->add_option("--out", o->out, "Output folder (created)")->required();
  cmd->add_option("--config", o->config_file, "Pipeline configuration (JSON, docs/pipeline.md); options below override it");
  cmd->add_option("--body", o->body, "Body mesh (default: the generated mannequin)");
  cmd->add_option("--group", o->body_groups, "Keep only these OBJ groups of the body (repeatable, or comma-separated)")
      ->delimiter(',');
  o->scale.add_to(*cmd, "body", true);  // --scale: the body's, as it always was
  cmd->add_option("--garment", o->garments, "Garment mesh made for the body (repeat for several)");
  cmd->add_option("--generate-garment", o->generated, "Generated garment for the mannequin: shirt, trousers, suit");
  cmd->add_option("--motion", o->motion, "BVH motion (default: the generated walk)");
  cmd->add_flag("--walk", o->walk, "Use the generated walk, even if the configuration names a BVH");
  cmd->add_option("--mapping", o->mapping, "Joint mapping override (JSON, docs/motion.md)");
  cmd->add_option("--first-frame", o->first_frame, "First motion frame (source frames)")->check(number_in(0, 1e9));
  cmd->add_option("--last-frame", o->last_frame, "Last motion frame, inclusive (-1: the last); past the end is refused")
      ->check(number_in(-1, 1e9));
  cmd->add_option("--fps", o->fps, "Subsample the motion to this rate")->check(number_above_at_most(0, 240));
  cmd->add_option("--reshape", o->reshape, "Body parameters (JSON: height, shoulder_width, chest_girth, waist_girth, "
                                           "hip_girth, arm_length, leg_length; metres)");
  cmd->add_option("--rig", o->rig_source,
                  "Where skeleton and skin weights come from: auto (default: a glTF/FBX/Collada body's own rig "
                  "when it has one, else ours embedded), file (the body's own, required) or embed (ours)")
      ->check(CLI::IsMember({"auto", "file", "embed"}));
  cmd->add_option("--rig-mapping", o->rig_mapping,
                  "Joint mapping override for the body's own skeleton (JSON as for --mapping, naming its joints)");
  cmd->add_option("--skeleton", o->skeleton, "Skeleton file to use instead of embedding one");
  cmd->add_option("--skinning", o->skinning, "lbs (linear blend, default) or dqs (dual quaternion)");
  cmd->add_flag("--no-refit", o->no_refit, "Use the garments as given");
  cmd->add_option("--refit-template", o->refit_template,
                  "The body the garments were made for, when --body is a reshaped copy of it (same vertices and "
                  "faces; read with --group and the body's scale): the garments are refitted from it");
  cmd->add_option("--min-clearance", o->min_clearance, "Refit: minimum garment-to-skin distance, metres")
      ->check(number_in(0, 0.05));
  cmd->add_option("--width", o->width, "Picture width, pixels")->check(number_in(16, 8192));
  cmd->add_option("--height", o->height, "Picture height, pixels")->check(number_in(16, 8192));
  cmd->add_flag("--no-video", o->no_video, "Do not write animation.mp4");
  cmd->add_flag("--no-glb", o->no_glb, "Do not write animation.glb");
  cmd->add_flag("--no-fail", o->no_fail, "Exit 0 even if a frame penetrates");
  cmd->add_flag("--raw", o->raw,
                "No contact handling (rig.contact and verify.contact_response off): the frames as skinning and "
                "coat-to-mesh make them, the paper's method alone");
  cmd->add_option("--export-frames", o->export_frames,
                  "Write each verified frame's meshes as verified into DIR/frames (obj or ply; output.frame_list "
                  "chooses frames), for tryon verify --frames")
      ->check(CLI::IsMember({"obj", "ply"}));
  cmd->add_option("--cache", o->cache, "Rig cache folder (default: <out>/cache)");
  return {cmd, [o, &global]() { return run_animate(*o, global); }};
}

Subcommand register_demo(CLI::App& app, const GlobalOptions& global) {
  struct DemoOptions {
    std::string out, bvh = "/usr/share/assimp/models/BVH/01_03.bvh";
    bool quick = false;
  };
  auto o = std::make_shared<DemoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "demo", "The full pipeline on the embedded default: the generated mannequin reshaped, its suit refitted, rigged, "
              "bound and driven by CMU motion capture 01_03 (climbing; a generated walk if absent), every frame "
              "verified; opens with report.html in --out");
  cmd->add_option("--out", o->out, "Output folder (created)")->required();
  cmd->add_option("--motion", o->bvh,
                  "The BVH to use; without this option, CMU 01_03 from assimp-testmodels, or the generated walk if "
                  "that is not installed")
      ->capture_default_str();
  cmd->add_flag("--quick", o->quick, "A small version (seconds): small meshes, 2 s of motion, small pictures");
  return {cmd, [o, cmd, &global]() {
            // A motion the user named must exist; only the default may fall back.
            PathChecks paths;
            if (cmd->count("--motion") > 0) paths.input("--motion", o->bvh);
            paths.output_folder("--out", o->out).check();
            const pipeline::PipelineConfig c = pipeline::demo_config(o->bvh, o->quick);
            if (c.motion.bvh.empty())
              log_warning(o->bvh + " not found (Debian package assimp-testmodels): using the generated walk");
            return run_pipeline(c, o->out, "", global, false);
          }};
}

}  // namespace tryon::app
