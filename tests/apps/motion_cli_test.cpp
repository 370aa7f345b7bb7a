#include "motion/motion_test_support.h"

#include "tryon/core/atomic_file.h"
#include "tryon/motion/bvh.h"
#include "tryon/motion/skeleton.h"

#include <nlohmann/json.hpp>

using namespace tryon;
namespace fs = std::filesystem;
using test::run_tryon;

TEST_CASE("tryon motion and retarget have --help", "[cli][motion]") {
  for (const std::vector<std::string>& args : {std::vector<std::string>{"motion", "--help"},
                                               {"motion", "info", "--help"},
                                               {"motion", "skeleton", "--help"},
                                               {"retarget", "--help"}}) {
    const auto r = run_tryon(args);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    REQUIRE(r.out.find("Usage") != std::string::npos);
  }
  REQUIRE(run_tryon({"motion"}).exit_code == 1);
}

TEST_CASE("tryon motion info reports joints, frames, fps, axes, units and the mapping", "[cli][motion][data]") {
  const auto path = test::find_system_file("/usr/share/assimp/models/BVH/01_03.bvh", "assimp-testmodels");
  if (!path) return;
  const auto r = run_tryon({"-q", "motion", "info", path->string(), "--json"});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  REQUIRE(j["joints"] == 31);
  REQUIRE(j["channels"] == 96);
  REQUIRE(j["frames"] == 4511);
  REQUIRE(j["fps"].get<double>() == Approx(120.0).epsilon(1e-4));
  REQUIRE(j["duration_s"].get<double>() == Approx(4511 * 0.0083333));
  REQUIRE(j["conventions"]["up_axis"] == "+y");
  REQUIRE(j["conventions"]["facing_axis"] == "+z");
  REQUIRE(j["conventions"]["units"] == "CMU (1/0.45 inch)");
  REQUIRE(j["mapped_joints"] == 20);
  REQUIRE(j["mapping_usable"] == true);
  bool found = false;
  for (const auto& m : j["mapping"])
    if (m["joint"] == "l_shoulder") {
      REQUIRE(m["bvh_joint"] == "LeftArm");
      found = true;
    }
  REQUIRE(found);
  REQUIRE(j["hierarchy"].size() == 31);

  const auto text = run_tryon({"motion", "info", path->string()});
  REQUIRE(text.exit_code == 0);
  REQUIRE(text.out.find("frames 4511") != std::string::npos);
  REQUIRE(text.out.find("l_elbow     <- LeftForeArm") != std::string::npos);
}

TEST_CASE("tryon motion info and retarget say how position channels below the root are read", "[cli][motion][data]") {
  TRYON_REQUIRE_DATA(pose, "makehuman/poses/standing01.bvh");
  const auto detected = run_tryon({"-q", "motion", "info", pose.string(), "--json"});
  INFO(detected.output);
  REQUIRE(detected.exit_code == 0);
  const nlohmann::json d = nlohmann::json::parse(detected.out)["non_root_position_channels"];
  REQUIRE(d["reading"] == "relative");
  REQUIRE(d["detected"] == true);
  REQUIRE(d["joints"] == 133);
  const auto given = run_tryon({"-q", "motion", "info", pose.string(), "--position-channels", "absolute"});
  REQUIRE(given.exit_code == 0);
  REQUIRE(given.out.find("133 joints, read as absolute (given") != std::string::npos);
  REQUIRE(run_tryon({"-q", "motion", "info", pose.string(), "--position-channels", "offset"}).exit_code == 1);
  TRYON_REQUIRE_DATA(base, "makehuman/base.obj");
  test::ScratchDir dir;
  REQUIRE(run_tryon({"-q", "motion", "skeleton", "--makehuman", base.string(), "--out", (dir / "mh.json").string()})
              .exit_code == 0);
  const auto r = run_tryon({"-q", "retarget", pose.string(), "--skeleton", (dir / "mh.json").string(), "--out",
                            (dir / "pose.bvh").string(), "--json"});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  REQUIRE(nlohmann::json::parse(r.out)["non_root_position_channels"]["reading"] == "relative");
}

TEST_CASE("tryon motion skeleton and tryon retarget write a BVH of our skeleton", "[cli][motion][data]") {
  TRYON_REQUIRE_DATA(base, "makehuman/base.obj");
  TRYON_REQUIRE_DATA(walk, "bvh/cmu_131_01.bvh");
  test::ScratchDir dir;
  const auto s = run_tryon({"-q", "motion", "skeleton", "--makehuman", base.string(), "--out", (dir / "s.json").string()});
  INFO(s.output);
  REQUIRE(s.exit_code == 0);
  REQUIRE(motion::read_skeleton(dir / "s.json").num_joints() == 20);

  const auto r = run_tryon({"-q", "retarget", walk.string(), "--skeleton", (dir / "s.json").string(), "--out",
                            (dir / "r.bvh").string(), "--json"});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  REQUIRE(j["frames"] == 994);
  REQUIRE(j["root_scale"].get<double>() > 0);
  const motion::BvhMotion out = motion::read_bvh(dir / "r.bvh");
  REQUIRE(out.joints.size() == 20);
  REQUIRE(out.num_frames == 994);
  REQUIRE(out.joints[0].name == "pelvis");

  // Absolute alignment and another order are accepted; bad option values are exit 1.
  REQUIRE(run_tryon({"-q", "retarget", walk.string(), "--skeleton", (dir / "s.json").string(), "--out",
                     (dir / "a.bvh").string(), "--rest-alignment", "absolute", "--order", "XYZ"})
              .exit_code == 0);
  REQUIRE(motion::read_bvh(dir / "a.bvh").joints[1].channels[0] == motion::Channel::Xrotation);
  const auto bad_order = run_tryon({"retarget", walk.string(), "--skeleton", (dir / "s.json").string(), "--out",
                                    (dir / "b.bvh").string(), "--order", "XXY"});
  REQUIRE(bad_order.exit_code == 1);
  REQUIRE(bad_order.output.find("rotation order 'XXY'") != std::string::npos);
  REQUIRE_FALSE(fs::exists(dir / "b.bvh"));
}

TEST_CASE("tryon motion and retarget: bad input exits 1 naming the line, nothing written", "[cli][motion]") {
  test::ScratchDir dir;
  const std::string good = test::stick_figure_bvh();
  std::string bad = good;
  bad.replace(bad.find("CHANNELS 3 Zrotation Xrotation Yrotation"), 40, "CHANNELS 3 Zrotation Xrotation Qrotation");
  test::write_text(dir / "bad.bvh", bad);
  test::write_text(dir / "good.bvh", good);
  const auto info = run_tryon({"motion", "info", (dir / "bad.bvh").string()});
  REQUIRE(info.exit_code == 1);
  REQUIRE(info.output.find("bad.bvh:9: unknown channel 'Qrotation' in JOINT Spine") != std::string::npos);

  test::write_text(dir / "s.json", "{\"joints\": []}");
  const auto no_skeleton = run_tryon({"retarget", (dir / "good.bvh").string(), "--skeleton",
                                      (dir / "s.json").string(), "--out", (dir / "r.bvh").string()});
  REQUIRE(no_skeleton.exit_code == 1);
  REQUIRE(no_skeleton.output.find("s.json: joint 'pelvis' is missing") != std::string::npos);
  REQUIRE_FALSE(fs::exists(dir / "r.bvh"));

  test::write_text(dir / "m.json", "{\"mapping\": {\"l_elbow\": \"NoSuchJoint\"}}");
  const auto bad_map = run_tryon({"motion", "info", (dir / "good.bvh").string(), "--mapping", (dir / "m.json").string()});
  REQUIRE(bad_map.exit_code == 1);
  REQUIRE(bad_map.output.find("'l_elbow' maps to 'NoSuchJoint'") != std::string::npos);

  const auto bad_retarget = run_tryon({"retarget", (dir / "bad.bvh").string(), "--skeleton", (dir / "s.json").string(),
                                       "--out", (dir / "r.bvh").string()});
  REQUIRE(bad_retarget.exit_code == 1);
  REQUIRE_FALSE(fs::exists(dir / "r.bvh"));
  REQUIRE(run_tryon({"motion", "info", (dir / "missing.bvh").string()}).exit_code == 1);
}
