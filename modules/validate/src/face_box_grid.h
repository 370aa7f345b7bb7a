#pragma once
// Face boxes of one mesh on the core box grid (core/box_grid.h): the broad
// phase of the exact face-face tests.
#include "tryon/core/box_grid.h"
#include "tryon/core/mesh.h"

#include <vector>

namespace tryon::validate::internal {

using FaceBox = Box3;
using tryon::boxes_overlap;
using tryon::face_box;

class FaceBoxGrid {
 public:
  /// Registers every face of `mesh`.
  explicit FaceBoxGrid(const TriangleMesh& mesh) {
    std::vector<int> all(static_cast<std::size_t>(mesh.num_faces()));
    for (int f = 0; f < mesh.num_faces(); ++f) all[f] = f;
    build(mesh, all);
  }
  /// Registers only `faces` (distinct indices of `mesh`'s faces); overlapping
  /// reports those indices.
  FaceBoxGrid(const TriangleMesh& mesh, const std::vector<int>& faces) { build(mesh, faces); }

  /// Faces whose boxes overlap `query` (closed boxes), sorted, no repeats.
  void overlapping(const FaceBox& query, std::vector<int>& out) const { grid_.overlapping(query, out); }

 private:
  void build(const TriangleMesh& mesh, const std::vector<int>& ids) {
    std::vector<Box3> boxes(ids.size());
    for (std::size_t i = 0; i < ids.size(); ++i) boxes[i] = face_box(mesh, ids[i]);
    grid_ = BoxGrid(std::move(boxes), ids);
  }
  BoxGrid grid_;
};

}  // namespace tryon::validate::internal
