#pragma once
// The face pairs of a mesh that cross at its current positions but did not
// at reference positions (the crossings a correction made in a mesh that
// may cross itself anyway: a garment with its folds), kept exact while
// vertices move. Only a face using a vertex that has left its reference
// position can have gained or lost a pair, so only the pairs of those faces
// (the domain) are tracked, at both positions; the domain grows as
// vertices move (self_intersecting_face_pairs with those faces as queries).
#include "tryon/core/mesh.h"
#include "tryon/validate/intersections.h"

#include <array>
#include <vector>

namespace tryon::validate {

/// The pairs of `now` that `reference` does not have (both sorted): the
/// crossings made, when both are complete lists.
std::vector<std::array<int, 2>> made_crossings(const std::vector<std::array<int, 2>>& now,
                                               const std::vector<std::array<int, 2>>& reference);

class CrossingsMade {
 public:
  using Pairs = std::vector<std::array<int, 2>>;

  /// Every crossing known beforehand: `now` all the self-intersecting pairs
  /// of the current positions, `reference` all those of the reference ones
  /// (both sorted, as self_intersecting_face_pairs gives them); the domain
  /// is every face.
  CrossingsMade(Pairs now, Pairs reference, int num_faces);

  /// Only the positions (faces F of `topology`): the pairs of the faces using
  /// a vertex where V differs from V_reference are found at both. `topology`
  /// must outlive this object (faces joining the domain later are tested at
  /// the reference positions with it). Throws InvalidInput when the
  /// positions do not fit the faces or one is not finite.
  CrossingsMade(const MatrixX3iR& F, const SelfIntersectionTopology& topology, const MatrixX3dR& V_reference,
                const MatrixX3dR& V);

  /// After the vertices flagged in `moved` changed position; `mesh` holds
  /// the current positions (its faces those given at construction).
  void update(const TriangleMesh& mesh, const SelfIntersectionTopology& topology, const std::vector<char>& moved);

  /// The pairs that cross now and did not at the reference, sorted.
  Pairs made() const { return made_crossings(now_, reference_); }
  std::size_t made_count() const { return made().size(); }
  /// The pairs of the domain that cross now (every crossing pair when
  /// constructed from both lists), sorted.
  const Pairs& now() const { return now_; }

 private:
  void grow_domain(const std::vector<int>& faces);

  Pairs now_, reference_;
  std::vector<char> in_domain_;  // per face
  // Reference positions, to find the reference pairs of faces entering the
  // domain (empty when every face is in it).
  TriangleMesh reference_mesh_;
  const SelfIntersectionTopology* topology_ = nullptr;
};

}  // namespace tryon::validate
