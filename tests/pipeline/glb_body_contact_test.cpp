// animation.glb carries the body contact (issue 18): where the body contact
// moved skin on a frame, the glb's body (glTF skinning of its base shape
// plus that frame's sparse morph target) lands on the body as verified
// (the run's exported frame), and without the morph target it would not.
#include "report/report_checks.h"
#include "support/test_support.h"

#include "tryon/core/atomic_file.h"
#include "tryon/io/mesh_io.h"

#include <catch2/catch.hpp>
#include <tiny_gltf.h>

using namespace tryon;
namespace fs = std::filesystem;
using nlohmann::json;

TEST_CASE("animation.glb's body carries the body contact: skinned base plus morph target is the verified body",
          "[pipeline][gltf][contact][quick_demo]") {
  test::ScratchDir dir;
  json config = test::read_json(test::quick_demo_output() / "config.json");
  config["output"]["frames"] = "ply";
  config["output"]["pictures"] = false;
  config["output"]["viewer"] = false;
  config["output"]["glb_fps"] = config["motion"]["fps"];  // every frame a morph target
  write_file_atomically(dir / "config.json", config.dump(2));
  const fs::path out = dir / "out";
  const test::CommandResult r =
      test::run_tryon({"animate", "--config", (dir / "config.json").string(), "--out", out.string(), "--no-fail"});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const json report = test::read_json(out / "report.json");
  tinygltf::Model m;
  test::load_glb(read_file_to_string(out / "animation.glb"), m);
  const tinygltf::Primitive& body = m.meshes[0].primitives.at(0);
  const int keys = report.at("glb").at("frames");
  REQUIRE(static_cast<int>(body.targets.size()) == keys);
  const std::vector<Eigen::Vector3d> base = test::gltf_vec3s(m, body.attributes.at("POSITION"));
  int frames_checked = 0;
  for (int k = 0; k < keys; ++k) {
    const json& f = report.at("frames")[static_cast<std::size_t>(k)];  // glb key k is output frame k here
    if (!f.contains("body_contact") || f.at("body_contact").at("moved_vertices") == 0) continue;
    const TriangleMesh verified = io::read_mesh(out / "frames" / ("body_" + std::to_string(k) + ".ply"));
    REQUIRE(static_cast<std::size_t>(verified.num_vertices()) == base.size());  // no seams on the mannequin
    const std::vector<Eigen::Vector3d> morph = test::gltf_vec3s(m, body.targets[static_cast<std::size_t>(k)].at("POSITION"));
    std::vector<Eigen::Vector3d> displaced = base;
    std::vector<std::size_t> moved;
    for (std::size_t i = 0; i < base.size(); ++i)
      if (morph[i].squaredNorm() > 0) displaced[i] += morph[i], moved.push_back(i);
    REQUIRE_FALSE(moved.empty());
    const std::vector<Eigen::Vector3d> with = test::gltf_skinned(m, displaced, static_cast<std::size_t>(k));
    const std::vector<Eigen::Vector3d> without = test::gltf_skinned(m, base, static_cast<std::size_t>(k));
    double error = 0, shift = 0;
    for (std::size_t i = 0; i < base.size(); ++i) {
      const Eigen::Vector3d v = verified.V.row(static_cast<Eigen::Index>(i)).transpose();
      error = std::max(error, (with[i] - v).norm());
      shift = std::max(shift, (without[i] - v).norm());
    }
    INFO("frame " << k << ": " << moved.size() << " displaced vertices");
    CHECK(error < 2e-5);  // float positions, rotations and weights
    CHECK(shift > 1e-3);  // the contact moved skin by more than a millimetre: without the morph, the glb misses it
    ++frames_checked;
  }
  CHECK(frames_checked > 0);
}
