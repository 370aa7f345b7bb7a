// Rigged glTF and FBX files: the skeleton and skin weights read with the mesh
// (io::MeshSkin) drive the same deformation as the file's own skinning, posed
// by the file's own animation (the reference of support/file_animation.h,
// computed from Assimp's scene per file vertex).
#include "support/file_animation.h"
#include "support/test_support.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/io/assimp_reader.h"
#include "tryon/rig/skinning.h"

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/scene.h>

#include <Eigen/SVD>

#include <functional>
#include <map>

using namespace tryon;
namespace fs = std::filesystem;

namespace {

std::optional<fs::path> model(const std::string& relative) {
  return test::find_system_file(fs::path("/usr/share/assimp/models") / relative, "assimp-testmodels");
}

// The rigid frame a posed node stands for, in metres: its polar rotation, its translation scaled.
Eigen::Isometry3d rigid_metres(const Eigen::Matrix4d& m, double metres) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m.block<3, 3>(0, 0), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = svd.matrixU() * svd.matrixV().transpose();
  out.translation() = metres * m.block<3, 1>(0, 3);
  return out;
}

rig::SkinWeights as_skin_weights(const io::MeshSkin& skin, const TriangleMesh& mesh) {
  rig::SkinWeights w;
  w.body = rig::body_fingerprint(mesh);
  w.joint = skin.joint;
  w.weight = skin.weight;
  for (const io::SkinJoint& j : skin.joints) w.joint_names.push_back(j.name);
  return w;
}

struct Posed {
  double worst = 0;   // largest distance between ours and the reference, metres
  double extent = 0;  // the posed mesh's size, metres
  double largest_move = 0;  // of a vertex from the rest mesh, metres
  int compared = 0;
};

// Our skinning (the mesh and skin read, joints posed by the file's animation
// through our bind frames) against the reference at animation time t (seconds).
Posed compare_at(const fs::path& path, double metres, double t) {
  io::MeshSkin skin;
  const TriangleMesh mesh = io::read_assimp(path, {}, nullptr, &skin);
  REQUIRE_FALSE(skin.empty());
  REQUIRE(skin.joint.rows() == mesh.num_vertices());
  const std::map<std::string, Eigen::Matrix4d> world = test::file_node_worlds(path, t);
  std::vector<Eigen::Isometry3d> T;
  for (const io::SkinJoint& j : skin.joints) T.push_back(rigid_metres(world.at(j.name), metres) * j.bind.inverse());
  const rig::LinearBlendSkinning lbs(mesh.V, as_skin_weights(skin, mesh));
  MatrixX3dR posed(mesh.num_vertices(), 3);
  lbs.apply(T, posed);

  Posed result;
  result.extent = (posed.colwise().maxCoeff() - posed.colwise().minCoeff()).norm();
  result.largest_move = (posed - mesh.V).rowwise().norm().maxCoeff();
  // Each file vertex against our vertex it was welded into (the one at its rest position).
  const test::FileSkinning reference = test::skin_with_file_animation(path, t, metres);
  for (std::size_t i = 0; i < reference.rest.size(); ++i) {
    Eigen::Index ours = 0;
    (mesh.V.rowwise() - reference.rest[i].transpose()).rowwise().squaredNorm().minCoeff(&ours);
    result.worst = std::max(result.worst, (posed.row(ours).transpose() - reference.posed[i]).norm());
    ++result.compared;
  }
  return result;
}

}  // namespace

TEST_CASE("Rigged files: the skin read drives the deformation the file's own animation gives", "[io][assimp][skin]") {
  struct Case {
    const char* file;
    double metres;  // the reader's unit: glTF metres, these FBX files centimetres
  };
  for (const Case& c : {Case{"glTF2/simple_skin/simple_skin.gltf", 1.0}, Case{"FBX/animation_with_skeleton.fbx", 0.01},
                        Case{"FBX/huesitos.fbx", 0.01}}) {
    INFO(c.file);
    const auto path = model(c.file);
    if (!path) return;
    const double duration = test::skin_with_file_animation(*path, 0, c.metres).duration_s;
    bool moved = false;
    for (double fraction : {0.0, 0.3, 0.55, 1.0}) {
      INFO("time " << fraction * duration);
      const Posed p = compare_at(*path, c.metres, fraction * duration);
      REQUIRE(p.compared > 0);
      REQUIRE(p.worst <= 1e-6 * p.extent);
      moved |= p.largest_move > 0.05 * p.extent;  // the animation bends the mesh
    }
    REQUIRE(moved);
  }
}

TEST_CASE("Rigged files: joints, bind frames and weights as the file gives them", "[io][assimp][skin]") {
  const auto path = model("glTF2/simple_skin/simple_skin.gltf");
  if (!path) return;
  io::MeshSkin skin;
  const TriangleMesh mesh = io::read_assimp(*path, {}, nullptr, &skin);
  // Two joints, the second the first's child, both bound at (0.5, 1, 0) by
  // their inverse bind matrices; every vertex of the strip weighted to them.
  REQUIRE(skin.num_joints() == 2);
  REQUIRE(skin.joints[0].parent == -1);
  REQUIRE(skin.joints[1].parent == 0);
  REQUIRE(skin.joints[0].is_bone);
  REQUIRE((skin.joints[1].bind.translation() - Eigen::Vector3d(0.5, 1.0, 0.0)).norm() < 1e-6);
  REQUIRE(skin.joint.rows() == mesh.num_vertices());
  for (int v = 0; v < mesh.num_vertices(); ++v) REQUIRE(skin.weight.row(v).sum() == Approx(1.0).margin(1e-12));
  // The bottom row (y = 0) moves with the first joint alone, the top (y = 2) with the second.
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    if (mesh.V(v, 1) == 0.0) REQUIRE((skin.joint(v, 0) == 0 && skin.weight(v, 0) == Approx(1.0)));
    if (mesh.V(v, 1) == 2.0) REQUIRE((skin.joint(v, 0) == 1 && skin.weight(v, 0) == Approx(1.0)));
  }
  REQUIRE(skin.find("nodes[2]") == 1);
  REQUIRE(skin.find("nope") == -1);

  // FBX weights that do not sum to 1 are renormalised and counted.
  const auto fbx = model("FBX/animation_with_skeleton.fbx");
  if (!fbx) return;
  io::MeshSkin fbx_skin;
  const TriangleMesh fbx_mesh = io::read_assimp(*fbx, {}, nullptr, &fbx_skin);
  REQUIRE(fbx_skin.num_joints() == 15);  // 14 bones below the armature's node
  REQUIRE_FALSE(fbx_skin.joints[0].is_bone);
  REQUIRE(fbx_skin.renormalised_vertices > 0);
  for (int v = 0; v < fbx_mesh.num_vertices(); ++v) REQUIRE(fbx_skin.weight.row(v).sum() == Approx(1.0).margin(1e-12));

  // A file without a skin reads with an empty one.
  const auto box = model("glTF2/BoxTextured-glTF/BoxTextured.gltf");
  if (!box) return;
  io::MeshSkin none;
  io::read_assimp(*box, {}, nullptr, &none);
  REQUIRE(none.empty());
}

TEST_CASE("FBX axis settings: a Z-up file is turned y up, its skeleton too, and left-handed or repeated axes are refused",
          "[io][assimp][skin]") {
  const auto path = model("FBX/huesitos.fbx");
  if (!path) return;
  // The file as ASCII FBX (Assimp's exporter), then relabelled: the same numbers, said to be Z up with the front at -y.
  test::ScratchDir dir;
  {
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile(path->string(), 0);
    REQUIRE(scene);
    Assimp::Exporter exporter;
    REQUIRE(exporter.Export(scene, "fbxa", (dir / "y_up.fbx").string()) == AI_SUCCESS);
  }
  const std::string y_up = read_file_to_string(dir / "y_up.fbx");
  auto relabelled = [&](const std::string& name, const std::map<std::string, int>& settings) {
    std::string text = y_up;
    for (const auto& [key, value] : settings) {
      const std::string line = "P: \"" + key + "\", \"int\", \"Integer\", \"\", ";
      const std::size_t at = text.find(line);
      REQUIRE(at != std::string::npos);
      const std::size_t end = text.find('\n', at);
      text.replace(at, end - at, line + std::to_string(value));
    }
    test::write_text(dir / name, text);
    return dir / name;
  };
  io::MeshSkin skin_y, skin_z;
  const TriangleMesh a = io::read_assimp(dir / "y_up.fbx", {}, nullptr, &skin_y);
  const TriangleMesh b = io::read_assimp(relabelled("z_up.fbx", {{"UpAxis", 2}, {"FrontAxis", 1}, {"FrontAxisSign", -1}}),
                                         {}, nullptr, &skin_z);
  // Side +x, up +z, front -y: ours = (x, z, -y), exactly.
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  REQUIRE(a.num_vertices() == b.num_vertices());
  REQUIRE(b.V == (a.V * R.transpose()).eval());
  REQUIRE(b.F == a.F);
  REQUIRE(skin_z.num_joints() == skin_y.num_joints());
  for (int j = 0; j < skin_y.num_joints(); ++j) {
    REQUIRE((skin_z.joints[j].bind.translation() - R * skin_y.joints[j].bind.translation()).norm() < 1e-12);
    REQUIRE((skin_z.joints[j].bind.linear() - R * skin_y.joints[j].bind.linear()).norm() < 1e-9);
  }
  REQUIRE(skin_z.joint == skin_y.joint);

  CHECK_THROWS_WITH(io::read_mesh(relabelled("left.fbx", {{"CoordAxisSign", -1}})), Catch::Contains("left-handed"));
  CHECK_THROWS_WITH(io::read_mesh(relabelled("same.fbx", {{"FrontAxis", 1}})), Catch::Contains("three different axes"));
}
