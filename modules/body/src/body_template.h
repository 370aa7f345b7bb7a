#pragma once
// Internal: the cached template body of one face count, and the calibrated
// map from it to a body.
#include "tryon/body/mannequin.h"

#include "body_map.h"

#include <array>
#include <filesystem>
#include <memory>

namespace tryon::body::internal {

struct BodyTemplate {
  TriangleMesh mesh;        ///< template surface, closed genus 0
  double floor0 = 0, top0 = 0;  ///< min and max y of the mesh
  /// For the hip, waist and chest levels: the faces crossing the level, with
  /// their vertices compacted (the only ones a girth measurement needs).
  std::array<TriangleMesh, 3> level_strips;
};

/// Built on first use per face count, then shared in this process (and, with
/// a `cache_folder`, read from or kept there for other processes:
/// template_cache.h). Thread-safe.
std::shared_ptr<const BodyTemplate> body_template(int target_faces, const std::filesystem::path& cache_folder = {});

/// The map for these parameters, calibrated so that the mapped template
/// measures as requested. @pre check_body_parameters(p) passed
BodyMap calibrate_body_map(const BodyTemplate& tmpl, const BodyParameters& p, std::uint64_t seed);

/// The template heights of the hip, waist and chest levels.
constexpr std::array<double, 3> kLevelHeights = {0.93, 1.07, 1.27};

}  // namespace tryon::body::internal
