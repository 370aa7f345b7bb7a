#pragma once
// Body reshaping from the seven semantic parameters: Chu et al.'s linear
// statistical model (docs/reshape.md, "Model").
//
// Chu, Tsai, Wang, Wang, "Exemplar-based statistical model for semantic
// parametric design of human body", Computers in Industry 61 (2010):
// the training shapes x_j (all vertex coordinates of body j, 3n) are reduced
// by PCA, x = mean + U c (eq. 1 there); the PCA coefficients are a linear
// function of the semantic parameters, c = A [p; 1], fitted by least squares
// (eq. 3); a new body is x = mean + U A [p; 1] (one matrix-vector product).
// The linear model leaves residuals in the measured values; the optional
// correction iterates p_in <- p_in + (p_requested - measure(x(p_in))).
#include "tryon/reshape/feasibility.h"
#include "tryon/reshape/makehuman.h"
#include "tryon/reshape/measure.h"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace tryon::validate {
class SelfIntersectionTopology;
}

namespace tryon::reshape {

/// The topology every body of a model shares.
struct ShapeTemplate {
  std::string name;            ///< "makehuman" or "mannequin" (names the measure definition)
  int num_vertices = 0;        ///< vertices of a full shape (MakeHuman: all 19,158 of base.obj)
  std::vector<int> body_vertices;  ///< body vertex i = full vertex body_vertices[i]
  MatrixX3iR F_body;           ///< the body surface's triangles, body numbering
  /// FNV-1a 64 of num_vertices, body_vertices and F_body: models and bodies of
  /// another topology are refused by comparing it.
  std::uint64_t fingerprint() const;
};

/// The MakeHuman template (all base.obj vertices; the body group is the surface).
ShapeTemplate makehuman_template(const MakehumanData& data);
/// The default mannequin (generate_mannequin, 12,894 faces): the body is all of it.
ShapeTemplate mannequin_template();

/// Training shapes in correspondence with their measured parameters.
struct TrainingSet {
  ShapeTemplate shape_template;
  MeasureDefinition definition;
  Eigen::MatrixXd shapes;      ///< 3 num_vertices by #bodies, column j = body j's full vertex list (x0 y0 z0 x1 ...), metres
  Eigen::MatrixXd parameters;  ///< 7 by #bodies, measured with `definition`, metres
  /// Per body, what generated it: MakeHuman's modifier values (gender, age,
  /// muscle, weight, height, proportions, african, asian, caucasian,
  /// measure-NAME) or the mannequin's generator parameters and shape seed.
  std::vector<std::vector<std::pair<std::string, double>>> sources;
  /// Per body, its group for the feasibility predictor, which fits one
  /// Gaussian per group: the sex ("female" / "male") of the mannequin and the
  /// anthropometric MakeHuman populations; empty for MakeHuman's slider
  /// sampling (one pooled Gaussian; docs/reshape.md, "Feasibility").
  std::vector<std::string> groups;
  /// Per body, whether the feasibility predictor learns from it (empty: every
  /// body). The anthropometric MakeHuman population leaves out the people its
  /// fit did not reach within 2 mm: their bodies still widen the shape space,
  /// but the predictor describes the people the model makes as asked.
  std::vector<bool> in_feasibility;
  /// The feasibility settings this population is calibrated with
  /// (docs/reshape.md, "Feasibility"); ShapeModelOptions::feasibility overrides.
  FeasibilityOptions feasibility_options;
};

/// Which MakeHuman bodies a model is trained on.
enum class MakehumanPopulation {
  /// Adults of the anthropometric survey law, each fitted with MakeHuman's
  /// modifiers (sample_anthropometric_makehuman_shapes); groups "female" and "male".
  anthropometric,
  /// MakeHuman's slider sampling (sample_makehuman_shapes); no groups.
  sliders,
};

/// `count` MakeHuman bodies of that population, separated where their
/// surface touches itself, then measured. Deterministic in `seed`.
TrainingSet makehuman_training_set(const MakehumanData& data, int count, std::uint64_t seed,
                                   MakehumanPopulation population = MakehumanPopulation::anthropometric);
/// `count` mannequins (body::sample_population(count, seed) + generate_mannequin), measured.
TrainingSet mannequin_training_set(int count, std::uint64_t seed);

struct ShapeModelOptions {
  /// PCA: keep the fewest components explaining this fraction of the
  /// variance, at most max_components. Defaults 0.9999 and 60.
  double variance_kept = 0.9999;
  int max_components = 60;
  /// Unset: the training set's own feasibility_options.
  std::optional<FeasibilityOptions> feasibility;
};

struct ShapeModel {
  ShapeTemplate shape_template;
  MeasureDefinition definition;
  Eigen::VectorXd mean;            ///< 3n, the mean shape
  Eigen::MatrixXd basis;           ///< 3n by k, orthonormal PCA directions
  Eigen::VectorXd variances;       ///< k, PCA variances (m^2)
  Eigen::MatrixXd coefficient_map; ///< k by 8: c = A [p; 1]
  FeasibilityModel feasibility;
  int num_training_bodies = 0;
  /// 3n by 8, basis * coefficient_map (derived on fit and load, not stored).
  Eigen::MatrixXd prediction;
  /// The tape measure for this topology (built on fit and load).
  std::shared_ptr<const BodyMeasurer> measurer;
  /// The body faces' topology for the self-intersection test (built on fit and load).
  std::shared_ptr<const validate::SelfIntersectionTopology> body_topology;
};

/// Fits the model (PCA through the #bodies x #bodies Gram matrix, then least
/// squares on standardised parameters). Throws InvalidInput for fewer than
/// 10 bodies or inconsistent sizes.
ShapeModel fit_shape_model(const TrainingSet& training, const ShapeModelOptions& options = {});

/// Full vertex list (num_vertices by 3, metres) for parameters `p`: the
/// linear prediction, one matrix-vector product.
MatrixX3dR predict_vertices(const ShapeModel& model, const ParameterVector& p);

/// Binary file: magic "TRYONSHM", format version, template fingerprint, the
/// arrays as little-endian doubles/ints with their sizes, and a trailing
/// FNV-1a 64 checksum of everything before it (docs/reshape.md).
void write_shape_model(const std::filesystem::path& path, const ShapeModel& model);
/// Throws IoError (cannot open) or InvalidInput (not a model, another version,
/// truncated, checksum mismatch), naming the file.
ShapeModel read_shape_model(const std::filesystem::path& path);
/// The same from the file's bytes (`name` in messages).
ShapeModel parse_shape_model(const std::string& bytes, const std::string& name);

struct ReshapeOptions {
  /// Correction iterations after the linear prediction (0: linear model only). Default 6.
  int correction_iterations = 6;
  /// Stop once every measured value is within this of the request, metres. Default 2e-4.
  double tolerance = 2e-4;
  /// Reshape even when the request is not feasible. Default false (throws InvalidInput with the reasons).
  bool is_forced = false;
  /// Test the output for self-intersections (validate::self_intersecting_face_pairs,
  /// exact) and remove any by a local separation (docs/reshape.md,
  /// "Self-intersections"). Default true; false skips the test (and the guarantee).
  bool remove_self_intersections = true;
  /// At most this many separation steps (each followed by the exact test). [1, 200], default 60.
  int max_repair_iterations = 60;
};

/// What the self-intersection step found and did.
struct SelfIntersectionRepair {
  bool is_checked = false;      ///< the exact test ran (ReshapeOptions::remove_self_intersections)
  int pairs_found = 0;          ///< intersecting face pairs of the body before the repair
  int pairs_remaining = 0;      ///< after it (0 unless the repair gave up)
  int iterations = 0;           ///< separation steps run
  int vertices_moved = 0;       ///< body vertices the repair moved
  double max_displacement = 0;  ///< largest vertex displacement, metres
  double seconds = 0;           ///< wall time of the test and the repair
};

struct ReshapeResult {
  MatrixX3dR V_all;         ///< full vertex list (MakeHuman: all base.obj vertices, for io::place_mhclo_garment)
  TriangleMesh body;        ///< the body surface: shape_template.F_body on V_all's body vertices
  ParameterVector requested = ParameterVector::Zero();
  ParameterVector measured = ParameterVector::Zero();  ///< the tape measure on `body`
  Feasibility feasibility;
  int iterations = 0;       ///< correction iterations run
  SelfIntersectionRepair self_intersections;
};

/// Reshapes: checks the values (check_parameter_values), the feasibility
/// (throws InvalidInput with the reasons unless options.is_forced), predicts,
/// corrects, removes self-intersections (unless disabled), measures. Same
/// faces for every result. If self-intersections remain after
/// max_repair_iterations steps: SolverError for a feasible request; a forced
/// one returns with self_intersections.pairs_remaining > 0.
ReshapeResult reshape_body(const ShapeModel& model, const ParameterVector& requested, const ReshapeOptions& options = {});

/// Throws InvalidInput unless `model` is of `shape_template` (same fingerprint).
void check_model_template(const ShapeModel& model, const ShapeTemplate& shape_template);

/// Reads a params JSON file: {"height": .., "shoulder_width": .., "chest_girth": ..,
/// "waist_girth": .., "hip_girth": .., "arm_length": .., "leg_length": ..} (metres;
/// optionally nested under "parameters"). Throws InvalidInput naming a missing or non-numeric key.
ParameterVector read_parameters_json(const std::filesystem::path& path);

}  // namespace tryon::reshape
