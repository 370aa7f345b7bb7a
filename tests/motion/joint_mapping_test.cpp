#include "motion/motion_test_support.h"

#include "tryon/core/errors.h"
#include "tryon/motion/joint_mapping.h"

#include <map>

using namespace tryon;
using namespace tryon::motion;
using test::TreeJoint;

namespace {

// our joint -> BVH joint name ("" unmapped)
std::map<std::string, std::string> named(const JointMapping& map, const BvhMotion& m) {
  std::map<std::string, std::string> out;
  const Skeleton& s = human_skeleton();
  for (int j = 0; j < s.num_joints(); ++j) out[s.joints[j].name] = map.source[j] < 0 ? "" : m.joints[map.source[j]].name;
  return out;
}

void require_mapping(const BvhMotion& m, const std::map<std::string, std::string>& expected) {
  const JointMapping map = automatic_joint_mapping(m);
  const auto got = named(map, m);
  for (const auto& [ours, bvh] : expected) {
    INFO(ours);
    REQUIRE(got.at(ours) == bvh);
  }
  REQUIRE_NOTHROW(check_joint_mapping(map, m, human_skeleton()));
}

// The MakeHuman default rig (names and parents as in rigs/default.mhskel; left side, the right mirrored).
std::vector<TreeJoint> makehuman_rig() {
  std::vector<TreeJoint> t = {{"root", "", 0, 9, 0},        {"spine05", "root", 0, 0, 0},
                              {"spine04", "spine05", 0, 1, 0}, {"spine03", "spine04", 0, 1, 0},
                              {"spine02", "spine03", 0, 1, 0}, {"spine01", "spine02", 0, 2, 0},
                              {"neck01", "spine01", 0, 2, 0},  {"neck02", "neck01", 0, 0.4, 0},
                              {"neck03", "neck02", 0, 0.4, 0}, {"head", "neck03", 0, 0.4, 0}};
  for (const char* side : {"L", "R"}) {
    const double x = side[0] == 'L' ? 1 : -1;
    auto n = [&](const char* base) { return std::string(base) + "." + side; };
    const std::vector<TreeJoint> limb = {
        {n("pelvis"), "root", 0, 0, 0},             {n("upperleg01"), n("pelvis"), 1.1 * x, -0.2, 0},
        {n("upperleg02"), n("upperleg01"), 0, -2, 0}, {n("lowerleg01"), n("upperleg02"), 0, -2, 0},
        {n("lowerleg02"), n("lowerleg01"), 0, -2, 0}, {n("foot"), n("lowerleg02"), 0, -2, 0},
        {n("toe1-1"), n("foot"), 0.2 * x, -0.5, 1}, {n("toe3-1"), n("foot"), 0, -0.5, 1},
        {n("clavicle"), "spine01", 0.3 * x, 1, 0},  {n("shoulder01"), n("clavicle"), 0.9 * x, 0.3, 0},
        {n("upperarm01"), n("shoulder01"), 0.5 * x, 0, 0}, {n("upperarm02"), n("upperarm01"), 0.7 * x, -0.8, 0},
        {n("lowerarm01"), n("upperarm02"), 0.7 * x, -0.8, 0}, {n("lowerarm02"), n("lowerarm01"), 0.6 * x, -0.6, 0},
        {n("wrist"), n("lowerarm02"), 0.6 * x, -0.6, 0}};
    t.insert(t.end(), limb.begin(), limb.end());
  }
  return t;
}

std::vector<TreeJoint> mixamo_rig() {
  std::vector<TreeJoint> t = {{"mixamorig:Hips", "", 0, 100, 0},          {"mixamorig:Spine", "mixamorig:Hips", 0, 10, 0},
                              {"mixamorig:Spine1", "mixamorig:Spine", 0, 12, 0}, {"mixamorig:Spine2", "mixamorig:Spine1", 0, 14, 0},
                              {"mixamorig:Neck", "mixamorig:Spine2", 0, 16, 0}, {"mixamorig:Head", "mixamorig:Neck", 0, 9, 0},
                              {"mixamorig:HeadTop_End", "mixamorig:Head", 0, 18, 0}};
  for (const char* side : {"Left", "Right"}) {
    const double x = side[0] == 'L' ? 1 : -1;
    auto n = [&](const char* base) { return std::string("mixamorig:") + side + base; };
    const std::vector<TreeJoint> limb = {
        {n("Shoulder"), "mixamorig:Spine2", 6 * x, 12, 0}, {n("Arm"), n("Shoulder"), 12 * x, 0, 0},
        {n("ForeArm"), n("Arm"), 27 * x, 0, 0},              {n("Hand"), n("ForeArm"), 25 * x, 0, 0},
        {n("HandIndex1"), n("Hand"), 9 * x, 0, 0},           {n("UpLeg"), "mixamorig:Hips", 9 * x, -6, 0},
        {n("Leg"), n("UpLeg"), 0, -42, 0},                   {n("Foot"), n("Leg"), 0, -40, 0},
        {n("ToeBase"), n("Foot"), 0, -6, 13}};
    t.insert(t.end(), limb.begin(), limb.end());
  }
  return t;
}

}  // namespace

TEST_CASE("Joint mapping: names are normalised for side and base", "[motion][mapping]") {
  struct Case {
    const char* name;
    Side side;
    const char* base;
  };
  const Case cases[] = {{"mixamorig:LeftUpLeg", Side::Left, "upleg"},   {"upperleg01.L", Side::Left, "upperleg01"},
                        {"lowerarm01.R", Side::Right, "lowerarm01"},    {"toe3-1.L", Side::Left, "toe31"},
                        {"LHipJoint", Side::Left, "hipjoint"},          {"RThumb", Side::Right, "thumb"},
                        {"lowerback", Side::Center, "lowerback"},       {"lhand", Side::Left, "hand"},
                        {"rhand", Side::Right, "hand"},                 {"Bip01 L Thigh", Side::Left, "thigh"},
                        {"Bip01 Spine", Side::Center, "spine"},         {"RightToeBase", Side::Right, "toebase"},
                        {"r_knee", Side::Right, "knee"},                {"L.Elbow", Side::Left, "elbow"},
                        {"Chest", Side::Center, "chest"},               {"Hips", Side::Center, "hips"},
                        {"Left", Side::Center, "left"},                 {"Neck1", Side::Center, "neck1"},
                        {"LeftForeArm", Side::Left, "forearm"},         {"hand_R", Side::Right, "hand"}};
  for (const Case& c : cases) {
    INFO(c.name);
    const NormalisedJointName n = normalise_joint_name(c.name);
    REQUIRE(n.side == c.side);
    REQUIRE(n.base == c.base);
  }
}

TEST_CASE("Joint mapping: the conventions of the data files", "[motion][mapping][data]") {
  for (const auto& fx : test::bvh_fixtures()) {
    INFO(fx.label);
    const BvhMotion m = read_bvh(fx.path);
    if (fx.label == "01_01" || fx.label == "01_03") {  // CMU / cgspeed names
      require_mapping(m, {{"pelvis", "Hips"},          {"spine_1", "LowerBack"},     {"spine_2", "Spine"},
                          {"spine_3", "Spine1"},       {"neck", "Neck"},             {"head", "Head"},
                          {"l_shoulder", "LeftArm"},   {"l_elbow", "LeftForeArm"},   {"l_wrist", "LeftHand"},
                          {"r_shoulder", "RightArm"},  {"r_elbow", "RightForeArm"},  {"r_wrist", "RightHand"},
                          {"l_hip", "LeftUpLeg"},      {"l_knee", "LeftLeg"},        {"l_ankle", "LeftFoot"},
                          {"l_toe", "LeftToeBase"},    {"r_hip", "RightUpLeg"},      {"r_knee", "RightLeg"},
                          {"r_ankle", "RightFoot"},    {"r_toe", "RightToeBase"}});
    } else if (fx.label.rfind("cmu_131", 0) == 0) {  // CMU subject 131 names
      require_mapping(m, {{"pelvis", "Hips"},             {"spine_1", "lowerback"},    {"spine_2", "Chest"},
                          {"spine_3", "Chest2"},          {"neck", "lowerneck"},       {"head", "Head"},
                          {"l_shoulder", "LeftShoulder"}, {"l_elbow", "LeftElbow"},    {"l_wrist", "LeftWrist"},
                          {"r_wrist", "RightWrist"},      {"l_hip", "LeftHip"},        {"l_knee", "LeftKnee"},
                          {"l_ankle", "LeftAnkle"},       {"l_toe", "LeftToe"},        {"r_toe", "RightToe"}});
    } else if (fx.label == "Boxing_Toes") {  // Ab, Chest; Z X Y rotations
      require_mapping(m, {{"pelvis", "Hips"},             {"spine_1", "Ab"},           {"spine_2", ""},
                          {"spine_3", "Chest"},           {"neck", "Neck"},            {"head", "Head"},
                          {"l_shoulder", "LeftShoulder"}, {"r_elbow", "RightElbow"},   {"l_wrist", "LeftWrist"},
                          {"l_hip", "LeftHip"},           {"r_knee", "RightKnee"},     {"l_ankle", "LeftAnkle"},
                          {"l_toe", "LeftToes"},          {"r_toe", "RightToes"}});
    }
  }
}

TEST_CASE("Joint mapping: MakeHuman and Mixamo rigs", "[motion][mapping]") {
  const BvhMotion mh = parse_bvh(test::tree_bvh(makehuman_rig()), "makehuman.bvh");
  // MakeHuman's spine05 starts at the pelvis; our spine_1..3 sit at spine03..01's heads.
  require_mapping(mh, {{"pelvis", "root"},               {"spine_1", "spine03"},       {"spine_2", "spine02"},
                       {"spine_3", "spine01"},           {"neck", "neck01"},           {"head", "head"},
                       {"l_shoulder", "upperarm01.L"},   {"l_elbow", "lowerarm01.L"},  {"l_wrist", "wrist.L"},
                       {"r_shoulder", "upperarm01.R"},   {"l_hip", "upperleg01.L"},    {"l_knee", "lowerleg01.L"},
                       {"l_ankle", "foot.L"},            {"l_toe", "toe3-1.L"},        {"r_hip", "upperleg01.R"},
                       {"r_knee", "lowerleg01.R"},       {"r_ankle", "foot.R"},        {"r_toe", "toe3-1.R"}});
  const BvhMotion mx = parse_bvh(test::tree_bvh(mixamo_rig()), "mixamo.bvh");
  require_mapping(mx, {{"pelvis", "mixamorig:Hips"},          {"spine_1", "mixamorig:Spine"},
                       {"spine_2", "mixamorig:Spine1"},       {"spine_3", "mixamorig:Spine2"},
                       {"neck", "mixamorig:Neck"},            {"head", "mixamorig:Head"},
                       {"l_shoulder", "mixamorig:LeftArm"},   {"l_elbow", "mixamorig:LeftForeArm"},
                       {"l_wrist", "mixamorig:LeftHand"},     {"r_wrist", "mixamorig:RightHand"},
                       {"l_hip", "mixamorig:LeftUpLeg"},      {"l_knee", "mixamorig:LeftLeg"},
                       {"l_ankle", "mixamorig:LeftFoot"},     {"l_toe", "mixamorig:LeftToeBase"},
                       {"r_toe", "mixamorig:RightToeBase"}});
  // Fewer source spine joints than ours: first to first, last to last.
  const BvhMotion one_spine = parse_bvh(test::tree_bvh({{"Hips", "", 0, 1, 0},
                                                        {"Chest", "Hips", 0, 1, 0},
                                                        {"Neck", "Chest", 0, 1, 0},
                                                        {"Head", "Neck", 0, 1, 0}}),
                                        "one.bvh");
  const auto got = named(automatic_joint_mapping(one_spine), one_spine);
  REQUIRE(got.at("spine_1") == "Chest");
  REQUIRE(got.at("spine_2") == "");
  REQUIRE(got.at("l_hip") == "");
  REQUIRE(got.at("pelvis") == "Hips");
}

TEST_CASE("Joint mapping: an override file, and mappings that cannot drive our skeleton", "[motion][mapping]") {
  const BvhMotion mx = parse_bvh(test::tree_bvh(mixamo_rig()), "mixamo.bvh");
  const Skeleton& ours = human_skeleton();
  JointMapping map = automatic_joint_mapping(mx);
  apply_mapping_overrides(map, mx, ours,
                          R"({"mapping": {"l_shoulder": "mixamorig:LeftShoulder", "spine_2": null}})", "m.json");
  const auto got = named(map, mx);
  REQUIRE(got.at("l_shoulder") == "mixamorig:LeftShoulder");
  REQUIRE(got.at("spine_2") == "");
  REQUIRE(map.origin[ours.find("spine_2")] == MappingOrigin::Override);
  REQUIRE(map.origin[ours.find("l_elbow")] == MappingOrigin::Automatic);
  REQUIRE_NOTHROW(check_joint_mapping(map, mx, ours));

  REQUIRE_THROWS_WITH(apply_mapping_overrides(map, mx, ours, "{", "m.json"), Catch::Contains("m.json:1: not valid JSON"));
  REQUIRE_THROWS_WITH(apply_mapping_overrides(map, mx, ours, R"({"l_elbow": "x"})", "m.json"),
                      Catch::Contains("m.json: expected {\"mapping\""));
  REQUIRE_THROWS_WITH(apply_mapping_overrides(map, mx, ours, R"({"mapping": {"finger": "x"}})", "m.json"),
                      Catch::Contains("m.json: 'finger' is not a joint of our skeleton"));
  REQUIRE_THROWS_WITH(apply_mapping_overrides(map, mx, ours, R"({"mapping": {"l_elbow": "Elbow"}})", "m.json"),
                      Catch::Contains("m.json: 'l_elbow' maps to 'Elbow', which is not a joint of the BVH file"));
  REQUIRE_THROWS_WITH(apply_mapping_overrides(map, mx, ours, R"({"mapping": {"l_elbow": 3}})", "m.json"),
                      Catch::Contains("must be a BVH joint name or null"));

  JointMapping wrong = automatic_joint_mapping(mx);
  apply_mapping_overrides(wrong, mx, ours, R"({"mapping": {"l_elbow": "mixamorig:RightForeArm", "r_elbow": null}})",
                          "m.json");
  REQUIRE_THROWS_WITH(check_joint_mapping(wrong, mx, ours),
                      Catch::Contains("'l_elbow' is mapped to BVH joint 'mixamorig:RightForeArm', which is not below "
                                      "'mixamorig:LeftArm' (mapped to 'l_shoulder')"));
  JointMapping twice = automatic_joint_mapping(mx);
  apply_mapping_overrides(twice, mx, ours, R"({"mapping": {"spine_2": "mixamorig:Spine2"}})", "m.json");
  REQUIRE_THROWS_WITH(check_joint_mapping(twice, mx, ours),
                      Catch::Contains("BVH joint 'mixamorig:Spine2' is mapped to both 'spine_2' and 'spine_3'"));
  JointMapping no_root = automatic_joint_mapping(mx);
  apply_mapping_overrides(no_root, mx, ours, R"({"mapping": {"pelvis": null}})", "m.json");
  REQUIRE_THROWS_WITH(check_joint_mapping(no_root, mx, ours), Catch::Contains("our root joint 'pelvis' is not mapped"));
}
