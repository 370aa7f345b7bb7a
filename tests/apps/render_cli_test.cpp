// tryon render: a PNG of a body and its garments.
#include "support/test_support.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/mesh.h"
#include "tryon/io/mesh_io.h"
#include "tryon/render/image.h"

using namespace tryon;
namespace fs = std::filesystem;
using test::run_tryon;

TEST_CASE("tryon render writes a PNG of the body and a garment, penetrations in red", "[cli][render]") {
  test::ScratchDir dir;
  // Body: a unit sphere; garment: a sphere of radius 1.05 shifted by 0.15 along
  // x, so the body pokes through it on the -x side: they cross along the
  // circle x = -0.267, which faces the camera in front.
  TriangleMesh body = make_icosphere(3, 1.0);
  TriangleMesh garment = make_icosphere(3, 1.05);
  garment.V.col(0).array() += 0.15;
  io::write_mesh(dir / "body.obj", body);
  io::write_mesh(dir / "garment.obj", garment);
  const auto r = run_tryon({"render", (dir / "body.obj").string(), "--garment", (dir / "garment.obj").string(), "-o",
                            (dir / "pic.png").string(), "--width", "120", "--height", "90", "--show-penetration"});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  REQUIRE(r.output.find("faces cross the body") != std::string::npos);
  const render::Image im = render::read_png(dir / "pic.png");
  REQUIRE(im.width == 120);
  REQUIRE(im.height == 90);
  // Red where the garment meets the body: some pixel is strongly red.
  bool has_red = false;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const std::uint8_t* p = im.pixel(x, y);
      has_red |= p[0] > 120 && p[0] > 3 * p[1] && p[0] > 3 * p[2];
    }
  REQUIRE(has_red);
  // Same input, same bytes.
  REQUIRE(run_tryon({"-q", "render", (dir / "body.obj").string(), "--garment", (dir / "garment.obj").string(), "-o",
                     (dir / "again.png").string(), "--width", "120", "--height", "90", "--show-penetration"})
              .exit_code == 0);
  REQUIRE(read_file_to_string(dir / "pic.png") == read_file_to_string(dir / "again.png"));
}

TEST_CASE("tryon render: bad input exits 1 and writes nothing", "[cli][render]") {
  test::ScratchDir dir;
  io::write_mesh(dir / "body.obj", make_icosphere(1));
  REQUIRE(run_tryon({"render", "--help"}).exit_code == 0);
  const auto bad_view = run_tryon({"render", (dir / "body.obj").string(), "-o", (dir / "a.png").string(), "--view", "top"});
  REQUIRE(bad_view.exit_code == 1);
  REQUIRE(bad_view.output.find("three-quarter") != std::string::npos);
  REQUIRE(run_tryon({"render", (dir / "body.obj").string(), "-o", (dir / "a.png").string(), "--width", "0"}).exit_code == 1);
  REQUIRE(run_tryon({"render", (dir / "missing.obj").string(), "-o", (dir / "a.png").string()}).exit_code == 1);
  REQUIRE(run_tryon({"render", (dir / "body.obj").string(), "-o", (dir / "no" / "a.png").string()}).exit_code == 1);
  REQUIRE(!fs::exists(dir / "a.png"));
}

TEST_CASE("tryon report-html builds the page from a report JSON", "[cli][report]") {
  test::ScratchDir dir;
  render::write_png(dir / "rest.png", render::Image(3, 2, 9, 9, 9));
  test::write_text(dir / "report.json",
                   R"({"title": "t", "frames": [{"time": 0, "inside_vertices": 0}, {"time": 0.1, "inside_vertices": 3}],
                       "images": [{"image": "rest.png", "caption": "rest pose"}]})");
  const auto r = run_tryon({"report-html", (dir / "report.json").string()});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string html = read_file_to_string(dir / "report.html");
  REQUIRE(html.find("data:image/png;base64,") != std::string::npos);
  REQUIRE(html.find("<svg") != std::string::npos);
  REQUIRE(run_tryon({"report-html", (dir / "report.json").string(), "-o", (dir / "b.html").string(), "--no-embed"})
              .exit_code == 0);
  REQUIRE(read_file_to_string(dir / "b.html").find("src=\"rest.png\"") != std::string::npos);
  // A tryon file that is not a report is refused, naming its kind.
  test::write_text(dir / "rig.json", R"({"format": "tryon-rig", "joints": []})");
  const auto rig = run_tryon({"report-html", (dir / "rig.json").string()});
  REQUIRE(rig.exit_code == 1);
  REQUIRE_THAT(rig.output, Catch::Contains("'tryon-rig' file, not a report"));
  REQUIRE(!std::filesystem::exists(dir / "rig.html"));
  test::write_text(dir / "bad.json", "{ not json");
  const auto bad = run_tryon({"report-html", (dir / "bad.json").string()});
  REQUIRE(bad.exit_code == 1);
  REQUIRE(bad.output.find("bad.json") != std::string::npos);
  REQUIRE(!std::filesystem::exists(dir / "bad.html"));
}
