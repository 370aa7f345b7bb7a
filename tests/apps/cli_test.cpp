#include "support/test_support.h"

#include <nlohmann/json.hpp>

#include <fstream>

using namespace tryon;
namespace fs = std::filesystem;
using test::run_tryon;

TEST_CASE("every subcommand has --help", "[cli]") {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--help"}, {"info", "--help"}, {"convert", "--help"}}) {
    const auto r = run_tryon(args);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    REQUIRE(r.out.find("Usage") != std::string::npos);
  }
  const auto none = run_tryon({});
  REQUIRE(none.exit_code == 1);
  REQUIRE(run_tryon({"frobnicate"}).exit_code == 1);
}

TEST_CASE("tryon info on the built-in mesh, as text and JSON", "[cli]") {
  const auto text = run_tryon({"info", "--builtin", "icosphere"});
  INFO(text.output);
  REQUIRE(text.exit_code == 0);
  REQUIRE(text.out.find("closed yes") != std::string::npos);
  const auto json = run_tryon({"-q", "info", "--builtin", "icosphere", "--json"});
  REQUIRE(json.exit_code == 0);
  const nlohmann::json j = nlohmann::json::parse(json.out);
  REQUIRE(j["report"]["closed"] == true);
  REQUIRE(j["report"]["genus"] == 0);
  REQUIRE(j["report"]["faces"] == 1280);
}

TEST_CASE("tryon info on the MakeHuman body reports it closed, genus 0, outward, no self-intersection",
          "[cli][data]") {
  TRYON_REQUIRE_DATA(base, "makehuman/base.obj");
  const auto r = run_tryon({"-q", "info", base.string(), "--group", "body", "--scale", "0.1", "--json"});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  REQUIRE(j["source"]["source_vertices"] == 19158);
  REQUIRE(j["source"]["source_faces"] == 18486);
  const auto& rep = j["report"];
  REQUIRE(rep["vertices"] == 13380);
  REQUIRE(rep["faces"] == 26756);
  REQUIRE(rep["closed"] == true);
  REQUIRE(rep["manifold"] == true);
  REQUIRE(rep["outward"] == true);
  REQUIRE(rep["genus"] == 0);
  REQUIRE(rep["self_intersections"].size() == 0);
}

TEST_CASE("bad input exits 1 with the file and line, and writes nothing", "[cli]") {
  test::ScratchDir dir;
  test::write_text(dir / "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n");
  const auto r = run_tryon({"info", (dir / "bad.obj").string()});
  REQUIRE(r.exit_code == 1);
  REQUIRE(r.output.find("bad.obj:4:") != std::string::npos);

  const auto c = run_tryon({"convert", (dir / "bad.obj").string(), (dir / "out.ply").string()});
  REQUIRE(c.exit_code == 1);
  REQUIRE_FALSE(fs::exists(dir / "out.ply"));

  REQUIRE(run_tryon({"info", (dir / "missing.obj").string()}).exit_code == 1);
  REQUIRE(run_tryon({"info", "--builtin", "icosphere", "--scale", "-2"}).exit_code == 1);
  REQUIRE(run_tryon({"info", "--builtin", "teapot"}).exit_code == 1);
  // Hand-made malformed files of each kind.
  const std::pair<const char*, const char*> files[] = {
      {"trunc.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2"},
      {"nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"},
      {"garbage.obj", "\x89PNG\r\n\x1a\n\x01\x02\x03"},
      {"empty.obj", ""},
      {"two.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n"}};
  for (const auto& [name, content] : files) {
    test::write_text(dir / name, content);
    const auto bad = run_tryon({"info", (dir / name).string()});
    INFO(name << ": " << bad.output);
    REQUIRE(bad.exit_code == 1);
    REQUIRE(bad.output.find(name) != std::string::npos);
    if (std::string(name) != "empty.obj") REQUIRE(bad.output.find(std::string(name) + ":") != std::string::npos);
  }
}

TEST_CASE("assimp's invalid files fail with exit 1 and name the line where there is one", "[cli][assimp]") {
  const auto folder = test::find_system_file("/usr/share/assimp/models/invalid", "assimp-testmodels");
  if (!folder) return;
  for (const auto& entry : fs::directory_iterator(*folder)) {
    const auto r = run_tryon({"info", entry.path().string()});
    INFO(entry.path() << ": " << r.output);
    REQUIRE(r.exit_code == 1);
    REQUIRE(r.output.find(entry.path().filename().string()) != std::string::npos);
  }
  const auto malformed = run_tryon({"info", (*folder / "malformed.obj").string()});
  REQUIRE(malformed.output.find("malformed.obj:23:") != std::string::npos);
}

TEST_CASE("tryon convert selects a group, scales, and round-trips through PLY", "[cli][data]") {
  TRYON_REQUIRE_DATA(base, "makehuman/base.obj");
  test::ScratchDir dir;
  const auto ply = run_tryon({"-q", "convert", base.string(), (dir / "body.ply").string(), "--group", "body",
                              "--scale", "0.1"});
  INFO(ply.output);
  REQUIRE(ply.exit_code == 0);
  const auto r = run_tryon({"-q", "info", (dir / "body.ply").string(), "--json", "--no-self-intersections"});
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  REQUIRE(j["report"]["vertices"] == 13380);
  REQUIRE(j["report"]["closed"] == true);
}

TEST_CASE("tryon info --repair fills holes and writes the repaired mesh", "[cli]") {
  test::ScratchDir dir;
  // An icosphere with one face removed, written by the tool itself.
  REQUIRE(run_tryon({"-q", "convert", "--help"}).exit_code == 0);
  TriangleMesh sphere = make_icosphere(2);
  std::ofstream out(dir / "holed.obj");
  for (int v = 0; v < sphere.num_vertices(); ++v)
    out << "v " << sphere.V(v, 0) << " " << sphere.V(v, 1) << " " << sphere.V(v, 2) << "\n";
  for (int f = 1; f < sphere.num_faces(); ++f)
    out << "f " << sphere.F(f, 0) + 1 << " " << sphere.F(f, 1) + 1 << " " << sphere.F(f, 2) + 1 << "\n";
  out.close();
  const auto r = run_tryon({"-q", "info", (dir / "holed.obj").string(), "--repair", (dir / "fixed.obj").string(),
                            "--json"});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  REQUIRE(j["report"]["boundary_loops"].size() == 1);
  REQUIRE(j["repair"]["holes_filled"] == 1);
  REQUIRE(j["repair"]["report"]["closed"] == true);
  REQUIRE(fs::exists(dir / "fixed.obj"));
}
