#include "face_box_tree.h"

#include <algorithm>
#include <deque>
#include <numeric>

namespace tryon::verify::internal {

FaceBoxTree::FaceBoxTree(const MatrixX3dR& V, const MatrixX3iR& F) {
  const int n = static_cast<int>(F.rows());
  if (n == 0) return;
  std::vector<Eigen::Vector3d> centroids(static_cast<std::size_t>(n));
  for (int f = 0; f < n; ++f)
    centroids[f] = (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))).transpose() / 3.0;
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  nodes_.reserve(static_cast<std::size_t>(n));
  build(order, centroids, 0, n);
  faces_ = std::move(order);
}

int FaceBoxTree::build(std::vector<int>& order, const std::vector<Eigen::Vector3d>& centroids, int begin, int end) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  if (end - begin <= kLeafFaces) {
    nodes_[id].first = begin;
    nodes_[id].count = end - begin;
    return id;
  }
  Eigen::Array3d lo = Eigen::Array3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (int i = begin; i < end; ++i) {
    lo = lo.min(centroids[order[i]].array());
    hi = hi.max(centroids[order[i]].array());
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  const int mid = begin + (end - begin) / 2;
  // Ties broken by face id: the same tree whatever the standard library.
  std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end, [&](int a, int b) {
    const double ca = centroids[a](axis), cb = centroids[b](axis);
    return ca < cb || (ca == cb && a < b);
  });
  build(order, centroids, begin, mid);
  const int right = build(order, centroids, mid, end);
  nodes_[id].right = right;
  return id;
}

std::vector<int> FaceBoxTree::subtrees(int parts) const {
  if (nodes_.empty()) return {};
  std::deque<int> open{0};
  std::vector<int> leaves;
  while (!open.empty() && static_cast<int>(open.size() + leaves.size()) < parts) {
    const int i = open.front();
    open.pop_front();
    if (nodes_[i].right < 0) {
      leaves.push_back(i);
      continue;
    }
    open.push_back(i + 1);
    open.push_back(nodes_[i].right);
  }
  leaves.insert(leaves.end(), open.begin(), open.end());
  std::sort(leaves.begin(), leaves.end());
  return leaves;
}

}  // namespace tryon::verify::internal
