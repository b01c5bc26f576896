#pragma once

#include <algorithm>
#include <array>
#include <numeric>
#include <vector>

#include <Eigen/Geometry>

namespace cfverify::geometry {

// Box overlap without early exits: traversals test many boxes whose outcome is hard to
// predict, and six comparisons combined with & beat a chain of branches.
inline bool BoxesOverlap(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b) {
  const auto& a0 = a.min();
  const auto& a1 = a.max();
  const auto& b0 = b.min();
  const auto& b1 = b.max();
  const int overlap = int{a0.x() <= b1.x()} & int{b0.x() <= a1.x()} & int{a0.y() <= b1.y()} &
                      int{b0.y() <= a1.y()} & int{a0.z() <= b1.z()} & int{b0.z() <= a1.z()};
  return overlap != 0;
}

// A static bounding-volume hierarchy of axis-aligned boxes (median split on the longest axis).
// Built once; queries do not allocate and are safe from many threads at once.
// Cost: building O(n log n); a box query O(log n + k) for k hits.
class AabbTree {
 public:
  AabbTree() = default;
  explicit AabbTree(const std::vector<Eigen::AlignedBox3d>& boxes);

  int size() const { return static_cast<int>(items_.size()); }

  // Calls visit(item) for every item whose box intersects `query`.
  template <typename Visit>
  void Query(const Eigen::AlignedBox3d& query, Visit&& visit) const;

  // Calls visit(item) for every item whose box satisfies overlaps(box), where overlaps() holds
  // for every box that contains a box it holds for (ray casts and other custom traversals).
  template <typename Overlaps, typename Visit>
  void QueryIf(Overlaps&& overlaps, Visit&& visit) const;

  // Nearest-element search: visits the items whose box lies within bound() of `p`, nearer
  // subtrees first; `bound` is re-read after every visit, so it may shrink as the search goes.
  template <typename Bound, typename Visit>
  void QueryNear(const Eigen::Vector3d& p, Bound&& bound, Visit&& visit) const;

  // The same with any lower bound distance(box) of the distance from the query to what a box
  // holds (a box-to-box distance for a segment query, say).
  template <typename Distance, typename Bound, typename Visit>
  void QueryNearBy(Distance&& distance, Bound&& bound, Visit&& visit) const;

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    int left = -1, right = -1;  // children of an inner node
    int first = 0, count = 0;   // items_[first, first + count) of a leaf
  };
  int Build(const std::vector<Eigen::AlignedBox3d>& boxes, int begin, int end);

  static constexpr int kLeafSize = 4;
  static constexpr int kMaxStack = 128;
  std::vector<Node> nodes_;
  std::vector<int> items_;
  std::vector<Eigen::AlignedBox3d> item_boxes_;  // item_boxes_[i] is the box of items_[i]
};

inline AabbTree::AabbTree(const std::vector<Eigen::AlignedBox3d>& boxes) {
  items_.resize(boxes.size());
  std::iota(items_.begin(), items_.end(), 0);
  if (boxes.empty()) return;
  nodes_.reserve(2 * boxes.size() / kLeafSize + 2);
  Build(boxes, 0, static_cast<int>(boxes.size()));
  item_boxes_.reserve(items_.size());
  for (int item : items_) item_boxes_.push_back(boxes[item]);
}

inline int AabbTree::Build(const std::vector<Eigen::AlignedBox3d>& boxes, int begin, int end) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Eigen::AlignedBox3d box;  // starts empty
  for (int i = begin; i < end; ++i) box.extend(boxes[items_[i]]);
  nodes_[index].box = box;
  if (end - begin <= kLeafSize) {
    nodes_[index].first = begin;
    nodes_[index].count = end - begin;
    return index;
  }
  // Median of the box centres along the longest axis; ties broken by item index so that the
  // tree, and so every traversal order, is deterministic.
  int axis = 0;
  box.sizes().maxCoeff(&axis);
  const int mid = (begin + end) / 2;
  std::nth_element(items_.begin() + begin, items_.begin() + mid, items_.begin() + end,
                   [&](int a, int b) {
                     const double ca = boxes[a].center()[axis], cb = boxes[b].center()[axis];
                     return ca < cb || (ca == cb && a < b);
                   });
  const int left = Build(boxes, begin, mid);
  const int right = Build(boxes, mid, end);
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

template <typename Visit>
void AabbTree::Query(const Eigen::AlignedBox3d& query, Visit&& visit) const {
  if (nodes_.empty()) return;
  std::array<int, kMaxStack> stack;
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (!BoxesOverlap(node.box, query)) continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        if (BoxesOverlap(item_boxes_[i], query)) visit(items_[i]);
      }
    } else {
      stack[top++] = node.right;
      stack[top++] = node.left;
    }
  }
}

template <typename Overlaps, typename Visit>
void AabbTree::QueryIf(Overlaps&& overlaps, Visit&& visit) const {
  if (nodes_.empty()) return;
  std::array<int, kMaxStack> stack;
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (!overlaps(node.box)) continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        if (overlaps(item_boxes_[i])) visit(items_[i]);
      }
    } else {
      stack[top++] = node.right;
      stack[top++] = node.left;
    }
  }
}

template <typename Bound, typename Visit>
void AabbTree::QueryNear(const Eigen::Vector3d& p, Bound&& bound, Visit&& visit) const {
  QueryNearBy([&p](const Eigen::AlignedBox3d& box) { return box.exteriorDistance(p); }, bound,
              visit);
}

template <typename Distance, typename Bound, typename Visit>
void AabbTree::QueryNearBy(Distance&& distance, Bound&& bound, Visit&& visit) const {
  if (nodes_.empty()) return;
  std::array<int, kMaxStack> stack;
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (distance(node.box) > bound()) continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        if (distance(item_boxes_[i]) <= bound()) visit(items_[i]);
      }
    } else {
      // Push the farther child first so that the nearer one is searched first.
      const double dl = distance(nodes_[node.left].box);
      const double dr = distance(nodes_[node.right].box);
      stack[top++] = dl <= dr ? node.right : node.left;
      stack[top++] = dl <= dr ? node.left : node.right;
    }
  }
}

}  // namespace cfverify::geometry
