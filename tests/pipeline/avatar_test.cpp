// Bring your own rig (issue 23): a rigged glTF avatar with Mixamo's joint
// names, extra joints (clavicles, a finger, a head end) that carry weights of
// their own, and bind frames that are not the identity, animated by
// `tryon animate` with its own skeleton and weights:
//  - the rig is the file's, mapped onto ours by name alone;
//  - the output glb keeps the avatar's skeleton, and skinning it with its own
//    weights by its own animation (the reference of support/file_animation.h)
//    gives exactly the body frames the run verified.
// The avatar is made here: the generated mannequin, rigged by our embedding and
// bone heat, written as a glb whose skeleton is Mixamo's (report::animation_glb).
#include "report/report_checks.h"
#include "support/file_animation.h"
#include "support/test_support.h"

#include "tryon/body/garment.h"
#include "tryon/body/mannequin.h"
#include "tryon/core/errors.h"
#include "tryon/io/assimp_reader.h"
#include "tryon/io/mesh_io.h"
#include "tryon/report/gltf_export.h"
#include "tryon/rig/avatar_rig.h"
#include "tryon/rig/bone_heat.h"
#include "tryon/rig/embed_skeleton.h"

#include <catch2/catch.hpp>

#include <map>
#include <set>

using namespace tryon;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::map<std::string, std::string>& mixamo_names() {
  static const std::map<std::string, std::string> names = {
      {"pelvis", "mixamorig:Hips"},         {"spine_1", "mixamorig:Spine"},        {"spine_2", "mixamorig:Spine1"},
      {"spine_3", "mixamorig:Spine2"},      {"neck", "mixamorig:Neck"},            {"head", "mixamorig:Head"},
      {"l_shoulder", "mixamorig:LeftArm"},  {"l_elbow", "mixamorig:LeftForeArm"},  {"l_wrist", "mixamorig:LeftHand"},
      {"r_shoulder", "mixamorig:RightArm"}, {"r_elbow", "mixamorig:RightForeArm"}, {"r_wrist", "mixamorig:RightHand"},
      {"l_hip", "mixamorig:LeftUpLeg"},     {"l_knee", "mixamorig:LeftLeg"},       {"l_ankle", "mixamorig:LeftFoot"},
      {"l_toe", "mixamorig:LeftToeBase"},   {"r_hip", "mixamorig:RightUpLeg"},     {"r_knee", "mixamorig:RightLeg"},
      {"r_ankle", "mixamorig:RightFoot"},   {"r_toe", "mixamorig:RightToeBase"}};
  return names;
}

struct Avatar {
  body::Mannequin mannequin;
  motion::Skeleton skeleton;  // ours, embedded
  fs::path glb, garment;
  std::vector<std::string> joint_names;  // the avatar's
};

// Adds an avatar joint (positions and rotations deterministic).
int add_joint(report::AnimationScene::OwnSkeleton& o, const std::string& name, int parent, const Eigen::Vector3d& at) {
  const int a = static_cast<int>(o.names.size());
  o.names.push_back(name);
  o.parents.push_back(parent);
  // A bind frame turned as an artist's tool leaves it (Mixamo's point along the bones).
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, (a % 3) - 1.0, 2.0).normalized();
  Eigen::Isometry3d bind = Eigen::Isometry3d::Identity();
  bind.translate(at);
  bind.rotate(Eigen::AngleAxisd(0.2 + 0.15 * a, axis));
  o.bind.push_back(bind);
  return a;
}

// The mannequin rigged by us, written as a Mixamo-named avatar: our joints under
// Mixamo's names, plus clavicles between Spine2 and the arms, a finger and a
// head end; the clavicles take half of Spine2's weight on their side, the
// finger a third of the hand's beyond the wrist.
const Avatar& avatar() {
  static test::ScratchDir dir;
  static const Avatar made = [] {
    Avatar a;
    body::MannequinOptions mo;
    mo.target_faces = 6000;
    a.mannequin = body::generate_mannequin(body::default_body_parameters(), mo);
    a.skeleton = rig::embed_skeleton(a.mannequin.mesh).skeleton;
    const rig::SkinWeights ours = rig::bone_heat_weights(a.mannequin.mesh, a.skeleton);

    report::AnimationScene s;
    s.body_V = a.mannequin.mesh.V;
    s.body_F = a.mannequin.mesh.F;
    for (const motion::SkeletonJoint& j : a.skeleton.joints) {
      s.joint_names.push_back(j.name);
      s.joint_parents.push_back(j.parent);
      s.joint_positions.push_back(j.position);
    }
    auto at = [&](const std::string& n) { return a.skeleton.joints[a.skeleton.find(n)].position; };
    report::AnimationScene::OwnSkeleton& o = s.own_skeleton;
    std::vector<int> avatar_of(a.skeleton.joints.size(), -1);
    int clavicle[2] = {-1, -1}, finger = -1;
    for (int j = 0; j < a.skeleton.num_joints(); ++j) {
      const motion::SkeletonJoint& joint = a.skeleton.joints[j];
      int parent = joint.parent < 0 ? -1 : avatar_of[joint.parent];
      if (joint.name == "l_shoulder" || joint.name == "r_shoulder") {
        const int side = joint.name[0] == 'l' ? 0 : 1;
        clavicle[side] = add_joint(o, side == 0 ? "mixamorig:LeftShoulder" : "mixamorig:RightShoulder", parent,
                                   0.5 * (at("spine_3") + joint.position));
        parent = clavicle[side];
      }
      avatar_of[j] = add_joint(o, mixamo_names().at(joint.name), parent, joint.position);
      if (joint.name == "head") add_joint(o, "mixamorig:HeadTop_End", avatar_of[j], joint.position + Eigen::Vector3d(0, 0.12, 0));
      if (joint.name == "l_wrist")
        finger = add_joint(o, "mixamorig:LeftHandIndex1", avatar_of[j],
                           joint.position + 0.06 * (joint.position - at("l_elbow")).normalized());
    }
    const int nv = a.mannequin.mesh.num_vertices();
    s.skin_joints = report::MatrixX4iR::Zero(nv, 4);
    s.skin_weights = report::MatrixX4dR::Zero(nv, 4);
    const int spine_3 = a.skeleton.find("spine_3"), l_wrist = a.skeleton.find("l_wrist");
    for (int v = 0; v < nv; ++v) {
      const double x = a.mannequin.mesh.V(v, 0);
      const bool beyond_wrist =
          (a.mannequin.mesh.V.row(v).transpose() - at("l_wrist")).dot(at("l_wrist") - at("l_elbow")) > 0;
      int slot = 0;
      for (int k = 0; k < std::min(3, ours.max_influences()) && ours.joint(v, k) >= 0; ++k) {
        const int j = ours.joint(v, k);
        double w = ours.weight(v, k);
        int extra = -1;
        if (j == spine_3 && std::abs(x) > 0.05) extra = clavicle[x > 0 ? 0 : 1];
        if (j == l_wrist && beyond_wrist) extra = finger;
        if (extra >= 0 && slot < 3) {
          const double part = j == spine_3 ? 0.5 : 1.0 / 3.0;
          s.skin_joints(v, slot) = extra;
          s.skin_weights(v, slot++) = part * w;
          w *= 1 - part;
        }
        s.skin_joints(v, slot) = avatar_of[j];
        s.skin_weights(v, slot++) = w;
        if (slot == 4) break;
      }
    }
    s.frame_times = {0.0};  // one frame, at rest: every joint at its bind frame
    s.own_skeleton.frames = {s.own_skeleton.bind};
    s.joint_rotations = {std::vector<Eigen::Quaterniond>(a.skeleton.joints.size(), Eigen::Quaterniond::Identity())};
    s.root_translations = {a.skeleton.joints[0].position};
    a.glb = dir / "avatar.glb";
    report::write_animation_glb(a.glb, s);
    a.joint_names = o.names;

    a.garment = dir / "suit.obj";
    io::write_mesh(a.garment, body::generate_garment(a.mannequin, body::GarmentType::Suit).mesh);
    return a;
  }();
  return made;
}

}  // namespace

TEST_CASE("Own rig: a Mixamo-named avatar maps onto our skeleton by name, its weights summed onto ours",
          "[pipeline][avatar]") {
  const Avatar& a = avatar();
  io::MeshSkin skin;
  const TriangleMesh body = io::read_assimp(a.glb, {}, nullptr, &skin);
  REQUIRE(body.num_vertices() == a.mannequin.mesh.num_vertices());
  REQUIRE(skin.num_joints() == static_cast<int>(a.joint_names.size()));
  const rig::AvatarRig r = rig::avatar_rig(body, skin, a.glb.string());
  // Every joint of ours found under its Mixamo name, at its bind position (the glb's floats).
  for (int j = 0; j < r.skeleton.num_joints(); ++j) {
    INFO(r.skeleton.joints[j].name);
    REQUIRE(r.mapping.source[j] >= 0);
    CHECK(skin.joints[r.mapping.source[j]].name == mixamo_names().at(r.skeleton.joints[j].name));
    CHECK((r.skeleton.joints[j].position - a.skeleton.joints[j].position).norm() < 1e-6);
  }
  // The extra joints follow ours: the clavicles Spine2's, the finger and the head end their parents'.
  for (int k = 0; k < skin.num_joints(); ++k) {
    const std::string& n = skin.joints[k].name;
    INFO(n);
    if (n == "mixamorig:LeftShoulder" || n == "mixamorig:RightShoulder") CHECK(r.our_joint[k] == r.skeleton.find("spine_3"));
    if (n == "mixamorig:LeftHandIndex1") CHECK(r.our_joint[k] == r.skeleton.find("l_wrist"));
    if (n == "mixamorig:HeadTop_End") CHECK(r.our_joint[k] == r.skeleton.find("head"));
  }
  // Per vertex, the weights given to a joint of ours are the file's weights of the joints that follow it.
  for (int v = 0; v < body.num_vertices(); v += 7) {
    std::map<int, double> expected;
    for (Eigen::Index s = 0; s < skin.joint.cols() && skin.joint(v, s) >= 0; ++s)
      expected[r.our_joint[skin.joint(v, s)]] += skin.weight(v, s);
    std::map<int, double> got;
    for (int s = 0; s < r.weights.max_influences() && r.weights.joint(v, s) >= 0; ++s)
      got[r.weights.joint(v, s)] += r.weights.weight(v, s);
    REQUIRE(got.size() == expected.size());
    for (const auto& [j, w] : expected) REQUIRE(got[j] == Approx(w).margin(1e-12));
  }
}

TEST_CASE("Own rig: a rig that ends at the feet gets its toes at the balls of the feet, not below the ankles",
          "[pipeline][avatar]") {
  const Avatar& a = avatar();
  io::MeshSkin skin;
  const TriangleMesh body = io::read_assimp(a.glb, {}, nullptr, &skin);
  const json no_toes = {{"mapping", {{"l_toe", nullptr}, {"r_toe", nullptr}}}};
  const rig::AvatarRig r = rig::avatar_rig(body, skin, a.glb.string(), no_toes.dump(), "no_toes.json");
  for (const char* side : {"l", "r"}) {
    INFO(side);
    const std::string s(side);
    const Eigen::Vector3d ankle = r.skeleton.joints[r.skeleton.find(s + "_ankle")].position;
    const Eigen::Vector3d toe = r.skeleton.joints[r.skeleton.find(s + "_toe")].position;
    const Eigen::Vector3d embedded = a.skeleton.joints[a.skeleton.find(s + "_toe")].position;
    CHECK(r.mapping.source[r.skeleton.find(s + "_toe")] == -1);
    CHECK(toe.z() > ankle.z() + 0.05);  // forward: the foot points ahead, as the motion's does
    CHECK(toe.y() < ankle.y());
    CHECK((toe - embedded).norm() < 0.05);  // near where our embedding puts the toe on the same body
  }
}

TEST_CASE("Own rig: an avatar without the limbs, facing the other way, or mapped badly is refused with what to do",
          "[pipeline][avatar]") {
  const Avatar& a = avatar();
  io::MeshSkin skin;
  const TriangleMesh body = io::read_assimp(a.glb, {}, nullptr, &skin);
  {  // Names no mapping knows: the message lists what is missing and the file's joints.
    io::MeshSkin renamed = skin;
    for (io::SkinJoint& j : renamed.joints) j.name = "bone_" + std::to_string(&j - renamed.joints.data());
    try {
      rig::avatar_rig(body, renamed, "avatar.glb");
      FAIL("accepted");
    } catch (const InvalidInput& e) {
      const std::string m = e.what();
      CHECK(m.find("avatar.glb") != std::string::npos);
      CHECK(m.find("l_hip") != std::string::npos);
      CHECK(m.find("bone_0") != std::string::npos);
      CHECK(m.find("mapping") != std::string::npos);
    }
    // ... and the override file fixes what it names (here: everything, from the Mixamo names).
    json mapping = json::object();
    for (int k = 0; k < skin.num_joints(); ++k)
      for (const auto& [ours, theirs] : mixamo_names())
        if (skin.joints[k].name == theirs) mapping[ours] = renamed.joints[k].name;
    const rig::AvatarRig r = rig::avatar_rig(body, renamed, "avatar.glb", json{{"mapping", mapping}}.dump(), "map.json");
    CHECK(r.mapping.num_mapped() == 20);
  }
  {  // Mirrored in x: the character faces -z.
    io::MeshSkin mirrored = skin;
    for (io::SkinJoint& j : mirrored.joints) j.bind.translation().x() *= -1;
    CHECK_THROWS_WITH(rig::avatar_rig(body, mirrored, "avatar.glb"), Catch::Contains("face +z"));
  }
  {  // Upside down.
    io::MeshSkin flipped = skin;
    for (io::SkinJoint& j : flipped.joints) j.bind.translation().y() *= -1;
    CHECK_THROWS_WITH(rig::avatar_rig(body, flipped, "avatar.glb"), Catch::Contains("upright"));
  }
  {  // Weights for another body.
    TriangleMesh fewer = body;
    fewer.V.conservativeResize(body.num_vertices() - 1, 3);
    CHECK_THROWS_WITH(rig::avatar_rig(fewer, skin, "avatar.glb"), Catch::Contains("vertices"));
  }
  {  // Two of our joints on one avatar joint.
    const json bad = {{"mapping", {{"l_knee", "mixamorig:LeftUpLeg"}, {"l_hip", "mixamorig:LeftUpLeg"}}}};
    CHECK_THROWS_AS(rig::avatar_rig(body, skin, "avatar.glb", bad.dump(), "bad.json"), InvalidInput);
  }
}

TEST_CASE("Own rig: tryon animate drives the avatar with its own weights and writes its own skeleton",
          "[pipeline][avatar][validator]") {
  TRYON_REQUIRE_DATA(bvh, "bvh/cmu_131_01.bvh");
  const Avatar& a = avatar();
  test::ScratchDir dir;
  const fs::path out = dir / "out";
  // --raw: the verified body is the skinned body, as the glb's.
  const test::CommandResult r =
      test::run_tryon({"animate", "--body", a.glb.string(), "--garment", a.garment.string(), "--motion", bvh.string(),
                       "--last-frame", "150", "--fps", "10", "--raw", "--no-video", "--no-fail", "--export-frames",
                       "obj", "--out", out.string()});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const json report = test::read_json(out / "report.json");
  const json& rig = report.at("rig");
  CHECK(rig.at("skeleton") == "the body file's own");
  CHECK(rig.at("file_joints") == static_cast<int>(a.joint_names.size()));
  CHECK(rig.at("placed_between_file_joints").empty());
  for (const auto& [ours, theirs] : mixamo_names()) CHECK(rig.at("mapping").at(ours) == theirs);
  CHECK(test::read_json(out / "config.json").at("rig").at("source") == "auto");

  // The glb: valid, with the avatar's joints, and its own skinning by its own
  // animation gives the verified frames.
  const test::GltfValidation v = test::validate_gltf_file(out / "animation.glb");
  if (v.ran) CHECK(v.exit_code == 0);
  const std::vector<std::string> bones = test::file_bone_names(out / "animation.glb");
  CHECK(std::set<std::string>(bones.begin(), bones.end()) ==
        std::set<std::string>(a.joint_names.begin(), a.joint_names.end()));
  const json& frames = report.at("frames");
  REQUIRE(frames.size() >= 8);
  const double t0 = frames[0].at("time");
  double largest_move = 0;
  for (std::size_t k = 0; k < frames.size(); k += 3) {
    INFO("frame " << k);
    const TriangleMesh verified = io::read_mesh(out / "frames" / ("body_" + std::to_string(k) + ".obj"));
    const test::FileSkinning glb =
        test::skin_with_file_animation(out / "animation.glb", frames[k].at("time").get<double>() - t0, 1.0);
    REQUIRE(glb.rest.size() >= static_cast<std::size_t>(verified.num_vertices()));
    // The glb's vertices are the body's (split at no seam: it has no UVs), in order, as floats.
    REQUIRE(glb.rest.size() == static_cast<std::size_t>(verified.num_vertices()));
    double worst = 0;
    for (int i = 0; i < verified.num_vertices(); ++i) {
      worst = std::max(worst, (glb.posed[i] - verified.V.row(i).transpose()).norm());
      largest_move = std::max(largest_move, (verified.V.row(i) - a.mannequin.mesh.V.row(i)).norm());
    }
    CHECK(worst < 2e-5);  // metres: float keys and positions
  }
  CHECK(largest_move > 0.05);  // the motion moved the body
}

TEST_CASE("Own rig: asking for a body's own rig where it has none, or mapping one that is not used, is refused",
          "[pipeline][avatar]") {
  const Avatar& a = avatar();
  test::ScratchDir dir;
  auto animate = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"animate", "--garment", a.garment.string(), "--walk", "--no-video",
                                     "--out", (dir / "out").string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return test::run_tryon(args);
  };
  {  // An OBJ holds no skin.
    const test::CommandResult r = animate({"--body", a.garment.string(), "--rig", "file"});
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.output, Catch::Contains(a.garment.string()) && Catch::Contains("own skeleton and skin weights"));
  }
  {  // A mapping for the body's own skeleton while ours is embedded.
    test::write_text(dir / "map.json", R"({"mapping": {}})");
    const test::CommandResult r =
        animate({"--body", a.glb.string(), "--rig", "embed", "--rig-mapping", (dir / "map.json").string()});
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.output, Catch::Contains("/rig/mapping"));
  }
  {  // A mapping naming a joint the avatar does not have.
    test::write_text(dir / "map.json", R"({"mapping": {"l_hip": "mixamorig:NoSuchJoint"}})");
    const test::CommandResult r = animate({"--body", a.glb.string(), "--rig-mapping", (dir / "map.json").string()});
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.output, Catch::Contains("NoSuchJoint"));
  }
  CHECK_FALSE(fs::exists(dir / "out" / "report.json"));
  const auto box = test::find_system_file("/usr/share/assimp/models/glTF2/BoxTextured-glTF/BoxTextured.gltf",
                                          "assimp-testmodels");
  if (!box) return;
  const test::CommandResult r = animate({"--body", box->string(), "--rig", "file"});
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.output, Catch::Contains("has no skeleton with skin weights"));
}

namespace {

// MakeHuman's default rig (rigs/default.mhskel: bones with head joints given as
// base-mesh vertex lists, parents; rigs/default_weights.mhw: per bone
// [vertex, weight] lists on base.obj), on hm08's body group, written as a
// rigged glb as a character tool exports it: the artist's 163 bones and
// weights (the strongest 4 per vertex), texture coordinates and seams.
struct MakeHumanAvatar {
  fs::path glb;
  int bones = 0;
};

std::optional<MakeHumanAvatar> makehuman_avatar() {
  static test::ScratchDir dir;
  const auto base = test::find_data("makehuman/base.obj");
  const auto skel = test::find_data("makehuman/rigs/default.mhskel");
  const auto mhw = test::find_data("makehuman/rigs/default_weights.mhw");
  if (!base || !skel || !mhw) return std::nullopt;
  static const MakeHumanAvatar made = [&] {
    io::MeshReadOptions ro;
    ro.scale = 0.1;  // decimetres
    const TriangleMesh full = io::read_mesh(*base, ro);
    ro.groups = {"body"};
    const TriangleMesh body = io::read_mesh(*base, ro);
    // base.obj vertex -> body vertex (select_groups keeps the body faces' vertices in order).
    const int body_group = static_cast<int>(std::find(full.group_names.begin(), full.group_names.end(), "body") -
                                            full.group_names.begin());
    std::vector<int> used(static_cast<std::size_t>(full.num_vertices()), 0), body_of(used.size(), -1);
    for (int f = 0; f < full.num_faces(); ++f)
      if (full.face_group[f] == body_group)
        for (int c = 0; c < 3; ++c) used[full.F(f, c)] = 1;
    for (int v = 0, next = 0; v < full.num_vertices(); ++v)
      if (used[v]) body_of[v] = next++;

    const json rig = test::read_json(*skel);
    const json weights = test::read_json(*mhw).at("weights");
    // Bones parents first.
    std::vector<std::string> order;
    std::map<std::string, int> index;
    while (order.size() < rig.at("bones").size())
      for (const auto& [name, bone] : rig.at("bones").items())
        if (!index.count(name) && (bone.at("parent").is_null() || index.count(bone.at("parent").get<std::string>()))) {
          index[name] = static_cast<int>(order.size());
          order.push_back(name);
        }
    report::AnimationScene s;
    s.body_V = body.V;
    s.body_F = body.F;
    s.body_polygons = body.polygons;
    s.joint_names = {"root"};
    s.joint_parents = {-1};
    s.joint_positions = {Eigen::Vector3d::Zero()};
    s.frame_times = {0.0};
    s.joint_rotations = {{Eigen::Quaterniond::Identity()}};
    s.root_translations = {Eigen::Vector3d::Zero()};
    std::vector<std::vector<std::pair<double, int>>> influences(static_cast<std::size_t>(body.num_vertices()));
    for (const std::string& name : order) {
      const json& bone = rig.at("bones").at(name);
      Eigen::Vector3d head = Eigen::Vector3d::Zero();
      const json& vertices = rig.at("joints").at(bone.at("head").get<std::string>());
      for (int v : vertices) head += full.V.row(v).transpose() / static_cast<double>(vertices.size());
      s.own_skeleton.names.push_back(name);
      s.own_skeleton.parents.push_back(bone.at("parent").is_null() ? -1 : index.at(bone.at("parent").get<std::string>()));
      s.own_skeleton.bind.push_back(Eigen::Isometry3d(Eigen::Translation3d(head)));
      if (weights.contains(name))
        for (const json& vw : weights.at(name))
          if (body_of[vw.at(0).get<int>()] >= 0)
            influences[static_cast<std::size_t>(body_of[vw.at(0).get<int>()])].push_back({vw.at(1).get<double>(), index.at(name)});
    }
    s.skin_joints = report::MatrixX4iR::Zero(body.num_vertices(), 4);
    s.skin_weights = report::MatrixX4dR::Zero(body.num_vertices(), 4);
    for (int v = 0; v < body.num_vertices(); ++v) {
      auto& in = influences[static_cast<std::size_t>(v)];
      std::sort(in.begin(), in.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
      for (std::size_t k = 0; k < std::min<std::size_t>(4, in.size()); ++k) {
        s.skin_joints(v, static_cast<Eigen::Index>(k)) = in[k].second;
        s.skin_weights(v, static_cast<Eigen::Index>(k)) = in[k].first;
      }
    }
    s.own_skeleton.frames = {s.own_skeleton.bind};  // one frame, at rest: every bone at its bind frame
    MakeHumanAvatar a;
    a.glb = dir / "makehuman_default_rig.glb";
    report::write_animation_glb(a.glb, s);
    a.bones = static_cast<int>(order.size());
    return a;
  }();
  return made;
}

}  // namespace

TEST_CASE("Own rig: MakeHuman's default rig (163 bones, artist weights) maps onto ours where our MakeHuman skeleton puts it",
          "[pipeline][avatar][makehuman]") {
  const auto mh = makehuman_avatar();
  if (!mh) return;
  TRYON_REQUIRE_DATA(base, "makehuman/base.obj");
  io::MeshSkin skin;
  const TriangleMesh body = io::read_assimp(mh->glb, {}, nullptr, &skin);
  REQUIRE(skin.num_joints() == mh->bones);
  REQUIRE(body.num_vertices() == test::makehuman_body()->num_vertices());  // seams welded back
  const rig::AvatarRig r = rig::avatar_rig(body, skin, mh->glb.string());
  const std::map<std::string, std::string> expected = {
      {"pelvis", "root"},        {"spine_1", "spine03"},      {"spine_2", "spine02"},    {"spine_3", "spine01"},
      {"neck", "neck01"},        {"head", "head"},            {"l_shoulder", "upperarm01.L"},
      {"l_elbow", "lowerarm01.L"}, {"l_wrist", "wrist.L"},    {"l_hip", "upperleg01.L"}, {"l_knee", "lowerleg01.L"},
      {"l_ankle", "foot.L"},     {"l_toe", "toe3-1.L"},       {"r_shoulder", "upperarm01.R"},
      {"r_elbow", "lowerarm01.R"}, {"r_wrist", "wrist.R"},    {"r_hip", "upperleg01.R"}, {"r_knee", "lowerleg01.R"},
      {"r_ankle", "foot.R"},     {"r_toe", "toe3-1.R"}};
  // Our skeleton made from the base mesh's joint groups (data/skeleton/makehuman_joints.json).
  const motion::Skeleton ours = motion::skeleton_from_makehuman(base);
  for (int j = 0; j < r.skeleton.num_joints(); ++j) {
    const std::string& name = r.skeleton.joints[j].name;
    INFO(name);
    REQUIRE(r.mapping.source[j] >= 0);
    CHECK(skin.joints[r.mapping.source[j]].name == expected.at(name));
    // The rig's joint heads are the base mesh's joint cubes: the same points,
    // to float precision; but MakeHuman's root bone, the pelvis by the
    // mapping (the hips' and neck's common ancestor, as for MakeHuman's BVH
    // files), starts 9 cm behind the hips' centre, where its tail and our
    // MakeHuman skeleton's pelvis are.
    const Eigen::Vector3d at = ours.joints[ours.find(name)].position;
    if (name == "pelvis") CHECK((r.skeleton.joints[j].position - at).norm() == Approx(0.092).margin(0.001));
    else CHECK((r.skeleton.joints[j].position - at).norm() < 1e-3);
  }
  // Every artist weight went somewhere: the face's bones to the head, the fingers to the wrists.
  CHECK(r.our_joint[skin.find("finger2-3.L")] == r.skeleton.find("l_wrist"));
  CHECK(r.our_joint[skin.find("clavicle.R")] == r.skeleton.find("spine_3"));
  CHECK(r.our_joint[skin.find("jaw")] == r.skeleton.find("head"));
  CHECK(r.our_joint[skin.find("pelvis.L")] == r.skeleton.find("pelvis"));
}

TEST_CASE("Own rig: tryon animate drives MakeHuman's default rig under a MakeHuman garment and CMU motion",
          "[pipeline][avatar][makehuman]") {
  const auto mh = makehuman_avatar();
  if (!mh) return;
  TRYON_REQUIRE_DATA(bvh, "bvh/cmu_131_01.bvh");
  TRYON_REQUIRE_DATA(clothes, "makehuman/clothes");
  test::ScratchDir dir;
  const fs::path garment = dir / "male_casualsuit01.obj";
  test::place_makehuman_garment("male_casualsuit01", garment, 0.1);
  const fs::path out = dir / "out";
  const test::CommandResult r =
      test::run_tryon({"animate", "--body", mh->glb.string(), "--garment", garment.string(), "--motion", bvh.string(),
                       "--last-frame", "240", "--fps", "10", "--raw", "--no-video", "--out", out.string()});
  INFO(r.output);
  REQUIRE((r.exit_code == 0 || r.exit_code == 3));
  const json report = test::read_json(out / "report.json");
  CHECK(report.at("rig").at("skeleton") == "the body file's own");
  CHECK(report.at("rig").at("file_joints") == mh->bones);
  CHECK(report.at("rig").at("mapping").at("l_elbow") == "lowerarm01.L");
  const json& v = report.at("verdict");
  INFO(v.dump());
  CHECK(v.at("rest_pose")[0].at("status") == "clean");
  // Every frame verified. Clean or not is issue 18's (this garment on this
  // motion penetrates under our embedded rig as well: 0 of 21 frames clean raw).
  CHECK(v.at("frames_verified") == 21);
}
