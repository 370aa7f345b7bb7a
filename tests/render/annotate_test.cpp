// Marks on rendered pictures (issue 22): project_to_pixel lands where the
// renderer draws a point, rings and labels touch only their own pixels.
#include "support/test_support.h"

#include "tryon/render/annotate.h"
#include "tryon/render/renderer.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace tryon;

namespace {

// A small red sphere at p in front of a far blue sphere: where is it drawn?
Eigen::Vector2d centroid_of_red(const render::Image& im) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const std::uint8_t* p = im.pixel(x, y);
      if (p[0] > 120 && p[1] < 80 && p[2] < 80) sum += Eigen::Vector2d(x + 0.5, y + 0.5), ++n;
    }
  REQUIRE(n > 0);
  return sum / n;
}

}  // namespace

TEST_CASE("project_to_pixel puts a point where the renderer draws it, in both projections", "[render]") {
  render::RenderOptions o;
  o.width = 200;
  o.height = 120;
  for (const auto projection : {render::Projection::Perspective, render::Projection::Orthographic}) {
    render::Camera cam;
    cam.projection = projection;
    cam.eye = {0.7, 1.4, 4.0};
    cam.target = {0.1, 1.0, 0.0};
    cam.ortho_height = 2.0;
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.1, 1.0, 0.0), Eigen::Vector3d(-0.5, 1.3, 0.2), Eigen::Vector3d(0.6, 0.6, -0.3)}) {
      TriangleMesh ball = make_icosphere(3, 0.04);
      ball.V.rowwise() += p.transpose();
      const render::Image im = render::render_image({render::make_scene_mesh(ball, {0.9, 0.05, 0.05})}, cam, o);
      const auto at = render::project_to_pixel(cam, o.width, o.height, p);
      REQUIRE(at.has_value());
      INFO("point " << p.transpose() << " projected to " << at->transpose());
      // A sphere's image is centred on its centre's projection within a pixel
      // (perspective stretches it slightly away from the centre of view).
      CHECK((centroid_of_red(im) - *at).norm() < 1.0);
    }
  }
  render::Camera cam;
  cam.eye = {0, 0, 5};
  cam.target = {0, 0, 0};
  const auto centre = render::project_to_pixel(cam, 200, 120, {0, 0, 0});
  REQUIRE(centre.has_value());
  CHECK(centre->x() == Approx(100));
  CHECK(centre->y() == Approx(60));
  CHECK_FALSE(render::project_to_pixel(cam, 200, 120, {0, 0, 6}).has_value());  // behind the eye
}

TEST_CASE("draw_label writes its text in its box only, and draw_ring a ring", "[render]") {
  const render::Rgb white = {255, 255, 255}, dark = {40, 40, 40};
  render::Image a(140, 40, 0, 128, 0), b(140, 40, 0, 128, 0);
  const int w = render::draw_label(a, 3, 4, "frame 380", 2, white, dark);
  render::draw_label(b, 3, 4, "frame 388", 2, white, dark);
  const auto size = render::label_size("frame 380", 2);
  CHECK(w == size[0]);
  CHECK(size[1] == 18);
  int inside_changed = 0, outside_changed = 0, differ = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const bool in_box = x >= 3 && x < 3 + size[0] && y >= 4 && y < 4 + size[1];
      const bool changed = a.pixel(x, y)[1] != 128 || a.pixel(x, y)[0] != 0;
      (in_box ? inside_changed : outside_changed) += changed ? 1 : 0;
      differ += std::equal(a.pixel(x, y), a.pixel(x, y) + 3, b.pixel(x, y)) ? 0 : 1;
    }
  CHECK(inside_changed == size[0] * size[1]);
  CHECK(outside_changed == 0);
  CHECK(differ > 0);  // 0 and 8 are different glyphs
  // Letters are lit in the glyph, not as a filled box.
  int lit = 0;
  for (int y = 4; y < 4 + size[1]; ++y)
    for (int x = 3; x < 3 + size[0]; ++x) lit += a.pixel(x, y)[0] == 255 ? 1 : 0;
  CHECK(lit > 0);
  CHECK(lit < size[0] * size[1] / 2);

  render::Image ring(60, 60, 0, 0, 0);
  render::draw_ring(ring, {30, 30}, 10, 2, {230, 0, 0});
  CHECK(ring.pixel(30 + 9, 30)[0] == 230);   // on the ring
  CHECK(ring.pixel(30, 30)[0] == 0);         // the centre stays
  CHECK(ring.pixel(30 + 15, 30)[0] == 0);    // outside
  CHECK(ring.pixel(30 + 10, 30)[1] == 255);  // the white halo
  render::draw_ring(ring, {-100, -100}, 10, 2, {230, 0, 0});  // clipped, no write out of bounds
}
