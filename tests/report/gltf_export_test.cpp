// glTF binary export: re-read with TinyGLTF (counts, positions, animation),
// Khronos validator with zero errors, Blender import where Blender is installed.
#include "report/animation_fixture.h"
#include "report/report_checks.h"
#include "support/test_support.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/io/mesh_io.h"
#include "tryon/io/mtl.h"
#include "tryon/render/image.h"
#include "tryon/report/gltf_export.h"

#include <tiny_gltf.h>

#include <array>
#include <set>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

using namespace tryon;
namespace fs = std::filesystem;

namespace {

const report::AnimationScene& fixture() {
  static const report::AnimationScene scene = test::make_animation_fixture();
  return scene;
}

using test::env_or;
using test::run_shell;
using test::shell_quote;

tinygltf::Model load(const std::string& bytes) {
  tinygltf::Model model;
  test::load_glb(bytes, model);
  return model;
}

template <typename T>
const T* accessor_data(const tinygltf::Model& m, int accessor) {
  const tinygltf::Accessor& a = m.accessors[static_cast<std::size_t>(accessor)];
  const tinygltf::BufferView& v = m.bufferViews[static_cast<std::size_t>(a.bufferView)];
  return reinterpret_cast<const T*>(m.buffers[static_cast<std::size_t>(v.buffer)].data.data() + v.byteOffset + a.byteOffset);
}

}  // namespace

TEST_CASE("animation glb re-read with TinyGLTF has the scene's counts and data", "[report][gltf]") {
  const report::AnimationScene& s = fixture();
  report::GlbOptions o;
  o.morph_frames_per_second = 8;  // 24 frames at 24 fps: every 3rd frame
  report::GlbSummary summary;
  const std::string bytes = report::animation_glb(s, o, &summary);
  REQUIRE(summary.morph_frame_indices == std::vector<int>{0, 3, 6, 9, 12, 15, 18, 21});
  REQUIRE(summary.num_frames == 22);
  const tinygltf::Model m = load(bytes);
  const std::size_t nj = s.joint_names.size();
  REQUIRE(m.asset.version == "2.0");
  REQUIRE(m.nodes.size() == nj + 2);
  REQUIRE(m.meshes.size() == 2);
  REQUIRE(m.skins.size() == 1);
  REQUIRE(m.skins[0].joints.size() == nj);
  REQUIRE(m.materials.size() == 2);
  REQUIRE(m.materials[0].pbrMetallicRoughness.baseColorFactor != m.materials[1].pbrMetallicRoughness.baseColorFactor);
  REQUIRE(m.scenes.size() == 1);

  // Body: positions and indices as given.
  const tinygltf::Primitive& body = m.meshes[0].primitives.at(0);
  const int pos = body.attributes.at("POSITION");
  REQUIRE(m.accessors[static_cast<std::size_t>(pos)].count == static_cast<std::size_t>(s.body_V.rows()));
  REQUIRE(m.accessors[static_cast<std::size_t>(body.indices)].count == static_cast<std::size_t>(3 * s.body_F.rows()));
  const float* p = accessor_data<float>(m, pos);
  for (Eigen::Index i = 0; i < s.body_V.rows(); i += 97)
    for (int k = 0; k < 3; ++k) REQUIRE(p[3 * i + k] == static_cast<float>(s.body_V(i, k)));
  const std::uint32_t* idx = accessor_data<std::uint32_t>(m, body.indices);
  for (Eigen::Index f = 0; f < s.body_F.rows(); f += 101)
    for (int k = 0; k < 3; ++k) REQUIRE(idx[3 * f + k] == static_cast<std::uint32_t>(s.body_F(f, k)));
  // Skeleton: node translations are the bind offsets from the parent.
  for (std::size_t j = 1; j < nj; ++j) {
    const Eigen::Vector3d offset = s.joint_positions[j] - s.joint_positions[static_cast<std::size_t>(s.joint_parents[j])];
    REQUIRE(m.nodes[j].translation.size() == 3);
    for (int k = 0; k < 3; ++k) REQUIRE(m.nodes[j].translation[static_cast<std::size_t>(k)] == Approx(offset[k]).margin(1e-12));
    const auto& kids = m.nodes[static_cast<std::size_t>(s.joint_parents[j])].children;
    REQUIRE(std::find(kids.begin(), kids.end(), static_cast<int>(j)) != kids.end());
  }
  // Weights sum to one.
  const float* w = accessor_data<float>(m, body.attributes.at("WEIGHTS_0"));
  for (Eigen::Index i = 0; i < s.body_V.rows(); ++i) REQUIRE(w[4 * i] + w[4 * i + 1] + w[4 * i + 2] + w[4 * i + 3] == Approx(1.0f).margin(1e-6));

  // Garment: one morph target per sampled frame; base + target = frame positions.
  const tinygltf::Primitive& g = m.meshes[1].primitives.at(0);
  REQUIRE(g.targets.size() == 8);
  REQUIRE(m.meshes[1].weights.size() == 8);
  const float* base = accessor_data<float>(m, g.attributes.at("POSITION"));
  const float* d = accessor_data<float>(m, g.targets[4].at("POSITION"));  // frame 12
  const MatrixX3dR& V12 = s.garments[0].V_frames[12];
  for (Eigen::Index i = 0; i < V12.rows(); i += 37)
    for (int k = 0; k < 3; ++k) REQUIRE(base[3 * i + k] + d[3 * i + k] == Approx(V12(i, k)).margin(1e-6));

  // Animation: a rotation channel per joint, the root translation, the garment weights.
  REQUIRE(m.animations.size() == 1);
  REQUIRE(m.animations[0].channels.size() == nj + 2);
  int weight_channels = 0;
  for (const auto& c : m.animations[0].channels)
    if (c.target_path == "weights") {
      ++weight_channels;
      const auto& sampler = m.animations[0].samplers[static_cast<std::size_t>(c.sampler)];
      REQUIRE(sampler.interpolation == "STEP");
      REQUIRE(m.accessors[static_cast<std::size_t>(sampler.output)].count == 64);
    }
  REQUIRE(weight_channels == 1);

  // The file's skinning reproduces the scene's: glTF joint matrices
  // (node TRS from the animation's key 6, times the inverse bind matrices)
  // applied to the rest positions give the LBS positions of frame 6.
  const std::size_t key = 6;
  const std::vector<Eigen::Vector3d> skinned = test::gltf_skinned(m, test::gltf_vec3s(m, pos), key);
  const MatrixX3dR expected = test::skin_positions(s, s.body_V, s.skin_joints, s.skin_weights, key);
  for (Eigen::Index i = 0; i < s.body_V.rows(); i += 13)
    for (int k = 0; k < 3; ++k) REQUIRE(skinned[static_cast<std::size_t>(i)][k] == Approx(expected(i, k)).margin(1e-5));

  // Deterministic, and the morph-target limit cuts the whole animation.
  o.morph_frames_per_second = 24;
  o.max_morph_frames = 5;
  const std::string a = report::animation_glb(s, o, &summary);
  REQUIRE(a == report::animation_glb(s, o));
  REQUIRE(summary.morph_frame_indices == std::vector<int>{0, 1, 2, 3, 4});
  REQUIRE(summary.num_frames == 5);  // the body stops with its garments
  REQUIRE(summary.duration == Approx(4.0 / 24));
  // Baking only the sampled frames gives the same file.
  report::AnimationScene sparse = s;
  sparse.garments[0].V_frames.clear();
  for (int f : summary.morph_frame_indices) {
    sparse.garments[0].frame_indices.push_back(f);
    sparse.garments[0].V_frames.push_back(s.garments[0].V_frames[static_cast<std::size_t>(f)]);
  }
  REQUIRE(report::animation_glb(sparse, o) == a);
  sparse.garments[0].frame_indices.back() += 1;  // frame 4 missing now
  REQUIRE_THROWS_WITH(report::animation_glb(sparse, o), Catch::Contains("no baked positions for frame 4"));
  const tinygltf::Model m5 = load(a);
  REQUIRE(m5.meshes[1].primitives[0].targets.size() == 5);
  // GLB header: magic, version 2, total length.
  REQUIRE(a.compare(0, 4, "glTF") == 0);
  std::uint32_t version = 0, length = 0;
  std::memcpy(&version, a.data() + 4, 4);
  std::memcpy(&length, a.data() + 8, 4);
  REQUIRE(version == 2);
  REQUIRE(length == a.size());
}

TEST_CASE("animation glb rejects malformed scenes naming the element", "[report][gltf]") {
  const report::AnimationScene s = test::make_sphere_animation();
  REQUIRE_NOTHROW(report::animation_glb(s));
  auto message = [](const report::AnimationScene& bad) {
    try {
      report::animation_glb(bad);
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  {
    auto bad = s;
    bad.skin_weights.row(7).setZero();
    REQUIRE(message(bad).find("skin_weights row 7 sums to 0") != std::string::npos);
  }
  {
    auto bad = s;
    bad.joint_parents[1] = 2;
    REQUIRE(message(bad).find("joint 1 (mid) has parent 2") != std::string::npos);
  }
  {
    auto bad = s;
    bad.body_displacements.resize(s.frame_times.size() - 1);
    REQUIRE(message(bad).find("frames of body displacements, the animation has") != std::string::npos);
    bad.body_displacements.resize(s.frame_times.size());
    bad.body_displacements[2] = {{static_cast<int>(s.body_V.rows()), Eigen::Vector3d::Zero()}};
    REQUIRE(message(bad).find("body displacement of frame 2 at vertex") != std::string::npos);
    bad.body_displacements[2] = {{3, Eigen::Vector3d(std::nan(""), 0, 0)}};
    REQUIRE(message(bad).find("is not finite") != std::string::npos);
  }
  {
    auto bad = s;
    bad.frame_times[2] = bad.frame_times[1];
    REQUIRE(message(bad).find("frame 2 time") != std::string::npos);
  }
  {
    auto bad = s;
    bad.garments[0].V_frames.pop_back();
    REQUIRE(message(bad).find("garment 0 (shell): 2 frames") != std::string::npos);
  }
  {
    auto bad = s;
    bad.body_F(4, 1) = static_cast<int>(bad.body_V.rows());
    REQUIRE(message(bad).find("face 4 uses vertex") != std::string::npos);
  }
  test::ScratchDir dir;
  auto bad = s;
  bad.joint_names[2] = bad.joint_names[1];
  REQUIRE_THROWS_AS(report::write_animation_glb(dir / "x.glb", bad), InvalidInput);
  REQUIRE(fs::is_empty(dir.path()));
}

TEST_CASE("animation glb passes the Khronos glTF validator with zero errors", "[report][gltf][validator]") {
  test::ScratchDir dir;
  const report::GlbSummary summary = report::write_animation_glb(dir / "animation.glb", fixture(), {});
  REQUIRE(summary.bytes == fs::file_size(dir / "animation.glb"));
  const test::GltfValidation v = test::validate_gltf_file(dir / "animation.glb");
  if (!v.ran) return;
  INFO(v.output);
  REQUIRE(v.exit_code == 0);
  const nlohmann::json& report = v.report;
  REQUIRE(report["issues"]["numErrors"] == 0);
  REQUIRE(report["info"]["animationCount"] == 1);
  REQUIRE(report["info"]["hasSkins"] == true);
  REQUIRE(report["info"]["hasMorphTargets"] == true);
  // Warnings are listed for whoever reads the log; none are expected.
  REQUIRE(report["issues"]["numWarnings"] == 0);

  // A body without garments (no morph targets, no weights channel) is valid too.
  report::AnimationScene bare = test::make_sphere_animation();
  bare.garments.clear();
  report::write_animation_glb(dir / "bare.glb", bare, {});
  const test::GltfValidation v2 = test::validate_gltf_file(dir / "bare.glb");
  INFO(v2.output);
  REQUIRE(v2.exit_code == 0);
  REQUIRE(v2.report["issues"]["numWarnings"] == 0);
}

namespace {

// Greatest distance from a point of `expected` to the nearest point of `got`
// (brute force: the fixture has a few thousand vertices).
double farthest_unmatched(const MatrixX3dR& expected, const std::vector<Eigen::Vector3d>& got) {
  double worst = 0;
  for (Eigen::Index i = 0; i < expected.rows(); ++i) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& p : got) nearest = std::min(nearest, (p - expected.row(i).transpose()).squaredNorm());
    worst = std::max(worst, std::sqrt(nearest));
  }
  return worst;
}

std::vector<Eigen::Vector3d> points(const nlohmann::json& list) {
  std::vector<Eigen::Vector3d> p;
  for (const auto& x : list) p.emplace_back(x[0].get<double>(), x[1].get<double>(), x[2].get<double>());
  return p;
}

}  // namespace

// Blender's own glTF importer is a second reader: its armature and shape
// keys, evaluated at a frame, must put the body and the garment where our
// scene has them (test::skin_positions, the baked garment frame). Blender
// is z-up: its (x, y, z) is glTF's (x, -z, y). Blender may split or merge
// vertices, so points are matched by distance, both ways.
TEST_CASE("animation glb imported in Blender poses the body and garment as the scene", "[report][gltf][blender]") {
  const std::string blender = env_or("TRYON_BLENDER", "blender");
  if (run_shell("command -v " + shell_quote(blender)).first != 0) {
    if (test::is_ci()) FAIL("CI=true and blender is not installed: bash .ci/deps installs it");
    test::skip_test("blender is not installed (Debian package blender)");
    return;
  }
  const report::AnimationScene& s = fixture();
  test::ScratchDir dir;
  const report::GlbSummary summary = report::write_animation_glb(dir / "animation.glb", s, {});
  REQUIRE(summary.morph_frame_indices.size() >= 3);
  // A frame that is both a body key and a garment morph target.
  const int frame = summary.morph_frame_indices[2];
  REQUIRE(frame > 0);
  const std::string script =
      "import bpy, json, sys\n"
      "import numpy\n"
      "# Debian 12's Blender 3.4 importer still names numpy.bool, which numpy\n"
      "# 1.24 removed (it was the builtin bool).\n"
      "if not hasattr(numpy, 'bool'): numpy.bool = bool\n"
      "glb, key, out = sys.argv[-3], int(sys.argv[-2]), sys.argv[-1]\n"
      "bpy.ops.wm.read_factory_settings(use_empty=True)\n"
      "r = bpy.ops.import_scene.gltf(filepath=glb)\n"
      "assert 'FINISHED' in r, r\n"
      "meshes = {o.name: o for o in bpy.data.objects if o.type == 'MESH'}\n"
      "arms = [o for o in bpy.data.objects if o.type == 'ARMATURE']\n"
      "# The body's keys: one per exported frame on every joint's rotation curve.\n"
      "frames = sorted({k.co[0] for a in bpy.data.actions for c in a.fcurves\n"
      "                 if 'rotation_quaternion' in c.data_path for k in c.keyframe_points})\n"
      "t = frames[key]\n"
      "bpy.context.scene.frame_set(int(t), subframe=t - int(t))\n"
      "deps = bpy.context.evaluated_depsgraph_get()\n"
      "result = {'meshes': sorted(meshes), 'armatures': len(arms), 'keys': len(frames), 'points': {}}\n"
      "for name, o in meshes.items():\n"
      "    e = o.evaluated_get(deps)\n"
      "    m = e.to_mesh()\n"
      "    w = e.matrix_world\n"
      "    result['points'][name] = [[p.x, p.z, -p.y] for p in (w @ v.co for v in m.vertices)]\n"
      "    e.to_mesh_clear()\n"
      "json.dump(result, open(out, 'w'))\n";
  test::write_text(dir / "pose.py", script);
  const auto [rc, out] = run_shell(shell_quote(blender) + " -b --factory-startup --python-exit-code 1 --python " +
                                   shell_quote((dir / "pose.py").string()) + " -- " +
                                   shell_quote((dir / "animation.glb").string()) + " " + std::to_string(frame) + " " +
                                   shell_quote((dir / "pose.json").string()));
  INFO(out);
  REQUIRE(rc == 0);
  const nlohmann::json got = test::read_json(dir / "pose.json");
  REQUIRE(got["armatures"] == 1);
  REQUIRE(got["keys"] == summary.num_frames);
  REQUIRE(got["meshes"].size() == 2);
  REQUIRE(got["points"].contains("body"));
  REQUIRE(got["points"].contains("top"));
  const MatrixX3dR body = test::skin_positions(s, s.body_V, s.skin_joints, s.skin_weights, static_cast<std::size_t>(frame));
  const MatrixX3dR& top = s.garments[0].V_frames[static_cast<std::size_t>(frame)];
  const auto blender_body = points(got["points"]["body"]), blender_top = points(got["points"]["top"]);
  // Both ways: every scene vertex has a Blender vertex on it, and back.
  const auto as_matrix = [](const std::vector<Eigen::Vector3d>& p) {
    MatrixX3dR m(static_cast<Eigen::Index>(p.size()), 3);
    for (std::size_t i = 0; i < p.size(); ++i) m.row(static_cast<Eigen::Index>(i)) = p[i].transpose();
    return m;
  };
  const auto as_points = [](const MatrixX3dR& m) {
    std::vector<Eigen::Vector3d> p;
    for (Eigen::Index i = 0; i < m.rows(); ++i) p.push_back(m.row(i).transpose());
    return p;
  };
  CHECK(farthest_unmatched(body, blender_body) < 1e-5);
  CHECK(farthest_unmatched(as_matrix(blender_body), as_points(body)) < 1e-5);
  CHECK(farthest_unmatched(top, blender_top) < 1e-5);
  CHECK(farthest_unmatched(as_matrix(blender_top), as_points(top)) < 1e-5);
  // Not the rest pose: the frame moves the arms by centimetres.
  double moved = 0;
  for (Eigen::Index i = 0; i < body.rows(); ++i) moved = std::max(moved, (body.row(i) - s.body_V.row(i)).norm());
  CHECK(moved > 0.05);
}

TEST_CASE("top4_influences keeps the four largest weights renormalised", "[report][gltf]") {
  Eigen::MatrixXd W(3, 6);
  W << 0.1, 0.3, 0.05, 0.25, 0.2, 0.1,  // keeps joints 1, 3, 4 and 0 (0 before 5 on the tie)
      0.0, 0.0, 2.0, 0.0, 0.0, 0.0,      // one influence: weight 1, the rest unused
      0.5, 0.5, 0.0, 0.0, 0.0, 0.0;
  report::MatrixX4iR J;
  report::MatrixX4dR w;
  report::top4_influences(W, J, w);
  REQUIRE(J.row(0) == Eigen::RowVector4i(1, 3, 4, 0));
  REQUIRE(w.row(0).sum() == Approx(1.0));
  REQUIRE(w(0, 0) == Approx(0.3 / 0.85));
  REQUIRE(J.row(1) == Eigen::RowVector4i(2, 0, 0, 0));
  REQUIRE(w.row(1) == Eigen::RowVector4d(1, 0, 0, 0));
  REQUIRE(J.row(2) == Eigen::RowVector4i(0, 1, 0, 0));
  W(2, 3) = -0.1;
  REQUIRE_THROWS_WITH(report::top4_influences(W, J, w), Catch::Contains("weight (2, 3)"));
  W.row(2).setZero();
  REQUIRE_THROWS_WITH(report::top4_influences(W, J, w), Catch::Contains("row 2 has no positive weight"));
}

namespace {

// Triangles as polygons with texture coordinates: a planar (x, y) map, the
// faces behind z = 0 on a second copy shifted by 0.5 in u, so the vertices on
// the rim carry two texture coordinates (a seam).
std::shared_ptr<const PolygonFaces> seamed_uvs(const MatrixX3dR& V, const MatrixX3iR& F) {
  auto P = std::make_shared<PolygonFaces>();
  const Eigen::Index nv = V.rows();
  P->UV.resize(2 * nv, 2);
  for (Eigen::Index v = 0; v < nv; ++v) {
    P->UV.row(v) << 0.25 * V(v, 0) + 0.25, 0.25 * V(v, 1) + 0.5;
    P->UV.row(nv + v) << P->UV(v, 0) + 0.5, P->UV(v, 1);
  }
  P->start.push_back(0);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const bool back = V(F(f, 0), 2) + V(F(f, 1), 2) + V(F(f, 2), 2) < 0;
    for (int k = 0; k < 3; ++k) {
      P->vertex.push_back(F(f, k));
      P->uv.push_back(F(f, k) + (back ? static_cast<int>(nv) : 0));
    }
    P->start.push_back(P->num_corners());
  }
  return P;
}

// The distinct (vertex, texture coordinate) pairs the polygons use.
std::size_t distinct_corners(const PolygonFaces& P) {
  std::set<std::pair<int, int>> pairs;
  for (int c = 0; c < P.num_corners(); ++c) pairs.emplace(P.vertex[c], P.uv[c]);
  return pairs.size();
}

}  // namespace

TEST_CASE("animation glb carries texture coordinates, vertices split at seams", "[report][gltf][validator]") {
  report::AnimationScene s = test::make_sphere_animation();
  REQUIRE(s.garments.size() == 1);
  s.body_polygons = seamed_uvs(s.body_V, s.body_F);
  report::AnimatedGarment& garment = s.garments[0];
  garment.polygons = seamed_uvs(garment.V_rest, garment.F);
  const tinygltf::Model m = load(report::animation_glb(s, {}, nullptr));
  struct Mesh {
    const MatrixX3dR& V;
    const MatrixX3iR& F;
    const PolygonFaces& P;
  };
  const Mesh meshes[2] = {{s.body_V, s.body_F, *s.body_polygons}, {garment.V_rest, garment.F, *garment.polygons}};
  for (int i = 0; i < 2; ++i) {
    const tinygltf::Primitive& prim = m.meshes[static_cast<std::size_t>(i)].primitives.at(0);
    const std::size_t count = distinct_corners(meshes[i].P);
    REQUIRE(count > static_cast<std::size_t>(meshes[i].V.rows()));  // the rim is split
    REQUIRE(m.accessors[static_cast<std::size_t>(prim.attributes.at("POSITION"))].count == count);
    REQUIRE(m.accessors[static_cast<std::size_t>(prim.attributes.at("TEXCOORD_0"))].count == count);
    REQUIRE(m.accessors[static_cast<std::size_t>(prim.attributes.at("NORMAL"))].count == count);
    const float* p = accessor_data<float>(m, prim.attributes.at("POSITION"));
    const float* uv = accessor_data<float>(m, prim.attributes.at("TEXCOORD_0"));
    const std::uint32_t* idx = accessor_data<std::uint32_t>(m, prim.indices);
    // Every corner: its glTF vertex is at the mesh vertex, with the corner's
    // texture coordinate (v flipped).
    for (Eigen::Index f = 0; f < meshes[i].F.rows(); ++f)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t g = idx[3 * f + k];
        const int v = meshes[i].F(f, k), t = meshes[i].P.uv[static_cast<std::size_t>(3 * f + k)];
        for (int c = 0; c < 3; ++c) REQUIRE(p[3 * g + c] == static_cast<float>(meshes[i].V(v, c)));
        REQUIRE(uv[2 * g] == static_cast<float>(meshes[i].P.UV(t, 0)));
        REQUIRE(uv[2 * g + 1] == static_cast<float>(1.0 - meshes[i].P.UV(t, 1)));
      }
  }
  // The garment's morph targets move the split vertices with their mesh vertex.
  const tinygltf::Primitive& g = m.meshes[1].primitives.at(0);
  const float* base = accessor_data<float>(m, g.attributes.at("POSITION"));
  const float* d = accessor_data<float>(m, g.targets.back().at("POSITION"));
  const MatrixX3dR& last = garment.V_frames.back();
  const std::uint32_t* idx = accessor_data<std::uint32_t>(m, g.indices);
  for (Eigen::Index f = 0; f < garment.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c)
        REQUIRE(base[3 * idx[3 * f + k] + c] + d[3 * idx[3 * f + k] + c] ==
                Approx(last(garment.F(f, k), c)).margin(1e-6));

  // Polygons that do not triangulate to the faces are refused.
  report::AnimationScene wrong = s;
  auto flipped = std::make_shared<PolygonFaces>(*garment.polygons);
  std::swap(flipped->vertex[1], flipped->vertex[2]);
  wrong.garments[0].polygons = flipped;
  REQUIRE_THROWS_WITH(report::animation_glb(wrong, {}, nullptr), Catch::Contains("not what its faces triangulate"));

  test::ScratchDir dir;
  report::write_animation_glb(dir / "textured.glb", s, {});
  const test::GltfValidation v = test::validate_gltf_file(dir / "textured.glb");
  if (!v.ran) return;
  INFO(v.output);
  REQUIRE(v.exit_code == 0);
  REQUIRE(v.report["issues"]["numErrors"] == 0);
  REQUIRE(v.report["issues"]["numWarnings"] == 0);
}

TEST_CASE("animation glb: the OBJ's materials become glTF materials, one primitive each, textures embedded",
          "[report][gltf][validator]") {
  test::ScratchDir dir;
  render::Image checker(4, 4, 200, 40, 40);
  for (int y = 0; y < 4; ++y)
    for (int x = (y % 2); x < 4; x += 2) checker.pixel(x, y)[1] = 220;
  render::write_png(dir / "checker.png", checker);
  test::write_text(dir / "cube.mtl",
                   "# two materials\nnewmtl red\nKd 0.9 0.1 0.1\nmap_Kd -s 1 1 1 checker.png\n"
                   "newmtl blue\nKd 0.1 0.2 0.9\n");
  // Six textured quads: three red (textured), three blue.
  test::write_text(dir / "cube.obj",
                   "mtllib cube.mtl\n"
                   "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                   "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                   "usemtl red\nf 1/1 4/4 3/3 2/2\nf 5/1 6/2 7/3 8/4\nf 1/1 2/2 6/3 5/4\n"
                   "usemtl blue\nf 4/1 8/2 7/3 3/4\nf 1/1 5/2 8/3 4/4\nf 2/1 3/2 7/3 6/4\n");
  const TriangleMesh cube = io::read_mesh(dir / "cube.obj");
  REQUIRE(cube.polygons->material_looks.size() == 2);
  REQUIRE(cube.polygons->material_looks[0].texture == fs::absolute(dir / "checker.png").lexically_normal().string());
  REQUIRE(cube.polygons->material_looks[1].colour.z() == 0.9);

  report::AnimationScene s = test::make_sphere_animation();
  report::AnimatedGarment& g = s.garments[0];
  g.V_rest = 0.3 * cube.V;
  g.F = cube.F;
  g.polygons = cube.polygons;
  for (std::size_t k = 0; k < g.V_frames.size(); ++k) {
    g.V_frames[k] = g.V_rest;
    g.V_frames[k].col(1).array() += 0.01 * static_cast<double>(k);
  }
  report::GlbSummary summary;
  const std::string bytes = report::animation_glb(s, {}, &summary);
  REQUIRE(summary.textures_embedded == std::vector<std::string>{cube.polygons->material_looks[0].texture});
  REQUIRE(summary.textures_not_embedded.empty());
  const tinygltf::Model m = load(bytes);
  const tinygltf::Mesh& mesh = m.meshes.at(1);
  REQUIRE(mesh.primitives.size() == 2);
  const tinygltf::Material& red = m.materials.at(static_cast<std::size_t>(mesh.primitives[0].material));
  const tinygltf::Material& blue = m.materials.at(static_cast<std::size_t>(mesh.primitives[1].material));
  REQUIRE(red.name == "red");
  REQUIRE(blue.name == "blue");
  for (const tinygltf::Primitive& p : mesh.primitives) {
    REQUIRE(m.accessors[static_cast<std::size_t>(p.indices)].count == 3 * 6);  // three quads each
    REQUIRE(p.attributes == mesh.primitives[0].attributes);                   // shared vertices
    REQUIRE(p.targets.size() == 3);
  }
  REQUIRE(blue.pbrMetallicRoughness.baseColorTexture.index == -1);
  REQUIRE(blue.pbrMetallicRoughness.baseColorFactor[2] > blue.pbrMetallicRoughness.baseColorFactor[0]);
  const int texture = red.pbrMetallicRoughness.baseColorTexture.index;
  REQUIRE(texture >= 0);
  const tinygltf::Image& image = m.images.at(static_cast<std::size_t>(m.textures.at(static_cast<std::size_t>(texture)).source));
  REQUIRE(image.mimeType == "image/png");
  const tinygltf::BufferView& view = m.bufferViews.at(static_cast<std::size_t>(image.bufferView));
  const std::string png = read_file_to_string(dir / "checker.png");
  REQUIRE(std::string(reinterpret_cast<const char*>(m.buffers[0].data.data() + view.byteOffset), view.byteLength) == png);

  write_file_atomically(dir / "textured.glb", [&](std::ostream& out) { out << bytes; });
  const test::GltfValidation v = test::validate_gltf_file(dir / "textured.glb");
  if (v.ran) {
    INFO(v.output);
    REQUIRE(v.exit_code == 0);
    REQUIRE(v.report["issues"]["numErrors"] == 0);
    REQUIRE(v.report["issues"]["numWarnings"] == 0);
  }

  // Another mesh's material of the same name but another look is its own glTF material.
  auto body = std::make_shared<PolygonFaces>(*seamed_uvs(s.body_V, s.body_F));
  body->material.names = {"red"};
  body->material.of_polygon.assign(static_cast<std::size_t>(body->num_polygons()), 0);
  MaterialLook green;
  green.has_colour = true;
  green.colour = Eigen::Vector3d(0.1, 0.8, 0.1);
  body->material_looks = {green};
  report::AnimationScene both = s;
  both.body_polygons = body;
  const tinygltf::Model mb = load(report::animation_glb(both, {}, nullptr));
  const int body_material = mb.meshes.at(0).primitives.at(0).material;
  const int garment_red = mb.meshes.at(1).primitives.at(0).material;
  REQUIRE(body_material != garment_red);
  REQUIRE(mb.materials.at(static_cast<std::size_t>(body_material)).name == "red");
  REQUIRE_FALSE(mb.materials.at(static_cast<std::size_t>(body_material)).doubleSided);
  REQUIRE(mb.materials.at(static_cast<std::size_t>(garment_red)).doubleSided);

  // A texture that is not PNG or JPEG is left out and said.
  test::write_text(dir / "checker.png", "GIF89a not a png");
  report::GlbSummary gif;
  report::animation_glb(s, {}, &gif);
  REQUIRE(gif.textures_embedded.empty());
  REQUIRE(gif.textures_not_embedded.size() == 1);
  REQUIRE_THAT(gif.textures_not_embedded[0], Catch::Contains("neither PNG nor JPEG"));
}

TEST_CASE("MTL: colours and textures read, bad values named by line", "[io][obj]") {
  const auto looks = io::parse_mtl("newmtl a b\nKd 0.5 0.25 1\nmap_Kd -bm 0.2 tex.png\nNs 10\nnewmtl c\n", "m.mtl", "/nowhere");
  REQUIRE(looks.size() == 2);
  REQUIRE(looks.at("a b").has_colour);
  REQUIRE(looks.at("a b").colour == Eigen::Vector3d(0.5, 0.25, 1));
  REQUIRE(looks.at("a b").texture == "tex.png");  // not found beside it: as written
  REQUIRE_FALSE(looks.at("c").has_colour);
  REQUIRE_THROWS_WITH(io::parse_mtl("newmtl a\nKd 0.5 2 0\n", "m.mtl", "."), Catch::Contains("m.mtl:2: Kd value '2' is not in [0, 1]"));
  REQUIRE_THROWS_WITH(io::parse_mtl("Kd 0.5 0.5 0.5\n", "m.mtl", "."), Catch::Contains("m.mtl:1: Kd before the first newmtl"));
  REQUIRE_THROWS_WITH(io::parse_mtl("newmtl a\nKd 0.5 nan 0\n", "m.mtl", "."), Catch::Contains("m.mtl:2:"));
}
