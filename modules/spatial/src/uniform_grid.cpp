// The paper's uniform grid, made exact: the search stops only when no
// unvisited cell can hold a triangle closer than the current m-th, so the
// answer equals brute force.
#include "distance.h"
#include "tryon/core/errors.h"
#include "tryon/spatial/nearest_triangles.h"

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace tryon::spatial {

namespace {

class UniformGrid final : public NearestTriangles {
 public:
  UniformGrid(const TriangleMesh& mesh, double stride, const std::vector<char>* excluded) : mesh_(mesh), boxes_(mesh) {
    const auto t0 = std::chrono::steady_clock::now();
    const int nf = mesh.num_faces();
    const std::vector<Eigen::Vector3d>& lo = boxes_.lo;
    const std::vector<Eigen::Vector3d>& hi = boxes_.hi;
    Eigen::Vector3d gmin = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d gmax = -gmin;
    double mean_side = 0;
    int counted = 0;
    for (int f = 0; f < nf; ++f) {
      if (excluded && (*excluded)[f]) continue;
      gmin = gmin.cwiseMin(lo[f]);
      gmax = gmax.cwiseMax(hi[f]);
      mean_side += (hi[f] - lo[f]).maxCoeff();
      ++counted;
    }
    if (counted == 0) throw InvalidInput("body has no face that can be searched (all excluded)");
    origin_ = gmin;
    const Eigen::Vector3d extent = (gmax - gmin).cwiseMax(1e-12);
    h_ = stride > 0 ? stride : mean_side / counted;
    if (!(h_ > 0)) h_ = extent.maxCoeff();
    // At most ~16 cells per face (memory); a coarser grid stays exact, only slower.
    // The cell count is the product of floor(extent / h) + 1 per axis.
    while (((extent / h_).array().floor() + 1.0).prod() > 16.0 * counted + 64) h_ *= 1.25;
    for (int k = 0; k < 3; ++k) dims_[k] = static_cast<int>(std::floor(extent(k) / h_)) + 1;
    start_.assign(static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2] + 1, 0);
    auto for_cells = [&](int f, auto&& visit) {
      int c0[3], c1[3];
      for (int k = 0; k < 3; ++k) {
        c0[k] = cell(lo[f](k), k);
        c1[k] = cell(hi[f](k), k);
      }
      for (int z = c0[2]; z <= c1[2]; ++z)
        for (int y = c0[1]; y <= c1[1]; ++y)
          for (int x = c0[0]; x <= c1[0]; ++x) visit(index(x, y, z));
    };
    for (int f = 0; f < nf; ++f)
      if (!(excluded && (*excluded)[f])) for_cells(f, [&](std::size_t c) { ++start_[c + 1]; });
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    faces_.resize(start_.back());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (int f = 0; f < nf; ++f)
      if (!(excluded && (*excluded)[f])) for_cells(f, [&](std::size_t c) { faces_[fill[c]++] = f; });
    build_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }

  void query(const Eigen::Vector3d& p, int m, double max_distance, std::vector<TriangleDistance>& out) const override {
    Scratch& s = scratch_.local();
    if (s.stamp.size() != static_cast<std::size_t>(mesh_.num_faces())) s.stamp.assign(mesh_.num_faces(), 0);
    if (++s.generation == 0) {  // wrapped: reset the stamps
      std::fill(s.stamp.begin(), s.stamp.end(), 0);
      s.generation = 1;
    }
    internal::BestM best(m, max_distance);
    const double slack = internal::distance_slack(p, boxes_.max_abs);
    int c[3];
    for (int k = 0; k < 3; ++k) c[k] = cell(p(k), k);
    const int max_ring = std::max({dims_[0], dims_[1], dims_[2]});
    for (int r = 0; r <= max_ring; ++r) {
      visit_ring(c, r, [&](std::size_t cell_index) {
        for (int i = start_[cell_index]; i < start_[cell_index + 1]; ++i) {
          const int f = faces_[i];
          if (s.stamp[f] == s.generation) continue;
          s.stamp[f] = s.generation;
          boxes_.offer(mesh_, f, p, best, slack);  // a box ruled out now stays out: the bound only shrinks
        }
      });
      // Every cell outside the block c +- r is at least this far from p.
      const double outside = distance_outside_block(p, c, r);
      if (outside == std::numeric_limits<double>::infinity()) break;  // the block covers the grid
      if (outside > max_distance) break;
      if (best.bound() < outside) break;  // strict: a tie outside could win on index
    }
    best.take(out);
  }

  Backend backend() const override { return Backend::UniformGrid; }

 private:
  struct Scratch {
    std::vector<unsigned> stamp;
    unsigned generation = 0;
  };

  int cell(double x, int axis) const {
    const double c = std::floor((x - origin_(axis)) / h_);
    return static_cast<int>(std::clamp(c, 0.0, static_cast<double>(dims_[axis] - 1)));
  }
  std::size_t index(int x, int y, int z) const {
    return (static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x;
  }

  // The cells at Chebyshev distance exactly r from c, clipped to the grid.
  template <class Visit>
  void visit_ring(const int (&c)[3], int r, const Visit& visit) const {
    const int x0 = std::max(0, c[0] - r), x1 = std::min(dims_[0] - 1, c[0] + r);
    const int y0 = std::max(0, c[1] - r), y1 = std::min(dims_[1] - 1, c[1] + r);
    const int z0 = std::max(0, c[2] - r), z1 = std::min(dims_[2] - 1, c[2] + r);
    for (int z = z0; z <= z1; ++z) {
      const bool z_on_shell = std::abs(z - c[2]) == r;
      for (int y = y0; y <= y1; ++y) {
        const bool yz_on_shell = z_on_shell || std::abs(y - c[1]) == r;
        if (yz_on_shell) {
          for (int x = x0; x <= x1; ++x) visit(index(x, y, z));
        } else {
          if (c[0] - r >= 0) visit(index(c[0] - r, y, z));
          if (r > 0 && c[0] + r < dims_[0]) visit(index(c[0] + r, y, z));
        }
      }
    }
  }

  // Lower bound of the distance from p to any cell outside the block of
  // cells c +- r (infinity when the block covers the whole grid). A margin of
  // 1e-9 cell sizes covers the rounding of the cell map.
  double distance_outside_block(const Eigen::Vector3d& p, const int (&c)[3], int r) const {
    double bound = std::numeric_limits<double>::infinity();
    const double margin = 1e-9 * h_;
    for (int k = 0; k < 3; ++k) {
      if (c[k] - r > 0) {
        const double face = origin_(k) + (c[k] - r) * h_;  // cells below start here and beyond
        bound = std::min(bound, std::max(0.0, p(k) - face - margin));
      }
      if (c[k] + r < dims_[k] - 1) {
        const double face = origin_(k) + (c[k] + r + 1) * h_;
        bound = std::min(bound, std::max(0.0, face - p(k) - margin));
      }
    }
    return bound;
  }

  const TriangleMesh& mesh_;
  internal::FaceBoxes boxes_;
  Eigen::Vector3d origin_;
  double h_ = 1;
  int dims_[3] = {1, 1, 1};
  std::vector<int> start_, faces_;
  mutable tbb::enumerable_thread_specific<Scratch> scratch_;
};

}  // namespace

std::unique_ptr<NearestTriangles> make_uniform_grid(const TriangleMesh& mesh, double stride,
                                                    const std::vector<char>* excluded) {
  return std::make_unique<UniformGrid>(mesh, stride, excluded);
}

}  // namespace tryon::spatial
