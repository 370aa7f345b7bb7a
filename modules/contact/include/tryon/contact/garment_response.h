#pragma once
// Garment contact response (issue 18, parts 2 and 3): after coat-to-mesh
// deformation (which follows the skin and does not collide), every garment
// vertex the verifier finds inside the body, touching it, closer than the
// threshold, or at a corner of a garment face crossing the body is pushed
// out, and the frame is verified again, exactly, until proven clean or the
// round limit is reached. Nothing is called clean without the proof: the
// result carries the verifier's own report of the positions returned.
//
// One round (the fine tuning of refit, docs/refit.md, on a posed frame):
//  - an inside vertex goes to its closest body point plus `clearance` along
//    the body's smooth normal there (the exact winding number said inside;
//    the direction and distance are approximate, the next verification
//    decides);
//  - an outside vertex that is too close or touching moves away from its
//    closest body point to `clearance`;
//  - a garment face crossing a body face with its corners outside (a body
//    ridge through a coarse panel) moves along the body face's normal n_b
//    until n_b separates the two triangles (separating axis), a further
//    clearance each round;
//  - a pushed vertex in a narrow gap between two parts (the other part's
//    surface within `gap_search` along the normal) goes to the middle of the
//    gap instead: pushed from opposite walls, two neighbours would span the
//    gap diagonally and cut a wall;
//  - from the second round on, what the pushes did not clear is relaxed
//    first (its positions smoothed over a few rings): a garment caught in a
//    crease, e.g. an armpit once the arm has come down, then bridges it;
//  - the displacement falls off smoothly over `smoothing_rings` rings
//    (umbrella smoothing with the pushed vertices held), so the garment
//    keeps its folds and shows no kink;
//  - no vertex ends more than `correction_limit` from where coat-to-mesh put
//    it: a frame that would need more is reported unresolved, not shredded.
//
// Temporal coherence: the correction (returned positions minus the
// deformed garment, without the untangling) is carried to the next frame
// scaled by `decay`, so the garment does not snap back and forth; a carried
// correction below `forget_below` is dropped. A carried correction is
// verified like any other position: where the uncorrected frame is clean
// and the carried one cannot be made so, the uncorrected one is returned.
#include "tryon/core/mesh.h"
#include "tryon/core/embree_scene.h"
#include "tryon/validate/intersections.h"
#include "tryon/validate/untangle.h"
#include "tryon/verify/frame_verifier.h"

#include <Eigen/Core>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace tryon::contact {

struct GarmentResponseOptions {
  /// Metres a pushed vertex ends outside the body (approximate); > 0.
  double clearance = 0.001;
  /// Push rounds per frame at most (each verified exactly); >= 1.
  int max_rounds = 12;
  /// Falloff of the displacement: rings, Jacobi steps, weight in (0, 1].
  int smoothing_rings = 2;
  int smoothing_steps = 4;
  double smoothing_lambda = 0.5;
  /// From the second round on, the region within relax_rings rings of what
  /// is left is relaxed (umbrella smoothing of positions, relax_steps
  /// steps) before the pushes: a garment caught in a crease bridges it.
  int relax_rings = 3;
  int relax_steps = 8;
  /// A pushed vertex whose closest body point faces another part of the
  /// body within this distance along the normal (metres, >= 0) goes to the
  /// middle of that gap instead: the layers caught between an arm and the
  /// torso then lie on the gap's mid-surface.
  double gap_search = 0.03;
  /// No vertex ends further than this from where coat-to-mesh put it
  /// (metres, > 0): a frame that would need more is reported unresolved
  /// rather than shredded.
  double correction_limit = 0.03;
  /// Fraction of the previous frame's correction carried over, [0, 1).
  double decay = 0.8;
  /// Carried corrections shorter than this are dropped (metres, >= 0).
  double forget_below = 1e-5;
  /// Passes of the untangling (validate/untangle.h) of the garment face
  /// pairs the pushes made cross, once the frame is clean; judged by the
  /// final verifier, kept only when proven clean with fewer crossings
  /// made. 0 turns it off; >= 0.
  int untangle_passes = 24;
};

/// Throws InvalidInput naming the first option out of range.
void check_garment_response_options(const GarmentResponseOptions& options);

struct GarmentResponseResult {
  /// The report of the returned positions: the final verdict (see respond).
  verify::FrameReport report;
  /// Rounds of pushes run on this frame (0: none needed).
  int rounds = 0;
  /// Distinct vertices pushed on this frame; vertices whose correction is
  /// not zero (pushed, carried over or moved by the falloff).
  int pushed_vertices = 0, moved_vertices = 0;
  /// |correction| over the moved vertices, metres.
  double max_correction = 0, mean_correction = 0;
  /// max over vertices of |correction now - correction on the previous frame|.
  double max_correction_change = 0;
  /// Ease change of the moved vertices against the uncorrected garment:
  /// distance to the body after minus before (signed, negative inside),
  /// median and largest, metres.
  double ease_change_median = 0, ease_change_max = 0;
  /// The garment against itself: face pairs that cross at the returned
  /// positions but did not as coat-to-mesh deformed the garment (exact;
  /// validate::self_intersecting_pairs_made over the faces of the moved
  /// vertices). Not a verdict against the body: reported beside it.
  int self_intersections_made = 0;
  /// The untangling of the crossings the pushes made (validate/untangle.h):
  /// whether it ran (a clean frame with crossings made) and was kept, the
  /// crossings made before it, its passes and reverts, the vertices it
  /// moved (when kept).
  struct Untangling {
    bool ran = false, kept = false;
    /// Judged clean, then dropped: the motion from the previous frame
    /// would penetrate with it and does not without it.
    bool dropped_for_motion = false;
    int pairs_before = 0, passes = 0, reverts = 0, moved_vertices = 0;
    int pairs_after = 0;  ///< crossings made at the positions it returned
  } untangling;
  /// The uncorrected garment was returned (no correction, or a carried one
  /// that could not be kept clean).
  bool is_uncorrected = true;
  std::string reason;  ///< why not clean, empty when clean
  double ms = 0;
};

/// Responds, frame after frame, for one garment (its faces fixed).
class GarmentContactResponder {
 public:
  /// @pre garment passes check_mesh (InvalidInput otherwise)
  explicit GarmentContactResponder(const TriangleMesh& garment, const GarmentResponseOptions& options = {});

  /// One frame. `body`: the posed body (its faces those `verifier` was built
  /// with); `V_deformed`: the garment as coat-to-mesh deformed it;
  /// `deformed_report`: a verifier's report of (body.V, V_deformed). Both
  /// verifiers are of this body's and garment's faces: `round_verifier`
  /// checks the rounds (it may skip the clearance statistics),
  /// `final_verifier` gives the report of the positions returned (a carried
  /// correction is checked by it first: clean at once, nothing else runs),
  /// except when they are V_deformed itself (is_uncorrected): then the
  /// result's report is `deformed_report`. The verifiers may be the same.
  /// Writes the returned positions into V_out. `motion_is_clean`, when
  /// given, says whether the motion from the previous frame to garment
  /// positions is proven clean (the continuous proof): an untangling that
  /// would make it penetrate where the positions before the untangling do
  /// not is dropped.
  /// Deterministic for any thread count.
  GarmentResponseResult respond(const TriangleMesh& body, const MatrixX3dR& V_deformed,
                                const verify::FrameReport& deformed_report, verify::SequenceVerifier& round_verifier,
                                verify::SequenceVerifier& final_verifier, MatrixX3dR& V_out,
                                const std::function<bool(const MatrixX3dR&)>& motion_is_clean = {});

  /// Forgets the carried correction (a jump in the motion).
  void reset();

  /// What one frame leaves to the next: the correction carried over (the
  /// pushes' only: an untangling is the frame's own, redone from there on
  /// the next), and the correction returned (what max_correction_change
  /// compares with).
  struct Carried {
    std::vector<Eigen::Vector3d> pushes, returned;
  };

  /// The state carried into the next frame, and setting it back: a frame
  /// responded to again (on a body changed since) starts from the same
  /// carried state as the first time.
  const Carried& carried_correction() const { return carried_; }
  void restore_carried_correction(Carried carried);

 private:
  // Moves apart the crossings made in X (clean, per its report; X_pushed:
  // the same positions, kept by the caller); true when kept, with `report`
  // the final verifier's of the positions kept, else X as it came.
  bool untangle(const TriangleMesh& body, const EmbreeScene& body_scene, const MatrixX3dR& V_deformed,
                verify::SequenceVerifier& final_verifier, const std::function<bool(const MatrixX3dR&)>& motion_is_clean,
                const MatrixX3dR& X_pushed, MatrixX3dR& X, verify::FrameReport& report,
                GarmentResponseResult& r) const;

  TriangleMesh garment_;
  GarmentResponseOptions options_;
  // The body's ray and distance queries, kept from frame to frame and
  // refitted (core's keep_scene_current) while the body's faces stay the same.
  std::unique_ptr<EmbreeScene> body_scene_;
  validate::SelfIntersectionTopology topology_;
  validate::SplitSeams seams_;  // of the rest garment: copies that move as one
  Carried carried_;  // from the previous frame
};

}  // namespace tryon::contact
