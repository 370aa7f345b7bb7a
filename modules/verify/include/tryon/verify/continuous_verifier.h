#pragma once
// The continuous-time proof: no garment point touches the body between two
// frames either, every vertex moving linearly from one frame to the next
// (docs/verify.md, "Continuous-time proof").
//
// Why it suffices: if at the interval's start no garment face meets the body
// surface and every garment component is outside (the discrete proof of
// frame_verifier.h), a garment point can only get inside by crossing the
// moving body surface: the winding number of p(t) with respect to B(t) is
// an integer that changes only when p(t) lies on B(t). Two triangles that are
// disjoint at t = 0 and share a point later first touch at a vertex of one on
// the other or at a point of an edge of each (Provot 1997; Bridson, Fedkiw
// and Anderson 2002). So the interval is clean when no garment vertex meets a
// body face, no body vertex meets a garment face and no garment edge meets a
// body edge at any t in [0, 1]: continuous collision queries (ccd.h), which
// never miss a contact.
//
// Broad phase: each face's boxes at the two ends, on a hierarchy per mesh
// refitted every interval (src/face_box_tree.h); nodes, faces and elements
// apart along a coordinate axis at both ends (the same one below) stay apart
// throughout, each point's projection being linear in t; then, per face pair
// left, the same along a face normal at either end. Every test is evaluated
// so that rounding never separates what is not.
#include "tryon/core/mesh.h"
#include "tryon/verify/ccd.h"
#include "tryon/verify/frame_verifier.h"

#include <array>
#include <memory>
#include <optional>
#include <string>

namespace tryon::verify {

enum class IntervalStatus {
  Clean,        ///< proven: no garment point touches the body at any time of the interval
  Penetrating,  ///< a contact (within the tolerance) at a time in [t_lo, t_hi], or the first frame penetrates
  Undecided,    ///< no proof either way (first frame undecided, or a query beyond its budget): see reason
};

const char* to_string(IntervalStatus s);

struct ContinuousOptions {
  CcdOptions ccd;
};

/// The first contact of a penetrating interval. Times are fractions of the
/// interval (0 its first frame, 1 its last).
struct IntervalContact {
  /// "garment vertex-body face", "body vertex-garment face" or "edge-edge".
  std::string kind;
  int garment_vertex = -1, body_face = -1;          ///< garment vertex-body face
  int body_vertex = -1, garment_face = -1;          ///< body vertex-garment face
  std::array<int, 2> garment_edge{-1, -1}, body_edge{-1, -1};  ///< edge-edge (vertex pairs)
  double t_lo = 0, t_hi = 0;   ///< no exact contact before t_lo; within distance_bound at t_hi
  double distance_bound = 0;   ///< metres
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< the garment point at t_hi (approximate)
};

struct IntervalReport {
  IntervalStatus status = IntervalStatus::Undecided;
  std::string reason;  ///< why Penetrating without a contact (its first frame penetrates), or Undecided
  std::optional<IntervalContact> contact;  ///< set exactly when a contact was found in the interval
  long candidate_face_pairs = 0;  ///< face pairs the box tests leave (not apart along a coordinate axis at both ends)
  long separated_face_pairs = 0;  ///< of those, apart along a face normal throughout
  long primitive_queries = 0;     ///< distinct vertex-face and edge-edge queries run
  long contact_queries = 0;       ///< of those, in contact
  long unresolved_queries = 0;    ///< of those, beyond the box budget
  /// Of the queries, those the first inclusion test (the whole parameter
  /// box) did not discard: the narrow phase's candidates before subdivision
  /// (those of them not in contact are its false positives).
  long queries_past_first_box = 0;
  long boxes = 0;                 ///< parameter boxes examined by the queries
  /// No query was needed: the broad phase alone proved the interval clean.
  bool decided_by_broad_phase = false;
  struct Timings {
    double broad_ms = 0, narrow_ms = 0, total_ms = 0;
  } timings;
};

/// Verifies intervals of one body and one garment whose faces stay fixed
/// (their topology is read once, at construction).
class ContinuousVerifier {
 public:
  /// @pre body and garment pass check_mesh (else InvalidInput)
  ContinuousVerifier(const TriangleMesh& body, const TriangleMesh& garment, const ContinuousOptions& options = {});
  ~ContinuousVerifier();
  ContinuousVerifier(const ContinuousVerifier&) = delete;
  ContinuousVerifier& operator=(const ContinuousVerifier&) = delete;

  /// The interval from frame (B0, G0) to frame (B1, G1). `first_frame` is the
  /// discrete verdict of (B0, G0): the proof starts from a clean (or only too
  /// close) frame; a penetrating one makes the interval penetrating at t = 0,
  /// an undecided one undecided. Vertex counts other than the construction's
  /// or non-finite coordinates give Undecided with the reason.
  IntervalReport verify(const MatrixX3dR& B0, const MatrixX3dR& G0, const MatrixX3dR& B1, const MatrixX3dR& G1,
                        FrameStatus first_frame) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tryon::verify
