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

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <mutex>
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

// The scene's meshes as one mesh, built node by node.
class SceneFlattener {
 public:
  SceneFlattener(const aiScene& scene, const std::string& name)
      : scene_(scene), name_(name),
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
      add_mesh(mesh, world, group_name(node, mesh));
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

  // The material's diffuse (glTF: base) colour and texture file. glTF's
  // colours are linear, ours sRGB. An embedded texture ("*0") is not kept.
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
      if (material.GetTexture(type, 0, &file) != aiReturn_SUCCESS || file.length == 0 || file.C_Str()[0] == '*')
        continue;
      look.texture = internal::resolved_beside(file.C_Str(), std::filesystem::path(name_).parent_path());
      break;
    }
    return look;
  }

  void add_mesh(const aiMesh& mesh, const Eigen::Matrix4d& world, const std::string& group) {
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

}  // namespace

bool is_assimp_extension(const std::string& extension) {
  return extension == "gltf" || extension == "glb" || extension == "fbx" || extension == "dae" || extension == "zae";
}

TriangleMesh read_assimp(const std::filesystem::path& path, const MeshReadOptions& options, MeshReadInfo* info) {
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
  SceneFlattener flattener(*scene, name);
  flattener.add_node(*scene->mRootNode, Eigen::Matrix4d::Identity(), 0);
  TriangleMesh mesh = flattener.take(info);
  mesh.V *= options.scale * metres_per_unit(*scene, path);
  check_mesh(mesh, name);
  return select_read_groups(std::move(mesh), options, name);
}

}  // namespace tryon::io
