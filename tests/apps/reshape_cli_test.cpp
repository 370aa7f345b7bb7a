// tryon train-model, reshape and measure: outputs, reports and bad input.
#include "support/test_support.h"

#include "tryon/core/atomic_file.h"
#include "tryon/io/mesh_io.h"

#include <cstdio>
#include <filesystem>

using namespace tryon;
namespace fs = std::filesystem;

namespace {
/// A mannequin model trained once per test run (30 bodies: a few seconds).
const fs::path& mannequin_model() {
  static test::ScratchDir dir;
  static const fs::path path = [] {
    const fs::path p = dir / "mannequin.model";
    const auto r = test::run_tryon(
        {"-q", "train-model", "--mannequin", "30", "-o", p.string(), "--population", (dir / "pop.json").string()});
    REQUIRE(r.exit_code == 0);
    const nlohmann::json pop = test::read_json(dir / "pop.json");
    REQUIRE(pop["template"] == "mannequin");
    REQUIRE(pop["bodies"].size() == 30);
    REQUIRE(pop["bodies"][0]["measured"].size() == 7);
    REQUIRE(pop["bodies"][0]["source"].contains("seed"));
    // The tape measure and the generator agree on the height.
    REQUIRE(pop["bodies"][0]["measured"]["height"].get<double>() ==
            Approx(pop["bodies"][0]["source"]["generator_height"].get<double>()).margin(1e-4));
    return p;
  }();
  return path;
}

/// The default mannequin's values as `tryon measure` reports them (a body in
/// the middle of the mannequin population).
std::vector<std::string> default_body_flags(const test::ScratchDir&) {
  return {"--height", "1.7500", "--shoulder", "0.4146", "--chest", "0.9597", "--waist", "0.7996",
          "--hip",    "0.9812", "--arm",      "0.6039", "--leg",   "0.8501"};
}

std::vector<std::string> operator+(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::vector<std::string> with(std::vector<std::string> args, const std::string& flag, const std::string& value) {
  for (std::size_t i = 0; i + 1 < args.size(); ++i)
    if (args[i] == flag) args[i + 1] = value;
  return args;
}

std::vector<std::string> without(std::vector<std::string> args, const std::string& flag) {
  for (std::size_t i = 0; i + 1 < args.size(); ++i)
    if (args[i] == flag) {
      args.erase(args.begin() + static_cast<long>(i), args.begin() + static_cast<long>(i) + 2);
      break;
    }
  return args;
}
}  // namespace

TEST_CASE("tryon train-model and reshape: body, report, params file, bad input", "[reshape][cli]") {
  SECTION("writes the body and a report that tryon measure confirms") {
    const fs::path& model = mannequin_model();
    test::ScratchDir dir;
    const std::vector<std::string> values = default_body_flags(dir);
    const auto report_path = dir / "report.json";
    auto r = test::run_tryon(std::vector<std::string>{"reshape", "--model", model.string(), "-o",
                                                      (dir / "b.obj").string(), "--report", report_path.string()} +
                             values);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const nlohmann::json rep = test::read_json(report_path);
    REQUIRE(rep.size() == 4);
    REQUIRE(rep.at("feasible") == true);
    REQUIRE(rep.at("self_intersections").at("remaining") == 0);  // checked by default
    REQUIRE(rep.at("reasons").empty());
    REQUIRE(rep.at("parameters").size() == 7);
    REQUIRE(rep["parameters"]["height"]["requested"] == std::stod(values[1]));
    r = test::run_tryon({"-q", "measure", (dir / "b.obj").string(), "--json"});
    REQUIRE(r.exit_code == 0);
    const nlohmann::json m = nlohmann::json::parse(r.out);
    REQUIRE(m["template"] == "mannequin");
    for (const auto& [name, e] : rep["parameters"].items()) {
      REQUIRE(m["parameters"][name].get<double>() == Approx(e["measured"].get<double>()).margin(1e-9));
      REQUIRE(e["measured"].get<double>() == Approx(e["requested"].get<double>()).margin(0.005));
    }
    // The same request from a params file gives the same body.
    std::string params = "{";
    const char* keys[] = {"height", "shoulder_width", "chest_girth", "waist_girth", "hip_girth", "arm_length", "leg_length"};
    for (int i = 0; i < 7; ++i) params += std::string(i ? ", " : "") + "\"" + keys[i] + "\": " + values[2 * i + 1];
    test::write_text(dir / "p.json", params + "}");
    r = test::run_tryon({"-q", "reshape", "--model", model.string(), "--params", (dir / "p.json").string(), "-o",
                         (dir / "c.obj").string()});
    REQUIRE(r.exit_code == 0);
    REQUIRE(read_file_to_string(dir / "b.obj") == read_file_to_string(dir / "c.obj"));
    // Without the self-intersection test the report says it was not checked.
    r = test::run_tryon({"-q", "reshape", "--model", model.string(), "--params", (dir / "p.json").string(), "-o",
                         (dir / "d.obj").string(), "--report", (dir / "d.json").string(),
                         "--no-self-intersection-check"});
    REQUIRE(r.exit_code == 0);
    REQUIRE(test::read_json(dir / "d.json").at("self_intersections").is_null());
  }
  SECTION("bad or unreasonable input exits 1 and writes nothing") {
    const fs::path& model = mannequin_model();
    test::ScratchDir dir;
    const std::vector<std::string> values = default_body_flags(dir);
    const std::string out = (dir / "b.obj").string(), report = (dir / "r.json").string();
    const std::vector<std::string> base = {"reshape", "--model", model.string(), "-o", out, "--report", report};
    struct Case {
      std::vector<std::string> args;
      std::string message;
    };
    test::write_text(dir / "junk.model", "not a model");
    const std::vector<Case> cases = {
        {base + with(values, "--waist", "-0.8"), "--waist: must be a finite number > 0"},
        {base + with(values, "--height", "nan"), "height"},
        {base + without(values, "--hip"), "missing --hip"},
        {base + with(values, "--waist", "1.60"), "not reasonable"},
        {with(base, "--model", (dir / "junk.model").string()) + values, "not a tryon shape model"},
        {base + values + std::vector<std::string>{"--template", "makehuman"}, "template \"mannequin\""},
    };
    for (const Case& c : cases) {
      const auto r = test::run_tryon(c.args);
      INFO(r.output);
      REQUIRE(r.exit_code == 1);
      REQUIRE_THAT(r.output, Catch::Contains(c.message));
      REQUIRE_FALSE(fs::exists(out));
      REQUIRE_FALSE(fs::exists(report));
    }
    // --force reshapes an unreasonable request and says why it is not reasonable.
    const auto r = test::run_tryon(base + with(values, "--waist", "1.60") + std::vector<std::string>{"--force"});
    REQUIRE(r.exit_code == 0);
    const nlohmann::json rep = test::read_json(report);
    REQUIRE(rep["feasible"] == false);
    REQUIRE_THAT(rep["reasons"][0].get<std::string>(), Catch::Contains("waist_girth"));
  }
}


TEST_CASE("tryon measure reads MakeHuman's base.obj and refuses unknown templates", "[reshape][cli]") {
  test::ScratchDir dir;
  test::write_text(dir / "tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  auto r = test::run_tryon({"measure", (dir / "tri.obj").string()});
  REQUIRE(r.exit_code == 1);
  REQUIRE_THAT(r.output, Catch::Contains("not a known template"));
  TRYON_REQUIRE_DATA(base, "makehuman/base.obj");
  r = test::run_tryon({"-q", "measure", base.string(), "--scale", "0.1", "--json", "--svg", (dir / "m.svg").string()});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json m = nlohmann::json::parse(r.out);
  REQUIRE(m["template"] == "makehuman");
  REQUIRE(m["parameters"]["height"].get<double>() == Approx(1.659).margin(0.01));
  REQUIRE(fs::file_size(dir / "m.svg") > 1000);
}

TEST_CASE("tryon reshape --base-out gives a base mesh that tryon mhclo-place dresses", "[reshape][cli]") {
  TRYON_REQUIRE_DATA(base, "makehuman/base.obj");
  const fs::path mh = base.parent_path();
  test::ScratchDir dir;
  const std::string model = (dir / "mh.model").string();
  REQUIRE(test::run_tryon({"-q", "train-model", "--makehuman", mh.string(), "--count", "40", "-o", model}).exit_code == 0);
  // Near the middle of the MakeHuman population (forced: a 40-body model's region is narrow).
  const std::vector<std::string> request = {"--height", "1.69", "--shoulder", "0.323", "--chest", "0.895",
                                            "--waist",  "0.726", "--hip",     "0.966", "--arm",   "0.549",
                                            "--leg",    "0.812", "--force"};
  const std::string full = (dir / "base_reshaped.obj").string(), report = (dir / "r.json").string();
  auto r = test::run_tryon(std::vector<std::string>{"-q", "reshape", "--model", model, "-o", (dir / "b.obj").string(),
                                                    "--base-out", full, "--makehuman", mh.string(), "--report",
                                                    report} +
                           request);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const TriangleMesh reshaped = io::read_mesh(full);
  REQUIRE(reshaped.num_vertices() == 19158);
  REQUIRE(reshaped.has_groups());
  // Both outputs keep base.obj's quads and texture coordinates (a reshape moves vertices only).
  test::require_same_faces(reshaped, io::read_mesh(base));
  io::MeshReadOptions body_group;
  body_group.groups = {"body"};
  const TriangleMesh body = io::read_mesh(dir / "b.obj");
  test::require_same_faces(body, io::read_mesh(base, body_group));
  REQUIRE(body.polygons->num_polygons() == 13378);
  REQUIRE(body.polygons->UV.rows() > 14000);
  // Its body group is the reshaped body, and measures as the report says.
  r = test::run_tryon({"-q", "measure", full, "--json"});
  REQUIRE(r.exit_code == 0);
  const nlohmann::json m = nlohmann::json::parse(r.out);
  const nlohmann::json rep = test::read_json(report);
  REQUIRE(m["template"] == "makehuman");
  REQUIRE(m["parameters"]["waist_girth"].get<double>() ==
          Approx(rep["parameters"]["waist_girth"]["measured"].get<double>()).margin(1e-9));
  REQUIRE(rep["parameters"]["height"]["measured"].get<double>() == Approx(1.69).margin(0.002));
  // MakeHuman's own garment placement works on it (metres in, metres out).
  const fs::path g = mh / "clothes" / "male_casualsuit01";
  r = test::run_tryon({"-q", "mhclo-place", "--base", full, "--mhclo", (g / "male_casualsuit01.mhclo").string(),
                       "--garment", (g / "male_casualsuit01.obj").string(), "-o", (dir / "placed.obj").string()});
  REQUIRE(r.exit_code == 0);
  const TriangleMesh placed = io::read_mesh(dir / "placed.obj");
  test::require_same_faces(placed, io::read_mesh(g / "male_casualsuit01.obj"));
  REQUIRE(placed.V.col(1).minCoeff() > 0.0);
  REQUIRE(placed.V.col(1).maxCoeff() < 1.69);
  // Without --makehuman, or with a mannequin model: exit 1, nothing written.
  const std::string other = (dir / "x.obj").string();
  r = test::run_tryon(std::vector<std::string>{"reshape", "--model", model, "-o", other, "--base-out", other} + request);
  REQUIRE(r.exit_code == 1);
  REQUIRE_FALSE(fs::exists(other));
}
