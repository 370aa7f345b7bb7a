#pragma once
// MakeHuman's artist-made shape space: the base mesh plus the adult macro
// targets (gender, age, muscle, weight, height, proportions, ethnicity) and
// the measurement targets, combined the way MakeHuman's modifiers combine
// them (docs/reshape.md, "Population"). The real-data training population.
#include "tryon/core/mesh.h"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

namespace tryon::reshape {

/// One target: sparse vertex offsets, metres (MakeHuman's decimetres x 0.1).
struct MakehumanTarget {
  std::vector<int> vertex;      ///< indices into base.obj's vertex list
  std::vector<Eigen::Vector3d> offset;  ///< one per index, metres
};

/// The base mesh and the targets the population uses.
struct MakehumanData {
  /// All of base.obj's vertices (19,158: body, helpers, joint cubes), metres,
  /// base.obj's frame (y up, origin near the pelvis).
  MatrixX3dR V_base;
  /// body_vertices[i] = base.obj index of body vertex i; the body is the `body`
  /// group, vertices compacted in file order (as io::read_mesh with groups {"body"}).
  std::vector<int> body_vertices;
  MatrixX3iR F_body;  ///< the `body` group's triangles in body numbering (26,756)
  /// By path under targets/ without ".target", e.g. "macrodetails/height/female-young-averagemuscle-averageweight-maxheight".
  std::map<std::string, MakehumanTarget> targets;
};

/// Reads DIR/base.obj and the targets under DIR/targets/macrodetails (universal,
/// ethnic, height, proportions) and DIR/targets/measure. Throws IoError or
/// InvalidInput naming the missing or malformed file (and line).
MakehumanData read_makehuman_data(const std::filesystem::path& dir);

/// The macro and measurement modifier values of one body (MakeHuman's slider
/// values). Adults only: age in [0.5, 1] (25 to 90 years; the data has no
/// baby/child targets).
struct MakehumanShape {
  double gender = 0.5;       ///< 0 female, 1 male
  double age = 0.5;          ///< [0.5, 1]: 0.5 = 25 years, 1 = 90 years
  double muscle = 0.5;       ///< [0, 1]
  double weight = 0.5;       ///< [0, 1]
  double height = 0.5;       ///< [0, 1]
  double proportions = 0.5;  ///< [0, 1]: 0 uncommon, 0.5 regular, 1 ideal
  double african = 1.0 / 3, asian = 1.0 / 3, caucasian = 1.0 / 3;  ///< each >= 0, sum 1
  /// Measurement modifiers in [-1, 1] by name ("waist-circ", "hips-circ", ...):
  /// negative applies measure-NAME-decr with weight -v, positive measure-NAME-incr with weight v.
  std::map<std::string, double> measures;
};

/// The targets and weights MakeHuman's modifiers give these values (the rule
/// of docs/reshape.md): products of the per-variable weights over each macro
/// target's name, plus the measurement targets. Throws InvalidInput for a
/// value outside its range.
std::vector<std::pair<std::string, double>> makehuman_target_weights(const MakehumanShape& shape);

/// All base.obj vertices of the body with these values, metres, moved along y
/// so that the lowest `body` vertex is on y = 0 (the floor).
/// Throws InvalidInput if a needed target is missing from `data`.
MatrixX3dR makehuman_vertices(const MakehumanData& data, const MakehumanShape& shape);

/// The `body` group (13,380 V / 26,756 F) of a full vertex list.
TriangleMesh makehuman_body_mesh(const MakehumanData& data, const MatrixX3dR& V_all);

/// One adult shape as sample_makehuman_shapes draws it (the distributions
/// below), from `rng`.
MakehumanShape random_makehuman_adult(std::mt19937_64& rng);

/// `count` distinct adult shapes, deterministic in `seed` (raw mt19937_64):
/// sex 50/50 (gender within 0.15 of 0 or 1), age 25-64 years (uniform in
/// [0.5, 0.8]), muscle, weight and height ~ N(0.5, 0.15) clipped to [0.1, 0.9],
/// proportions ~ N(0.5, 0.2) clipped to [0, 1], ethnicity uniform on the
/// simplex, every measurement modifier ~ N(0, 0.15) clipped to +-0.4.
/// Throws InvalidInput unless 1 <= count <= 100000.
std::vector<MakehumanShape> sample_makehuman_shapes(int count, std::uint64_t seed);

}  // namespace tryon::reshape
