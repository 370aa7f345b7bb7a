#pragma once
// Garment refitting: a garment made for a template body, fitted to a
// reshaped body of the same topology with no penetration, same faces and
// (as far as the new shape allows) the same ease allowance.
//
// The method (paper, section 3.3, "global adjustment, then fine tuning";
// docs/refit.md):
//  1. Global adjustment. The garment is bound to the template body by
//     coat-to-mesh binding (bind::bind_garment_to_body, the paper's
//     equation 1) and the binding is evaluated on the reshaped body: every
//     garment vertex follows its body triangles at its template offset from
//     the skin (the ease allowance; equation 1's sqrt(A / A0) factor, which
//     animation keeps, only with RefitOptions::scale_offsets_with_area).
//  1b. Crossings of the garment with itself that the global adjustment
//     made are repaired locally: its displacement is smoothed over the
//     crossing faces and rings around them, wider each attempt, each checked exactly.
//  2. Case one, garment vertices inside the body: candidates from Embree ray
//     casts (parity of the hits along several fixed directions; a vertex is a
//     candidate if any ray says odd), confirmed by the exact winding-number
//     test (verify::PointInMeshClassifier), then moved out along the body's
//     smooth normal at their closest surface point to their template ease
//     (at least the minimum clearance). Vertices outside but closer than the
//     minimum clearance are moved the same way.
//  3. Case two, body vertices inside the garment (a bump through a panel
//     while no garment vertex is inside): each body vertex's nearest garment
//     point is found with an AABB tree over the garment
//     (spatial::make_nearest_triangles); a body vertex on the outer side of
//     the garment there (or closer than the clearance to it) pushes that
//     garment face out along the body normal.
//  4. The moved region is smoothed: Laplacian (umbrella) smoothing of the
//     displacement field over a few rings around the moved vertices, pushed
//     vertices held at their displacement, boundary loops and seams fixed, so
//     the push leaves no kink and the garment keeps its own folds.
//  4c. With check_self_intersections, the round's move is checked exactly
//     and incrementally for garment self-intersections it would create; the
//     smoothing, then the spread, of unpushed vertices in such pairs is undone.
//  Steps 2-4 repeat until the verifier (verify::SequenceVerifier) proves the
//  rest pose clean (no intersecting face pair, no vertex inside, every
//  vertex at least the minimum clearance away) or the iteration limit is
//  reached; then the result says what is left (it never claims clean). The
//  body is never changed (no skin is hidden or moved).
#include "tryon/bind/garment_binding.h"
#include "tryon/core/mesh.h"
#include "tryon/verify/frame_verifier.h"

#include <array>
#include <string>
#include <vector>

namespace tryon::refit {

struct RefitOptions {
  /// Every garment vertex ends at least this far from the body (metres,
  /// approximate distance as the verifier measures it); > 0.
  double min_clearance = 0.002;
  /// Rounds of (case one, case two, smoothing, verification) at most; >= 1.
  int max_iterations = 12;
  /// Pushed vertices go this much beyond their target (fraction of the
  /// minimum clearance), so float rounding of the distance queries cannot
  /// leave them a hair short of it. [0, 1].
  double target_margin = 0.25;
  /// Global adjustment: whether the binding's normal offsets are scaled by
  /// sqrt(A / A0) of their body triangles (coat-to-mesh's equation 1 as
  /// bind::apply_binding evaluates it for animation). Default false: the
  /// offset d is kept, so each garment vertex keeps its absolute ease
  /// allowance (a tight garment stays tight, a loose one loose; on a body
  /// 1.44 times taller the scaled offsets grow by about 40%, docs/refit.md).
  bool scale_offsets_with_area = false;
  /// Binding used for the global adjustment (m, distance range, backend).
  /// A garment with no vertex within binding.max_distance of the template
  /// body is refused.
  bind::BindOptions binding;
  /// Embree rays per vertex for the case-one candidates (fixed directions), [1, 8].
  int rays = 3;
  /// Case two looks for the garment within this distance of each body
  /// vertex (metres, > 0); a bump deeper than this is caught by case one or
  /// by the verifier's face pairs.
  double case_two_radius = 0.02;
  /// The push spreads to the region around a pushed vertex (every layer
  /// above it moves with it): a kernel of this radius across the push
  /// direction and spread_normal (at least twice the push) along it, metres.
  double spread_tangential = 0.012;
  double spread_normal = 0.03;
  /// Smoothing of the displacement: how many rings of neighbours around the
  /// pushed vertices move with them (0: no smoothing), Jacobi steps, and the
  /// step weight lambda in (0, 1].
  int smoothing_rings = 2;
  int smoothing_steps = 4;
  double smoothing_lambda = 0.5;
  /// Exact garment self-intersection test before and after (O(n log n));
  /// the result lists the pairs the refit introduced.
  bool check_self_intersections = true;
  /// Once clean against the body, rounds spent undoing garment
  /// self-intersections the refit introduced (the best clean state is kept).
  int max_self_intersection_rounds = 8;
  /// Once clean, passes of moving apart each pair of garment faces the refit
  /// made cross, along the axis that separated them in the input (before the
  /// rounds above; docs/refit.md, "Undoing crossings"); 0: none. >= 0.
  int untangle_passes = 24;
  /// Attempts of the local repair of crossings made by the global adjustment
  /// (smoothing of its displacement over the crossing faces and rings around
  /// them, wider each attempt, checked exactly); 0: no repair. >= 0.
  int global_repair_attempts = 12;
  /// Wall-clock limit in seconds (0: none, the default). When spent the
  /// refit stops at the next round and returns its best state, saying so
  /// (RefitResult::stop_reason, budget_reached). The stops that bound the
  /// work whatever the machine (divergence, the iteration limits, the
  /// guard's passes) are deterministic; this one is not, so it is off unless
  /// asked for.
  double time_budget_s = 0;
  /// An opening (boundary loop) whose length after the refit differs from its
  /// length after the global adjustment by more than this fraction makes the
  /// result worse than its input (RefitResult::worse_than_input). In [0, 1].
  double opening_tolerance = 0.02;
};

/// Throws InvalidInput naming the first option out of range.
void check_refit_options(const RefitOptions& options);

/// Throws InvalidInput unless `body` is a reshaped copy of `template_body`:
/// the same vertex and face counts (naming both, as for a proxy mesh) and the
/// same faces (naming the first that differs). The names label the meshes in
/// the message. refit_garment checks this first; callers may check it before
/// other expensive work.
void check_refit_bodies(const TriangleMesh& template_body, const TriangleMesh& body,
                        const std::string& template_name = "the template body", const std::string& body_name = "body");

/// Ease statistics of one region of the garment (metres). Ease is the
/// signed distance of a garment vertex to the body (negative inside):
/// template ease against the template body, fitted ease against the body.
struct EaseRegionStats {
  std::string name;  ///< e.g. "all", "tight", "shirt/loose"
  int vertices = 0;
  double template_median = 0, fitted_median = 0;
  double change_median = 0;      ///< median of (fitted - template)
  double abs_change_median = 0;  ///< median of |fitted - template|
  double abs_change_p95 = 0, abs_change_max = 0;
  /// Fraction of the region's vertices whose fitted ease falls in the same
  /// ease class as their template ease ("tight stays tight").
  double same_class_fraction = 0;
};

/// The ease classes the regions are split by (template ease, metres):
/// "inside" (< 0, the template garment penetrates), "tight" [0, 5 mm),
/// "fitted" [5 mm, 20 mm), "loose" >= 20 mm.
const char* ease_class_name(double ease);

struct RefitIteration {
  int case_one_candidates = 0;  ///< ray-cast candidates tested exactly
  int case_one_inside = 0;      ///< confirmed inside by the exact test
  int too_close = 0;            ///< outside but nearer than the minimum clearance
  int case_two_body_vertices = 0;  ///< body vertices on the wrong side of the garment
  int pushed_vertices = 0;      ///< garment vertices given a displacement this round
  int smoothed_vertices = 0;    ///< moved by the smoothing only
  int boosted_vertices = 0;     ///< corners of faces the verifier still found crossing
  int self_intersection_pairs = 0;  ///< garment face pairs this refit made cross, being undone
  int guarded_vertices = 0;  ///< moves reverted (smoothing, then spread) because they would make the garment cross itself
  int guard_passes_cut = 0;  ///< 1 when the guard stopped at its pass limit or the time budget with crossings left (counted as introduced)
  // The verifier's verdict after this round.
  verify::FrameStatus status = verify::FrameStatus::Undecided;
  int intersecting_pairs = 0, inside_vertices = 0, too_close_vertices = 0;
  double min_clearance = 0;  ///< metres, approximate
};

struct RefitTimings {
  double checks_ms = 0, template_ease_ms = 0, bind_ms = 0, global_ms = 0, setup_ms = 0;
  double case_one_ms = 0, case_two_ms = 0, smoothing_ms = 0, verify_ms = 0;
  double self_intersection_ms = 0, ease_ms = 0, total_ms = 0;
};

struct RefitResult {
  /// The refitted garment: the input's faces, groups and vertex count.
  TriangleMesh garment;
  /// Proven by the verifier: Clean with the minimum clearance as threshold.
  bool is_clean = false;
  /// Why the refit stopped, in words: "clean", the iteration limit, a
  /// divergence (with what grew), the time budget.
  std::string stop_reason;
  bool diverged = false, budget_reached = false;
  /// The round whose positions are returned (0: the global adjustment): the
  /// best clean one, or, not clean, the one with the fewest violations.
  int kept_round = 0;
  /// Exact self-intersecting face pairs of the body itself (where its parts
  /// press into each other, e.g. the thighs of a heavy body): a garment
  /// between two such parts cannot be outside both, so these pairs explain
  /// a refit that cannot be made clean there.
  int body_self_intersections = 0;
  /// The final verdict (complete lists when not clean).
  verify::FrameReport verdict;
  /// Rounds: clean, those up to the returned clean state; not clean, every
  /// round run (kept_round names the one returned).
  int iterations = 0;
  std::vector<RefitIteration> rounds;

  /// Garment vertices inside the template body as given (exact), inside the
  /// body after the global adjustment (exact), and after the refit.
  int inside_template = 0, inside_after_global = 0, inside_after = 0;
  /// Distinct garment vertices moved by each step over all rounds.
  int moved_case_one = 0, moved_case_two = 0, moved_by_spread = 0, moved_by_smoothing = 0, moved_by_boost = 0;

  /// Garment self-intersections (exact), before (the input) and after, and
  /// the pairs present after but not before; -1 when not checked.
  int self_intersections_before = -1, self_intersections_after = -1;
  /// After the global adjustment alone (the binding moves loose folds too).
  int self_intersections_after_global = -1;
  /// After the local repair of those (-1 when none was needed) and its attempts.
  int self_intersections_after_repair = -1, global_repair_attempts = 0;
  std::vector<std::array<int, 2>> introduced_self_intersections;
  /// The separating-axis moves of crossings the refit made (untangle_passes):
  /// how often they ran (on clean states with such crossings), their
  /// passes, how often moved vertices went back around a violation the
  /// verifier found, how many runs' results were kept, the crossings made
  /// by the refit at the runs' starts and after them (summed over the runs;
  /// a run not judged clean with fewer ends where it began), and the
  /// distinct vertices moved by kept runs.
  /// `second_way_run`: crossings made by the refit remained after the first
  /// way (every gain kept between rounds), so the refit ran again keeping
  /// only complete untanglings between rounds; `second_way_kept`: that
  /// result is the one returned (these counts are its own; timings.total_ms
  /// is both ways' time).
  struct Untangling {
    int runs = 0, passes = 0, reverts = 0, kept = 0, pairs_before = 0, pairs_after = 0, moved_vertices = 0;
    bool second_way_run = false, second_way_kept = false;
  } untangling;

  /// Boundary loops (vertex cycles, from validate::analyse_mesh) and the
  /// ratio of each loop's length after the refit to its length after the
  /// global adjustment (1: the opening kept its size).
  int boundary_loops = 0;
  double boundary_length_ratio_min = 1, boundary_length_ratio_max = 1;
  /// Each opening: its vertex count, length after the global adjustment and
  /// after the refit (metres), their ratio, the loop's centroid after the refit,
  /// and how many of its vertices were inside the body after the global adjustment.
  struct Opening {
    int vertices = 0, inside_after_global = 0;
    double length_global = 0, length_after = 0, ratio = 1;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  };
  std::vector<Opening> openings;
  /// Why the result is worse than its input, in words; empty when it is not:
  /// more garment self-intersections than the input, an opening stretched or
  /// shrunk beyond RefitOptions::opening_tolerance (or without a length after
  /// the global adjustment), except an opening that grew and had vertices
  /// inside the body after the global adjustment: it had to grow to clear the
  /// skin, and is listed in openings_grown_to_clear_skin instead (MakeHuman's
  /// garments place sleeves and collars inside the skin). Set whether clean or not.
  std::vector<std::string> worse_than_input;
  std::vector<std::string> openings_grown_to_clear_skin;

  /// Per garment vertex: template ease, fitted ease (metres, signed).
  std::vector<double> template_ease, fitted_ease;
  /// "all", then each ease class, then (garment with face groups) each
  /// group and each group/class pair.
  std::vector<EaseRegionStats> ease_regions;

  bind::BindReport bind_report;
  RefitTimings timings;
};

/// Refits `garment` from `template_body` to `body`.
/// @param template_body the body the garment was made for: closed, oriented
///        outward, metres (any unit, consistently)
/// @param body the reshaped body: the template's vertex count and faces
/// @param garment #V by 3 positions fitted to the template body (it may
///        already penetrate it: those vertices are resolved too), any faces
/// @pre template_body closed (else TopologyError), body of the same topology
///      (else InvalidInput), at least one garment vertex within
///      options.binding.max_distance of the template (else InvalidInput),
///      every mesh passes check_mesh (else InvalidInput)
/// Deterministic for any thread count (parallel loops write per-vertex slots).
RefitResult refit_garment(const TriangleMesh& template_body, const TriangleMesh& body, const TriangleMesh& garment,
                          const RefitOptions& options = {});

}  // namespace tryon::refit
