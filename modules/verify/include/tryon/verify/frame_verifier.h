#pragma once
// The verifier: for one frame (body B, garment G), an exact decision whether
// any point of G is inside B, with the evidence. QA decisions rest on it, so
// it never answers `Clean` for a frame that is not.
//
// The proof (issue 10): if no garment face meets B's surface and, in every
// connected component of G, one vertex is outside B, then no point of G is
// inside B (a component is connected; to have points inside and outside it
// would have to cross the surface). So a clean frame costs one broad-phase
// intersection search plus one exact inside test per garment component.
// With contact allowed, a touching pair is tolerated only if the garment face
// lies on the closed outer side of the body face's plane and meets no edge of
// that face: near the relative interior of a body face the inside is the open
// inner half-space, so such a contact cannot lead inside; contacts at body
// edges or vertices are counted as violations (conservative).
#include "tryon/core/mesh.h"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace tryon::verify {

enum class FrameStatus {
  Clean,        ///< proven: no garment point inside the body (and clearance >= threshold)
  Penetrating,  ///< intersecting (or, without allowed contact, touching) face pairs or vertices, or vertices inside
  TooClose,     ///< no penetration, but a garment vertex is closer than the threshold
  Undecided,    ///< the proof could not be made (body not closed, NaN, ...): see reason
};

const char* to_string(FrameStatus s);

struct VerifyOptions {
  /// Tolerate touching (see above); otherwise any shared point is a violation.
  bool allow_contact = false;
  /// Metres; > 0 turns "closer than this" into a violation (status TooClose).
  double clearance_threshold = 0.0;
  /// Compute clearance statistics (approximate distances, Embree point queries).
  bool compute_clearance = true;
  /// Keep every garment vertex's distance in the report.
  bool per_vertex_distances = false;
  /// Check the body for self-intersections (exact, O(n log n)); in a sequence
  /// only on the first frame unless `body_self_intersections_every_frame`.
  bool check_body_self_intersections = true;
  bool body_self_intersections_every_frame = false;
  /// Undecided ("units?") for a frame whose garment and body sizes differ by
  /// the factor of a unit mistake (verify/garment_scale.h): a garment in
  /// centimetres on a body in metres is never clean. Off only for synthetic
  /// geometry (a single tiny triangle near a surface is a fair question).
  bool require_same_units = true;
};

struct InsideVertex {
  int vertex = -1;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double depth = 0;  ///< distance to the body surface, metres (approximate)
  int winding_number = 0;
};

struct ClearanceStats {
  bool is_computed = false;
  double min = 0, p01 = 0, mean = 0;  ///< garment-vertex-to-body distances, metres (approximate)
  int argmin_vertex = -1;
  std::vector<double> per_vertex;  ///< filled on request
};

struct FrameReport {
  FrameStatus status = FrameStatus::Undecided;
  std::string reason;  ///< why Undecided, empty otherwise

  // Body validity.
  bool body_closed = false, body_manifold = false, body_oriented = false, body_outward = false;
  bool body_self_intersections_checked = false;
  int body_self_intersecting_pairs = 0;
  /// "winding number (nonzero rule)": always the rule used; the report says
  /// when the body self-intersects, where parity would differ.
  std::string inside_rule = "winding number (nonzero rule)";

  /// Pairs (garment face, body face) sharing a point, sorted; with contact
  /// allowed, only those that are not tolerated contacts.
  std::vector<std::array<int, 2>> intersecting_pairs;
  /// Centroid of the garment face of each pair (same order), metres.
  std::vector<Eigen::Vector3d> pair_positions;
  int tolerated_contacts = 0;
  /// Garment vertices strictly inside the body, by increasing index. Complete
  /// whenever the status is Penetrating.
  std::vector<InsideVertex> inside_vertices;
  /// Garment vertices exactly on the body surface, found when every vertex is
  /// classified (touching: a violation unless contact is allowed).
  std::vector<int> touching_vertices;
  int garment_components = 0;
  /// Whether every garment vertex was classified (true on penetrating frames),
  /// or only one per component (the proof's shortcut on clean frames).
  bool all_vertices_classified = false;
  std::vector<int> too_close_vertices;  ///< closer than the threshold, by index
  ClearanceStats clearance;

  struct Timings {
    double body_check_ms = 0, pairs_ms = 0, inside_ms = 0, clearance_ms = 0, total_ms = 0;
  } timings;
};

/// Verifies frames of one body and one garment whose topology (faces) stays
/// fixed: the body's topology is validated and the garment's components are
/// found once, at construction; each frame passes new vertex positions.
/// What it carries from call to call (face hierarchies and an Embree scene
/// refitted to each frame, each garment vertex's nearest body face of the
/// last frame, and after a call on the same body positions the pairs and
/// distances away from the garment vertices that moved) makes calls
/// faster and changes no answer: every report is a fresh verifier's.
class SequenceVerifier {
 public:
  /// @pre body and garment pass check_mesh (else InvalidInput)
  SequenceVerifier(const TriangleMesh& body, const TriangleMesh& garment, const VerifyOptions& options = {});
  ~SequenceVerifier();
  SequenceVerifier(const SequenceVerifier&) = delete;
  SequenceVerifier& operator=(const SequenceVerifier&) = delete;

  /// One frame. A vertex count that differs from the construction meshes,
  /// non-finite coordinates or an invalid body give Undecided with the reason.
  FrameReport verify(const MatrixX3dR& V_body, const MatrixX3dR& V_garment);

  /// The garment component of each garment vertex.
  const std::vector<int>& garment_component_of_vertex() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The violations a report lists (intersecting pairs, inside, touching and
/// too-close vertices), to rank states of one frame against each other; an
/// Undecided report ranks after every decided one (a quarter of the largest
/// long long, so that a few can be added).
long long violation_count(const FrameReport& report);

/// The garment vertices at a report's violations: inside, touching, too
/// close, and the corners of the garment faces (of `garment_F`) crossing
/// the body; sorted, each once.
std::vector<int> violation_vertices(const FrameReport& report, const MatrixX3iR& garment_F);

/// One-shot form: one frame, everything built for it.
FrameReport verify_frame(const TriangleMesh& body, const TriangleMesh& garment, const VerifyOptions& options = {});

}  // namespace tryon::verify
