#include "tryon/io/assimp_reader.h"

#include "tryon/core/errors.h"
#include "tryon/core/geometry.h"

#include "resolve_path.h"

#include <assimp/DefaultLogger.hpp>
#include <assimp/Importer.hpp>
#include <assimp/LogStream.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/Core>
#include <Eigen/SVD>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <mutex>
#include <optional>
#include <set>

namespace tryon::io {

namespace {

// A glTF file can make a node its own descendant; Assimp refuses most such
// files, this keeps a deep or cyclic graph from exhausting the stack anyway.
constexpr int kMaxNodeDepth = 256;

// Assimp says what it dropped (faces with out-of-range indices, vertices past
// the last whole triangle) only through its logger, of which there is one
// per process: reads are serialised, and the logger lives for one read.
class AssimpMessages {
 public:
  AssimpMessages() : lock_(mutex()) {
    Assimp::DefaultLogger::create("", Assimp::Logger::NORMAL, 0);
    Assimp::DefaultLogger::get()->attachStream(new Collector(messages_), Assimp::Logger::Warn | Assimp::Logger::Err);
  }
  ~AssimpMessages() { Assimp::DefaultLogger::kill(); }
  AssimpMessages(const AssimpMessages&) = delete;
  AssimpMessages& operator=(const AssimpMessages&) = delete;

  /// The first message saying that part of the file was dropped, or "".
  std::string first_drop() const {
    for (const std::string& m : messages_)
      if (m.find("dropped") != std::string::npos) return m;
    return {};
  }

 private:
  struct Collector : Assimp::LogStream {
    explicit Collector(std::vector<std::string>& out) : out_(out) {}
    void write(const char* message) override {
      std::string m(message);
      while (!m.empty() && (m.back() == '\n' || m.back() == '\r')) m.pop_back();
      // "Warn,  T0: text": the text alone.
      const std::size_t colon = m.find(": ");
      out_.push_back(colon == std::string::npos ? m : m.substr(colon + 2));
    }
    std::vector<std::string>& out_;
  };
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  std::vector<std::string> messages_;  // filled by the Collector the logger owns
};

Eigen::Matrix4d to_eigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4;
  return out;
}

// ---------------------------------------------------------------- skin

using MatrixXiR = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using MatrixXdR = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Influences = std::vector<std::pair<int, double>>;  // (joint, weight)

// The skeleton and weights of a scene, gathered mesh by mesh as the
// flattener places them (it knows which of our vertices each file vertex became).
class SkinCollector {
 public:
  // `axes`: the file's axes to ours, applied above the scene's root.
  SkinCollector(const aiScene& scene, const std::string& name, const Eigen::Matrix4d& axes) : name_(name), axes_(axes) {
    std::set<std::string> bone_names;
    for (unsigned m = 0; m < scene.mNumMeshes; ++m)
      for (unsigned b = 0; b < scene.mMeshes[m]->mNumBones; ++b) bone_names.insert(scene.mMeshes[m]->mBones[b]->mName.C_Str());
    if (bone_names.empty()) return;
    std::vector<const aiNode*> bones;
    for (const std::string& bone : bone_names) {
      const aiNode* node = scene.mRootNode->FindNode(bone.c_str());
      if (!node) throw InvalidInput(name_ + ": bone '" + bone + "' names no node of the scene");
      bones.push_back(node);
      is_bone_.insert(node);
    }
    // One tree: every node on the way from the bones' lowest common ancestor to each bone.
    const aiNode* top = bones.front();
    for (const aiNode* b : bones)
      while (!is_ancestor_or_self(top, b)) top = top->mParent;
    std::set<const aiNode*> in_tree;
    for (const aiNode* b : bones)
      for (const aiNode* n = b; n != top->mParent; n = n->mParent) in_tree.insert(n);
    add_joints(*top, -1, in_tree, world_of(*top), 0);
  }

  bool empty() const { return joints_.empty(); }

  // A placed mesh: `ours[i]` is our vertex for the mesh's file vertex i.
  void add_mesh(const aiMesh& mesh, const aiNode& node, const Eigen::Matrix4d& world, const std::vector<int>& ours,
                const std::string& what) {
    if (empty()) return;
    grow(static_cast<std::size_t>(*std::max_element(ours.begin(), ours.end()) + 1));
    if (mesh.mNumBones == 0) return add_rigid_mesh(node, ours, what);
    std::vector<Influences> file(mesh.mNumVertices);
    for (unsigned b = 0; b < mesh.mNumBones; ++b) {
      const aiBone& bone = *mesh.mBones[b];
      const int j = joint_index_.at(bone.mName.C_Str());
      set_bone_bind(j, world * to_eigen(bone.mOffsetMatrix).inverse(), what);
      for (unsigned k = 0; k < bone.mNumWeights; ++k) {
        const aiVertexWeight& w = bone.mWeights[k];
        if (w.mVertexId >= mesh.mNumVertices)
          throw InvalidInput(what + ": bone '" + bone.mName.C_Str() + "' weights vertex " + std::to_string(w.mVertexId) +
                             ", the mesh has " + std::to_string(mesh.mNumVertices));
        if (!std::isfinite(w.mWeight) || w.mWeight < 0)
          throw InvalidInput(what + ": bone '" + bone.mName.C_Str() + "' gives vertex " + std::to_string(w.mVertexId) +
                             " the weight " + std::to_string(w.mWeight) + " (weights are finite and >= 0)");
        if (w.mWeight > 0) file[w.mVertexId].emplace_back(j, w.mWeight);
      }
    }
    for (unsigned i = 0; i < mesh.mNumVertices; ++i) {
      Influences& in = file[i];
      std::sort(in.begin(), in.end());
      double sum = 0;
      for (const auto& p : in) sum += p.second;
      if (!(sum > 0)) throw InvalidInput(what + ": vertex " + std::to_string(i) + " has no skin weight");
      if (std::abs(sum - 1.0) > 1e-3) renormalised_.insert(ours[i]);
      for (auto& p : in) p.second /= sum;
      add_copy(ours[i], merged(in));
    }
  }

  // The skin on our vertices 0 .. num_vertices - 1, translations scaled by `metres`.
  MeshSkin take(int num_vertices, double metres) {
    MeshSkin skin;
    skin.joints = joints_;
    for (std::size_t j = 0; j < joints_.size(); ++j) skin.joints[j].bind = rigid(bind_[j], metres, j);
    grow(static_cast<std::size_t>(num_vertices));
    std::size_t k = 1;
    for (Influences& in : accumulated_) {
      for (auto& p : in) p.second /= std::max(1, copies_[&in - accumulated_.data()]);
      std::stable_sort(in.begin(), in.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
      k = std::max(k, in.size());
    }
    skin.joint = MatrixXiR::Constant(num_vertices, static_cast<Eigen::Index>(k), -1);
    skin.weight = MatrixXdR::Zero(num_vertices, static_cast<Eigen::Index>(k));
    for (int v = 0; v < num_vertices; ++v)
      for (std::size_t s = 0; s < accumulated_[v].size(); ++s) {
        skin.joint(v, static_cast<Eigen::Index>(s)) = accumulated_[v][s].first;
        skin.weight(v, static_cast<Eigen::Index>(s)) = accumulated_[v][s].second;
      }
    skin.renormalised_vertices = static_cast<int>(renormalised_.size());
    skin.averaged_vertices = static_cast<int>(averaged_.size());
    skin.rigid_vertices = rigid_;
    return skin;
  }

  /// Per vertex, -1 or the index into unbound_meshes() of the mesh without
  /// bones and outside the skeleton that it belongs to.
  const std::vector<int>& unbound() const { return unbound_; }
  const std::vector<std::string>& unbound_meshes() const { return unbound_meshes_; }

 private:
  // Room for our vertices 0 .. n - 1 in the per-vertex arrays.
  void grow(std::size_t n) {
    if (accumulated_.size() >= n) return;
    accumulated_.resize(n);
    copies_.resize(n, 0);
    unbound_.resize(n, -1);
  }

  static bool is_ancestor_or_self(const aiNode* a, const aiNode* n) {
    for (; n; n = n->mParent)
      if (n == a) return true;
    return false;
  }
  Eigen::Matrix4d world_of(const aiNode& node) const {
    Eigen::Matrix4d m = to_eigen(node.mTransformation);
    for (const aiNode* p = node.mParent; p; p = p->mParent) m = to_eigen(p->mTransformation) * m;
    return axes_ * m;
  }

  void add_joints(const aiNode& node, int parent, const std::set<const aiNode*>& in_tree, const Eigen::Matrix4d& world,
                  int depth) {
    if (depth > kMaxNodeDepth) throw InvalidInput(name_ + ": the skeleton is deeper than " + std::to_string(kMaxNodeDepth) + " joints");
    int self = parent;
    if (in_tree.count(&node)) {
      self = static_cast<int>(joints_.size());
      SkinJoint joint;
      joint.name = node.mName.C_Str();
      joint.parent = parent;
      joint.is_bone = is_bone_.count(&node) > 0;
      if (!joint_index_.emplace(joint.name, self).second)
        throw InvalidInput(name_ + ": two joints are named '" + joint.name + "'");
      joints_.push_back(joint);
      bind_.push_back(world);
      bind_set_.push_back(false);
      node_of_.push_back(&node);
    }
    for (unsigned c = 0; c < node.mNumChildren; ++c)
      add_joints(*node.mChildren[c], self, in_tree, world * to_eigen(node.mChildren[c]->mTransformation), depth + 1);
  }

  void set_bone_bind(int j, const Eigen::Matrix4d& bind, const std::string& what) {
    if (!bind.allFinite()) throw InvalidInput(what + ": the inverse bind matrix of bone '" + joints_[j].name + "' is singular");
    if (!bind_set_[j]) {
      bind_[j] = bind;
      bind_set_[j] = true;
      return;
    }
    const double size = 1.0 + bind.block<3, 1>(0, 3).norm();
    if ((bind - bind_[j]).cwiseAbs().maxCoeff() > 1e-6 * size)
      throw InvalidInput(what + ": bone '" + joints_[j].name + "' has another bind pose than in an earlier mesh");
  }

  // A mesh without bones moves with the nearest joint at or above its node.
  void add_rigid_mesh(const aiNode& node, const std::vector<int>& ours, const std::string& what) {
    int joint = -1;
    for (const aiNode* n = &node; n && joint < 0; n = n->mParent) {
      const auto it = std::find(node_of_.begin(), node_of_.end(), n);
      if (it != node_of_.end()) joint = static_cast<int>(it - node_of_.begin());
    }
    if (joint < 0) {
      unbound_meshes_.push_back(what);
      for (int v : ours) unbound_[v] = static_cast<int>(unbound_meshes_.size()) - 1;
      return;
    }
    std::set<int> vertices(ours.begin(), ours.end());
    rigid_ += static_cast<int>(vertices.size());
    for (int v : vertices) add_copy(v, {{joint, 1.0}});
  }

  static Influences merged(const Influences& sorted_by_joint) {
    Influences out;
    for (const auto& p : sorted_by_joint) {
      if (!out.empty() && out.back().first == p.first) out.back().second += p.second;
      else out.push_back(p);
    }
    return out;
  }

  // One file vertex's influences (sorted by joint) added to our vertex v.
  void add_copy(int v, const Influences& in) {
    Influences& acc = accumulated_[v];
    if (copies_[v] > 0) {
      bool same = acc.size() == in.size();
      for (std::size_t s = 0; same && s < in.size(); ++s)
        same = acc[s].first == in[s].first && std::abs(acc[s].second / copies_[v] - in[s].second) <= 1e-9;
      if (!same) averaged_.insert(v);
      Influences sum = acc;
      sum.insert(sum.end(), in.begin(), in.end());
      std::sort(sum.begin(), sum.end());
      acc = merged(sum);
    } else {
      acc = in;
    }
    ++copies_[v];
  }

  // A rotation and translation: the polar factor of the matrix's linear part.
  Eigen::Isometry3d rigid(const Eigen::Matrix4d& m, double metres, std::size_t j) const {
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m.block<3, 3>(0, 0), Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Vector3d s = svd.singularValues();
    const Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
    if (!(s.minCoeff() > 0) || s.maxCoeff() > s.minCoeff() * (1 + 1e-4) || r.determinant() < 0)
      throw InvalidInput(name_ + ": the bind pose of joint '" + joints_[j].name +
                         "' is not a rotation times a uniform scale (it shears, stretches or mirrors)");
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    out.linear() = r;
    out.translation() = metres * m.block<3, 1>(0, 3);
    return out;
  }

  std::string name_;
  Eigen::Matrix4d axes_;
  std::vector<SkinJoint> joints_;
  std::vector<Eigen::Matrix4d> bind_;  // file units, as the file gives them
  std::vector<bool> bind_set_;
  std::vector<const aiNode*> node_of_;
  std::map<std::string, int> joint_index_;
  std::set<const aiNode*> is_bone_;
  std::vector<Influences> accumulated_;  // per our vertex: sum over its file copies
  std::vector<int> copies_, unbound_;
  std::set<int> averaged_;  // our vertices whose file copies had different weights
  std::vector<std::string> unbound_meshes_;
  std::set<int> renormalised_;  // our vertices with a file copy whose weights did not sum to 1
  int rigid_ = 0;
};

// The scene's meshes as one mesh, built node by node.
class SceneFlattener {
 public:
  SceneFlattener(const aiScene& scene, const std::string& name, SkinCollector* skin)
      : scene_(scene), name_(name), skin_(skin),
        colours_are_linear_(extension_of(name) == "gltf" || extension_of(name) == "glb") {
    faces_.start.push_back(0);
    for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
      any_uvs_ |= scene.mMeshes[m]->HasTextureCoords(0);
      any_normals_ |= scene.mMeshes[m]->HasNormals();
    }
  }

  void add_node(const aiNode& node, const Eigen::Matrix4d& parent, int depth) {
    if (depth > kMaxNodeDepth)
      throw InvalidInput(name_ + ": the node hierarchy is deeper than " + std::to_string(kMaxNodeDepth) +
                         " levels (a node that contains itself?)");
    const Eigen::Matrix4d world = parent * to_eigen(node.mTransformation);
    for (unsigned k = 0; k < node.mNumMeshes; ++k) {
      if (node.mMeshes[k] >= scene_.mNumMeshes)
        throw InvalidInput(name_ + ": node '" + std::string(node.mName.C_Str()) + "' uses mesh " +
                           std::to_string(node.mMeshes[k]) + ", the file has " + std::to_string(scene_.mNumMeshes));
      const aiMesh& mesh = *scene_.mMeshes[node.mMeshes[k]];
      add_mesh(mesh, node, world, group_name(node, mesh));
    }
    for (unsigned c = 0; c < node.mNumChildren; ++c) add_node(*node.mChildren[c], world, depth + 1);
  }

  TriangleMesh take(MeshReadInfo* info) {
    if (faces_.num_polygons() == 0)
      throw InvalidInput(name_ + ": no triangles or polygons in the file" +
                         (lines_and_points_ > 0 ? " (only " + std::to_string(lines_and_points_) + " lines and points)"
                                                : std::string()));
    TriangleMesh out;
    out.V = Eigen::Map<const MatrixX3dR>(x_.data(), static_cast<Eigen::Index>(x_.size() / 3), 3);
    faces_.UV = Eigen::Map<const MatrixX2dR>(uv_.data(), static_cast<Eigen::Index>(uv_.size() / 2), 2);
    out.F = fan_triangulation(faces_);
    for (int p = 0; p < faces_.num_polygons(); ++p)
      out.face_group.insert(out.face_group.end(), static_cast<std::size_t>(faces_.corners_of(p) - 2), polygon_group_[p]);
    out.group_names = group_names_;
    if (info) {
      info->source_vertices = file_vertices_;
      info->source_faces = faces_.num_polygons();
      info->source_triangles = out.num_faces();
      info->polygons_triangulated = 0;
      for (int p = 0; p < faces_.num_polygons(); ++p) info->polygons_triangulated += faces_.corners_of(p) > 3;
      info->groups.clear();
      for (std::size_t g = 0; g < group_names_.size(); ++g) info->groups.emplace_back(group_names_[g], group_polygons_[g]);
      info->lines_and_points_skipped = lines_and_points_;
    }
    out.polygons = std::make_shared<const PolygonFaces>(std::move(faces_));
    return out;
  }

 private:
  // The node's name, else the mesh's, else "mesh<k>"; made unique with "_2", "_3" ...
  std::string group_name(const aiNode& node, const aiMesh& mesh) {
    std::string base = node.mName.length > 0 ? node.mName.C_Str() : mesh.mName.C_Str();
    if (base.empty()) base = "mesh" + std::to_string(group_names_.size());
    std::string name = base;
    for (int k = 2; used_names_.count(name) > 0; ++k) name = base + "_" + std::to_string(k);
    used_names_.insert(name);
    return name;
  }

  int material_of(const aiMesh& mesh) {
    if (mesh.mMaterialIndex >= scene_.mNumMaterials) return -1;
    const std::string name = scene_.mMaterials[mesh.mMaterialIndex]->GetName().C_Str();
    if (name.empty()) return -1;
    const auto it = std::find(faces_.material.names.begin(), faces_.material.names.end(), name);
    if (it != faces_.material.names.end()) return static_cast<int>(it - faces_.material.names.begin());
    faces_.material.names.push_back(name);
    faces_.material_looks.push_back(look_of(*scene_.mMaterials[mesh.mMaterialIndex]));
    return static_cast<int>(faces_.material.names.size()) - 1;
  }

  // The material's diffuse (glTF: base) colour and texture: a file beside
  // the scene, or the image the file embeds (glb's "*0", FBX's by name),
  // whose bytes are kept as the file has them. Raw texels and a reference to
  // an embedded image that is not there keep empty bytes and say so in the
  // texture's name (the glb writer lists it as not embedded). glTF's colours
  // are linear, ours sRGB.
  MaterialLook look_of(const aiMaterial& material) const {
    MaterialLook look;
    aiColor4D colour;
    if (material.Get(AI_MATKEY_COLOR_DIFFUSE, colour) == aiReturn_SUCCESS) {
      const double c[3] = {colour.r, colour.g, colour.b};
      for (int k = 0; k < 3; ++k) {
        const double v = std::clamp(std::isfinite(c[k]) ? c[k] : 0.0, 0.0, 1.0);
        look.colour[k] = colours_are_linear_ ? linear_to_srgb(v) : v;
      }
      look.has_colour = true;
    }
    aiString file;
    for (const aiTextureType type : {aiTextureType_BASE_COLOR, aiTextureType_DIFFUSE}) {
      if (material.GetTexture(type, 0, &file) != aiReturn_SUCCESS || file.length == 0) continue;
      if (const aiTexture* embedded = scene_.GetEmbeddedTexture(file.C_Str())) {
        look.texture = name_ + " " + file.C_Str();
        if (embedded->mHeight == 0) {
          look.texture_bytes = std::make_shared<const std::string>(reinterpret_cast<const char*>(embedded->pcData),
                                                                   embedded->mWidth);
        } else {  // raw texels, no image file: said where it is left out
          look.texture += " (embedded as raw texels, not an image file)";
          look.texture_bytes = std::make_shared<const std::string>();
        }
      } else if (file.C_Str()[0] == '*') {
        look.texture = name_ + " " + file.C_Str() + " (an embedded image the file does not hold)";
        look.texture_bytes = std::make_shared<const std::string>();
      } else {
        look.texture = internal::resolved_beside(file.C_Str(), std::filesystem::path(name_).parent_path());
      }
      break;
    }
    return look;
  }

  void add_mesh(const aiMesh& mesh, const aiNode& node, const Eigen::Matrix4d& world, const std::string& group) {
    const std::string what = name_ + ": mesh '" + group + "'";
    const int g = static_cast<int>(group_names_.size());
    group_names_.push_back(group);
    group_polygons_.push_back(0);
    // Welded by exact position within this placed mesh: file vertex -> ours.
    std::map<std::array<double, 3>, int> welded;
    std::vector<int> ours(mesh.mNumVertices);
    const int first_file_vertex = file_vertices_;
    for (unsigned i = 0; i < mesh.mNumVertices; ++i) {
      const aiVector3D& v = mesh.mVertices[i];
      const Eigen::Vector4d p = world * Eigen::Vector4d(v.x, v.y, v.z, 1.0);
      const std::array<double, 3> key = {p.x() / p.w(), p.y() / p.w(), p.z() / p.w()};
      for (double c : key)
        if (!std::isfinite(c)) throw InvalidInput(what + ": vertex " + std::to_string(i) + " has a non-finite coordinate");
      const auto [it, added] = welded.emplace(key, static_cast<int>(x_.size() / 3));
      if (added) x_.insert(x_.end(), key.begin(), key.end());
      ours[i] = it->second;
      if (any_uvs_) {
        const bool has = mesh.HasTextureCoords(0);
        const double u = has ? mesh.mTextureCoords[0][i].x : 0.0, w = has ? mesh.mTextureCoords[0][i].y : 0.0;
        if (!std::isfinite(u) || !std::isfinite(w))
          throw InvalidInput(what + ": vertex " + std::to_string(i) + " has a non-finite texture coordinate");
        uv_.push_back(u);
        uv_.push_back(w);
      }
    }
    file_vertices_ += static_cast<int>(mesh.mNumVertices);
    if (skin_ && mesh.mNumVertices > 0) skin_->add_mesh(mesh, node, world, ours, what);
    const int material = material_of(mesh);
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices < 3) {
        ++lines_and_points_;
        continue;
      }
      for (unsigned c = 0; c < face.mNumIndices; ++c) {
        const unsigned i = face.mIndices[c];
        if (i >= mesh.mNumVertices)
          throw InvalidInput(what + ": face " + std::to_string(f) + " uses vertex " + std::to_string(i) +
                             ", the mesh has " + std::to_string(mesh.mNumVertices));
        faces_.vertex.push_back(ours[i]);
        const int file_vertex = first_file_vertex + static_cast<int>(i);
        if (any_uvs_) faces_.uv.push_back(mesh.HasTextureCoords(0) ? file_vertex : -1);
        if (any_normals_) faces_.normal.push_back(mesh.HasNormals() ? file_vertex : -1);
      }
      faces_.start.push_back(faces_.num_corners());
      faces_.material.of_polygon.push_back(material);
      polygon_group_.push_back(g);
      ++group_polygons_[g];
    }
    if (any_normals_) faces_.normal_slots = file_vertices_;
  }

  const aiScene& scene_;
  std::string name_;
  SkinCollector* skin_;
  bool colours_are_linear_;
  bool any_uvs_ = false, any_normals_ = false;
  std::vector<double> x_, uv_;
  PolygonFaces faces_;
  std::vector<int> polygon_group_, group_polygons_;
  std::vector<std::string> group_names_;
  std::set<std::string> used_names_;
  int file_vertices_ = 0, lines_and_points_ = 0;
};

// FBX gives its unit as UnitScaleFactor, in centimetres (100: metres), which
// Assimp 5.2 reports but does not apply (AI_CONFIG_FBX_CONVERT_TO_M changes
// nothing there); Collada's <unit> Assimp applies itself; glTF is in metres.
double metres_per_unit(const aiScene& scene, const std::filesystem::path& path) {
  if (extension_of(path) != "fbx" || !scene.mMetaData) return 1.0;
  float centimetres = 0;  // Assimp stores it as a float
  if (!scene.mMetaData->Get("UnitScaleFactor", centimetres)) return 0.01;  // FBX's default unit: the centimetre
  if (!(centimetres > 0) || !std::isfinite(centimetres))
    throw InvalidInput(path.string() + ": the FBX unit scale factor " + std::to_string(centimetres) + " is not a length");
  return centimetres / 100.0;
}

// FBX says which of its axes is up, which is the front and which the side
// (UpAxis, FrontAxis, CoordAxis: 0 x, 1 y, 2 z, each with a sign), which
// Assimp 5.2 reports but does not apply. Ours are y up, +z front, +x side, as
// FBX's default (the identity here): the rotation whose rows are the file's
// side, up and front directions takes the file's coordinates into ours. Other
// formats: the identity (glTF is y up; Assimp turns Collada's Z_UP itself).
Eigen::Matrix4d axes_to_ours(const aiScene& scene, const std::filesystem::path& path) {
  Eigen::Matrix4d out = Eigen::Matrix4d::Identity();
  if (extension_of(path) != "fbx" || !scene.mMetaData) return out;
  const char* keys[3][2] = {{"CoordAxis", "CoordAxisSign"}, {"UpAxis", "UpAxisSign"}, {"FrontAxis", "FrontAxisSign"}};
  const int defaults[3] = {0, 1, 2};
  std::set<int> used;
  for (int row = 0; row < 3; ++row) {
    int axis = defaults[row], sign = 1;
    scene.mMetaData->Get(keys[row][0], axis);
    scene.mMetaData->Get(keys[row][1], sign);
    if (axis < 0 || axis > 2 || (sign != 1 && sign != -1) || !used.insert(axis).second)
      throw InvalidInput(path.string() + ": the FBX axis settings (" + keys[row][0] + " " + std::to_string(axis) + ", " +
                         keys[row][1] + " " + std::to_string(sign) + ") do not name three different axes");
    out.row(row).setZero();
    out(row, axis) = sign;
  }
  if (out.block<3, 3>(0, 0).determinant() < 0)
    throw InvalidInput(path.string() + ": the FBX axis settings are left-handed (a mirror of ours); export the file "
                       "right-handed (y up, +z front, +x side)");
  return out;
}

// The vertices select_read_groups keeps (those of the groups' faces, in
// order; every vertex without groups), so per-vertex data can follow them.
std::vector<int> kept_vertices(const TriangleMesh& mesh, const std::vector<std::string>& groups) {
  std::vector<int> kept;
  if (groups.empty()) {
    for (int v = 0; v < mesh.num_vertices(); ++v) kept.push_back(v);
    return kept;
  }
  std::vector<char> wanted(mesh.group_names.size(), 0), used(static_cast<std::size_t>(mesh.num_vertices()), 0);
  for (std::size_t g = 0; g < mesh.group_names.size(); ++g)
    wanted[g] = std::find(groups.begin(), groups.end(), mesh.group_names[g]) != groups.end();
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (wanted[mesh.face_group[f]])
      for (int c = 0; c < 3; ++c) used[mesh.F(f, c)] = 1;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (used[v]) kept.push_back(v);
  return kept;
}

// The skin's rows of the kept vertices; each must be moved by a joint.
void keep_skin_rows(MeshSkin& skin, const std::vector<int>& kept, const SkinCollector& collector,
                    const std::string& name) {
  for (int v : kept)
    if (skin.joint(v, 0) < 0) {
      const int mesh = collector.unbound()[v];
      throw InvalidInput(name + ": " + (mesh >= 0 ? collector.unbound_meshes()[mesh] : std::string("a mesh")) +
                         " has no skin and is not below a joint of the skeleton, so nothing moves its vertices "
                         "(leave it out with the body's groups)");
    }
  MatrixXiR joint(static_cast<Eigen::Index>(kept.size()), skin.joint.cols());
  MatrixXdR weight(joint.rows(), joint.cols());
  for (std::size_t i = 0; i < kept.size(); ++i) {
    joint.row(static_cast<Eigen::Index>(i)) = skin.joint.row(kept[i]);
    weight.row(static_cast<Eigen::Index>(i)) = skin.weight.row(kept[i]);
  }
  skin.joint = std::move(joint);
  skin.weight = std::move(weight);
}

}  // namespace

bool is_assimp_extension(const std::string& extension) {
  return extension == "gltf" || extension == "glb" || extension == "fbx" || extension == "dae" || extension == "zae";
}

TriangleMesh read_assimp(const std::filesystem::path& path, const MeshReadOptions& options, MeshReadInfo* info,
                         MeshSkin* skin) {
  check_read_options(options);
  const std::string name = path.string();
  const AssimpMessages messages;
  Assimp::Importer importer;
  // No triangulation: the file's polygons are kept and fan-triangulated by us.
  const aiScene* scene = importer.ReadFile(name, aiProcess_ValidateDataStructure);
  if (!scene) throw InvalidInput(name + ": not readable as a mesh (Assimp: " + importer.GetErrorString() + ")");
  const std::string dropped = messages.first_drop();
  if (!dropped.empty()) throw InvalidInput(name + ": refused: Assimp reports \"" + dropped + "\" (a file is read whole or not at all)");
  if (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)
    throw InvalidInput(name + ": the file is incomplete (Assimp read a scene without its data)");
  if (!scene->mRootNode || scene->mNumMeshes == 0) throw InvalidInput(name + ": no meshes in the file");
  const Eigen::Matrix4d axes = axes_to_ours(*scene, path);
  std::optional<SkinCollector> collector;
  if (skin) collector.emplace(*scene, name, axes);
  SceneFlattener flattener(*scene, name, collector ? &*collector : nullptr);
  flattener.add_node(*scene->mRootNode, axes, 0);
  TriangleMesh mesh = flattener.take(info);
  const double metres = options.scale * metres_per_unit(*scene, path);
  mesh.V *= metres;
  check_mesh(mesh, name);
  if (!skin) return select_read_groups(std::move(mesh), options, name);
  // Built aside and handed over only when everything succeeded.
  MeshSkin read = collector->take(mesh.num_vertices(), metres);
  const std::vector<int> kept = kept_vertices(mesh, options.groups);
  TriangleMesh selected = select_read_groups(std::move(mesh), options, name);
  if (!read.empty()) keep_skin_rows(read, kept, *collector, name);
  *skin = std::move(read);
  return selected;
}

int MeshSkin::find(const std::string& name) const {
  for (std::size_t j = 0; j < joints.size(); ++j)
    if (joints[j].name == name) return static_cast<int>(j);
  return -1;
}

}  // namespace tryon::io
