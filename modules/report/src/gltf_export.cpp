#include "tryon/report/gltf_export.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/core/geometry.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace tryon::report {

namespace {

std::string row_name(const char* array, Eigen::Index i) { return std::string(array) + " row " + std::to_string(i); }

void check_faces(const MatrixX3iR& F, Eigen::Index nv, const std::string& what) {
  if (F.rows() == 0) throw InvalidInput(what + ": no faces");
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= nv)
        throw InvalidInput(what + ": face " + std::to_string(f) + " uses vertex " + std::to_string(F(f, k)) +
                           ", mesh has " + std::to_string(nv));
}

void check_colour(const Eigen::Vector3d& c, const std::string& what) {
  if (!(c.minCoeff() >= 0 && c.maxCoeff() <= 1)) throw InvalidInput(what + ": colour outside [0, 1]");
}

// Area-weighted vertex normals; an isolated or fully degenerate vertex gets
// +y, as glTF requires unit normals.
MatrixX3dR unit_vertex_normals(const MatrixX3dR& V, const MatrixX3iR& F) {
  MatrixX3dR N = vertex_normals(V, F);
  for (Eigen::Index i = 0; i < N.rows(); ++i)
    if (N.row(i).squaredNorm() == 0) N.row(i) = Eigen::RowVector3d(0, 1, 0);
  return N;
}

// Unit normals as floats, re-normalised after rounding so the validator's unit test holds.
std::vector<float> unit_floats(const MatrixX3dR& N) {
  std::vector<float> out(static_cast<std::size_t>(3 * N.rows()));
  for (Eigen::Index i = 0; i < N.rows(); ++i) {
    Eigen::Vector3d n = N.row(i).transpose();
    const double len = n.norm();
    n = len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d(0, 1, 0);
    for (int k = 0; k < 3; ++k) out[static_cast<std::size_t>(3 * i + k)] = static_cast<float>(n[k]);
  }
  return out;
}

// glTF has one texture coordinate per vertex: a mesh vertex with several (on
// a seam) becomes one glTF vertex per distinct texture coordinate index. The
// triangles keep their order (the fan of each polygon, as F).
struct SeamSplit {
  std::vector<int> source;  ///< per glTF vertex: its mesh vertex
  std::vector<float> uv;    ///< empty, or per glTF vertex u, 1 - v
  MatrixX3iR F;             ///< the triangles over glTF vertices
};

SeamSplit split_at_seams(const std::shared_ptr<const PolygonFaces>& polygons, const MatrixX3iR& F, Eigen::Index nv) {
  SeamSplit out;
  if (!polygons || !polygons->has_uvs()) {
    out.source.resize(static_cast<std::size_t>(nv));
    for (Eigen::Index v = 0; v < nv; ++v) out.source[static_cast<std::size_t>(v)] = static_cast<int>(v);
    out.F = F;
    return out;
  }
  const PolygonFaces& P = *polygons;
  if (P.num_triangles() != F.rows() || fan_triangulation(P) != F)
    throw InvalidInput("animation scene: the polygons given with a mesh are not what its faces triangulate");
  std::map<std::pair<int, int>, int> index;  // (vertex, texture coordinate) -> glTF vertex
  std::vector<int> corner(static_cast<std::size_t>(P.num_corners()));
  for (int c = 0; c < P.num_corners(); ++c) {
    const auto [it, added] = index.emplace(std::make_pair(P.vertex[c], P.uv[c]), static_cast<int>(out.source.size()));
    if (added) {
      out.source.push_back(P.vertex[c]);
      const bool has = P.uv[c] >= 0;
      out.uv.push_back(has ? static_cast<float>(P.UV(P.uv[c], 0)) : 0.0f);
      out.uv.push_back(has ? static_cast<float>(1.0 - P.UV(P.uv[c], 1)) : 0.0f);
    }
    corner[static_cast<std::size_t>(c)] = it->second;
  }
  out.F.resize(F.rows(), 3);
  Eigen::Index f = 0;
  for (int p = 0; p < P.num_polygons(); ++p) {
    const int s = P.start[p];
    for (int k = 1; k + 1 < P.corners_of(p); ++k, ++f) out.F.row(f) << corner[s], corner[s + k], corner[s + k + 1];
  }
  return out;
}

// Per-vertex values (`width` each) gathered for the glTF vertices.
template <typename T>
std::vector<T> gathered(const std::vector<T>& per_vertex, int width, const SeamSplit& split) {
  std::vector<T> out;
  out.reserve(split.source.size() * static_cast<std::size_t>(width));
  for (int v : split.source)
    out.insert(out.end(), per_vertex.begin() + static_cast<std::ptrdiff_t>(width) * v,
               per_vertex.begin() + static_cast<std::ptrdiff_t>(width) * (v + 1));
  return out;
}

std::vector<float> to_floats(const MatrixX3dR& V) {
  std::vector<float> out(static_cast<std::size_t>(3 * V.rows()));
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k) out[static_cast<std::size_t>(3 * i + k)] = static_cast<float>(V(i, k));
  return out;
}

// One buffer, views appended at 4-byte boundaries (every component here is 1, 2 or 4 bytes).
class GlbBuilder {
 public:
  explicit GlbBuilder(tinygltf::Model& model) : model_(model) { model_.buffers.resize(1); }

  int add_view(const void* data, std::size_t bytes, int target) {
    auto& buf = model_.buffers[0].data;
    while (buf.size() % 4) buf.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buf.size();
    view.byteLength = bytes;
    view.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    buf.insert(buf.end(), p, p + bytes);
    model_.bufferViews.push_back(view);
    return static_cast<int>(model_.bufferViews.size()) - 1;
  }

  /// A float accessor of `count` elements of `width` components (type), with min/max.
  int add_floats(const std::vector<float>& v, int width, int type, int target, bool with_bounds) {
    const std::size_t count = v.size() / static_cast<std::size_t>(width);
    const int view = add_view(v.data(), v.size() * sizeof(float), target);
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.type = type;
    a.count = count;
    if (with_bounds) {
      a.minValues.assign(static_cast<std::size_t>(width), std::numeric_limits<double>::infinity());
      a.maxValues.assign(static_cast<std::size_t>(width), -std::numeric_limits<double>::infinity());
      for (std::size_t i = 0; i < count; ++i)
        for (int k = 0; k < width; ++k) {
          const double x = v[i * static_cast<std::size_t>(width) + static_cast<std::size_t>(k)];
          a.minValues[static_cast<std::size_t>(k)] = std::min(a.minValues[static_cast<std::size_t>(k)], x);
          a.maxValues[static_cast<std::size_t>(k)] = std::max(a.maxValues[static_cast<std::size_t>(k)], x);
        }
    }
    model_.accessors.push_back(a);
    return static_cast<int>(model_.accessors.size()) - 1;
  }

  template <typename T>
  int add_integers(const std::vector<T>& v, int component_type, int type, std::size_t count, int target) {
    const int view = add_view(v.data(), v.size() * sizeof(T), target);
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = component_type;
    a.type = type;
    a.count = count;
    model_.accessors.push_back(a);
    return static_cast<int>(model_.accessors.size()) - 1;
  }

  /// A VEC3 float accessor of `count` elements, zero but at `indices`
  /// (increasing) where it holds `values` (3 per index): glTF's sparse
  /// accessor without a base buffer view; without indices, all zeros. With
  /// min/max (a morph target's POSITION needs them).
  int add_sparse_vec3(std::size_t count, const std::vector<std::uint32_t>& indices, const std::vector<float>& values) {
    tinygltf::Accessor a;
    a.bufferView = -1;
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.type = TINYGLTF_TYPE_VEC3;
    a.count = count;
    // The zeros count unless every element is listed.
    const double start = indices.size() == count ? std::numeric_limits<double>::infinity() : 0.0;
    a.minValues.assign(3, start);
    a.maxValues.assign(3, start == 0 ? 0.0 : -start);
    for (std::size_t i = 0; i < values.size(); ++i) {
      a.minValues[i % 3] = std::min(a.minValues[i % 3], static_cast<double>(values[i]));
      a.maxValues[i % 3] = std::max(a.maxValues[i % 3], static_cast<double>(values[i]));
    }
    if (!indices.empty()) {
      a.sparse.isSparse = true;
      a.sparse.count = static_cast<int>(indices.size());
      a.sparse.indices.bufferView = add_view(indices.data(), indices.size() * sizeof(std::uint32_t), -1);
      a.sparse.indices.byteOffset = 0;
      a.sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
      a.sparse.values.bufferView = add_view(values.data(), values.size() * sizeof(float), -1);
      a.sparse.values.byteOffset = 0;
    }
    model_.accessors.push_back(a);
    return static_cast<int>(model_.accessors.size()) - 1;
  }

  int add_indices(const MatrixX3iR& F) {
    std::vector<std::uint32_t> idx(static_cast<std::size_t>(3 * F.rows()));
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k) idx[static_cast<std::size_t>(3 * f + k)] = static_cast<std::uint32_t>(F(f, k));
    return add_integers(idx, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, idx.size(),
                        TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  }

 private:
  tinygltf::Model& model_;
};

int add_material(tinygltf::Model& model, const std::string& name, const Eigen::Vector3d& srgb, bool double_sided) {
  tinygltf::Material m;
  m.name = name;
  // baseColorFactor is linear (glTF 2.0, 3.9.2).
  m.pbrMetallicRoughness.baseColorFactor = {srgb_to_linear(srgb.x()), srgb_to_linear(srgb.y()),
                                            srgb_to_linear(srgb.z()), 1.0};
  m.pbrMetallicRoughness.metallicFactor = 0.0;
  m.pbrMetallicRoughness.roughnessFactor = 0.8;
  m.doubleSided = double_sided;
  model.materials.push_back(m);
  return static_cast<int>(model.materials.size()) - 1;
}

// The file's materials as glTF materials: each material look once, its
// texture (PNG or JPEG, the formats glTF allows) embedded once however many
// materials use it; the mesh's own colour where its polygons have none.
class MaterialTable {
 public:
  MaterialTable(tinygltf::Model& model, GlbBuilder& builder, GlbSummary& summary)
      : model_(model), builder_(builder), summary_(summary) {}

  /// The primitives of one mesh: one per material its polygons use, in order
  /// of first use, each with that material's triangles; all share `shared`'s
  /// attributes and morph targets. Without materials: `shared` whole.
  std::vector<tinygltf::Primitive> primitives(const tinygltf::Primitive& shared, const SeamSplit& split,
                                              const PolygonFaces* polygons, const std::string& name,
                                              const Eigen::Vector3d& colour, bool double_sided) {
    const std::vector<int> material = triangle_materials(polygons, split.F.rows());
    std::vector<int> used;  // material indices in order of first use (-1: the mesh's colour)
    for (int m : material)
      if (std::find(used.begin(), used.end(), m) == used.end()) used.push_back(m);
    std::vector<tinygltf::Primitive> out;
    for (int m : used) {
      tinygltf::Primitive prim = shared;
      MatrixX3iR F(std::count(material.begin(), material.end(), m), 3);
      Eigen::Index next = 0;
      for (Eigen::Index f = 0; f < split.F.rows(); ++f)
        if (material[static_cast<std::size_t>(f)] == m) F.row(next++) = split.F.row(f);
      prim.indices = builder_.add_indices(F);
      prim.material = m < 0 ? plain(name, colour, double_sided)
                            : of_look(polygons->material.names[static_cast<std::size_t>(m)],
                                      polygons->material_looks.empty() ? MaterialLook{} : polygons->material_looks[m],
                                      colour, double_sided, !split.uv.empty());
      out.push_back(std::move(prim));
    }
    return out;
  }

 private:
  static std::vector<int> triangle_materials(const PolygonFaces* P, Eigen::Index triangles) {
    std::vector<int> out(static_cast<std::size_t>(triangles), -1);
    if (!P || P->material.empty()) return out;
    const std::vector<int> polygon = polygon_of_triangle(*P);
    for (std::size_t f = 0; f < out.size(); ++f) out[f] = P->material.of_polygon[polygon[f]];
    return out;
  }

  // A glTF material is shared only by what looks the same: the same name,
  // colour, texture, sidedness (two garments' "Material" may differ).
  static std::string key_of(const char* kind, const std::string& name, const Eigen::Vector3d& colour,
                            const std::string& texture, bool double_sided, bool has_uvs) {
    std::ostringstream key;
    key.precision(17);
    key << kind << '\n' << name << '\n' << colour.x() << ' ' << colour.y() << ' ' << colour.z() << '\n' << texture
        << '\n' << double_sided << has_uvs;
    return key.str();
  }

  int plain(const std::string& name, const Eigen::Vector3d& colour, bool double_sided) {
    const std::string key = key_of("plain", name, colour, "", double_sided, false);
    const auto it = materials_.find(key);
    if (it != materials_.end()) return it->second;
    return materials_[key] = add_material(model_, name, colour, double_sided);
  }

  int of_look(const std::string& name, const MaterialLook& look, const Eigen::Vector3d& colour, bool double_sided,
              bool has_uvs) {
    const std::string key = key_of("look", name, look.has_colour ? look.colour : colour, look.texture, double_sided,
                                   has_uvs);
    const auto it = materials_.find(key);
    if (it != materials_.end()) return it->second;
    const int index = add_material(model_, name, look.has_colour ? look.colour : colour, double_sided);
    if (!look.texture.empty()) {
      if (!has_uvs) {
        summary_.textures_not_embedded.push_back(look.texture + " (material " + name + "): the mesh has no texture coordinates");
      } else if (const int texture = texture_of(look, name); texture >= 0) {
        // The texture multiplies the base colour factor (glTF 2.0, 3.9.2): white shows it as it is.
        model_.materials[static_cast<std::size_t>(index)].pbrMetallicRoughness.baseColorFactor = {1.0, 1.0, 1.0, 1.0};
        model_.materials[static_cast<std::size_t>(index)].pbrMetallicRoughness.baseColorTexture.index = texture;
      }
    }
    return materials_[key] = index;
  }

  // The glTF texture of a look's image (its file, or the bytes its file
  // embeds), embedded on first use; -1 (and said in the summary) where it
  // cannot be read or is neither PNG nor JPEG.
  int texture_of(const MaterialLook& look, const std::string& material) {
    const std::string& path = look.texture;
    const auto it = textures_.find(path);
    if (it != textures_.end()) return it->second;
    std::string bytes;
    try {
      bytes = look.texture_bytes ? *look.texture_bytes : read_file_to_string(path);
    } catch (const std::exception& e) {
      summary_.textures_not_embedded.push_back(path + " (material " + material + "): " + e.what());
      return textures_[path] = -1;
    }
    if (look.texture_bytes && bytes.empty()) {
      summary_.textures_not_embedded.push_back(path + " (material " + material + "): no image bytes in the source file");
      return textures_[path] = -1;
    }
    const bool png = bytes.size() > 8 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
    const bool jpeg = bytes.size() > 3 && static_cast<unsigned char>(bytes[0]) == 0xFF &&
                      static_cast<unsigned char>(bytes[1]) == 0xD8 && static_cast<unsigned char>(bytes[2]) == 0xFF;
    if (!png && !jpeg) {
      summary_.textures_not_embedded.push_back(path + " (material " + material + "): neither PNG nor JPEG, the image "
                                               "formats glTF allows");
      return textures_[path] = -1;
    }
    tinygltf::Image image;
    image.name = std::filesystem::path(path).filename().string();
    image.mimeType = png ? "image/png" : "image/jpeg";
    image.bufferView = builder_.add_view(bytes.data(), bytes.size(), -1);
    model_.images.push_back(image);
    if (model_.samplers.empty()) {
      tinygltf::Sampler sampler;  // repeat wrapping, linear filtering: the glTF defaults, said
      sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
      sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
      model_.samplers.push_back(sampler);
    }
    tinygltf::Texture texture;
    texture.source = static_cast<int>(model_.images.size()) - 1;
    texture.sampler = 0;
    model_.textures.push_back(texture);
    summary_.textures_embedded.push_back(path);
    return textures_[path] = static_cast<int>(model_.textures.size()) - 1;
  }

  tinygltf::Model& model_;
  GlbBuilder& builder_;
  GlbSummary& summary_;
  std::map<std::string, int> materials_, textures_;
};

Eigen::Quaterniond normalised(const Eigen::Quaterniond& q) { return q.normalized(); }

// A rigid frame: finite, orthonormal, not a mirror.
bool is_rigid(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d r = t.linear();
  return t.matrix().allFinite() && (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-6 &&
         r.determinant() > 0;
}

void check_own_skeleton(const AnimationScene::OwnSkeleton& o, std::size_t num_frames) {
  const std::size_t na = o.names.size();
  if (na > 65535) throw InvalidInput("animation scene: " + std::to_string(na) + " own joints, at most 65535");
  if (o.parents.size() != na || o.bind.size() != na)
    throw InvalidInput("animation scene: own skeleton: " + std::to_string(na) + " names, " + std::to_string(o.parents.size()) +
                       " parents, " + std::to_string(o.bind.size()) + " bind frames");
  std::set<std::string> names;
  for (std::size_t a = 0; a < na; ++a) {
    const std::string what = "animation scene: own joint " + std::to_string(a) + " (" + o.names[a] + ")";
    if (o.names[a].empty() || !names.insert(o.names[a]).second) throw InvalidInput(what + ": empty or repeated name");
    if ((a == 0) != (o.parents[a] == -1) || o.parents[a] >= static_cast<int>(a) || o.parents[a] < -1)
      throw InvalidInput(what + ": parent " + std::to_string(o.parents[a]) +
                         " (one root, joint 0; parents before their children)");
    if (!is_rigid(o.bind[a])) throw InvalidInput(what + ": the bind frame is not a finite rotation and translation");
  }
  if (o.frames.size() != num_frames)
    throw InvalidInput("animation scene: own skeleton: " + std::to_string(o.frames.size()) + " posed frames, the animation has " +
                       std::to_string(num_frames));
  for (std::size_t f = 0; f < o.frames.size(); ++f) {
    if (o.frames[f].size() != na)
      throw InvalidInput("animation scene: own skeleton: frame " + std::to_string(f) + " poses " +
                         std::to_string(o.frames[f].size()) + " joints of " + std::to_string(na));
    for (std::size_t a = 0; a < na; ++a)
      if (!is_rigid(o.frames[f][a]))
        throw InvalidInput("animation scene: own joint " + std::to_string(a) + " (" + o.names[a] + "), frame " +
                           std::to_string(f) + ": the posed frame is not a finite rotation and translation");
  }
}

// The joints as the file holds them: names, tree, world bind frames and,
// per frame, each node's rotation and translation relative to its parent.
struct WrittenSkeleton {
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<Eigen::Isometry3d> bind;
  std::vector<std::vector<Eigen::Quaterniond>> rotation;  // [frame][joint]
  std::vector<std::vector<Eigen::Vector3d>> translation;
  int size() const { return static_cast<int>(names.size()); }
};

// Ours: bind orientations identity, so a node's rotation is the joint's local
// rotation and its translation its bind offset (the root's: its position).
WrittenSkeleton our_skeleton(const AnimationScene& s, int num_frames) {
  WrittenSkeleton w;
  w.names = s.joint_names;
  w.parents = s.joint_parents;
  const std::size_t nj = s.joint_names.size();
  for (std::size_t j = 0; j < nj; ++j) w.bind.push_back(Eigen::Isometry3d(Eigen::Translation3d(s.joint_positions[j])));
  for (int f = 0; f < num_frames; ++f) {
    const std::size_t fi = static_cast<std::size_t>(f);
    w.rotation.push_back(s.joint_rotations[fi]);
    std::vector<Eigen::Vector3d> t(nj);
    for (std::size_t j = 0; j < nj; ++j) {
      const int p = s.joint_parents[j];
      t[j] = p < 0 ? s.root_translations[fi] : Eigen::Vector3d(s.joint_positions[j] - s.joint_positions[static_cast<std::size_t>(p)]);
    }
    w.translation.push_back(std::move(t));
  }
  return w;
}

// The body's own: each node's transform relative to its parent's, from the
// posed world frames given.
WrittenSkeleton own_skeleton(const AnimationScene& s, int num_frames) {
  const AnimationScene::OwnSkeleton& o = s.own_skeleton;
  WrittenSkeleton w;
  w.names = o.names;
  w.parents = o.parents;
  w.bind = o.bind;
  for (int f = 0; f < num_frames; ++f) {
    const std::vector<Eigen::Isometry3d>& G = o.frames[static_cast<std::size_t>(f)];
    std::vector<Eigen::Quaterniond> rotation(G.size());
    std::vector<Eigen::Vector3d> translation(G.size());
    for (std::size_t a = 0; a < G.size(); ++a) {
      const Eigen::Isometry3d local = o.parents[a] < 0 ? G[a] : G[static_cast<std::size_t>(o.parents[a])].inverse() * G[a];
      rotation[a] = Eigen::Quaterniond(local.linear()).normalized();
      translation[a] = local.translation();
    }
    w.rotation.push_back(std::move(rotation));
    w.translation.push_back(std::move(translation));
  }
  return w;
}

// Joint j's bind offset from its parent (node transform at bind).
Eigen::Isometry3d bind_local(const WrittenSkeleton& w, int j) {
  const int p = w.parents[static_cast<std::size_t>(j)];
  return p < 0 ? w.bind[static_cast<std::size_t>(j)]
               : Eigen::Isometry3d(w.bind[static_cast<std::size_t>(p)].inverse() * w.bind[static_cast<std::size_t>(j)]);
}

// Whether joint j's translation differs from its bind offset in some frame
// (then it needs a channel; ours only at the root).
bool translation_moves(const WrittenSkeleton& w, int j) {
  if (w.parents[static_cast<std::size_t>(j)] < 0) return true;
  const Eigen::Vector3d bind = bind_local(w, j).translation();
  for (const auto& frame : w.translation)
    if ((frame[static_cast<std::size_t>(j)] - bind).norm() > 1e-9 * (1.0 + bind.norm())) return true;
  return false;
}

}  // namespace

void top4_influences(const Eigen::MatrixXd& W, MatrixX4iR& joints, MatrixX4dR& weights) {
  joints = MatrixX4iR::Zero(W.rows(), 4);
  weights = MatrixX4dR::Zero(W.rows(), 4);
  std::vector<std::pair<double, int>> row(static_cast<std::size_t>(W.cols()));
  for (Eigen::Index i = 0; i < W.rows(); ++i) {
    for (Eigen::Index j = 0; j < W.cols(); ++j) {
      const double w = W(i, j);
      if (!(w >= 0 && std::isfinite(w)))
        throw InvalidInput("top4_influences: weight (" + std::to_string(i) + ", " + std::to_string(j) + ") is " + std::to_string(w));
      row[static_cast<std::size_t>(j)] = {w, static_cast<int>(j)};
    }
    const std::size_t k = std::min<std::size_t>(4, row.size());
    std::partial_sort(row.begin(), row.begin() + static_cast<std::ptrdiff_t>(k), row.end(), [](const auto& a, const auto& b) {
      return a.first != b.first ? a.first > b.first : a.second < b.second;
    });
    double sum = 0;
    for (std::size_t s = 0; s < k; ++s) sum += row[s].first;
    if (!(sum > 0)) throw InvalidInput("top4_influences: row " + std::to_string(i) + " has no positive weight");
    for (std::size_t s = 0; s < k; ++s)
      if (row[s].first > 0) {
        joints(i, static_cast<Eigen::Index>(s)) = row[s].second;
        weights(i, static_cast<Eigen::Index>(s)) = row[s].first / sum;
      }
  }
}

void check_animation_scene(const AnimationScene& s) {
  const Eigen::Index nv = s.body_V.rows();
  if (nv == 0) throw InvalidInput("animation scene: the body has no vertices");
  if (!s.body_V.allFinite()) throw InvalidInput("animation scene: body_V has a non-finite coordinate");
  check_faces(s.body_F, nv, "animation scene: body");
  if (s.body_N.rows() != 0 && s.body_N.rows() != nv)
    throw InvalidInput("animation scene: " + std::to_string(s.body_N.rows()) + " body normals for " +
                       std::to_string(nv) + " vertices");
  if (s.body_N.rows() && !s.body_N.allFinite()) throw InvalidInput("animation scene: body_N has a non-finite value");
  check_colour(s.body_colour, "animation scene: body");

  const std::size_t nj = s.joint_names.size();
  if (nj == 0) throw InvalidInput("animation scene: no joints");
  if (nj > 65535) throw InvalidInput("animation scene: " + std::to_string(nj) + " joints, at most 65535");
  if (s.joint_parents.size() != nj || s.joint_positions.size() != nj)
    throw InvalidInput("animation scene: " + std::to_string(nj) + " joint names, " +
                       std::to_string(s.joint_parents.size()) + " parents, " +
                       std::to_string(s.joint_positions.size()) + " positions");
  std::set<std::string> names;
  int roots = 0;
  for (std::size_t j = 0; j < nj; ++j) {
    if (s.joint_names[j].empty()) throw InvalidInput("animation scene: joint " + std::to_string(j) + " has no name");
    if (!names.insert(s.joint_names[j]).second)
      throw InvalidInput("animation scene: joint name '" + s.joint_names[j] + "' appears twice");
    const int p = s.joint_parents[j];
    if (p == -1) ++roots;
    else if (p < 0 || p >= static_cast<int>(j))
      throw InvalidInput("animation scene: joint " + std::to_string(j) + " (" + s.joint_names[j] + ") has parent " +
                         std::to_string(p) + "; parents must come before their children");
    if (!s.joint_positions[j].allFinite())
      throw InvalidInput("animation scene: joint " + std::to_string(j) + " has a non-finite position");
  }
  if (roots != 1 || s.joint_parents[0] != -1)
    throw InvalidInput("animation scene: the skeleton needs exactly one root, joint 0 (found " + std::to_string(roots) + ")");

  const std::size_t written_joints = s.own_skeleton.empty() ? nj : s.own_skeleton.names.size();
  if (!s.own_skeleton.empty()) check_own_skeleton(s.own_skeleton, s.frame_times.size());
  if (s.skin_joints.rows() != nv || s.skin_weights.rows() != nv)
    throw InvalidInput("animation scene: skin_joints has " + std::to_string(s.skin_joints.rows()) +
                       " rows, skin_weights " + std::to_string(s.skin_weights.rows()) + ", body has " +
                       std::to_string(nv) + " vertices");
  for (Eigen::Index i = 0; i < nv; ++i) {
    double sum = 0;
    for (int k = 0; k < 4; ++k) {
      const double w = s.skin_weights(i, k);
      if (!(w >= 0 && std::isfinite(w))) throw InvalidInput("animation scene: " + row_name("skin_weights", i) + " has weight " + std::to_string(w));
      if (w > 0 && (s.skin_joints(i, k) < 0 || s.skin_joints(i, k) >= static_cast<int>(written_joints)))
        throw InvalidInput("animation scene: " + row_name("skin_joints", i) + " uses joint " +
                           std::to_string(s.skin_joints(i, k)) + ", skeleton has " + std::to_string(written_joints));
      sum += w;
    }
    if (!(sum > 0)) throw InvalidInput("animation scene: " + row_name("skin_weights", i) + " sums to 0");
  }

  const std::size_t nf = s.frame_times.size();
  if (nf == 0) throw InvalidInput("animation scene: no frames");
  for (std::size_t f = 0; f < nf; ++f) {
    if (!std::isfinite(s.frame_times[f])) throw InvalidInput("animation scene: frame " + std::to_string(f) + " time is not finite");
    if (f > 0 && !(static_cast<float>(s.frame_times[f] - s.frame_times[0]) > static_cast<float>(s.frame_times[f - 1] - s.frame_times[0])))
      throw InvalidInput("animation scene: frame " + std::to_string(f) + " time " + std::to_string(s.frame_times[f]) +
                         " is not after the previous one (in single precision)");
  }
  if (s.joint_rotations.size() != nf || s.root_translations.size() != nf)
    throw InvalidInput("animation scene: " + std::to_string(nf) + " frame times, " +
                       std::to_string(s.joint_rotations.size()) + " rotation frames, " +
                       std::to_string(s.root_translations.size()) + " root translations");
  for (std::size_t f = 0; f < nf; ++f) {
    if (s.joint_rotations[f].size() != nj)
      throw InvalidInput("animation scene: frame " + std::to_string(f) + " has " + std::to_string(s.joint_rotations[f].size()) +
                         " joint rotations, skeleton has " + std::to_string(nj));
    for (std::size_t j = 0; j < nj; ++j) {
      const Eigen::Quaterniond& q = s.joint_rotations[f][j];
      if (!q.coeffs().allFinite() || !(q.norm() > 0.5 && q.norm() < 2))
        throw InvalidInput("animation scene: frame " + std::to_string(f) + " joint " + std::to_string(j) +
                           ": rotation is not a unit quaternion");
    }
    if (!s.root_translations[f].allFinite())
      throw InvalidInput("animation scene: frame " + std::to_string(f) + " root translation is not finite");
  }

  if (!s.body_displacements.empty()) {
    if (s.body_displacements.size() != nf)
      throw InvalidInput("animation scene: " + std::to_string(s.body_displacements.size()) +
                         " frames of body displacements, the animation has " + std::to_string(nf));
    for (std::size_t f = 0; f < nf; ++f)
      for (const auto& [v, d] : s.body_displacements[f])
        if (v < 0 || v >= nv || !d.allFinite())
          throw InvalidInput("animation scene: body displacement of frame " + std::to_string(f) + " at vertex " +
                             std::to_string(v) + (d.allFinite() ? " is out of range" : " is not finite"));
  }

  std::set<std::string> garment_names;
  for (std::size_t g = 0; g < s.garments.size(); ++g) {
    const AnimatedGarment& ga = s.garments[g];
    const std::string what = "animation scene: garment " + std::to_string(g) + " (" + ga.name + ")";
    if (ga.name.empty()) throw InvalidInput("animation scene: garment " + std::to_string(g) + " has no name");
    if (!garment_names.insert(ga.name).second) throw InvalidInput(what + ": name appears twice");
    if (ga.V_rest.rows() == 0) throw InvalidInput(what + ": no vertices");
    if (!ga.V_rest.allFinite()) throw InvalidInput(what + ": V_rest has a non-finite coordinate");
    check_faces(ga.F, ga.V_rest.rows(), what);
    check_colour(ga.colour, what);
    if (ga.frame_indices.empty()) {
      if (ga.V_frames.size() != nf)
        throw InvalidInput(what + ": " + std::to_string(ga.V_frames.size()) + " frames, the animation has " + std::to_string(nf));
    } else {
      if (ga.frame_indices.size() != ga.V_frames.size())
        throw InvalidInput(what + ": " + std::to_string(ga.frame_indices.size()) + " frame indices for " +
                           std::to_string(ga.V_frames.size()) + " baked frames");
      for (std::size_t k = 0; k < ga.frame_indices.size(); ++k) {
        const int f = ga.frame_indices[k];
        if (f < 0 || f >= static_cast<int>(nf) || (k > 0 && f <= ga.frame_indices[k - 1]))
          throw InvalidInput(what + ": frame_indices[" + std::to_string(k) + "] = " + std::to_string(f) +
                             " (expected strictly increasing frames in [0, " + std::to_string(nf) + "))");
      }
    }
    for (std::size_t f = 0; f < ga.V_frames.size(); ++f) {
      if (ga.V_frames[f].rows() != ga.V_rest.rows())
        throw InvalidInput(what + ": frame " + std::to_string(f) + " has " + std::to_string(ga.V_frames[f].rows()) +
                           " vertices, the rest shape " + std::to_string(ga.V_rest.rows()));
      if (!ga.V_frames[f].allFinite()) throw InvalidInput(what + ": frame " + std::to_string(f) + " has a non-finite coordinate");
    }
  }
}

std::vector<int> morph_frame_indices(const std::vector<double>& t, const GlbOptions& o) {
  if (t.empty()) throw InvalidInput("morph_frame_indices: no frames");
  if (!(o.morph_frames_per_second > 0 && o.morph_frames_per_second <= 240))
    throw InvalidInput("glb options: morph_frames_per_second " + std::to_string(o.morph_frames_per_second) + " outside (0, 240]");
  if (o.max_morph_frames < 1 || o.max_morph_frames > 1000)
    throw InvalidInput("glb options: max_morph_frames " + std::to_string(o.max_morph_frames) + " outside [1, 1000]");
  // Sample k is the frame nearest to t0 + k * step (ties: the earlier one):
  // frame times such as a BVH's k * 0.0083333 fall a hair short of the
  // multiples of 0.1, and "the first frame at or after" then skipped a frame
  // at every sample, halving the rate.
  // A sample past the last frame by less than half a frame is the last
  // frame's (its time may be a hair short of the multiple).
  for (std::size_t f = 0; f < t.size(); ++f)
    if (!std::isfinite(t[f]) || (f > 0 && t[f] < t[f - 1]))
      throw InvalidInput("morph_frame_indices: frame time " + std::to_string(f) + " is not finite or goes back");
  const double step = 1.0 / o.morph_frames_per_second;
  const double end = t.back() + (t.size() > 1 ? 0.5 * (t[t.size() - 1] - t[t.size() - 2]) : 0.0);
  std::vector<int> out;
  for (long long k = 0; static_cast<int>(out.size()) < o.max_morph_frames;) {
    const double target = t.front() + static_cast<double>(k) * step;
    if (target > end) break;
    const auto it = std::lower_bound(t.begin(), t.end(), target);
    std::size_t f = static_cast<std::size_t>(it - t.begin());
    if (f == t.size()) f = t.size() - 1;
    else if (f > 0 && target - t[f - 1] <= t[f] - target) f = f - 1;
    if (out.empty() || static_cast<int>(f) > out.back()) out.push_back(static_cast<int>(f));
    if (f + 1 == t.size()) break;
    // The next frame is nearest only for targets past the midpoint to it:
    // skip the steps before (sparse frames cost their count, not the time).
    const double next_k = std::ceil((0.5 * (t[f] + t[f + 1]) - t.front()) / step);
    if (next_k > 1e15) break;  // beyond any animation's length
    k = std::max(k + 1, static_cast<long long>(next_k));
  }
  return out;
}

namespace {

// The body's morph targets, one per sampled frame: its bind-space
// displacements (AnimationScene::body_displacements) as sparse POSITION
// accessors over the glTF vertices (a vertex split at a seam moves with its
// copies), the mesh's initial weights and target names as for the garments.
void add_body_targets(GlbBuilder& b, const AnimationScene& s, const SeamSplit& split, const std::vector<int>& sampled,
                      tinygltf::Primitive& prim, tinygltf::Mesh& mesh) {
  const std::size_t gltf_vertices = split.source.size();
  tinygltf::Value::Array target_names;
  std::vector<const Eigen::Vector3d*> moved(static_cast<std::size_t>(s.body_V.rows()), nullptr);
  for (int frame : sampled) {
    const auto& d = s.body_displacements[static_cast<std::size_t>(frame)];
    for (const auto& [v, offset] : d) moved[static_cast<std::size_t>(v)] = &offset;
    std::vector<std::uint32_t> indices;
    std::vector<float> values;
    for (std::size_t i = 0; i < gltf_vertices; ++i)
      if (const Eigen::Vector3d* offset = moved[static_cast<std::size_t>(split.source[i])]) {
        indices.push_back(static_cast<std::uint32_t>(i));
        for (int k = 0; k < 3; ++k) values.push_back(static_cast<float>((*offset)[k]));
      }
    for (const auto& [v, offset] : d) moved[static_cast<std::size_t>(v)] = nullptr;
    prim.targets.push_back({{"POSITION", b.add_sparse_vec3(gltf_vertices, indices, values)}});
    target_names.push_back(tinygltf::Value("frame_" + std::to_string(frame)));
  }
  mesh.weights.assign(sampled.size(), 0.0);
  mesh.weights[0] = 1.0;
  tinygltf::Value::Object extras;
  extras["targetNames"] = tinygltf::Value(target_names);
  mesh.extras = tinygltf::Value(extras);
}

}  // namespace

std::string animation_glb(const AnimationScene& s, const GlbOptions& o, GlbSummary* summary) {
  check_animation_scene(s);
  const std::vector<int> sampled = morph_frame_indices(s.frame_times, o);
  const int last_frame = sampled.back();
  const int num_frames = last_frame + 1;
  const double t0 = s.frame_times[0];
  // The skeleton written: ours, or the body's own posed from ours.
  const WrittenSkeleton w = s.own_skeleton.empty() ? our_skeleton(s, num_frames) : own_skeleton(s, num_frames);
  const int nj = w.size();

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = o.generator;
  GlbBuilder b(model);

  // Skeleton nodes 0 .. nj-1.
  model.nodes.resize(static_cast<std::size_t>(nj));
  for (int j = 0; j < nj; ++j) {
    tinygltf::Node& n = model.nodes[static_cast<std::size_t>(j)];
    n.name = w.names[static_cast<std::size_t>(j)];
    const Eigen::Isometry3d bind = bind_local(w, j);
    n.translation = {bind.translation().x(), bind.translation().y(), bind.translation().z()};
    const Eigen::Quaterniond r(bind.linear());
    if (!bind.linear().isIdentity(0.0)) n.rotation = {r.x(), r.y(), r.z(), r.w()};
    const int p = w.parents[static_cast<std::size_t>(j)];
    if (p >= 0) model.nodes[static_cast<std::size_t>(p)].children.push_back(j);
  }

  const int num_targets = static_cast<int>(sampled.size());
  const bool has_body_morphs = std::any_of(s.body_displacements.begin(), s.body_displacements.end(),
                                           [](const auto& d) { return !d.empty(); });
  // The body: skinned mesh at the scene root without a transform (glTF 2.0, 3.7.3.3).
  GlbSummary written;
  MaterialTable materials(model, b, written);
  {
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    const SeamSplit split = split_at_seams(s.body_polygons, s.body_F, s.body_V.rows());
    prim.attributes["POSITION"] =
        b.add_floats(gathered(to_floats(s.body_V), 3, split), 3, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
    const MatrixX3dR N = s.body_N.rows() ? s.body_N : unit_vertex_normals(s.body_V, s.body_F);
    prim.attributes["NORMAL"] =
        b.add_floats(gathered(unit_floats(N), 3, split), 3, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
    if (!split.uv.empty())
      prim.attributes["TEXCOORD_0"] = b.add_floats(split.uv, 2, TINYGLTF_TYPE_VEC2, TINYGLTF_TARGET_ARRAY_BUFFER, false);
    // Per vertex: equal joints merged, slots sorted by weight (then joint),
    // weights renormalised to sum to 1; unused slots joint 0, weight 0.
    const Eigen::Index nv = s.body_V.rows();
    std::vector<std::uint16_t> joints(static_cast<std::size_t>(4 * nv), 0);
    std::vector<float> weights(static_cast<std::size_t>(4 * nv), 0.0f);
    for (Eigen::Index i = 0; i < nv; ++i) {
      std::map<int, double> merged;
      for (int k = 0; k < 4; ++k)
        if (s.skin_weights(i, k) > 0) merged[s.skin_joints(i, k)] += s.skin_weights(i, k);
      std::vector<std::pair<double, int>> slots;
      double sum = 0;
      for (const auto& [j, w] : merged) {
        slots.push_back({w, j});
        sum += w;
      }
      std::sort(slots.begin(), slots.end(), [](const auto& a, const auto& c) {
        return a.first != c.first ? a.first > c.first : a.second < c.second;
      });
      // Round to float, then put the rounding residue on the largest weight.
      float fsum = 0;
      for (std::size_t k = 0; k < slots.size(); ++k) {
        joints[static_cast<std::size_t>(4 * i) + k] = static_cast<std::uint16_t>(slots[k].second);
        weights[static_cast<std::size_t>(4 * i) + k] = static_cast<float>(slots[k].first / sum);
        if (k > 0) fsum += weights[static_cast<std::size_t>(4 * i) + k];
      }
      weights[static_cast<std::size_t>(4 * i)] = 1.0f - fsum;
    }
    joints = gathered(joints, 4, split);
    const std::size_t gltf_vertices = split.source.size();
    if (nj <= 256) {
      std::vector<std::uint8_t> j8(joints.begin(), joints.end());
      prim.attributes["JOINTS_0"] = b.add_integers(j8, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_VEC4,
                                                   gltf_vertices, TINYGLTF_TARGET_ARRAY_BUFFER);
    } else {
      prim.attributes["JOINTS_0"] = b.add_integers(joints, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4,
                                                   gltf_vertices, TINYGLTF_TARGET_ARRAY_BUFFER);
    }
    prim.attributes["WEIGHTS_0"] =
        b.add_floats(gathered(weights, 4, split), 4, TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER, false);
    tinygltf::Mesh mesh;
    if (has_body_morphs) add_body_targets(b, s, split, sampled, prim, mesh);
    mesh.name = "body";
    mesh.primitives = materials.primitives(prim, split, s.body_polygons.get(), "skin", s.body_colour, false);
    model.meshes.push_back(mesh);

    // Inverse bind matrices (column-major 4x4): ours are translations by
    // -bind position, since every bind orientation of ours is the identity.
    std::vector<float> ibm(static_cast<std::size_t>(16 * nj), 0.0f);
    for (int j = 0; j < nj; ++j) {
      const Eigen::Matrix4d inverse = w.bind[static_cast<std::size_t>(j)].inverse().matrix();
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) ibm[static_cast<std::size_t>(16 * j + 4 * c + r)] = static_cast<float>(inverse(r, c));
    }
    tinygltf::Skin skin;
    skin.name = "skeleton";
    skin.inverseBindMatrices = b.add_floats(ibm, 16, TINYGLTF_TYPE_MAT4, -1, false);
    skin.skeleton = 0;
    for (int j = 0; j < nj; ++j) skin.joints.push_back(j);
    model.skins.push_back(skin);

    tinygltf::Node n;
    n.name = "body";
    n.mesh = 0;
    n.skin = 0;
    model.nodes.push_back(n);
  }
  const int body_node = static_cast<int>(model.nodes.size()) - 1;

  // Garments: base shape plus one morph target per sampled frame.
  std::vector<int> garment_nodes;
  for (std::size_t g = 0; g < s.garments.size(); ++g) {
    const AnimatedGarment& ga = s.garments[g];
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    const SeamSplit split = split_at_seams(ga.polygons, ga.F, ga.V_rest.rows());
    const std::vector<float> base = gathered(to_floats(ga.V_rest), 3, split);
    const std::vector<float> base_n = gathered(unit_floats(unit_vertex_normals(ga.V_rest, ga.F)), 3, split);
    prim.attributes["POSITION"] = b.add_floats(base, 3, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
    prim.attributes["NORMAL"] = b.add_floats(base_n, 3, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
    if (!split.uv.empty())
      prim.attributes["TEXCOORD_0"] = b.add_floats(split.uv, 2, TINYGLTF_TYPE_VEC2, TINYGLTF_TARGET_ARRAY_BUFFER, false);
    tinygltf::Value::Array target_names;
    for (int k = 0; k < num_targets; ++k) {
      const int frame = sampled[static_cast<std::size_t>(k)];
      std::size_t slot = static_cast<std::size_t>(frame);
      if (!ga.frame_indices.empty()) {
        const auto it = std::lower_bound(ga.frame_indices.begin(), ga.frame_indices.end(), frame);
        if (it == ga.frame_indices.end() || *it != frame)
          throw InvalidInput("animation scene: garment " + std::to_string(g) + " (" + ga.name +
                             "): no baked positions for frame " + std::to_string(frame) +
                             ", which becomes a morph target (see morph_frame_indices)");
        slot = static_cast<std::size_t>(it - ga.frame_indices.begin());
      }
      const MatrixX3dR& Vk = ga.V_frames[slot];
      const std::vector<float> pk = gathered(to_floats(Vk), 3, split);
      const std::vector<float> nk = gathered(unit_floats(unit_vertex_normals(Vk, ga.F)), 3, split);
      // Displacements are taken between the float values, so base + target
      // reproduces the float frame positions exactly where no rounding occurs.
      std::vector<float> dp(pk.size()), dn(nk.size());
      for (std::size_t i = 0; i < pk.size(); ++i) {
        dp[i] = pk[i] - base[i];
        dn[i] = nk[i] - base_n[i];
      }
      std::map<std::string, int> target;
      target["POSITION"] = b.add_floats(dp, 3, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
      target["NORMAL"] = b.add_floats(dn, 3, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
      prim.targets.push_back(target);
      target_names.push_back(tinygltf::Value("frame_" + std::to_string(sampled[static_cast<std::size_t>(k)])));
    }
    tinygltf::Mesh mesh;
    mesh.name = ga.name;
    mesh.primitives = materials.primitives(prim, split, ga.polygons.get(), ga.name, ga.colour, true);
    mesh.weights.assign(static_cast<std::size_t>(num_targets), 0.0);
    mesh.weights[0] = 1.0;
    // Blender and three.js read the target names from here.
    tinygltf::Value::Object extras;
    extras["targetNames"] = tinygltf::Value(target_names);
    mesh.extras = tinygltf::Value(extras);
    model.meshes.push_back(mesh);
    tinygltf::Node n;
    n.name = ga.name;
    n.mesh = static_cast<int>(model.meshes.size()) - 1;
    model.nodes.push_back(n);
    garment_nodes.push_back(static_cast<int>(model.nodes.size()) - 1);
  }

  // The animation.
  tinygltf::Animation anim;
  anim.name = "motion";
  {
    std::vector<float> times(static_cast<std::size_t>(num_frames));
    for (int f = 0; f < num_frames; ++f) times[static_cast<std::size_t>(f)] = static_cast<float>(s.frame_times[static_cast<std::size_t>(f)] - t0);
    const int input = b.add_floats(times, 1, TINYGLTF_TYPE_SCALAR, -1, true);
    auto add_channel = [&](int node, const std::string& path, int output, const std::string& interpolation, int in) {
      tinygltf::AnimationSampler sampler;
      sampler.input = in;
      sampler.output = output;
      sampler.interpolation = interpolation;
      anim.samplers.push_back(sampler);
      tinygltf::AnimationChannel channel;
      channel.sampler = static_cast<int>(anim.samplers.size()) - 1;
      channel.target_node = node;
      channel.target_path = path;
      anim.channels.push_back(channel);
    };
    for (int j = 0; j < nj; ++j) {
      if (!translation_moves(w, j)) continue;
      std::vector<float> t(static_cast<std::size_t>(3 * num_frames));
      for (int f = 0; f < num_frames; ++f)
        for (int k = 0; k < 3; ++k)
          t[static_cast<std::size_t>(3 * f + k)] =
              static_cast<float>(w.translation[static_cast<std::size_t>(f)][static_cast<std::size_t>(j)][k]);
      add_channel(j, "translation", b.add_floats(t, 3, TINYGLTF_TYPE_VEC3, -1, false), "LINEAR", input);
    }
    for (int j = 0; j < nj; ++j) {
      // glTF order x, y, z, w; consecutive keys on one hemisphere so
      // interpolation takes the short way.
      std::vector<float> q(static_cast<std::size_t>(4 * num_frames));
      Eigen::Quaterniond previous = Eigen::Quaterniond::Identity();
      for (int f = 0; f < num_frames; ++f) {
        Eigen::Quaterniond r = normalised(w.rotation[static_cast<std::size_t>(f)][static_cast<std::size_t>(j)]);
        if ((f > 0 && r.dot(previous) < 0) || (f == 0 && r.w() < 0)) r.coeffs() = -r.coeffs();
        previous = r;
        Eigen::Vector4f c(static_cast<float>(r.x()), static_cast<float>(r.y()), static_cast<float>(r.z()), static_cast<float>(r.w()));
        c.normalize();
        for (int k = 0; k < 4; ++k) q[static_cast<std::size_t>(4 * f + k)] = c[k];
      }
      add_channel(j, "rotation", b.add_floats(q, 4, TINYGLTF_TYPE_VEC4, -1, false), "LINEAR", input);
    }
    std::vector<int> morph_nodes = garment_nodes;
    if (has_body_morphs) morph_nodes.push_back(body_node);
    if (!morph_nodes.empty()) {
      std::vector<float> mtimes(static_cast<std::size_t>(num_targets));
      for (int k = 0; k < num_targets; ++k)
        mtimes[static_cast<std::size_t>(k)] = times[static_cast<std::size_t>(sampled[static_cast<std::size_t>(k)])];
      const int minput = b.add_floats(mtimes, 1, TINYGLTF_TYPE_SCALAR, -1, true);
      // Key k: weight 1 on target k, 0 elsewhere; STEP holds it until key k+1.
      std::vector<float> w(static_cast<std::size_t>(num_targets) * static_cast<std::size_t>(num_targets), 0.0f);
      for (int k = 0; k < num_targets; ++k) w[static_cast<std::size_t>(k) * static_cast<std::size_t>(num_targets) + static_cast<std::size_t>(k)] = 1.0f;
      const int output = b.add_floats(w, 1, TINYGLTF_TYPE_SCALAR, -1, false);
      for (int node : morph_nodes) add_channel(node, "weights", output, "STEP", minput);
    }
  }
  model.animations.push_back(anim);

  tinygltf::Scene scene;
  scene.name = "tryon";
  scene.nodes.push_back(0);
  scene.nodes.push_back(body_node);
  for (int n : garment_nodes) scene.nodes.push_back(n);
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  auto& buf = model.buffers[0].data;
  while (buf.size() % 4) buf.push_back(0);

  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, out, false, true)) throw IoError("TinyGLTF could not serialise the scene");
  std::string bytes = out.str();
  if (summary) {
    summary->textures_embedded = written.textures_embedded;
    summary->textures_not_embedded = written.textures_not_embedded;
    summary->num_frames = num_frames;
    summary->num_morph_frames = garment_nodes.empty() && !has_body_morphs ? 0 : num_targets;
    summary->duration = s.frame_times[static_cast<std::size_t>(last_frame)] - t0;
    summary->morph_frame_indices = sampled;
    summary->bytes = bytes.size();
  }
  return bytes;
}

GlbSummary write_animation_glb(const std::filesystem::path& path, const AnimationScene& scene, const GlbOptions& options) {
  GlbSummary summary;
  const std::string bytes = animation_glb(scene, options, &summary);
  write_file_atomically(path, [&](std::ostream& s) { s.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
  return summary;
}

}  // namespace tryon::report
