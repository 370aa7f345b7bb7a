#include "support/test_support.h"

#include "tryon/io/mesh_io.h"

#include <nlohmann/json.hpp>

#include <fstream>

using namespace tryon;
namespace fs = std::filesystem;
using test::read_json;
using test::run_tryon;

namespace {
std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
}  // namespace

TEST_CASE("tryon verify: exit 0 and a clean report for a garment shell, 3 when pushed in", "[cli][verify]") {
  test::ScratchDir dir;
  io::write_mesh(dir / "body.obj", make_icosphere(3));
  TriangleMesh shell = make_icosphere(2, 1.02);
  io::write_mesh(dir / "garment.obj", shell);
  const auto clean = run_tryon({"-q", "verify", "--body", (dir / "body.obj").string(), "--garment",
                                (dir / "garment.obj").string(), "--report", (dir / "r.json").string(), "--junit",
                                (dir / "r.xml").string()});
  INFO(clean.output);
  REQUIRE(clean.exit_code == 0);
  const nlohmann::json j = read_json(dir / "r.json");
  REQUIRE(j["format"] == "tryon-verify-report");
  REQUIRE(j["summary"]["clean"] == 1);
  REQUIRE(j["frames"][0]["status"] == "clean");
  REQUIRE(j["frames"][0]["clearance"]["min"].get<double>() > 0.01);
  REQUIRE(read_text(dir / "r.xml").find("failures=\"0\"") != std::string::npos);

  for (int v = 0; v < shell.num_vertices(); ++v)
    if (shell.V(v, 1) > 0.8) shell.V.row(v) *= 0.9;
  io::write_mesh(dir / "pushed.obj", shell);
  const auto bad = run_tryon({"-q", "verify", "--body", (dir / "body.obj").string(), "--garment",
                              (dir / "pushed.obj").string(), "--report", (dir / "bad.json").string(), "--junit",
                              (dir / "bad.xml").string()});
  REQUIRE(bad.exit_code == 3);
  const nlohmann::json b = read_json(dir / "bad.json");
  const auto& frame = b["frames"][0];
  REQUIRE(frame["status"] == "penetrating");
  REQUIRE(frame["counts"]["inside_vertices"].get<int>() > 0);
  // Listed deepest first, each with index, position and depth.
  const auto& inside = frame["inside_vertices"];
  REQUIRE(inside[0].contains("position"));
  REQUIRE(inside[0]["depth"].get<double>() >= inside[inside.size() - 1]["depth"].get<double>());
  REQUIRE(read_text(dir / "bad.xml").find("<failure type=\"penetrating\"") != std::string::npos);

  // A clearance threshold larger than the clearance makes it a violation too.
  const auto close = run_tryon({"-q", "verify", "--body", (dir / "body.obj").string(), "--garment",
                                (dir / "garment.obj").string(), "--clearance", "0.5"});
  REQUIRE(close.exit_code == 3);
  REQUIRE(close.out.find("too_close") != std::string::npos);
}

TEST_CASE("tryon verify over a folder of frames", "[cli][verify]") {
  test::ScratchDir dir;
  const TriangleMesh body = make_icosphere(3);
  const TriangleMesh shell = make_icosphere(2, 1.3);
  io::write_mesh(dir / "body.obj", body);
  io::write_mesh(dir / "garment.obj", shell);
  fs::create_directory(dir / "frames");
  // Ten frames: the garment moves sideways and crosses the body from frame 6 on.
  for (int k = 0; k < 10; ++k) {
    TriangleMesh g = shell;
    g.V.col(0).array() += 0.02 * k * (k >= 6 ? 5 : 1);
    io::write_mesh(dir / "frames" / ("garment_" + std::to_string(k) + ".obj"), g);
  }
  const auto r = run_tryon({"-q", "verify", "--body", (dir / "body.obj").string(), "--garment",
                            (dir / "garment.obj").string(), "--frames", (dir / "frames").string(), "--report",
                            (dir / "r.json").string()});
  INFO(r.output);
  REQUIRE(r.exit_code == 3);
  const nlohmann::json j = read_json(dir / "r.json");
  REQUIRE(j["frames"].size() == 11);  // the rest pose first
  REQUIRE(j["frames"][0]["frame"] == "rest");
  REQUIRE(j["frames"][0]["status"] == "clean");
  // Numeric order of the frame keys (0, 1, ..., 9), not file-system order.
  for (int k = 0; k < 10; ++k) {
    REQUIRE(j["frames"][k + 1]["frame"] == std::to_string(k));
    REQUIRE(j["frames"][k + 1]["status"] == (k < 6 ? "clean" : "penetrating"));
  }
  // A frame with another vertex count is not a frame of this garment: bad
  // input for the whole run, before any proof (no report).
  io::write_mesh(dir / "frames" / "garment_10.obj", make_icosphere(1, 1.3));
  const auto mismatch = run_tryon({"-q", "verify", "--body", (dir / "body.obj").string(), "--garment",
                                   (dir / "garment.obj").string(), "--frames", (dir / "frames").string(),
                                   "--report", (dir / "m.json").string(), "--no-clearance"});
  INFO(mismatch.output);
  REQUIRE(mismatch.exit_code == 1);
  REQUIRE(mismatch.output.find("garment_10.obj: 42 vertices") != std::string::npos);
  REQUIRE_FALSE(fs::exists(dir / "m.json"));
}

TEST_CASE("tryon verify calls an open body undecided (exit 5) and refuses bad files with exit 1", "[cli][verify]") {
  test::ScratchDir dir;
  TriangleMesh open = make_icosphere(2);
  open.F.conservativeResize(open.num_faces() - 1, 3);
  io::write_mesh(dir / "open.obj", open);
  io::write_mesh(dir / "garment.obj", make_icosphere(1, 1.5));
  const auto r = run_tryon({"verify", "--body", (dir / "open.obj").string(), "--garment",
                            (dir / "garment.obj").string(), "--report", (dir / "r.json").string()});
  REQUIRE(r.exit_code == 5);
  REQUIRE(r.out.find("undecided") != std::string::npos);
  REQUIRE(read_json(dir / "r.json")["frames"][0]["reason"].get<std::string>().find("not closed") != std::string::npos);
  test::write_text(dir / "bad.obj", "v 0 0 0\nf 1 2 3\n");
  const auto bad = run_tryon({"verify", "--body", (dir / "bad.obj").string(), "--garment",
                              (dir / "garment.obj").string(), "--report", (dir / "x.json").string()});
  REQUIRE(bad.exit_code == 1);
  REQUIRE(bad.output.find("bad.obj:2:") != std::string::npos);
  REQUIRE_FALSE(fs::exists(dir / "x.json"));
}

TEST_CASE("tryon mhclo-place puts a MakeHuman garment on the body", "[cli][data]") {
  TRYON_REQUIRE_DATA(base, "makehuman/base.obj");
  TRYON_REQUIRE_DATA(g, "makehuman/clothes/male_casualsuit03");
  test::ScratchDir dir;
  const auto r = run_tryon({"-q", "mhclo-place", "--base", base.string(), "--mhclo", (g / "male_casualsuit03.mhclo").string(),
                            "--garment", (g / "male_casualsuit03.obj").string(), "-o", (dir / "placed.obj").string(),
                            "--scale", "0.1"});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const TriangleMesh placed = io::read_mesh(dir / "placed.obj");
  const TriangleMesh original = io::read_mesh(g / "male_casualsuit03.obj");
  REQUIRE(placed.F == original.F);
  // MakeHuman's placement: the garment's own OBJ coordinates are centimetres off it.
  const double mean_shift = (placed.V - 0.1 * original.V).rowwise().norm().mean();
  REQUIRE(mean_shift > 0.005);
  REQUIRE(mean_shift < 0.2);
  // Placed in the base mesh's decimetres, then verified with --scale 0.1 for both meshes.
  REQUIRE(run_tryon({"-q", "mhclo-place", "--base", base.string(), "--mhclo", (g / "male_casualsuit03.mhclo").string(),
                     "--garment", (g / "male_casualsuit03.obj").string(), "-o", (dir / "dm.obj").string()})
              .exit_code == 0);
  const auto v = run_tryon({"-q", "verify", "--body", base.string(), "--group", "body", "--scale", "0.1",
                            "--garment", (dir / "dm.obj").string(), "--no-clearance", "--report",
                            (dir / "r.json").string()});
  REQUIRE(v.exit_code == 3);
  const int inside = read_json(dir / "r.json")["frames"][0]["counts"]["inside_vertices"];
  REQUIRE(inside >= 80);
  REQUIRE(inside <= 470);
}

TEST_CASE("tryon verify --continuous finds a panel tunnelling through a thin part between clean frames",
          "[cli][verify][continuous]") {
  test::ScratchDir dir;
  // A flat ellipsoid (a thin body part, 3 cm thick) and a panel over it.
  TriangleMesh arm = make_icosphere(3);
  arm.V.col(0) *= 0.25;
  arm.V.col(1) *= 0.0625;
  arm.V.col(2) *= 0.015625;
  io::write_mesh(dir / "arm.obj", arm);
  TriangleMesh panel;
  const int n = 8;
  panel.V.resize((n + 1) * (n + 1), 3);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) panel.V.row(j * (n + 1) + i) << -0.125 + 0.25 * i / n, -0.05 + 0.1 * j / n, 0.0625;
  panel.F.resize(2 * n * n, 3);
  for (int j = 0, f = 0; j < n; ++j)
    for (int i = 0; i < n; ++i, f += 2) {
      const int a = j * (n + 1) + i;
      panel.F.row(f) << a, a + 1, a + n + 2;
      panel.F.row(f + 1) << a, a + n + 2, a + n + 1;
    }
  io::write_mesh(dir / "panel.obj", panel);
  // Frames: the panel 6.25 cm above, then 6.25 cm below (two clean frames),
  // or in four steps; and a motion that stays above.
  auto write_frames = [&](const fs::path& folder, const std::vector<double>& heights) {
    fs::create_directories(folder);
    for (std::size_t k = 0; k < heights.size(); ++k) {
      TriangleMesh m = panel;
      m.V.col(2).setConstant(heights[k]);
      io::write_mesh(folder / ("garment_" + std::to_string(k) + ".obj"), m);
    }
  };
  write_frames(dir / "jump", {0.0625, -0.0625});
  write_frames(dir / "steps", {0.0625, 0.03125, 0, -0.03125, -0.0625});
  write_frames(dir / "above", {0.0625, 0.03125, 0.0625});
  auto verify = [&](const std::string& frames, const std::string& name) {
    return run_tryon({"-q", "verify", "--body", (dir / "arm.obj").string(), "--garment", (dir / "panel.obj").string(),
                      "--frames", (dir / frames).string(), "--continuous", "--report",
                      (dir / (name + ".json")).string(), "--junit", (dir / (name + ".xml")).string()});
  };
  const auto jump = verify("jump", "jump");
  INFO(jump.output);
  REQUIRE(jump.exit_code == 3);
  CHECK(jump.out.find("3 frames (the rest pose and 2 from --frames): 3 clean") != std::string::npos);
  CHECK(jump.out.find("interval 0 to 1: penetrating") != std::string::npos);
  const nlohmann::json j = read_json(dir / "jump.json");
  REQUIRE(j["interval_summary"]["penetrating"] == 1);
  const nlohmann::json& contact = j["intervals"][0]["contact"];
  // The panel (z = 0.0625 - 0.125 t) meets the top (z = 0.015625) at t = 0.375.
  CHECK(contact["t_lo"].get<double>() <= 0.375);
  CHECK(contact["t_hi"].get<double>() >= 0.374);
  CHECK(read_text(dir / "jump.xml").find("name=\"interval 0 to 1\"") != std::string::npos);
  CHECK(read_text(dir / "jump.xml").find("<failure type=\"interval penetrating\"") != std::string::npos);

  // Four times the frame rate: frame 2 (z = 0) penetrates, and the first
  // interval that penetrates is 0 to 1, at the same time of the motion.
  const auto steps = verify("steps", "steps");
  REQUIRE(steps.exit_code == 3);
  const nlohmann::json s = read_json(dir / "steps.json");
  REQUIRE(s["intervals"][0]["status"] == "clean");
  REQUIRE(s["intervals"][1]["status"] == "penetrating");
  const double t_hi = (1 + s["intervals"][1]["contact"]["t_hi"].get<double>()) / 4;
  CHECK(std::abs(t_hi - 0.375) < 0.001);

  const auto above = verify("above", "above");
  CHECK(above.exit_code == 0);
  CHECK(above.out.find("2 intervals between consecutive frames (continuous-time proof): 2 clean") != std::string::npos);

  // A report onto one of the frames would overwrite an input: refused, the
  // frame unchanged.
  const std::string frame_before = read_text(dir / "jump" / "garment_1.obj");
  const auto onto = run_tryon({"-q", "verify", "--body", (dir / "arm.obj").string(), "--garment",
                               (dir / "panel.obj").string(), "--frames", (dir / "jump").string(), "--continuous",
                               "--report", (dir / "jump" / "garment_1.obj").string()});
  CHECK(onto.exit_code == 1);
  CHECK(onto.output.find("inputs are never overwritten") != std::string::npos);
  CHECK(read_text(dir / "jump" / "garment_1.obj") == frame_before);

  // One frame has no interval: refused before any mesh is read.
  write_frames(dir / "one", {0.0625});
  const auto one = verify("one", "one");
  CHECK(one.exit_code == 1);
  CHECK(one.output.find("at least two frames") != std::string::npos);
}
