#pragma once

#include <algorithm>
#include <array>
#include <limits>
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

// Squared distance between two boxes (0 when they overlap), without branches.
inline double BoxesSquaredDistance(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b) {
  const Eigen::Array3d gap = (a.min() - b.max()).array().max((b.min() - a.max()).array()).max(0.0);
  return gap.matrix().squaredNorm();
}

// A tree's boxes after its items have moved (a refit): the structure stays, the boxes change.
// Kept in a per-thread workspace, so that the tree itself stays immutable.
struct AabbTreeBoxes {
  std::vector<Eigen::AlignedBox3d> nodes;  // by node
  std::vector<Eigen::AlignedBox3d> items;  // in the tree's leaf order
};

// A static bounding-volume hierarchy of axis-aligned boxes.
// Built once; queries do not allocate and are safe from many threads at once.
// Cost: building O(n log n); a box query O(log n + k) for k hits.
class AabbTree {
 public:
  // How a node's items are split in two.
  enum class Split {
    kMedian,       // at the median centre along the longest axis: O(n log n) to build
    kSurfaceArea,  // where the children's surface areas, weighted by their item counts, are
                   // least (SAH): large boxes are kept apart from clusters of small ones, so
                   // traversals prune early; O(n log^2 n) to build, for small sets
  };
  AabbTree() = default;
  explicit AabbTree(const std::vector<Eigen::AlignedBox3d>& boxes, Split split = Split::kMedian);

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

  // The same with any lower bound squared_distance(box) of the squared distance from the query
  // to what a box holds (a box-to-box distance for a segment query, say).
  template <typename SquaredDistance, typename Bound, typename Visit>
  void QueryNearBy(SquaredDistance&& squared_distance, Bound&& bound, Visit&& visit) const;

  // Recomputes every box of the tree from box_of(item), the items' boxes wherever they are now
  // (a moving part's elements in a fixed part's frame, say). Cost O(n).
  template <typename BoxOf>
  void Refit(BoxOf&& box_of, AabbTreeBoxes& boxes) const;

  // Dual traversal: calls visit(item, other_item) for every pair of an item of this tree, with
  // the refitted boxes `mine`, and an item of `other` whose boxes overlap. Cost about
  // O(log n + log m + k) per overlapping pair region instead of one query per item.
  template <typename Visit>
  void QueryPairs(const AabbTreeBoxes& mine, const AabbTree& other, Visit&& visit) const;

  // Dual traversal with this tree in its own frame: to_other(box) returns a box, in other's
  // frame, that holds everything `box` holds (a part's boxes moved by a rotation and a
  // translation, grown as the query needs: the centre moved, the half sizes multiplied by the
  // rotation's absolute values). Calls visit(item, other_item, other_item_box) for every pair
  // whose converted and other boxes overlap: a superset of the pairs whose exact boxes do,
  // which visit tests itself. Cost: the node pairs whose boxes overlap, never n or m.
  template <typename ToOther, typename Visit>
  void QueryPairsMoved(const AabbTree& other, ToOther&& to_other, Visit&& visit) const;

  // Nearest-pair search with this tree in its own frame (to_other as above): calls
  // visit(item, other_item) for the item pairs whose converted boxes lie within bound() of
  // each other, nearer node pairs first; `bound` is re-read after every visit, so it may
  // shrink as the search goes.
  template <typename ToOther, typename Bound, typename Visit>
  void QueryPairsNearMoved(const AabbTree& other, ToOther&& to_other, Bound&& bound,
                           Visit&& visit) const;

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    int left = -1, right = -1;  // children of an inner node
    int first = 0, count = 0;   // items_[first, first + count) of a leaf
  };
  int Build(const std::vector<Eigen::AlignedBox3d>& boxes, Split split, int begin, int end);
  // The SAH cut of items_[begin, end): reorders them and returns the cut.
  int SurfaceAreaSplit(const std::vector<Eigen::AlignedBox3d>& boxes, int begin, int end);
  // Which node of a pair to split: this one unless it is a leaf or the other is larger.
  static bool SplitFirst(const Node& a, const Eigen::AlignedBox3d& box_a, const Node& b,
                         const Eigen::AlignedBox3d& box_b);
  // The dual traversal of QueryPairs and QueryPairsMoved: node_box(n) is this tree's node n in
  // other's frame, split_box(n) the box whose size decides which node to split, item_box(i,
  // leaf, leaf_box) the box of item slot i in other's frame; visit(i, j) gets item slots.
  template <typename NodeBox, typename SplitBox, typename ItemBox, typename Visit>
  void DualTraverse(const AabbTree& other, NodeBox&& node_box, SplitBox&& split_box,
                    ItemBox&& item_box, Visit&& visit) const;

  // Leaves of 8: for parts of tens of elements a leaf's brute force beats deeper traversals.
  static constexpr int kLeafSize = 8;
  // SAH above this many items would cost too much to build; the median split takes over.
  // Its cuts stay within the middle half, so depth <= log_{4/3}(n) below and log2(n) above:
  // under 64 even at 1e9 items, and a dual traversal's stack holds both depths.
  static constexpr int kMaxSurfaceAreaItems = 1024;
  static constexpr int kMaxStack = 128;
  std::vector<Node> nodes_;
  std::vector<int> items_;
  std::vector<Eigen::AlignedBox3d> item_boxes_;  // item_boxes_[i] is the box of items_[i]
};

inline AabbTree::AabbTree(const std::vector<Eigen::AlignedBox3d>& boxes, Split split) {
  items_.resize(boxes.size());
  std::iota(items_.begin(), items_.end(), 0);
  if (boxes.empty()) return;
  nodes_.reserve(2 * boxes.size() / kLeafSize + 2);
  Build(boxes, split, 0, static_cast<int>(boxes.size()));
  item_boxes_.reserve(items_.size());
  for (int item : items_) item_boxes_.push_back(boxes[item]);
}

inline int AabbTree::Build(const std::vector<Eigen::AlignedBox3d>& boxes, Split split, int begin,
                           int end) {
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
  int mid;
  if (split == Split::kSurfaceArea && end - begin <= kMaxSurfaceAreaItems) {
    mid = SurfaceAreaSplit(boxes, begin, end);
  } else {
    // Median of the box centres along the longest axis; ties broken by item index so that
    // the tree, and so every traversal order, is deterministic.
    int axis = 0;
    box.sizes().maxCoeff(&axis);
    mid = (begin + end) / 2;
    std::nth_element(items_.begin() + begin, items_.begin() + mid, items_.begin() + end,
                     [&](int a, int b) {
                       const double ca = boxes[a].center()[axis], cb = boxes[b].center()[axis];
                       return ca < cb || (ca == cb && a < b);
                     });
  }
  const int left = Build(boxes, split, begin, mid);
  const int right = Build(boxes, split, mid, end);
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

inline int AabbTree::SurfaceAreaSplit(const std::vector<Eigen::AlignedBox3d>& boxes, int begin,
                                      int end) {
  auto area = [](const Eigen::AlignedBox3d& b) {
    if (b.isEmpty()) return 0.0;
    const Eigen::Vector3d d = b.sizes();
    return d.x() * d.y() + d.y() * d.z() + d.z() * d.x();
  };
  const int n = end - begin;
  std::vector<int> order(items_.begin() + begin, items_.begin() + end), best_order;
  std::vector<double> suffix(n + 1, 0.0);
  double best_cost = std::numeric_limits<double>::infinity();
  int best_cut = -1;
  for (int axis = 0; axis < 3; ++axis) {
    // Items by centre along the axis (ties by index: deterministic), then every cut.
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      const double ca = boxes[a].center()[axis], cb = boxes[b].center()[axis];
      return ca < cb || (ca == cb && a < b);
    });
    Eigen::AlignedBox3d acc;
    for (int k = n - 1; k >= 0; --k) suffix[k] = area(acc.extend(boxes[order[k]]));
    acc.setEmpty();
    for (int k = 1; k < n; ++k) {
      acc.extend(boxes[order[k - 1]]);
      // Cuts near the middle only: the tree stays within its traversal stack.
      if (4 * k < n || 4 * k > 3 * n) continue;
      const double cost = area(acc) * k + suffix[k] * (n - k);
      if (cost < best_cost) best_cost = cost, best_cut = k, best_order = order;
    }
  }
  std::copy(best_order.begin(), best_order.end(), items_.begin() + begin);
  return begin + best_cut;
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
  QueryNearBy([point = Eigen::AlignedBox3d(p, p)](
                  const Eigen::AlignedBox3d& box) { return BoxesSquaredDistance(box, point); },
              bound, visit);
}

template <typename SquaredDistance, typename Bound, typename Visit>
void AabbTree::QueryNearBy(SquaredDistance&& squared_distance, Bound&& bound, Visit&& visit) const {
  if (nodes_.empty()) return;
  auto within = [&bound](double d2) {
    const double b = bound();
    return d2 <= b * b;
  };
  std::array<int, kMaxStack> stack;
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (!within(squared_distance(node.box))) continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        if (within(squared_distance(item_boxes_[i]))) visit(items_[i]);
      }
    } else {
      // Push the farther child first so that the nearer one is searched first.
      const double dl = squared_distance(nodes_[node.left].box);
      const double dr = squared_distance(nodes_[node.right].box);
      stack[top++] = dl <= dr ? node.right : node.left;
      stack[top++] = dl <= dr ? node.left : node.right;
    }
  }
}

template <typename BoxOf>
void AabbTree::Refit(BoxOf&& box_of, AabbTreeBoxes& boxes) const {
  boxes.items.resize(items_.size());
  boxes.nodes.resize(nodes_.size());
  for (size_t i = 0; i < items_.size(); ++i) boxes.items[i] = box_of(items_[i]);
  // Build() numbers children after their parent, so a backward sweep sees children first.
  for (int n = static_cast<int>(nodes_.size()) - 1; n >= 0; --n) {
    const Node& node = nodes_[n];
    Eigen::AlignedBox3d& box = boxes.nodes[n];
    if (node.count > 0) {
      box = boxes.items[node.first];
      for (int i = node.first + 1; i < node.first + node.count; ++i) box.extend(boxes.items[i]);
    } else {
      box = boxes.nodes[node.left];
      box.extend(boxes.nodes[node.right]);
    }
  }
}

inline bool AabbTree::SplitFirst(const Node& a, const Eigen::AlignedBox3d& box_a, const Node& b,
                                 const Eigen::AlignedBox3d& box_b) {
  if (a.count > 0) return false;
  if (b.count > 0) return true;
  return box_a.sizes().sum() >= box_b.sizes().sum();
}

template <typename NodeBox, typename SplitBox, typename ItemBox, typename Visit>
void AabbTree::DualTraverse(const AabbTree& other, NodeBox&& node_box, SplitBox&& split_box,
                            ItemBox&& item_box, Visit&& visit) const {
  if (nodes_.empty() || other.nodes_.empty()) return;
  std::array<std::array<int, 2>, kMaxStack> stack;
  int top = 0;
  stack[top++] = {0, 0};
  while (top > 0) {
    const auto [ia, ib] = stack[--top];
    const Node& a = nodes_[ia];
    const Node& b = other.nodes_[ib];
    decltype(auto) box_a = node_box(ia);  // a reference where node_box gives one
    if (!BoxesOverlap(box_a, b.box)) continue;
    if (a.count > 0 && b.count > 0) {
      // Two leaves: the other's items that meet this whole leaf, then item by item.
      std::array<int, kLeafSize> near;
      int num_near = 0;
      for (int j = b.first; j < b.first + b.count; ++j) {
        if (BoxesOverlap(box_a, other.item_boxes_[j])) near[num_near++] = j;
      }
      for (int i = a.first; i < a.first + a.count && num_near > 0; ++i) {
        decltype(auto) box = item_box(i, a, box_a);
        if (!BoxesOverlap(box, b.box)) continue;
        for (int k = 0; k < num_near; ++k) {
          const int j = near[k];
          if (BoxesOverlap(box, other.item_boxes_[j])) visit(i, j);
        }
      }
    } else if (SplitFirst(a, split_box(ia), b, b.box)) {
      stack[top++] = {a.right, ib};
      stack[top++] = {a.left, ib};
    } else {
      stack[top++] = {ia, b.right};
      stack[top++] = {ia, b.left};
    }
  }
}

template <typename Visit>
void AabbTree::QueryPairs(const AabbTreeBoxes& mine, const AabbTree& other, Visit&& visit) const {
  auto node_box = [&](int n) -> const Eigen::AlignedBox3d& { return mine.nodes[n]; };
  DualTraverse(
      other, node_box, node_box,
      [&](int i, const Node&, const Eigen::AlignedBox3d&) -> const Eigen::AlignedBox3d& {
        return mine.items[i];
      },
      [&](int i, int j) { visit(items_[i], other.items_[j]); });
}

template <typename ToOther, typename Visit>
void AabbTree::QueryPairsMoved(const AabbTree& other, ToOther&& to_other, Visit&& visit) const {
  DualTraverse(
      other, [&](int n) { return to_other(nodes_[n].box); },
      [&](int n) -> const Eigen::AlignedBox3d& { return nodes_[n].box; },
      [&](int i, const Node& leaf, const Eigen::AlignedBox3d& leaf_box) {
        // A leaf of one item: its box is the leaf's, already converted.
        return leaf.count == 1 ? leaf_box : to_other(item_boxes_[i]);
      },
      [&](int i, int j) { visit(items_[i], other.items_[j], other.item_boxes_[j]); });
}

template <typename ToOther, typename Bound, typename Visit>
void AabbTree::QueryPairsNearMoved(const AabbTree& other, ToOther&& to_other, Bound&& bound,
                                   Visit&& visit) const {
  if (nodes_.empty() || other.nodes_.empty()) return;
  auto within = [&bound](double d2) {
    const double b = bound();
    return d2 <= b * b;
  };
  struct Entry {
    int a, b;
    double d2;  // lower bound of the squared distance, known when pushed
  };
  std::array<Entry, 2 * kMaxStack> stack;
  int top = 0;
  stack[top++] = {0, 0, BoxesSquaredDistance(to_other(nodes_[0].box), other.nodes_[0].box)};
  while (top > 0) {
    const Entry e = stack[--top];
    if (!within(e.d2)) continue;
    const Node& a = nodes_[e.a];
    const Node& b = other.nodes_[e.b];
    if (a.count > 0 && b.count > 0) {
      for (int i = a.first; i < a.first + a.count; ++i) {
        const Eigen::AlignedBox3d box = to_other(item_boxes_[i]);
        if (!within(BoxesSquaredDistance(box, b.box))) continue;
        for (int j = b.first; j < b.first + b.count; ++j) {
          if (within(BoxesSquaredDistance(box, other.item_boxes_[j]))) {
            visit(items_[i], other.items_[j]);
          }
        }
      }
      continue;
    }
    // Split one node; push the farther child pair first so that the nearer one goes first.
    Entry l, r;
    if (SplitFirst(a, a.box, b, b.box)) {
      l = {a.left, e.b, BoxesSquaredDistance(to_other(nodes_[a.left].box), b.box)};
      r = {a.right, e.b, BoxesSquaredDistance(to_other(nodes_[a.right].box), b.box)};
    } else {
      const Eigen::AlignedBox3d box_a = to_other(a.box);
      l = {e.a, b.left, BoxesSquaredDistance(box_a, other.nodes_[b.left].box)};
      r = {e.a, b.right, BoxesSquaredDistance(box_a, other.nodes_[b.right].box)};
    }
    stack[top++] = l.d2 <= r.d2 ? r : l;
    stack[top++] = l.d2 <= r.d2 ? l : r;
  }
}

}  // namespace cfverify::geometry
