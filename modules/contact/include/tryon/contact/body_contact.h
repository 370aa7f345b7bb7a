#pragma once
// Body self-contact (issue 18, part 1): where skinning drives two parts of
// the posed body into each other (an arm hanging against the torso, the
// thighs, a forearm against its upper arm at deep flexion), both sides are
// pushed back to a shared contact surface and the posed body is then proven
// free of self-intersection by the exact test (validate/intersections.h).
//
// The method, after Vaillant et al. 2013 ("Implicit Skinning: Real-Time
// Skin Deformation with Contact Modeling"), whose contact surface is where
// the two parts' fields meet; here on the mesh itself:
//  1. The exact self-intersecting face pairs seed the region; their corners
//     and a few rings around them are the candidates.
//  2. A candidate v with unit normal n is buried in another part when the
//     point v + eps n, just outside its own surface, is inside the body (the
//     exact winding number, verify::PointInMeshClassifier: with the parts
//     overlapping, the nonzero rule counts the other part's volume). The
//     other part's surface lies behind it, at distance d along -n (Embree
//     ray, the first face facing it): signed gap s = -d. A candidate not
//     buried sees the other part in front of it, within the gap, at s >= 0.
//  3. In one dimension, parts A (surface a, normal +x) and B (surface b,
//     normal -x) overlap by a - b; the contact surface is the midplane
//     (a + b) / 2, and with a gap g left between them (room for the garment
//     layers that lie there) each side moves back by (g - s) / 2 along its
//     own normal. Each candidate does so.
//  4. The displacement falls off smoothly over `falloff_rings` rings
//     (umbrella smoothing, the pushed vertices held): no kink beyond the
//     contact. The volume change is reported (the contact flattens both
//     sides; no bulge is added).
//  5. The exact test is run again, on the faces that moved; when a round
//     did not lower the count, the pairs it created are undone where they
//     were made (their faces' vertices go back). Rounds repeat on what is left, and the state with the fewest
//     pairs is returned.
//  6. Pairs left where skinning creased one part's skin into itself (a
//     fold: no vertex is buried in another part) are relaxed: umbrella
//     smoothing of the positions around them, kept only when the exact count
//     falls.
// A body proven free (`is_proven_free`) has no self-intersecting face pair
// at all, exactly; otherwise the pairs left are listed: never a guess.
#include "tryon/core/mesh.h"
#include "tryon/validate/intersections.h"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace tryon {
class EmbreeScene;
}
namespace tryon::verify {
class PointInMeshClassifier;
}

namespace tryon::contact {

struct BodyContactOptions {
  /// Metres left between two parts in contact after the resolution (room
  /// for the garment layers caught between them); >= 0.
  double gap = 0.01;
  /// Rounds of (candidates, pushes, falloff, exact test) at most; >= 1.
  int max_rounds = 6;
  /// Rings of candidates around the corners of intersecting faces; >= 1.
  int candidate_rings = 3;
  /// Rings of smooth falloff around the pushed vertices, its Jacobi steps
  /// and weight lambda in (0, 1].
  int falloff_rings = 3;
  int falloff_steps = 6;
  double falloff_lambda = 0.5;
  /// How far behind a buried vertex the other part's surface is looked for
  /// (metres, > 0): a push never exceeds half of it.
  double search_distance = 0.04;
};

/// Throws InvalidInput naming the first option out of range.
void check_body_contact_options(const BodyContactOptions& options);

struct BodyContactResult {
  /// Exact self-intersecting face pairs before and after.
  int pairs_before = 0, pairs_after = 0;
  /// The pairs left (sorted), empty when proven free.
  std::vector<std::array<int, 2>> remaining_pairs;
  /// No self-intersecting face pair after (exact).
  bool is_proven_free = false;
  int rounds = 0;
  /// Vertices pushed to the contact surface, and moved at all (with the falloff).
  int contact_vertices = 0, moved_vertices = 0;
  /// Of the moved vertices, metres.
  double max_displacement = 0, mean_displacement = 0;
  int most_displaced_vertex = -1;  ///< where max_displacement is (-1: nothing moved)
  /// (volume after - volume before) / volume before.
  double volume_change = 0;
  std::string reason;  ///< why not proven free, empty otherwise
  double ms = 0;
};

/// Resolves the self-contacts of posed bodies with the faces (topology) of
/// one rest body: the topology and the rest body's own self-intersections
/// are found once.
class BodyContactResolver {
 public:
  /// @pre rest_body passes check_mesh and is closed (InvalidInput otherwise)
  BodyContactResolver(const TriangleMesh& rest_body, const BodyContactOptions& options = {});

  /// The rest body's exact self-intersecting pairs (a bad input for
  /// animation: reported before any frame).
  const std::vector<std::array<int, 2>>& rest_pairs() const { return rest_pairs_; }

  BodyContactResolver(const BodyContactResolver&) = delete;
  BodyContactResolver& operator=(const BodyContactResolver&) = delete;
  BodyContactResolver(BodyContactResolver&&) = delete;
  BodyContactResolver& operator=(BodyContactResolver&&) = delete;
  ~BodyContactResolver();

  /// Moves V (the posed body's positions, the rest body's vertex count) in
  /// place. Deterministic for any thread count. A body without
  /// self-intersections costs one exact test and is left unchanged.
  /// Not thread-safe (one resolver per thread).
  BodyContactResult resolve(MatrixX3dR& V);

  /// Widens the gaps between parts near `near_points` (points on or by the
  /// posed body V, e.g. where a garment caught between an arm and the
  /// torso could not be made clean) to the configured gap: the corners of
  /// the body faces nearest them and `candidate_rings` rings around them
  /// are the candidates of one round of steps 2 to 5, so parts that are
  /// close without intersecting are pushed apart as in a contact. Never
  /// leaves more self-intersecting pairs than V had (V is then unchanged);
  /// `pairs_before` and `pairs_after` count them.
  BodyContactResult widen_gaps(MatrixX3dR& V, const std::vector<Eigen::Vector3d>& near_points);

 private:
  // Takes the posed positions V (the rest body's vertex count, else
  // InvalidInput) into mesh_; their exact self-intersecting pairs.
  std::vector<std::array<int, 2>> load(const MatrixX3dR& V);
  // One round of steps 2 to 5 on `candidates` (and candidate_rings rings
  // around them) of the positions in mesh_: moves mesh_.V, flags the
  // vertices pushed in ever_pushed and counts them in pushed_count, returns
  // the exact pairs after, from `pairs` before.
  std::vector<std::array<int, 2>> push_round(std::vector<int> candidates, const std::vector<std::array<int, 2>>& pairs,
                                             std::vector<char>& ever_pushed, int& pushed_count);
  // Step 6: pairs left after the pushes where skinning creased one part's
  // skin into itself (no vertex buried in another part: a belly folded in a
  // deep crouch) are relaxed: umbrella smoothing of the positions over the
  // pairs' corners and 1, 2, 3 rings around them, the rest held, each
  // attempt kept only when the exact count falls. Returns the pairs after.
  std::vector<std::array<int, 2>> relax_folds(std::vector<std::array<int, 2>> pairs);
  // Moved and contact vertices, displacements and volume change of mesh_.V
  // against V0.
  void summarise(const MatrixX3dR& V0, double volume_before, const std::vector<char>& ever_pushed,
                 BodyContactResult& r) const;
  // The exact pairs after the vertices flagged in `moved` changed, from the
  // pairs before (only the faces using them are tested again).
  std::vector<std::array<int, 2>> pairs_after_moving(const std::vector<std::array<int, 2>>& pairs,
                                                     const std::vector<char>& moved) const;
  // scene_ and inside_ made on the first round and refitted to mesh_'s
  // positions on later ones.
  void keep_queries_current();

  TriangleMesh mesh_;  // the rest faces; positions replaced per call
  BodyContactOptions options_;
  validate::SelfIntersectionTopology topology_;
  std::vector<std::array<int, 2>> rest_pairs_;
  // mesh_'s ray and distance queries and its inside test (the classifier
  // refers to mesh_: the resolver is neither copied nor moved).
  std::unique_ptr<EmbreeScene> scene_;
  std::unique_ptr<verify::PointInMeshClassifier> inside_;
};

}  // namespace tryon::contact
