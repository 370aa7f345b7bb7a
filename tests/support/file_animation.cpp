#include "support/file_animation.h"

#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <functional>
#include <map>

namespace tryon::test {

namespace {

Eigen::Matrix4d to_eigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4;
  return out;
}

// A channel's value at time t: linear between keys, held outside them.
template <typename Key, typename Lerp>
auto sample(const Key* keys, unsigned n, double t, Lerp lerp) {
  if (t <= keys[0].mTime || n == 1) return lerp(keys[0].mValue, keys[0].mValue, 0.0);
  for (unsigned k = 0; k + 1 < n; ++k)
    if (t <= keys[k + 1].mTime)
      return lerp(keys[k].mValue, keys[k + 1].mValue, (t - keys[k].mTime) / (keys[k + 1].mTime - keys[k].mTime));
  return lerp(keys[n - 1].mValue, keys[n - 1].mValue, 0.0);
}

// Every node's world transform at time t (ticks) of `anim` (null: the file's pose).
void node_worlds(const aiNode& node, const Eigen::Matrix4d& parent, const aiAnimation* anim, double t,
                 std::map<std::string, Eigen::Matrix4d>& out) {
  Eigen::Matrix4d local = to_eigen(node.mTransformation);
  for (unsigned c = 0; anim && c < anim->mNumChannels; ++c) {
    const aiNodeAnim& ch = *anim->mChannels[c];
    if (std::string(ch.mNodeName.C_Str()) != node.mName.C_Str()) continue;
    const auto lerp3 = [](const aiVector3D& a, const aiVector3D& b, double s) {
      return Eigen::Vector3d(a.x + s * (b.x - a.x), a.y + s * (b.y - a.y), a.z + s * (b.z - a.z));
    };
    const auto slerp = [](const aiQuaternion& a, const aiQuaternion& b, double s) {
      return Eigen::Quaterniond(a.w, a.x, a.y, a.z).slerp(s, Eigen::Quaterniond(b.w, b.x, b.y, b.z));
    };
    Eigen::Affine3d m = Eigen::Affine3d::Identity();
    if (ch.mNumPositionKeys) m.translate(sample(ch.mPositionKeys, ch.mNumPositionKeys, t, lerp3));
    if (ch.mNumRotationKeys) m.rotate(sample(ch.mRotationKeys, ch.mNumRotationKeys, t, slerp).normalized());
    if (ch.mNumScalingKeys) m.scale(sample(ch.mScalingKeys, ch.mNumScalingKeys, t, lerp3));
    local = m.matrix();
  }
  const Eigen::Matrix4d world = parent * local;
  out[node.mName.C_Str()] = world;
  for (unsigned c = 0; c < node.mNumChildren; ++c) node_worlds(*node.mChildren[c], world, anim, t, out);
}

const aiNode* node_of_mesh(const aiNode& n, unsigned mesh) {
  for (unsigned k = 0; k < n.mNumMeshes; ++k)
    if (n.mMeshes[k] == mesh) return &n;
  for (unsigned c = 0; c < n.mNumChildren; ++c)
    if (const aiNode* found = node_of_mesh(*n.mChildren[c], mesh)) return found;
  return nullptr;
}

}  // namespace

FileSkinning skin_with_file_animation(const std::filesystem::path& path, double seconds, double metres) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path.string(), 0);
  INFO(path.string());
  REQUIRE(scene);
  REQUIRE(scene->mNumAnimations > 0);
  const aiAnimation& anim = *scene->mAnimations[0];
  const double ticks_per_second = anim.mTicksPerSecond > 0 ? anim.mTicksPerSecond : 1.0;
  FileSkinning out;
  out.duration_s = anim.mDuration / ticks_per_second;
  std::map<std::string, Eigen::Matrix4d> world, rest;
  node_worlds(*scene->mRootNode, Eigen::Matrix4d::Identity(), &anim, seconds * ticks_per_second, world);
  node_worlds(*scene->mRootNode, Eigen::Matrix4d::Identity(), nullptr, 0, rest);
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh& am = *scene->mMeshes[m];
    if (am.mNumBones == 0) continue;
    const aiNode* node = node_of_mesh(*scene->mRootNode, m);
    REQUIRE(node);
    const Eigen::Matrix4d mesh_world = rest.at(node->mName.C_Str());
    std::vector<Eigen::Matrix4d> sum(am.mNumVertices, Eigen::Matrix4d::Zero());
    std::vector<double> total(am.mNumVertices, 0.0);
    for (unsigned b = 0; b < am.mNumBones; ++b) {
      const aiBone& bone = *am.mBones[b];
      const Eigen::Matrix4d M = world.at(bone.mName.C_Str()) * to_eigen(bone.mOffsetMatrix);
      for (unsigned k = 0; k < bone.mNumWeights; ++k) {
        sum[bone.mWeights[k].mVertexId] += bone.mWeights[k].mWeight * M;
        total[bone.mWeights[k].mVertexId] += bone.mWeights[k].mWeight;
      }
    }
    for (unsigned i = 0; i < am.mNumVertices; ++i) {
      REQUIRE(total[i] > 0);
      const Eigen::Vector4d v(am.mVertices[i].x, am.mVertices[i].y, am.mVertices[i].z, 1.0);
      out.posed.push_back(metres * (sum[i] * v / total[i]).head<3>());
      out.rest.push_back(metres * (mesh_world * v).head<3>());
    }
  }
  REQUIRE_FALSE(out.posed.empty());
  return out;
}

std::map<std::string, Eigen::Matrix4d> file_node_worlds(const std::filesystem::path& path, double seconds) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path.string(), 0);
  REQUIRE(scene);
  REQUIRE(scene->mNumAnimations > 0);
  const aiAnimation& anim = *scene->mAnimations[0];
  std::map<std::string, Eigen::Matrix4d> world;
  node_worlds(*scene->mRootNode, Eigen::Matrix4d::Identity(), &anim,
              seconds * (anim.mTicksPerSecond > 0 ? anim.mTicksPerSecond : 1.0), world);
  return world;
}

std::vector<std::string> file_bone_names(const std::filesystem::path& path) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path.string(), 0);
  REQUIRE(scene);
  std::vector<std::string> names;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m)
    for (unsigned b = 0; b < scene->mMeshes[m]->mNumBones; ++b) {
      const std::string n = scene->mMeshes[m]->mBones[b]->mName.C_Str();
      if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
    }
  return names;
}

}  // namespace tryon::test
