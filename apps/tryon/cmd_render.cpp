// tryon render: a picture of a body and its garments (Embree ray casting),
// with the garment faces that cross the body painted red on request.
#include "cli_common.h"

#include "tryon/core/errors.h"
#include "tryon/render/image.h"
#include "tryon/render/renderer.h"
#include "tryon/validate/intersections.h"

#include <chrono>
#include <memory>
#include <set>

namespace tryon::app {

namespace {

struct RenderCliOptions {
  std::string body, out;
  std::vector<std::string> garments;
  MeshInputOptions input;
  int width = 640, height = 480, supersampling = 2, ao_samples = 24;
  std::string view = "front", projection = "perspective";
  bool show_penetration = false;
};

int run_render(const RenderCliOptions& o, const GlobalOptions& global) {
  // Every option is checked before the (slow) work and before anything is written.
  PathChecks paths;
  paths.input("BODY", o.body);
  for (const std::string& g : o.garments) paths.input("--garment", g);
  paths.output("-o", o.out, {"png"}).check();
  render::RenderOptions ro;
  ro.width = o.width;
  ro.height = o.height;
  ro.supersampling = o.supersampling;
  ro.ao_samples = o.ao_samples;
  render::check_render_options(ro);
  render::CameraFit fit;
  fit.view = render::parse_view(o.view);
  if (o.projection == "perspective") fit.projection = render::Projection::Perspective;
  else if (o.projection == "orthographic") fit.projection = render::Projection::Orthographic;
  else throw InvalidInput("--projection '" + o.projection + "' (expected perspective or orthographic)");

  const TriangleMesh body = io::read_mesh(o.body, o.input.read_options());
  check_mesh(body, o.body);
  io::MeshReadOptions garment_read = o.input.read_options();
  garment_read.groups.clear();  // --group selects the body's faces only
  std::vector<render::SceneMesh> meshes = {render::make_scene_mesh(body, render::skin_colour())};
  for (std::size_t g = 0; g < o.garments.size(); ++g) {
    const TriangleMesh garment = io::read_mesh(o.garments[g], garment_read);
    check_mesh(garment, o.garments[g]);
    render::SceneMesh m = render::make_scene_mesh(garment, render::cloth_colour(static_cast<int>(g)));
    if (o.show_penetration) {
      // Exact triangle-triangle tests (validate): garment faces crossing the body turn red.
      std::set<int> faces;
      for (const auto& pair : validate::intersecting_face_pairs(garment, body)) faces.insert(pair[0]);
      render::paint_faces(m, std::vector<int>(faces.begin(), faces.end()), render::penetration_colour());
      log_info(global, o.garments[g] + ": " + std::to_string(faces.size()) + " faces cross the body");
    }
    meshes.push_back(std::move(m));
  }
  const render::Camera camera =
      render::fit_camera(render::bounding_box(meshes), static_cast<double>(o.width) / o.height, fit);
  const auto start = std::chrono::steady_clock::now();
  const render::Image image = render::render_image(meshes, camera, ro);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  render::write_png(o.out, image);
  log_info(global, "wrote " + o.out + " (" + std::to_string(o.width) + " x " + std::to_string(o.height) + ", " +
                       std::to_string(static_cast<int>(ms + 0.5)) + " ms)");
  return 0;
}

}  // namespace

Subcommand register_render(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<RenderCliOptions>();
  CLI::App* cmd = app.add_subcommand("render", "Render a body and its garments to a PNG picture (ray casting with "
                                               "ambient occlusion; camera fitted to the meshes)");
  cmd->add_option("body", o->body, "Body mesh (.obj, .ply, .off, .stl)")->required();
  cmd->add_option("--garment", o->garments, "Garment mesh (repeatable); drawn in distinct colours");
  cmd->add_option("-o,--out", o->out, "Output picture (.png)")->required();
  o->input.add_to(*cmd);
  cmd->add_option("--width", o->width, "Picture width, pixels")->check(number_in(1, 16384))->capture_default_str();
  cmd->add_option("--height", o->height, "Picture height, pixels")->check(number_in(1, 16384))->capture_default_str();
  cmd->add_option("--view", o->view, "front, three-quarter, side or back")->capture_default_str();
  cmd->add_option("--projection", o->projection, "perspective or orthographic")->capture_default_str();
  cmd->add_option("--supersampling", o->supersampling, "n x n rays per edge pixel (adaptive anti-aliasing); 1: one ray per pixel")
      ->check(number_in(1, 8))
      ->capture_default_str();
  cmd->add_option("--ao-samples", o->ao_samples, "Ambient-occlusion rays per vertex; 0: off")
      ->check(number_in(0, 1024))
      ->capture_default_str();
  cmd->add_flag("--show-penetration", o->show_penetration,
                "Paint garment faces that intersect the body red (exact triangle tests)");
  return {cmd, [o, &global]() { return run_render(*o, global); }};
}

}  // namespace tryon::app
