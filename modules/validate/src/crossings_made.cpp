#include "tryon/validate/crossings_made.h"

#include "tryon/core/errors.h"

#include <algorithm>
#include <iterator>
#include <string>

namespace tryon::validate {

namespace {

using Pairs = CrossingsMade::Pairs;

Pairs merged(const Pairs& a, const Pairs& b) {
  Pairs out;
  std::merge(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<int> faces_using(const MatrixX3iR& F, const std::vector<char>& vertex_flag) {
  std::vector<int> faces;
  for (int f = 0; f < F.rows(); ++f)
    if (vertex_flag[F(f, 0)] || vertex_flag[F(f, 1)] || vertex_flag[F(f, 2)]) faces.push_back(f);
  return faces;
}

}  // namespace

Pairs made_crossings(const Pairs& now, const Pairs& reference) {
  Pairs made;
  std::set_difference(now.begin(), now.end(), reference.begin(), reference.end(), std::back_inserter(made));
  return made;
}

CrossingsMade::CrossingsMade(Pairs now, Pairs reference, int num_faces)
    : now_(std::move(now)), reference_(std::move(reference)), in_domain_(static_cast<std::size_t>(num_faces), 1) {}

CrossingsMade::CrossingsMade(const MatrixX3iR& F, const SelfIntersectionTopology& topology,
                             const MatrixX3dR& V_reference, const MatrixX3dR& V)
    : in_domain_(static_cast<std::size_t>(F.rows()), 0), topology_(&topology) {
  if (V_reference.rows() != V.rows())
    throw InvalidInput("crossings made: " + std::to_string(V_reference.rows()) + " and " + std::to_string(V.rows()) +
                       " vertices");
  if (!V_reference.allFinite() || !V.allFinite())
    throw InvalidInput("crossings made: a position is not a finite number");
  reference_mesh_.F = F;
  reference_mesh_.V = V_reference;
  std::vector<char> differs(static_cast<std::size_t>(V.rows()), 0);
  for (int v = 0; v < V.rows(); ++v) differs[v] = V.row(v) != V_reference.row(v);
  const std::vector<int> faces = faces_using(F, differs);
  if (faces.empty()) return;
  grow_domain(faces);
  TriangleMesh mesh;
  mesh.F = F;
  mesh.V = V;
  now_ = self_intersecting_face_pairs(mesh, topology, faces);
}

void CrossingsMade::grow_domain(const std::vector<int>& faces) {
  std::vector<int> fresh;
  for (int f : faces)
    if (!in_domain_[f]) {
      in_domain_[f] = 1;
      fresh.push_back(f);
    }
  if (fresh.empty()) return;
  // Every face is in the domain when constructed from both lists, so only
  // the second form gets here, with the reference positions at hand.
  reference_ = merged(reference_, self_intersecting_face_pairs(reference_mesh_, *topology_, fresh));
}

void CrossingsMade::update(const TriangleMesh& mesh, const SelfIntersectionTopology& topology,
                           const std::vector<char>& moved) {
  if (static_cast<int>(moved.size()) != mesh.num_vertices() || mesh.num_faces() != static_cast<int>(in_domain_.size()))
    throw InvalidInput("crossings made: the update's mesh or flags do not fit the faces given at construction");
  const std::vector<int> faces = faces_using(mesh.F, moved);
  if (faces.empty()) return;
  grow_domain(faces);
  now_ = self_intersecting_face_pairs_after_moving(mesh, topology, now_, moved);
}


}  // namespace tryon::validate
