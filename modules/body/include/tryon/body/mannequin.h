#pragma once
// The embedded default body: a generated mannequin with ground-truth joints.
//
// Construction (docs/body.md): one template surface, the zero set of a smooth
// union of rounded cones, ellipsoids and an elliptic generalised cylinder
// around a fixed skeleton, meshed once per face count (marching tetrahedra,
// then CGAL isotropic remeshing with the vertices projected back onto the
// implicit surface) and cached; each body is that template moved by a smooth
// parameter-driven map of space that is a bijection (a composition of maps
// that are monotone in one coordinate for fixed others), so every body of one
// face count has the same faces and vertex i is the same place on every body.
// The map is calibrated on the output mesh: measured girths and height match
// the request (to 0.1 mm in practice), joint distances match exactly.
//
// Frame: metres, y up, the character faces +z, its left is +x, soles on y = 0.
// Bind pose: T-pose, arms horizontal along +-x with palms down, legs straight
// and parallel, feet forward.
#include "tryon/core/mesh.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace tryon::body {

/// The seven semantic parameters, metres. Accepted ranges are checked by
/// check_body_parameters (absolute ranges, then ratios between them).
struct BodyParameters {
  double height = 1.75;          ///< floor to top of head; [1.40, 2.10]
  double shoulder_width = 0.38;  ///< distance between the shoulder joints; [0.17, 0.27] x height
  double chest_girth = 0.96;     ///< convex-hull perimeter of the slice at the chest level; [0.70, 1.50]
  double waist_girth = 0.80;     ///< same at the waist level; [0.55, 1.45]
  double hip_girth = 0.98;       ///< same at the hip level; [0.75, 1.50]
  double arm_length = 0.545;     ///< |shoulder-elbow| + |elbow-wrist|; [0.27, 0.36] x height
  double leg_length = 0.84;      ///< |hip-knee| + |knee-ankle|; [0.42, 0.53] x height
};

/// The parameters of the template (the default body).
BodyParameters default_body_parameters();

/// A parameter's name (the key in parameter files, manifests and reports) and its field.
struct BodyParameterField {
  const char* name;
  double BodyParameters::*member;
};
/// The seven parameters in their canonical order: height, shoulder_width,
/// chest_girth, waist_girth, hip_girth, arm_length, leg_length.
const std::array<BodyParameterField, 7>& body_parameter_fields();

/// Throws InvalidInput naming the first parameter outside its accepted range
/// (absolute, or relative: shoulder_width, arm_length and leg_length against
/// height, waist/hip in [0.60, 1.25], chest/waist in [0.85, 1.60],
/// chest/hip in [0.75, 1.35], chest/height in [0.42, 0.80], hip/height in
/// [0.45, 0.80], chest/shoulder_width in [1.9, 3.4]), with the range.
void check_body_parameters(const BodyParameters& p);

struct MannequinOptions {
  /// Number of triangles; the result is within 2% (a closed genus-0 mesh has
  /// an even count, F = 2V - 4). [1000, 600000]; default the paper's body.
  int target_faces = 12894;
  /// Secondary shape (head size, neck, thigh and calf girth within +-5%, not
  /// affecting the seven parameters); 0 gives the neutral mannequin.
  std::uint64_t seed = 0;
  /// A folder shared by processes (e.g. a batch run's cache) where the
  /// template surface of each face count is kept once built, checksummed,
  /// and read by the next process instead of built again (seconds); the
  /// mannequin is the same bit for bit either way. Empty: built in this
  /// process (and kept in its memory) only.
  std::filesystem::path template_cache;
};

struct Joint {
  std::string name;     ///< the project's skeleton names (pelvis, spine_1..3, neck, head, l_/r_ shoulder, elbow, wrist, hip, knee, ankle, toe)
  int parent = -1;      ///< index into Mannequin::joints, -1 for the pelvis; parents come first
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< bind pose, metres, body frame
};

namespace internal {
struct BodyMap;
}

struct Mannequin {
  TriangleMesh mesh;          ///< closed, 2-manifold, genus 0, outward, metres
  std::vector<Joint> joints;  ///< 20 joints, ground truth of the template skeleton moved by the same map
  BodyParameters parameters;  ///< as requested
  std::uint64_t seed = 0;
  /// Heights (y, metres) of the horizontal slices where the girths are defined.
  double chest_level = 0, waist_level = 0, hip_level = 0;
  /// The map from template space to this body (used to fit garments).
  std::shared_ptr<const internal::BodyMap> map;

  /// Index of the joint with this name, -1 if none.
  int find_joint(const std::string& name) const;
};

/// Generates the mannequin. The template for options.target_faces is built
/// on first use (about a second at the default size, ~a minute at 500k faces)
/// and cached for the process; later calls cost a calibration (milliseconds
/// at the default size). Thread-safe and deterministic.
/// Throws InvalidInput for parameters outside the ranges or a face count outside [1000, 600000].
Mannequin generate_mannequin(const BodyParameters& parameters, const MannequinOptions& options = {});

/// The joints as a skeleton file (format of tryon/motion/skeleton.h:
/// {"joints": [{"name", "parent", "position"}], ...}), readable by motion::read_skeleton.
std::string joints_to_json(const Mannequin& mannequin);

}  // namespace tryon::body
