#include "tryon/body/garment.h"

#include "tryon/core/cgal_adapter.h"
#include "tryon/core/checksum.h"
#include "tryon/core/errors.h"

#include "body_map.h"
#include "interp.h"
#include "surface_mesher.h"
#include "template_cache.h"
#include "template_field.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <tuple>

namespace tryon::body {

namespace {

using Eigen::Vector3d;

enum class Piece { Shirt, Trousers };

// Template heights of the openings (metres) and the wrist cut (|x|).
constexpr double kNeckCut = 1.525;
constexpr double kShirtHem = 1.00;
constexpr double kWristCut = internal::kWristX - 0.01;
constexpr double kTrouserTop = 1.08;
constexpr double kAnkleCut = 0.14;

struct GarmentTemplate {
  TriangleMesh mesh;
  std::vector<double> ease_factor;  ///< per vertex: multiplier of the ease (tighter at collar, waist band)
};

// Ease multiplier at a template position.
double ease_factor(Piece piece, const Vector3d& p) {
  if (piece == Piece::Shirt) return 1.0 - 0.5 * internal::smoothstep(kNeckCut - 0.07, kNeckCut - 0.025, p.y());
  return 1.0 - 0.5 * internal::smoothstep(0.90, 0.96, p.y());
}

double template_ease(double ease) { return 1.25 * ease; }

// An ease as a cache key: its exact bits (two eases that differ at all give
// different templates, so none may share one).
std::uint64_t ease_key(double ease) {
  std::uint64_t bits;
  std::memcpy(&bits, &ease, sizeof bits);
  return bits;
}

// The cut (not yet remeshed) offset surface of one piece, cached per ease.
std::shared_ptr<const TriangleMesh> cut_piece(Piece piece, double ease) {
  static std::mutex mutex;
  static std::map<std::pair<int, std::uint64_t>, std::shared_ptr<const TriangleMesh>> cache;
  const auto key = std::make_pair(static_cast<int>(piece), ease_key(ease));
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const double level = template_ease(ease);
  const double h = 0.008;
  // Only the region between the openings (and a margin of grid cells) is
  // meshed: where the box cuts the surface the mesh is open, and the cuts
  // below remove those parts.
  Eigen::AlignedBox3d box = internal::template_box(level + 2.5 * h);
  if (piece == Piece::Shirt) {
    box.min().x() = -kWristCut - 3 * h;
    box.max().x() = kWristCut + 3 * h;
    box.min().y() = kShirtHem - 3 * h;
    box.max().y() = kNeckCut + 3 * h;
  } else {
    box.min().y() = kAnkleCut - 3 * h;
    box.max().y() = kTrouserTop + 3 * h;
  }
  TriangleMesh m = internal::marching_tetrahedra(
      [level](const Vector3d& p) { return internal::template_field(p) - level; }, box, h);
  if (piece == Piece::Shirt) {
    m = internal::cut_by_plane(m, Vector3d(0, 1, 0), -kNeckCut);
    m = internal::cut_by_plane(m, Vector3d(0, -1, 0), kShirtHem);
    m = internal::cut_by_plane(m, Vector3d(1, 0, 0), -kWristCut);
    m = internal::cut_by_plane(m, Vector3d(-1, 0, 0), -kWristCut);
  } else {
    m = internal::cut_by_plane(m, Vector3d(0, 1, 0), -kTrouserTop);
    m = internal::cut_by_plane(m, Vector3d(0, -1, 0), kAnkleCut);
  }
  auto out = std::make_shared<const TriangleMesh>(internal::largest_component(m));
  cache.emplace(key, out);
  return out;
}

// The template of a piece around its mesh: the ease multiplier per vertex.
std::shared_ptr<const GarmentTemplate> template_from_mesh(Piece piece, TriangleMesh mesh) {
  auto t = std::make_shared<GarmentTemplate>();
  t->mesh = std::move(mesh);
  t->ease_factor.resize(t->mesh.num_vertices());
  for (int v = 0; v < t->mesh.num_vertices(); ++v) t->ease_factor[v] = ease_factor(piece, t->mesh.V.row(v).transpose());
  return t;
}

std::shared_ptr<const GarmentTemplate> piece_template(Piece piece, double ease, int faces) {
  static std::mutex mutex;
  static std::map<std::tuple<int, std::uint64_t, int>, std::shared_ptr<const GarmentTemplate>> cache;
  const auto key = std::make_tuple(static_cast<int>(piece), ease_key(ease), faces);
  {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = cache.find(key);
    if (it != cache.end()) return it->second;
  }
  const auto cut = cut_piece(piece, ease);
  const double level = template_ease(ease);
  const auto t = template_from_mesh(
      piece, internal::remesh_to_face_count(*cut, faces, [level](TriangleMesh& m, const std::vector<bool>& boundary) {
        for (int v = 0; v < m.num_vertices(); ++v)
          if (!boundary[v]) m.V.row(v) = internal::project_to_level(m.V.row(v).transpose(), level).transpose();
      }));
  std::lock_guard<std::mutex> lock(mutex);
  cache.emplace(key, t);
  return t;
}

using PieceTemplates = std::vector<std::pair<Piece, std::shared_ptr<const GarmentTemplate>>>;

// The pieces of a garment type and their face counts (a suit's faces split
// in proportion to its pieces' areas).
std::vector<std::pair<Piece, int>> pieces_of(GarmentType type, double ease, int faces) {
  if (type == GarmentType::Shirt) return {{Piece::Shirt, faces}};
  if (type == GarmentType::Trousers) return {{Piece::Trousers, faces}};
  const double as = internal::surface_area(*cut_piece(Piece::Shirt, ease));
  const double at = internal::surface_area(*cut_piece(Piece::Trousers, ease));
  const int fs = static_cast<int>(std::lround(faces * as / (as + at)));
  return {{Piece::Shirt, fs}, {Piece::Trousers, faces - fs}};
}

std::vector<Piece> piece_kinds(GarmentType type) {
  if (type == GarmentType::Shirt) return {Piece::Shirt};
  if (type == GarmentType::Trousers) return {Piece::Trousers};
  return {Piece::Shirt, Piece::Trousers};
}

// The templates of a garment's pieces, built in this process or read from
// the shared cache folder (template_cache.h).
PieceTemplates garment_templates(GarmentType type, double ease, int faces, const std::filesystem::path& cache_folder) {
  const std::string name = "garment-v" + std::to_string(internal::kTemplateGeneratorVersion) + "-" + to_string(type) +
                           "-e" + to_hex(ease_key(ease)) + "-f" + std::to_string(faces) + ".tpl";
  // Kept in this process too, so a worker reads the file once.
  static std::mutex mutex;
  static std::map<std::string, PieceTemplates> cache;
  const std::string key = (cache_folder / name).string();
  std::lock_guard<std::mutex> lock(mutex);
  if (const auto it = cache.find(key); it != cache.end()) return it->second;
  PieceTemplates built;
  const std::vector<Piece> kinds = piece_kinds(type);
  std::vector<TriangleMesh> meshes = internal::cached_template_meshes(cache_folder, name, kinds.size(), [&] {
    std::vector<TriangleMesh> out;
    for (const auto& [piece, piece_faces] : pieces_of(type, ease, faces)) {
      built.emplace_back(piece, piece_template(piece, ease, piece_faces));
      out.push_back(built.back().second->mesh);
    }
    return out;
  });
  if (built.empty()) {  // read from the folder
    for (std::size_t k = 0; k < kinds.size(); ++k)
      built.emplace_back(kinds[k], template_from_mesh(kinds[k], std::move(meshes[k])));
  }
  cache.emplace(key, built);
  return built;
}

}  // namespace

const char* to_string(GarmentType type) {
  switch (type) {
    case GarmentType::Shirt: return "shirt";
    case GarmentType::Trousers: return "trousers";
    case GarmentType::Suit: return "suit";
  }
  return "?";
}

GarmentType parse_garment_type(const std::string& name) {
  if (name == "shirt") return GarmentType::Shirt;
  if (name == "trousers") return GarmentType::Trousers;
  if (name == "suit") return GarmentType::Suit;
  throw InvalidInput("garment '" + name + "' is not one of: shirt, trousers, suit");
}

int default_garment_faces(GarmentType type) { return type == GarmentType::Suit ? 18890 : 5973; }

void check_garment_options(GarmentType type, const GarmentOptions& options) {
  if (!std::isfinite(options.ease) || options.ease < 0.005 || options.ease > 0.03)
    throw InvalidInput("ease = " + std::to_string(options.ease) + " m is outside the accepted range [0.005, 0.03] m");
  const int faces = options.target_faces == 0 ? default_garment_faces(type) : options.target_faces;
  if (faces < 1000 || faces > 200000)
    throw InvalidInput("garment faces = " + std::to_string(faces) + " is outside the accepted range [1000, 200000]");
}

Garment generate_garment(const Mannequin& body, GarmentType type, const GarmentOptions& options) {
  check_garment_options(type, options);
  const int faces = options.target_faces == 0 ? default_garment_faces(type) : options.target_faces;
  if (!body.map) throw InvalidInput("generate_garment: the body is not a generate_mannequin result (no map)");

  const PieceTemplates pieces = garment_templates(type, options.ease, faces, options.template_cache);

  cgal::FaceTree tree;
  cgal::build_face_tree(tree, body.mesh);
  tree.accelerate_distance_queries();

  Garment out;
  out.type = type;
  double ease_sum = 0;
  out.min_ease = std::numeric_limits<double>::infinity();
  for (const auto& [piece, t] : pieces) {
    const int v0 = out.mesh.num_vertices(), f0 = out.mesh.num_faces();
    out.mesh.V.conservativeResize(v0 + t->mesh.num_vertices(), 3);
    out.mesh.F.conservativeResize(f0 + t->mesh.num_faces(), 3);
    for (int v = 0; v < t->mesh.num_vertices(); ++v) {
      Vector3d p = body.map->apply(t->mesh.V.row(v).transpose());
      const cgal::Point c = tree.closest_point(cgal::Point(p.x(), p.y(), p.z()));
      const Vector3d q(c.x(), c.y(), c.z());
      const double d = (p - q).norm();
      const double target = options.ease * t->ease_factor[v];
      if (d > target) p = q + (p - q) * (target / d);
      out.mesh.V.row(v0 + v) = p.transpose();
      const double fitted = std::min(d, target);
      ease_sum += fitted;
      out.min_ease = std::min(out.min_ease, fitted);
    }
    for (int f = 0; f < t->mesh.num_faces(); ++f)
      for (int c = 0; c < 3; ++c) out.mesh.F(f0 + f, c) = t->mesh.F(f, c) + v0;
    if (type == GarmentType::Suit) {
      const int group = static_cast<int>(out.mesh.group_names.size());
      out.mesh.group_names.push_back(piece == Piece::Shirt ? "shirt" : "trousers");
      out.mesh.face_group.insert(out.mesh.face_group.end(), t->mesh.num_faces(), group);
    }
  }
  out.mean_ease = ease_sum / std::max(1, out.mesh.num_vertices());
  return out;
}

}  // namespace tryon::body
