// tryon generate / tryon population / tryon info --builtin mannequin.
#include "support/test_support.h"

#include "tryon/io/mesh_io.h"
#include "tryon/validate/mesh_report.h"

#include <nlohmann/json.hpp>

#include <fstream>

using namespace tryon;
namespace fs = std::filesystem;
using test::run_tryon;

using test::read_json;

TEST_CASE("tryon generate writes a body, its joints and a garment", "[cli][body]") {
  test::ScratchDir dir;
  const auto r = run_tryon({"-q", "generate", "--body", (dir / "body.obj").string(), "--garment", "trousers",
                            "--garment-out", (dir / "trousers.obj").string(), "--garment-faces", "2000", "--joints",
                            (dir / "joints.json").string(), "--faces", "2000", "--height", "1.80", "--waist", "0.90"});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const TriangleMesh body = io::read_mesh(dir / "body.obj");
  REQUIRE(std::abs(body.num_faces() - 2000) <= 40);
  const validate::MeshReport rb = validate::analyse_mesh(body, {false});
  REQUIRE(rb.is_closed());
  REQUIRE(rb.genus() == 0);
  REQUIRE(body.V.col(1).maxCoeff() - body.V.col(1).minCoeff() == Approx(1.80).margin(0.01));
  const TriangleMesh trousers = io::read_mesh(dir / "trousers.obj");
  REQUIRE(validate::analyse_mesh(trousers, {false}).boundary_loops.size() == 3);
  const nlohmann::json j = read_json(dir / "joints.json");
  REQUIRE(j["joints"].size() == 20);
  REQUIRE(j["parameters"]["height"] == 1.80);
}

TEST_CASE("tryon generate: bad input exits 1 naming the parameter and writes nothing", "[cli][body]") {
  test::ScratchDir dir;
  const auto bad = run_tryon({"generate", "--body", (dir / "b.obj").string(), "--height", "5", "--joints",
                              (dir / "j.json").string()});
  REQUIRE(bad.exit_code == 1);
  REQUIRE(bad.output.find("height") != std::string::npos);
  REQUIRE(bad.output.find("[1.40, 2.10]") != std::string::npos);
  const auto inconsistent = run_tryon({"generate", "--body", (dir / "b.obj").string(), "--waist", "1.44", "--hip",
                                       "0.76", "--chest", "1.2"});
  REQUIRE(inconsistent.exit_code == 1);
  REQUIRE(inconsistent.output.find("waist_girth / hip_girth") != std::string::npos);
  REQUIRE(run_tryon({"generate", "--body", (dir / "b.obj").string(), "--garment", "shirt"}).exit_code == 1);
  REQUIRE(run_tryon({"generate", "--body", (dir / "b.obj").string(), "--garment", "hat", "--garment-out",
                     (dir / "g.obj").string()})
              .exit_code == 1);
  REQUIRE(run_tryon({"generate", "--body", (dir / "b.obj").string(), "--garment", "shirt", "--garment-out",
                     (dir / "g.obj").string(), "--ease", "0.5"})
              .exit_code == 1);
  REQUIRE(run_tryon({"generate", "--body", (dir / "b.obj").string(), "--faces", "10"}).exit_code == 1);
  REQUIRE(fs::is_empty(dir.path()));
}

TEST_CASE("tryon population writes bodies in correspondence with their parameters", "[cli][body]") {
  test::ScratchDir dir;
  const fs::path out = dir / "pop";
  const auto r = run_tryon({"-q", "population", "--count", "3", "--seed", "7", "--out", out.string(), "--faces", "1500"});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = read_json(out / "parameters.json");
  REQUIRE(j["bodies"].size() == 3);
  TriangleMesh first;
  for (const auto& b : j["bodies"]) {
    const TriangleMesh m = io::read_mesh(out / b["file"].get<std::string>());
    const double h = m.V.col(1).maxCoeff() - m.V.col(1).minCoeff();
    REQUIRE(h == Approx(b["height"].get<double>()).margin(0.01));
    REQUIRE(b["joints"].size() == 20);
    if (first.is_empty()) first = m;
    REQUIRE(m.F == first.F);  // same topology
  }
  REQUIRE(j["bodies"][0]["height"] != j["bodies"][1]["height"]);
  // Bad count: exit 1, nothing written.
  const fs::path none = dir / "none";
  REQUIRE(run_tryon({"population", "--count", "0", "--out", none.string()}).exit_code == 1);
  REQUIRE(!fs::exists(none));
}

TEST_CASE("tryon info --builtin mannequin reports a closed genus-0 body", "[cli][body]") {
  const auto r = run_tryon({"-q", "info", "--builtin", "mannequin", "--json"});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  REQUIRE(j["report"]["closed"] == true);
  REQUIRE(j["report"]["genus"] == 0);
  REQUIRE(j["report"]["outward"] == true);
  REQUIRE(j["report"]["self_intersections"].size() == 0);
}
