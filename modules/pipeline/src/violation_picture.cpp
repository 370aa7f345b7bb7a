#include "tryon/pipeline/violation_picture.h"

#include "tryon/core/errors.h"
#include "tryon/core/geometry.h"
#include "tryon/render/annotate.h"

#include <cmath>
#include <limits>

namespace tryon::pipeline {

std::vector<int> violating_garment_faces(const TriangleMesh& garment, const verify::FrameReport& r) {
  std::vector<char> mark(static_cast<std::size_t>(garment.num_faces()), 0);
  for (const auto& p : r.intersecting_pairs) mark[p[0]] = 1;
  std::vector<char> bad(static_cast<std::size_t>(garment.num_vertices()), 0);
  for (const verify::InsideVertex& v : r.inside_vertices) bad[v.vertex] = 1;
  for (int v : r.touching_vertices) bad[v] = 1;
  for (int v : r.too_close_vertices) bad[v] = 1;
  for (int f = 0; f < garment.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      if (bad[garment.F(f, k)]) mark[f] = 1;
  std::vector<int> faces;
  for (int f = 0; f < garment.num_faces(); ++f)
    if (mark[f]) faces.push_back(f);
  return faces;
}

namespace {

// The closest point of the body surface to p, and the outward normal of the
// face it lies on (the body is closed and outward-oriented, a precondition
// of the verifier's proof).
struct SkinPoint {
  Eigen::Vector3d point;
  Eigen::Vector3d normal;
};

SkinPoint closest_skin_point(const TriangleMesh& body, const Eigen::Vector3d& p) {
  SkinPoint best{p, Eigen::Vector3d::UnitZ()};
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int f = 0; f < body.num_faces(); ++f) {
    const Eigen::Vector3d a = body.V.row(body.F(f, 0)), b = body.V.row(body.F(f, 1)), c = body.V.row(body.F(f, 2));
    const ClosestPointOnTriangle q = closest_point_on_triangle(p, a, b, c);
    const Eigen::Vector3d n = triangle_normal(a, b, c);
    if (q.squared_distance < best_d2 && n.squaredNorm() > 0) {
      best_d2 = q.squared_distance;
      best = {q.point, n};
    }
  }
  return best;
}

// Not render::make_scene_mesh: a posed copy of a mesh may carry its rest
// pose's normals, so the renderer computes them from the posed faces.
render::SceneMesh scene_mesh(const MatrixX3dR& V, const MatrixX3iR& F, const Eigen::Vector3d& colour) {
  render::SceneMesh m;
  m.V = V;
  m.F = F;
  m.colour = colour;
  return m;
}

}  // namespace

render::Image violation_picture(const render::Renderer& renderer, const TriangleMesh& body,
                                const std::vector<TriangleMesh>& garments,
                                const std::vector<verify::FrameReport>& reports, const Eigen::Vector3d& focus,
                                double depth, const ViolationPictureOptions& options) {
  if (reports.size() != garments.size())
    throw InvalidInput("violation_picture: " + std::to_string(reports.size()) + " reports for " +
                       std::to_string(garments.size()) + " garments");
  if (body.num_faces() == 0) throw InvalidInput("violation_picture: the body has no faces");
  if (!(options.close_up_height > 0) || !(options.cut_radius >= 0))
    throw InvalidInput("violation_picture: close_up_height must be > 0 and cut_radius >= 0");

  // Body faces that a garment crosses, from every garment's pairs.
  std::vector<int> crossed;
  for (const verify::FrameReport& r : reports)
    for (const auto& p : r.intersecting_pairs) crossed.push_back(p[1]);
  std::vector<render::SceneMesh> scene;
  scene.push_back(scene_mesh(body.V, body.F, render::skin_colour()));
  if (!crossed.empty()) render::paint_faces(scene[0], crossed, render::penetration_colour());
  std::vector<std::vector<int>> red_faces;
  for (std::size_t g = 0; g < garments.size(); ++g) {
    scene.push_back(scene_mesh(garments[g].V, garments[g].F, render::cloth_colour(static_cast<int>(g))));
    red_faces.push_back(violating_garment_faces(garments[g], reports[g]));
    if (!red_faces.back().empty()) render::paint_faces(scene.back(), red_faces.back(), render::penetration_colour());
  }
  const int w = renderer.options().width, h = renderer.options().height;
  const double aspect = static_cast<double>(w) / h;
  render::CameraFit fit;
  fit.view = render::View::ThreeQuarter;
  const render::Camera overview = render::fit_camera(render::bounding_box(scene), aspect, fit);
  render::Image whole = renderer.render(scene, overview);
  // Where the close-up looks, ringed on the overview.
  if (const auto at = render::project_to_pixel(overview, w, h, focus))
    render::draw_ring(whole, *at, std::max(6.0, 0.07 * h), std::max(2.0, h / 160.0), {230, 0, 0});

  // Close-up: the camera outside the skin point nearest the violation, along
  // the skin's normal there, looking at the violation. Every face in front
  // of the violation, within `cut` of the line of sight, is left out (a
  // tunnel through sleeves, arms or skin), except the violations' own red
  // faces: the viewer sees the violation and what surrounds it.
  const SkinPoint skin = closest_skin_point(body, focus);
  const double cut = std::max(options.cut_radius, 1.5 * depth);
  render::Camera camera;
  constexpr double kFovDegrees = 30.0;
  const double distance = 0.5 * options.close_up_height / std::tan(0.5 * kFovDegrees * 3.14159265358979323846 / 180.0);
  camera.target = focus;
  camera.eye = skin.point + distance * skin.normal;
  camera.vertical_fov_degrees = kFovDegrees;
  // Up: the scene's y unless the view looks along it.
  camera.up = std::abs(skin.normal.y()) > 0.95 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitY();
  std::vector<render::SceneMesh> close;
  for (std::size_t m = 0; m < scene.size(); ++m) {
    const render::SceneMesh& in = scene[m];
    const std::vector<int>& keep_red = m == 0 ? crossed : red_faces[m - 1];
    std::vector<char> is_red(static_cast<std::size_t>(in.F.rows()), 0);
    for (int f : keep_red) is_red[f] = 1;
    std::vector<int> kept;
    for (int f = 0; f < in.F.rows(); ++f) {
      const Eigen::Vector3d centroid =
          (in.V.row(in.F(f, 0)) + in.V.row(in.F(f, 1)) + in.V.row(in.F(f, 2))).transpose() / 3.0;
      const double t = closest_point_on_segment(centroid, camera.eye, focus);
      const bool in_tunnel = (centroid - (camera.eye + t * (focus - camera.eye))).norm() < cut &&
                             (centroid - focus).dot(camera.eye - focus) > 0;
      if (is_red[f] || !in_tunnel) kept.push_back(f);
    }
    render::SceneMesh out;
    out.V = in.V;
    out.colour = in.colour;
    out.F.resize(static_cast<Eigen::Index>(kept.size()), 3);
    out.face_colours.resize(static_cast<Eigen::Index>(kept.size()), 3);
    for (std::size_t i = 0; i < kept.size(); ++i) {
      const auto r = static_cast<Eigen::Index>(i);
      out.F.row(r) = in.F.row(kept[i]);
      out.face_colours.row(r) = in.face_colours.rows() > 0 ? Eigen::RowVector3d(in.face_colours.row(kept[i]))
                                                           : Eigen::RowVector3d(in.colour.transpose());
    }
    close.push_back(std::move(out));
  }
  const render::Image detail = renderer.render(close, camera);

  render::TileOptions tiles;
  tiles.columns = 2;
  return render::tile_images({whole, detail}, tiles);
}

}  // namespace tryon::pipeline
