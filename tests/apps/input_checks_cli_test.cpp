// A user mistake never yields a "clean" verdict, and never a silent change:
// units, ranges, overwritten inputs, early checks, exit codes (issue 20),
// tried as a user would, through the tryon program.
#include "support/test_support.h"

#include "tryon/io/mesh_io.h"

#include <chrono>
#include <fstream>

using namespace tryon;
namespace fs = std::filesystem;
using test::run_tryon;

namespace {

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A unit sphere body and a shell 2 cm outside it: clean in the same units.
struct SphereAndShell {
  test::ScratchDir dir;
  fs::path body = dir / "body.obj", garment = dir / "garment.obj";
  SphereAndShell() {
    io::write_mesh(body, make_icosphere(3));
    io::write_mesh(garment, make_icosphere(2, 1.02));
  }
  std::string b() const { return body.string(); }
  std::string g() const { return garment.string(); }
};

const char* kTinyBvh =
    "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation "
    "Xrotation\n  JOINT LeftUpLeg\n  {\n    OFFSET 1 -2 0\n    CHANNELS 3 Zrotation Yrotation Xrotation\n    End "
    "Site\n    {\n      OFFSET 0 -4 0\n    }\n  }\n}\nMOTION\nFrames: 2\nFrame Time: .0083333\n"
    "0 17 0 0 0 0 10 20 30\n0.5 17.1 0.2 -1 2 -3 11 21 31\n";

}  // namespace

TEST_CASE("a garment in other units than the body is refused, never clean", "[cli][input]") {
  SphereAndShell s;
  // Centimetres against metres: 100 times larger.
  TriangleMesh cm = make_icosphere(2, 1.02);
  cm.V *= 100.0;
  io::write_mesh(s.dir / "cm.obj", cm);
  const std::string cm_path = (s.dir / "cm.obj").string();
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"verify", "--body", s.b(), "--garment", cm_path},
        {"bind", "--body", s.b(), "--garment", cm_path, "-o", (s.dir / "x.binding").string()},
        {"refit", "--template-body", s.b(), "--body", s.b(), "--garment", cm_path, "-o", (s.dir / "x.obj").string()},
        {"animate", "--body", s.b(), "--garment", cm_path, "--out", (s.dir / "anim").string(), "--no-video"}}) {
    const auto r = run_tryon(args);
    INFO(args[0] << ": " << r.output);
    CHECK(r.exit_code == 1);
    CHECK(r.output.find("not in the same units") != std::string::npos);
    CHECK(r.out.find("clean") == std::string::npos);
  }
  REQUIRE_FALSE(fs::exists(s.dir / "x.binding"));
  REQUIRE_FALSE(fs::exists(s.dir / "anim"));

  // Placed beside the body, not on it.
  TriangleMesh away = make_icosphere(2, 1.02);
  away.V.col(0).array() += 5.0;
  io::write_mesh(s.dir / "away.obj", away);
  const auto r = run_tryon({"verify", "--body", s.b(), "--garment", (s.dir / "away.obj").string()});
  INFO(r.output);
  REQUIRE(r.exit_code == 1);
  REQUIRE(r.output.find("not placed on this body") != std::string::npos);
}

TEST_CASE("verify: --body-scale and --garment-scale read each mesh in its own units", "[cli][input]") {
  SphereAndShell s;
  TriangleMesh dm = make_icosphere(3);
  dm.V *= 10.0;  // decimetres
  io::write_mesh(s.dir / "body_dm.obj", dm);
  const std::string body_dm = (s.dir / "body_dm.obj").string();
  // Read as metres, the garment sits inside the 10 m body: penetrating, not clean.
  const auto wrong = run_tryon({"verify", "--body", body_dm, "--garment", s.g()});
  REQUIRE(wrong.exit_code == 3);
  const auto both = run_tryon({"verify", "--body", body_dm, "--garment", s.g(), "--scale", "0.1"});
  REQUIRE(both.exit_code == 3);  // --scale applies to the garment too
  const auto right = run_tryon({"verify", "--body", body_dm, "--garment", s.g(), "--body-scale", "0.1"});
  INFO(right.output);
  REQUIRE(right.exit_code == 0);
  REQUIRE(right.out.find("rest: clean") != std::string::npos);
}

TEST_CASE("verify --frames: other faces and unpaired keys are refused, the rest pose is verified", "[cli][input]") {
  SphereAndShell s;
  fs::create_directory(s.dir / "frames");
  const std::string frames = (s.dir / "frames").string();
  auto run = [&] { return run_tryon({"verify", "--body", s.b(), "--garment", s.g(), "--frames", frames}); };

  // Same vertex count, other faces.
  TriangleMesh other = make_icosphere(2, 1.02);
  std::swap(other.F(7, 1), other.F(7, 2));
  io::write_mesh(s.dir / "frames" / "garment_0.obj", other);
  auto r = run();
  INFO(r.output);
  REQUIRE(r.exit_code == 1);
  REQUIRE(r.output.find("garment_0.obj: face 7 is") != std::string::npos);

  // body_1 beside garment_01: two halves of no pair.
  fs::remove(s.dir / "frames" / "garment_0.obj");
  io::write_mesh(s.dir / "frames" / "body_1.obj", make_icosphere(3));
  io::write_mesh(s.dir / "frames" / "garment_01.obj", make_icosphere(2, 1.02));
  io::write_mesh(s.dir / "frames" / "body_2.obj", make_icosphere(3));
  io::write_mesh(s.dir / "frames" / "garment_2.obj", make_icosphere(2, 1.02));
  r = run();
  INFO(r.output);
  REQUIRE(r.exit_code == 1);
  REQUIRE(r.output.find("without their other half") != std::string::npos);

  // A frame may not take the rest pose's name.
  io::write_mesh(s.dir / "frames" / "garment_rest.obj", make_icosphere(2, 1.02));
  r = run();
  REQUIRE(r.exit_code == 1);
  REQUIRE(r.output.find("a frame named 'rest'") != std::string::npos);
  fs::remove(s.dir / "frames" / "garment_rest.obj");

  // Clean frames, but the rest garment penetrates: not clean.
  for (const char* f : {"body_1.obj", "garment_01.obj", "body_2.obj", "garment_2.obj"}) fs::remove(s.dir / "frames" / f);
  io::write_mesh(s.dir / "frames" / "garment_1.obj", make_icosphere(2, 1.02));
  TriangleMesh inside = make_icosphere(2, 1.02);
  inside.V.row(0) *= 0.5;
  io::write_mesh(s.dir / "pushed.obj", inside);
  r = run_tryon({"verify", "--body", s.b(), "--garment", (s.dir / "pushed.obj").string(), "--frames", frames});
  // garment_1 has the pushed garment's faces (same icosphere), so it is a valid frame of it.
  INFO(r.output);
  REQUIRE(r.exit_code == 3);
  REQUIRE(r.out.find("rest: penetrating") != std::string::npos);
  REQUIRE(r.out.find("2 frames (the rest pose and 1 from --frames)") != std::string::npos);
}

TEST_CASE("undecided has its own exit code and says nothing was checked", "[cli][input]") {
  SphereAndShell s;
  TriangleMesh open = make_icosphere(3);
  open.F.conservativeResize(open.num_faces() - 1, 3);
  io::write_mesh(s.dir / "open.obj", open);
  const auto r = run_tryon({"verify", "--body", (s.dir / "open.obj").string(), "--garment", s.g()});
  INFO(r.output);
  REQUIRE(r.exit_code == 5);
  REQUIRE(r.out.find("rest: undecided (body is not closed") != std::string::npos);
  REQUIRE(r.out.find("not checked") != std::string::npos);
  REQUIRE(r.out.find("0 intersecting pairs") == std::string::npos);
}

TEST_CASE("a body a billion billion times too small is still outward", "[cli][input]") {
  test::ScratchDir dir;
  io::write_mesh(dir / "sphere.obj", make_icosphere(2));
  const auto r = run_tryon({"-q", "info", (dir / "sphere.obj").string(), "--scale", "1e-110", "--json",
                            "--no-self-intersections"});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  REQUIRE(j["report"]["outward"] == true);
}

TEST_CASE("measure warns about a body outside 0.5-2.6 m", "[cli][input]") {
  test::ScratchDir dir;
  const auto g = run_tryon({"-q", "generate", "--body", (dir / "m.obj").string()});
  REQUIRE(g.exit_code == 0);
  const auto fine = run_tryon({"measure", (dir / "m.obj").string()});
  INFO(fine.output);
  REQUIRE(fine.exit_code == 0);
  REQUIRE(fine.output.find("outside 0.5-2.6 m") == std::string::npos);
  const auto dm = run_tryon({"measure", (dir / "m.obj").string(), "--scale", "10"});
  INFO(dm.output);
  REQUIRE(dm.exit_code == 0);
  REQUIRE(dm.output.find("warning:") != std::string::npos);
  REQUIRE(dm.output.find("outside 0.5-2.6 m") != std::string::npos);
}

TEST_CASE("no command overwrites one of its inputs, also through a link", "[cli][input]") {
  SphereAndShell s;
  const std::string body_before = read_text(s.body), garment_before = read_text(s.garment);
  fs::create_symlink(s.body, s.dir / "link.obj");
  const std::string link = (s.dir / "link.obj").string();
  test::write_text(s.dir / "m.bvh", kTinyBvh);
  test::write_text(s.dir / "r.json", "{\"title\": \"x\"}\n");
  const std::string bvh = (s.dir / "m.bvh").string(), json = (s.dir / "r.json").string();
  const std::vector<std::vector<std::string>> commands = {
      {"info", s.b(), "--repair", s.b()},
      {"info", s.b(), "--repair", link},
      {"verify", "--body", s.b(), "--garment", s.g(), "--report", s.b()},
      {"deform", "--binding", (s.dir / "none.binding").string(), "--body", s.b(), "-o", s.b()},
      {"generate", "--body", s.b(), "--garment", "shirt", "--garment-out", s.b()},
      {"convert", s.b(), s.b()},
      {"convert", s.b(), link},
      {"retarget", bvh, "--skeleton", json, "--out", bvh},
      {"refit", "--template-body", s.b(), "--body", s.b(), "--garment", s.g(), "-o", s.g()},
      {"report-html", json, "-o", json},
      {"mhclo-place", "--base", s.b(), "--mhclo", json, "--garment", s.g(), "-o", s.g()},
  };
  for (const auto& args : commands) {
    const auto r = run_tryon(args);
    INFO(args[0] << " " << args.back() << ": " << r.output);
    CHECK(r.exit_code == 1);
    const bool refused = r.output.find("is also the input") != std::string::npos ||
                         r.output.find("is also the output") != std::string::npos ||
                         r.output.find("no such file") != std::string::npos ||
                         r.output.find("cannot write") != std::string::npos;
    CHECK(refused);
  }
  REQUIRE(read_text(s.body) == body_before);
  REQUIRE(read_text(s.garment) == garment_before);
  REQUIRE(read_text(s.dir / "m.bvh") == kTinyBvh);
  REQUIRE(read_text(s.dir / "r.json") == "{\"title\": \"x\"}\n");
}

TEST_CASE("numeric options refuse NaN, infinity and out-of-range values in words", "[cli][input]") {
  SphereAndShell s;
  const std::string out = (s.dir / "out").string();
  const std::vector<std::vector<std::string>> commands = {
      {"animate", "--out", out, "--fps", "-1"},
      {"animate", "--out", out, "--fps", "nan"},
      {"animate", "--out", out, "--width", "0"},
      {"animate", "--out", out, "--height", "0"},
      {"animate", "--out", out, "--min-clearance", "-1"},
      {"animate", "--out", out, "--first-frame", "inf"},
      {"bind", "--body", s.b(), "--garment", s.g(), "-o", out, "--max", "nan"},
      {"bind", "--body", s.b(), "--garment", s.g(), "-o", out, "--min", "nan"},
      {"bind", "--body", s.b(), "--garment", s.g(), "-o", out, "--grid-stride", "nan"},
      {"verify", "--body", s.b(), "--garment", s.g(), "--scale", "0"},
      {"verify", "--body", s.b(), "--garment", s.g(), "--clearance", "inf"},
      {"render", s.b(), "-o", out + ".png", "--width", "nan"},
      {"render", s.b(), "-o", out + ".png", "--width", "0100"},  // octal to CLI11's integer conversion
  };
  for (const auto& args : commands) {
    const auto r = run_tryon(args);
    INFO(r.output);
    CHECK(r.exit_code == 1);
    CHECK((r.output.find("must be a finite number") != std::string::npos ||
           r.output.find("without leading zeros") != std::string::npos));
    CHECK(r.output.find("1797693") == std::string::npos);  // no 309-digit bound
  }
  REQUIRE_FALSE(fs::exists(out));

  // A bind configuration file's values obey the same rules.
  test::write_text(s.dir / "bind.json", "{\"max\": -0.5}");
  const auto cfg = run_tryon({"bind", "--body", s.b(), "--garment", s.g(), "-o", out, "--config",
                              (s.dir / "bind.json").string()});
  INFO(cfg.output);
  REQUIRE(cfg.exit_code == 1);
  REQUIRE(cfg.output.find("bind.json: max distance must be a finite number >= 0") != std::string::npos);
}

TEST_CASE("inputs and outputs are checked before any work", "[cli][input]") {
  SphereAndShell s;
  test::write_text(s.dir / "garbage.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0");
  test::write_text(s.dir / "m.bvh", kTinyBvh);
  test::write_text(s.dir / "a_file", "x");
  const std::string out = (s.dir / "out").string();
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"animate", "--out", out, "--motion", (s.dir / "typo.bvh").string()}, "--motion " + (s.dir / "typo.bvh").string() + ": no such file"},
      {{"animate", "--out", out, "--motion", (s.dir / "garbage.bvh").string()}, "garbage.bvh"},
      {{"animate", "--out", (s.dir / "a_file").string()}, "exists and is not a folder"},
      {{"animate", "--out", out, "--body", (s.dir / "nope.obj").string()}, "--body " + (s.dir / "nope.obj").string() + ": no such file"},
      {{"animate", "--out", out, "--motion", (s.dir / "m.bvh").string(), "--last-frame", "999999"},
       "last_frame 999999 is past the last frame 1"},
      {{"demo", "--out", out, "--motion", (s.dir / "typo.bvh").string()}, "no such file"},
      {{"train-model", "--mannequin", "20", "-o", "/nonexistent/m"}, "the folder /nonexistent does not exist"},
      {{"generate", "--body", (s.dir / "x.stl").string()}, "cannot write '.stl' files"},
      {{"render", s.b(), "-o", (s.dir / "p.jpg").string()}, "cannot write '.jpg' files (writable: .png)"},
  };
  for (const Case& c : cases) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = run_tryon(c.args);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    INFO(c.args[0] << ": " << r.output << " (" << seconds << " s)");
    CHECK(r.exit_code == 1);
    CHECK(r.output.find(c.message) != std::string::npos);
  }
  REQUIRE_FALSE(fs::exists(out));
}

TEST_CASE("the quiet flag works after the subcommand, and an unknown subcommand is named", "[cli][input]") {
  SphereAndShell s;
  const auto after = run_tryon({"info", s.b(), "-q", "--no-self-intersections"});
  INFO(after.output);
  REQUIRE(after.exit_code == 0);
  REQUIRE(after.output.find("tryon: reading") == std::string::npos);
  const auto before = run_tryon({"info", s.b(), "--no-self-intersections"});
  REQUIRE(before.output.find("tryon: reading") != std::string::npos);

  const auto foo = run_tryon({"foo"});
  REQUIRE(foo.exit_code == 1);
  REQUIRE(foo.output.find("unknown subcommand 'foo' of tryon") != std::string::npos);
  const auto nested = run_tryon({"batch", "frobnicate", "x"});
  REQUIRE(nested.exit_code == 1);
  REQUIRE(nested.output.find("unknown subcommand 'frobnicate' of tryon batch") != std::string::npos);
}
