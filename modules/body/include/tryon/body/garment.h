#pragma once
// Garments made for the mannequin: a fitted shirt (open at neck, waist and
// wrists), trousers (open at waist and ankles), or both ("suit").
//
// Construction (docs/body.md): in template space, the level set at 1.25 x ease
// of the template body's field is meshed (marching tetrahedra), cut by planes
// at the openings, remeshed to the face count and cached; for a body, it is
// moved by the body's own template-to-body map (so it follows every
// parameter), then each vertex is pulled toward its closest body point until
// it is at the requested ease (never pushed: on the segment from a point to
// its closest surface point the distance only decreases, so the vertex stays
// outside). Where a body is much thinner than the template the gap can stay
// below the ease; Garment::min_ease reports it.
#include "tryon/body/mannequin.h"
#include "tryon/core/mesh.h"

#include <filesystem>
#include <string>

namespace tryon::body {

enum class GarmentType { Shirt, Trousers, Suit };

const char* to_string(GarmentType type);
/// "shirt", "trousers" or "suit"; throws InvalidInput naming the accepted values.
GarmentType parse_garment_type(const std::string& name);

/// Default face count: shirt 5,973 and trousers 5,973 (the paper's first suit,
/// about 3,101 vertices), suit 18,890 (the paper's second suit, about 9,701 vertices).
int default_garment_faces(GarmentType type);

struct GarmentOptions {
  /// Distance from the skin, metres, [0.005, 0.03]. Half of it at the collar
  /// (shirt) and at the waist band (trousers).
  double ease = 0.015;
  /// Number of triangles (within 2%); 0 for default_garment_faces. [1000, 200000].
  int target_faces = 0;
  /// A folder shared by processes where the garment template of each
  /// (type, ease, faces) is kept once built, as MannequinOptions::template_cache.
  std::filesystem::path template_cache;
};

struct Garment {
  /// Open 2-manifold: a shirt has 4 boundary loops (neck, waist, wrists),
  /// trousers 3 (waist, ankles); a suit holds both, face groups "shirt" and
  /// "trousers". Metres, body frame.
  TriangleMesh mesh;
  GarmentType type = GarmentType::Shirt;
  /// Approximate garment-vertex-to-body distances after fitting, metres.
  double min_ease = 0, mean_ease = 0;
};

/// Throws InvalidInput naming the option and its range: ease outside
/// [0.005, 0.03] m, face count outside [1000, 200000].
void check_garment_options(GarmentType type, const GarmentOptions& options);

/// Fits a garment to `body` (from generate_mannequin). Deterministic; the
/// garment template is cached per (type, ease, faces), so garments of one
/// type and options have the same faces on every body.
/// Throws InvalidInput for options outside their ranges.
/// @pre body.map is set (a generate_mannequin result)
Garment generate_garment(const Mannequin& body, GarmentType type, const GarmentOptions& options = {});

}  // namespace tryon::body
