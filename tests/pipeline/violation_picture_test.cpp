#include "support/test_support.h"

#include "tryon/core/errors.h"
#include "tryon/pipeline/violation_picture.h"
#include "tryon/render/annotate.h"
#include "tryon/verify/frame_verifier.h"

#include <tbb/global_control.h>

using namespace tryon;

namespace {

// Pixels of `image` in [x0, x1) x [y0, y1) that are clearly red (the
// penetration colour, shaded): red dominating green and blue.
// Red surfaces (shaded), not the overview's ring (exactly 230, 0, 0).
int red_pixels(const render::Image& image, int x0, int x1, int y0, int y1) {
  int n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const std::uint8_t* p = image.pixel(x, y);
      const bool ring = p[0] == 230 && p[1] == 0 && p[2] == 0;
      n += !ring && p[0] > 120 && p[0] > 2 * p[1] && p[0] > 2 * p[2];
    }
  return n;
}

// The ring's pixels and their centre.
std::pair<int, Eigen::Vector2d> ring_pixels(const render::Image& image, int x0, int x1, int y0, int y1) {
  int n = 0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const std::uint8_t* p = image.pixel(x, y);
      if (p[0] == 230 && p[1] == 0 && p[2] == 0) ++n, sum += Eigen::Vector2d(x + 0.5, y + 0.5);
    }
  return {n, n > 0 ? Eigen::Vector2d(sum / n) : sum};
}

}  // namespace

TEST_CASE("violating garment faces are the faces around inside vertices and the garment faces of pairs",
          "[pipeline][pictures]") {
  const TriangleMesh g = make_icosphere(1, 1.0);
  verify::FrameReport r;
  verify::InsideVertex v;
  v.vertex = 0;
  r.inside_vertices.push_back(v);
  r.intersecting_pairs.push_back({7, 3});
  const std::vector<int> faces = pipeline::violating_garment_faces(g, r);
  std::vector<int> expected;
  for (int f = 0; f < g.num_faces(); ++f)
    if (f == 7 || g.F(f, 0) == 0 || g.F(f, 1) == 0 || g.F(f, 2) == 0) expected.push_back(f);
  CHECK(faces == expected);
  CHECK(pipeline::violating_garment_faces(g, verify::FrameReport{}).empty());
}

TEST_CASE("a garment hidden under the skin shows in the close-up's tunnel, not in the whole figure",
          "[pipeline][pictures]") {
  // A shell of radius 0.95 entirely inside a body sphere of radius 1: every
  // garment vertex 5 cm deep, nothing of it visible from outside.
  const TriangleMesh body = make_icosphere(4, 1.0);
  const TriangleMesh shell = make_icosphere(3, 0.95);
  verify::SequenceVerifier verifier(body, shell);
  const verify::FrameReport report = verifier.verify(body.V, shell.V);
  REQUIRE(report.status == verify::FrameStatus::Penetrating);
  REQUIRE(report.inside_vertices.size() == static_cast<std::size_t>(shell.num_vertices()));
  const verify::InsideVertex& deepest = report.inside_vertices.front();

  render::RenderOptions ro;
  ro.width = ro.height = 96;
  ro.ao_samples = 0;
  const render::Renderer renderer(ro);
  const render::Image picture =
      pipeline::violation_picture(renderer, body, {shell}, {report}, deepest.position, deepest.depth);
  // Two panels side by side (render::tile_images, gap 4).
  REQUIRE(picture.width == 2 * 96 + 3 * 4);
  REQUIRE(picture.height == 96 + 2 * 4);
  const int left = red_pixels(picture, 4, 4 + 96, 4, 4 + 96);
  const int right = red_pixels(picture, 8 + 96, 8 + 2 * 96, 4, 4 + 96);
  CHECK(left == 0);          // the skin hides the shell
  CHECK(right > 96 * 96 / 50);  // the tunnel shows it
  // The overview rings where the close-up looks (the overview's camera fits the scene, three-quarter view).
  render::CameraFit fit;
  fit.view = render::View::ThreeQuarter;
  const render::Camera overview = render::fit_camera(
      render::bounding_box({render::make_scene_mesh(body, render::skin_colour()),
                            render::make_scene_mesh(shell, render::cloth_colour(0))}),
      1.0, fit);
  const auto at = render::project_to_pixel(overview, 96, 96, deepest.position);
  REQUIRE(at.has_value());
  const auto [ring, centre] = ring_pixels(picture, 4, 4 + 96, 4, 4 + 96);
  CHECK(ring > 20);
  CHECK((centre - (*at + Eigen::Vector2d(4, 4))).norm() < 2.0);
  // Centre of the close-up: the violation itself.
  CHECK(red_pixels(picture, 8 + 96 + 40, 8 + 96 + 56, 4 + 40, 4 + 56) > 200);

  // The same bytes with one thread.
  const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const render::Image again =
      pipeline::violation_picture(renderer, body, {shell}, {report}, deepest.position, deepest.depth);
  CHECK(again.rgb == picture.rgb);

  CHECK_THROWS_AS(pipeline::violation_picture(renderer, body, {shell}, {}, deepest.position, 0), InvalidInput);
}
