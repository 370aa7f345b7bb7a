#pragma once
// The tape measure: the seven semantic parameters of a body, measured on any
// body in a template's topology (vertex i is the same place on every body).
//
// What is measured where comes from a small per-template definition file
// (data/measure/<template>.json, compiled in): landmark vertex indices and
// rules such as "waist = smallest girth between the heights of these two
// landmarks". See docs/reshape.md for the definitions and their pictures.
#include "tryon/body/mannequin.h"
#include "tryon/core/mesh.h"

#include <Eigen/Core>

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tryon::reshape {

/// The seven parameters as a vector, in this order (metres):
/// height, shoulder_width, chest_girth, waist_girth, hip_girth, arm_length, leg_length.
constexpr int kNumParameters = 7;
using ParameterVector = Eigen::Matrix<double, kNumParameters, 1>;

/// "height", "shoulder_width", "chest_girth", "waist_girth", "hip_girth",
/// "arm_length", "leg_length" (the keys of params JSON files and reports).
const std::array<std::string, kNumParameters>& parameter_names();

ParameterVector to_vector(const body::BodyParameters& p);
body::BodyParameters to_parameters(const ParameterVector& v);

/// A horizontal girth: the plane is at a landmark's height ("at"), or the
/// smallest / largest girth between two landmark heights ("min_between",
/// "max_between"). Heights are landmark y plus an offset (metres).
struct GirthRule {
  enum class Kind { At, MinBetween, MaxBetween };
  Kind kind = Kind::At;
  std::string from;          ///< landmark name (the only one for At)
  std::string to;            ///< landmark name (MinBetween / MaxBetween)
  double from_offset = 0;    ///< metres added to the height of `from`
  double to_offset = 0;      ///< metres added to the height of `to`
};

/// A template's measurement definition (data/measure/<name>.json).
struct MeasureDefinition {
  std::string name;         ///< template name, e.g. "makehuman"
  int num_vertices = 0;     ///< vertices of a body in this topology
  int num_faces = 0;        ///< triangles of a body in this topology
  std::map<std::string, int> landmarks;  ///< name -> vertex index
  std::array<std::string, 2> shoulder_points;           ///< shoulder width = distance between these
  std::vector<std::vector<std::string>> arm_paths;      ///< arm length = mean over paths of the polyline length
  std::string crotch;                                   ///< leg length = height of this landmark above the floor
  GirthRule chest, waist, hip;
  /// Per parameter, the factor from what the landmarks give to the value of
  /// the parameter's standard definition (JSON "to_standard", default 1;
  /// only shoulder_width, arm_length and leg_length may have one):
  /// for a template whose landmarks cannot be the standard's (the mannequin
  /// has joints, not an acromion or a radiale), a documented calibration.
  ParameterVector to_standard = ParameterVector::Ones();
  std::string source_json;  ///< the definition text as read (stored in model files)
};

/// Parses a definition; `what` names it in error messages. Throws InvalidInput
/// naming the key that is missing or wrong (unknown landmark, index out of range).
MeasureDefinition parse_measure_definition(std::string_view json_text, const std::string& what);
MeasureDefinition read_measure_definition(const std::filesystem::path& path);

/// The definitions in data/measure/ ("makehuman", "mannequin"). Throws InvalidInput for another name.
MeasureDefinition builtin_measure_definition(const std::string& name);
std::vector<std::string> builtin_measure_definition_names();
/// The built-in definition whose vertex and face counts match, if any.
std::optional<MeasureDefinition> recognise_template(int num_vertices, int num_faces);

/// One girth plane and what it cut.
struct GirthSection {
  double y = 0;          ///< height of the plane, metres
  double girth = 0;      ///< convex-hull perimeter of the torso contour, metres
  int num_loops = 0;     ///< closed contours cut by the plane (torso, arms, hands)
  std::vector<Eigen::Vector2d> torso;  ///< the torso contour (x, z), the loop of largest enclosed area
  std::vector<Eigen::Vector2d> hull;   ///< its convex hull (x, z), counter-clockwise
};

struct BodyMeasurements {
  ParameterVector values = ParameterVector::Zero();  ///< the seven parameters, metres
  double floor_y = 0, top_y = 0;                     ///< min and max y of the body
  GirthSection chest, waist, hip;
  std::map<std::string, Eigen::Vector3d> landmarks;  ///< positions of the definition's landmarks
};

/// Measures bodies of one topology. Build once (edge adjacency of the faces),
/// measure many: the faces at the girth planes' heights are bucketed by height
/// once per body, then 63 plane cuts (MakeHuman's rules) each visit their
/// bucket only (~1 ms CPU for 27k triangles; the three girth searches, and the
/// samples of each, run in parallel, with the same values on any thread count).
///
/// Definitions: height = max y - min y; shoulder width = |a - b| of the two
/// shoulder points; arm length = mean over the arm paths of the polyline
/// length (shoulder point to wrist); leg length (inseam) = y(crotch) - min y;
/// those three times the definition's to_standard factors;
/// a girth = perimeter of the convex hull of the torso's cross-section (the
/// closed contour of largest enclosed area in the plane: the arms and hands cut
/// by the same plane are other contours and are excluded); a min/max rule
/// samples 17 heights (both ends included) between its two landmark heights
/// and refines the best by golden-section search (12 steps).
class BodyMeasurer {
 public:
  /// @pre F is a closed 2-manifold (every edge has two faces), F.rows() and the
  /// landmark indices match the definition. Throws InvalidInput otherwise.
  BodyMeasurer(MeasureDefinition definition, const MatrixX3iR& F);

  /// V: #V by 3, metres, y up, the body standing (upright along y), in the
  /// definition's topology. Throws InvalidInput if #V differs or a value is not finite.
  BodyMeasurements measure(const MatrixX3dR& V) const;
  ParameterVector measure_values(const MatrixX3dR& V) const { return measure(V).values; }

  /// The cross-section by the plane y = `y` (a vertex on the plane counts as above).
  GirthSection section(const MatrixX3dR& V, double y) const;

  /// Faces bucketed by height for one V (each section then visits only the
  /// faces of its bucket: every face a plane crosses is in the plane's bucket).
  /// Read-only once built: sections of one V may run in parallel.
  struct FaceBuckets {
    double y_lo = 0, y_hi = -1;     ///< the heights covered (a plane outside them is not cut)
    double y0 = 0, inv_step = 0;
    std::vector<int> start, faces;  ///< CSR: bucket b holds faces[start[b] .. start[b+1]), ascending
  };
  /// All of the body's heights.
  FaceBuckets bucket_faces(const MatrixX3dR& V) const;
  /// Only the faces that reach heights [y_lo, y_hi] (measure() buckets the girth planes' heights).
  FaceBuckets bucket_faces(const MatrixX3dR& V, double y_lo, double y_hi) const;
  GirthSection section(const MatrixX3dR& V, const FaceBuckets& buckets, double y) const;

  const MeasureDefinition& definition() const { return definition_; }
  const MatrixX3iR& faces() const { return F_; }

 private:
  MeasureDefinition definition_;
  MatrixX3iR F_;
  /// face_edges_(f, k): the edge from corner k to corner k+1 of face f.
  MatrixX3iR face_edges_;
  std::vector<std::array<int, 2>> edge_vertices_, edge_faces_;
};

/// One-shot: measures `body` with `definition`.
BodyMeasurements measure_body(const TriangleMesh& body, const MeasureDefinition& definition);

/// An SVG picture of the definition on `body`: front and side views (the
/// body's silhouette edges, the three girth planes, the landmarks and the
/// arm and shoulder lines) and the three cross-sections seen from above with
/// the torso contour and its convex hull. For docs/img/.
std::string measurement_svg(const TriangleMesh& body, const BodyMeasurements& m, const std::string& title);

}  // namespace tryon::reshape
