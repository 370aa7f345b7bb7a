#pragma once
// A bounding box hierarchy over a mesh's faces, built once on the rest mesh
// and refitted with new face boxes as the mesh moves, and the traversal of
// two such trees for the face pairs whose boxes are not apart. Two kinds of
// box serve: a frame's boxes (Box3: the discrete proof's pairs,
// frame_verifier.cpp) and an interval's boxes at both ends (EndBoxes: the
// continuous proof's broad phase, continuous_verifier.cpp).
//
// Why boxes per end and not one swept box: a coordinate axis is a fixed axis,
// so two sets of linearly moving points whose boxes are apart along it at
// both ends, the same set below at both ends, stay apart throughout (the gap
// between any two points is linear in t). A motion both share (a garment
// following the skin, however far the skin moves in a frame) leaves such a
// gap as it is, where it would inflate the swept boxes until everything near
// overlaps. Box coordinates are the points' own doubles: the test is exact.
//
// Refitting keeps the rest pose's hierarchy (as cloth simulators do for
// deforming meshes): its boxes stay tight where the motion is locally rigid,
// which is how skin and the garment bound to it move. A grid instead would be
// rebuilt every frame and queried once per face.
#include "tryon/core/box_grid.h"
#include "tryon/core/mesh.h"

#include <tbb/scalable_allocator.h>

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

namespace tryon::verify::internal {

/// Boxes of a set of points at the interval's two ends.
struct EndBoxes {
  Box3 at[2];
};

inline EndBoxes end_boxes_union(const EndBoxes& a, const EndBoxes& b) {
  return {{box_union(a.at[0], b.at[0]), box_union(a.at[1], b.at[1])}};
}

/// Apart along one coordinate axis at both ends, the same one below at both
/// (exact): then apart at every time between.
inline bool apart_on_a_coordinate(const EndBoxes& a, const EndBoxes& b) {
  for (int k = 0; k < 3; ++k)
    if ((a.at[0].hi(k) < b.at[0].lo(k) && a.at[1].hi(k) < b.at[1].lo(k)) ||
        (b.at[0].hi(k) < a.at[0].lo(k) && b.at[1].hi(k) < a.at[1].lo(k)))
      return true;
  return false;
}

/// What the tree needs of a box type: apart (no pair under two such boxes can
/// meet), union, and a size (which of two nodes to open first).
inline bool apart_on_a_coordinate(const Box3& a, const Box3& b) { return !boxes_overlap(a, b); }
inline Box3 box_union_of(const Box3& a, const Box3& b) { return box_union(a, b); }
inline EndBoxes box_union_of(const EndBoxes& a, const EndBoxes& b) { return end_boxes_union(a, b); }
inline double size_of(const Box3& b) { return (b.hi - b.lo).sum(); }
inline double size_of(const EndBoxes& b) { return size_of(box_union(b.at[0], b.at[1])); }  // the swept box's

/// Whether the segment a -> b may meet `box`: false only when it certainly
/// misses it. The slab test in doubles runs on the box widened by a relative
/// 1e-9 of the coordinates involved, far more than its rounding, so every box
/// the segment meets passes (more may: the caller's exact test decides).
inline bool segment_may_meet_box(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Box3& box) {
  double t0 = 0, t1 = 1;
  for (int k = 0; k < 3; ++k) {
    const double pad = 1e-9 * (std::abs(box.lo(k)) + std::abs(box.hi(k)) + std::abs(a(k)) + std::abs(b(k))) + 1e-300;
    const double lo = box.lo(k) - pad, hi = box.hi(k) + pad, d = b(k) - a(k);
    if (d == 0) {
      if (a(k) < lo || a(k) > hi) return false;
      continue;
    }
    double u = (lo - a(k)) / d, v = (hi - a(k)) / d;
    if (u > v) std::swap(u, v);
    t0 = std::max(t0, u), t1 = std::min(t1, v);
    if (!(t0 <= t1 + 1e-9)) return false;
  }
  return true;
}

/// The hierarchy (fixed, built once) and, per frame or interval, its nodes'
/// boxes (`Boxes`, the caller's buffer: one tree serves concurrent calls).
class FaceBoxTree {
 public:
  /// A hierarchy over the faces of F, split at the median of the longest
  /// axis of the faces' centroids in V (the rest mesh), at most kLeafFaces
  /// faces a leaf.
  FaceBoxTree(const MatrixX3dR& V, const MatrixX3iR& F);

  /// Every node's box (Box3 or EndBoxes), and its size.
  template <class Box>
  struct Boxes {
    std::vector<Box, tbb::scalable_allocator<Box>> box;
    std::vector<double, tbb::scalable_allocator<double>> size;  // size_of(box): which node to open first
  };

  /// The nodes' boxes from the faces' (face_box(f) for face f).
  template <class FaceBox>
  auto refit(const FaceBox& face_box) const {
    using Box = std::decay_t<decltype(face_box(0))>;
    Boxes<Box> boxes;
    boxes.box.resize(nodes_.size());
    boxes.size.resize(nodes_.size());
    for (int i = static_cast<int>(nodes_.size()) - 1; i >= 0; --i) {
      const Node& node = nodes_[i];
      Box& b = boxes.box[i];
      if (node.right < 0) {
        b = face_box(faces_[node.first]);
        for (int k = node.first + 1; k < node.first + node.count; ++k) b = box_union_of(b, face_box(faces_[k]));
      } else {
        b = box_union_of(boxes.box[i + 1], boxes.box[node.right]);
      }
      boxes.size[i] = size_of(b);
    }
    return boxes;
  }

  /// Calls visit(a, b) for every face a under `first`'s node `first_node`
  /// (0: the root) and every face b of `second` whose leaves' boxes are not
  /// apart on a coordinate.
  template <class Box, class Visit>
  static void for_each_near_pair(const FaceBoxTree& first, const Boxes<Box>& first_boxes, int first_node,
                                 const FaceBoxTree& second, const Boxes<Box>& second_boxes, const Visit& visit) {
    if (first.nodes_.empty() || second.nodes_.empty()) return;
    const Traversal<Box, Visit> t{first, first_boxes, second, second_boxes, visit};
    t.descend(first_node, 0);
  }

  /// Calls visit(f) for every face f whose box passes `may_meet` (a test on
  /// a Box3 that passes every box containing one that passes: a segment or a
  /// box that may meet it), each once. `boxes` are the nodes' boxes from
  /// face_box.
  template <class MayMeet, class FaceBox, class Visit>
  void for_each_face_that_may_meet(const MayMeet& may_meet, const Boxes<Box3>& boxes, const FaceBox& face_box,
                                   const Visit& visit) const {
    if (nodes_.empty()) return;
    std::vector<int> stack{0};
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      if (!may_meet(boxes.box[i])) continue;
      const Node& x = nodes_[i];
      if (x.right >= 0) {
        stack.push_back(x.right);
        stack.push_back(i + 1);
        continue;
      }
      for (int k = x.first; k < x.first + x.count; ++k)
        if (may_meet(face_box(faces_[k]))) visit(faces_[k]);
    }
  }

  /// Nodes whose subtrees partition the faces into at least `parts` groups
  /// (fewer if the tree has fewer leaves): independent tasks for a parallel
  /// traversal, each owning its faces.
  std::vector<int> subtrees(int parts) const;

  static constexpr int kLeafFaces = 2;

 private:
  struct Node {
    int right = -1;            // internal: the second child (the first is the next node); -1 for a leaf
    int first = 0, count = 0;  // leaf: faces_[first, first + count)
  };

  int build(std::vector<int>& order, const std::vector<Eigen::Vector3d>& centroids, int begin, int end);

  template <class Box, class Visit>
  struct Traversal {
    const FaceBoxTree& a;
    const Boxes<Box>& a_boxes;
    const FaceBoxTree& b;
    const Boxes<Box>& b_boxes;
    const Visit& visit;

    void descend(int na, int nb) const {
      if (apart_on_a_coordinate(a_boxes.box[na], b_boxes.box[nb])) return;
      const Node &x = a.nodes_[na], &y = b.nodes_[nb];
      const bool x_leaf = x.right < 0, y_leaf = y.right < 0;
      if (x_leaf && y_leaf) {
        for (int i = x.first; i < x.first + x.count; ++i)
          for (int j = y.first; j < y.first + y.count; ++j) visit(a.faces_[i], b.faces_[j]);
      } else if (y_leaf || (!x_leaf && a_boxes.size[na] >= b_boxes.size[nb])) {
        descend(na + 1, nb);
        descend(x.right, nb);
      } else {
        descend(na, nb + 1);
        descend(na, y.right);
      }
    }
  };

  std::vector<Node> nodes_;  // depth-first order: a node's children come after it
  std::vector<int> faces_;   // face ids in leaf order
};

}  // namespace tryon::verify::internal
