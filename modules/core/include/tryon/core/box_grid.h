#pragma once
// Broad phase for box-box questions: a uniform grid over a set of closed
// axis-aligned boxes (compressed rows: cell -> box ids). Used for the exact
// face-face tests (validate; the continuous-time proof's broad phase, which
// used it too, has box trees of its own: verify/src/face_box_tree.h).
// CGAL's box_intersection_d took 40+ ms for 17k x 27k boxes on this
// machine; this grid answers the same question in a few ms and parallelises
// over queries.
//
// Soundness: a box [lo, hi] is registered in cells cell(lo) .. cell(hi) per
// axis, with cell(x) = floor((x - origin) / h) evaluated in doubles. That map
// is monotone in x, so two closed boxes that overlap get overlapping cell
// ranges, and share a cell: no overlapping pair is ever missed. The final box
// test compares the boxes' own doubles (exact).
#include "tryon/core/mesh.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <vector>

namespace tryon {

/// A closed axis-aligned box.
struct Box3 {
  Eigen::Array3d lo, hi;
};

inline bool boxes_overlap(const Box3& a, const Box3& b) { return (a.lo <= b.hi).all() && (b.lo <= a.hi).all(); }

/// The smallest box holding both.
inline Box3 box_union(const Box3& a, const Box3& b) { return {a.lo.min(b.lo), a.hi.max(b.hi)}; }

/// The box of face f's three corners (exact: the corners' own doubles).
inline Box3 face_box(const TriangleMesh& m, int f) {
  const Eigen::Array3d a = m.V.row(m.F(f, 0)).transpose().array(), b = m.V.row(m.F(f, 1)).transpose().array(),
                       c = m.V.row(m.F(f, 2)).transpose().array();
  return {a.min(b).min(c), a.max(b).max(c)};
}

class BoxGrid {
 public:
  BoxGrid() = default;
  /// Registers boxes[i] under the id ids[i] (ids.size() == boxes.size()).
  /// Cell size: the mean largest box side, enlarged if the grid would have
  /// more than 8 cells per box.
  BoxGrid(std::vector<Box3> boxes, std::vector<int> ids) : boxes_(std::move(boxes)), ids_(std::move(ids)) { build(); }

  /// Ids of the boxes that overlap `query` (closed boxes), sorted, no
  /// repeats. `out` is cleared first.
  void overlapping(const Box3& query, std::vector<int>& out) const {
    out.clear();
    if (boxes_.empty()) return;
    for_cells(query, [&](std::size_t c) {
      for (int i = start_[c]; i < start_[c + 1]; ++i)
        if (boxes_overlap(boxes_[members_[i]], query)) out.push_back(ids_[members_[i]]);
    });
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }

 private:
  void build() {
    const int n = static_cast<int>(boxes_.size());
    if (n == 0) return;
    Eigen::Array3d lo = Eigen::Array3d::Constant(1e300), hi = Eigen::Array3d::Constant(-1e300);
    double mean_side = 0;
    for (const Box3& b : boxes_) {
      lo = lo.min(b.lo);
      hi = hi.max(b.hi);
      mean_side += (b.hi - b.lo).maxCoeff();
    }
    origin_ = lo;
    const Eigen::Array3d extent = (hi - lo).max(1e-300);
    h_ = std::max(mean_side / n, extent.maxCoeff() * 1e-6);
    if (!(h_ > 0) || !std::isfinite(h_)) h_ = 1.0;
    while (cells_for(extent).prod() > 8.0 * n + 64) h_ *= 1.5;
    const Eigen::Array3d counts = cells_for(extent);
    for (int k = 0; k < 3; ++k) dims_[k] = static_cast<int>(counts(k));
    // Compressed rows: count, prefix sum, fill.
    start_.assign(static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2] + 1, 0);
    for (int i = 0; i < n; ++i) for_cells(boxes_[i], [&](std::size_t c) { ++start_[c + 1]; });
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    members_.resize(start_.back());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (int i = 0; i < n; ++i) for_cells(boxes_[i], [&](std::size_t c) { members_[fill[c]++] = i; });
  }

  Eigen::Array3d cells_for(const Eigen::Array3d& extent) const { return (extent / h_).floor() + 1.0; }

  int cell(double x, int axis) const {
    const double c = std::floor((x - origin_(axis)) / h_);
    return static_cast<int>(std::clamp(c, 0.0, static_cast<double>(dims_[axis] - 1)));
  }

  template <class Visit>
  void for_cells(const Box3& b, const Visit& visit) const {
    // Clamping keeps the map monotone, so queries outside the grid still meet
    // the border cells they could overlap.
    int lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
      lo[k] = cell(b.lo(k), k);
      hi[k] = cell(b.hi(k), k);
    }
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) visit((static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x);
  }

  std::vector<Box3> boxes_;
  std::vector<int> ids_;  // registered ids
  Eigen::Array3d origin_ = Eigen::Array3d::Zero();
  double h_ = 1.0;
  int dims_[3] = {1, 1, 1};
  std::vector<int> start_;    // cell -> members_ range
  std::vector<int> members_;  // positions in ids_ / boxes_
};

}  // namespace tryon
