#include "cfverify/geometry/aabb_tree.h"

#include <random>
#include <set>

#include <gtest/gtest.h>

namespace cfverify::geometry {
namespace {

// 100 random cubic queries of side `side` in [0, 10]^3: the tree finds exactly the boxes a
// brute-force scan finds, each once.
void ExpectQueriesMatchBruteForce(const AabbTree& tree,
                                  const std::vector<Eigen::AlignedBox3d>& boxes, double side,
                                  std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 10);
  for (int q = 0; q < 100; ++q) {
    const Eigen::Vector3d lo(u(rng), u(rng), u(rng));
    const Eigen::AlignedBox3d query(lo, lo + Eigen::Vector3d::Constant(side));
    std::set<int> found, expected;
    tree.Query(query, [&](int i) { EXPECT_TRUE(found.insert(i).second); });
    for (size_t i = 0; i < boxes.size(); ++i) {
      if (boxes[i].intersects(query)) expected.insert(static_cast<int>(i));
    }
    EXPECT_EQ(found, expected);
  }
}

TEST(AabbTree, QueryFindsExactlyTheOverlappingBoxes) {
  // Against a brute-force scan, on random boxes.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 10), s(0, 0.5);
  std::vector<Eigen::AlignedBox3d> boxes;
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d lo(u(rng), u(rng), u(rng));
    boxes.emplace_back(lo, lo + Eigen::Vector3d(s(rng), s(rng), s(rng)));
  }
  ExpectQueriesMatchBruteForce(AabbTree(boxes), boxes, 1.0, rng);
}

TEST(AabbTree, QueryNearFindsTheNearestBox) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 10);
  std::vector<Eigen::AlignedBox3d> boxes;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    boxes.emplace_back(p, p);
  }
  const AabbTree tree(boxes);
  for (int q = 0; q < 50; ++q) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    double best = std::numeric_limits<double>::infinity();
    int visited = 0;
    tree.QueryNear(
        p, [&] { return best; },
        [&](int i) {
          ++visited;
          best = std::min(best, boxes[i].exteriorDistance(p));
        });
    double expected = std::numeric_limits<double>::infinity();
    for (const auto& b : boxes) expected = std::min(expected, b.exteriorDistance(p));
    EXPECT_EQ(best, expected);
    EXPECT_LT(visited, 100);  // pruning works: far fewer than 500 visits
  }
}

// Random boxes of mixed sizes: many small ones and a few large ones, as a part's vertices,
// edges and faces.
std::vector<Eigen::AlignedBox3d> MixedBoxes(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> u(0, 10), small(0, 0.3), large(2, 8);
  std::vector<Eigen::AlignedBox3d> boxes;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d lo(u(rng), u(rng), u(rng));
    const bool big = i % 7 == 0;
    auto size = [&] { return big ? large(rng) : small(rng); };
    boxes.emplace_back(lo, lo + Eigen::Vector3d(size(), size(), size()));
  }
  return boxes;
}

TEST(AabbTree, SurfaceAreaTreeFindsExactlyTheOverlappingBoxes) {
  std::mt19937_64 rng(11);
  const auto boxes = MixedBoxes(rng, 700);
  const AabbTree tree(boxes, AabbTree::Split::kSurfaceArea);
  EXPECT_EQ(tree.size(), 700);
  ExpectQueriesMatchBruteForce(tree, boxes, 0.7, rng);
}

TEST(AabbTree, SurfaceAreaTreeOfIdenticalBoxesStaysShallow) {
  // Every cut costs the same: a tree that took the first cut each time would be 2000 deep and
  // overflow the traversal stack. It must still answer, and find every box.
  const std::vector<Eigen::AlignedBox3d> boxes(
      2000, Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()));
  const AabbTree tree(boxes, AabbTree::Split::kSurfaceArea);
  int found = 0;
  tree.Query(boxes[0], [&](int) { ++found; });
  EXPECT_EQ(found, 2000);
}

TEST(AabbTree, RefitAndPairQueryMatchBruteForce) {
  // Tree A is built at one place, its items then moved by a rigid motion and refitted; the
  // dual traversal must report exactly the overlapping pairs of the moved boxes and B's.
  for (const auto split : {AabbTree::Split::kMedian, AabbTree::Split::kSurfaceArea}) {
    std::mt19937_64 rng(17);
    const auto boxes_a = MixedBoxes(rng, 300), boxes_b = MixedBoxes(rng, 500);
    const AabbTree tree_a(boxes_a, split), tree_b(boxes_b, split);
    const Eigen::Vector3d shift(1.5, -0.5, 2.0);
    std::vector<Eigen::AlignedBox3d> moved;
    for (const auto& b : boxes_a) moved.emplace_back(b.min() + shift, b.max() + shift);
    AabbTreeBoxes refit;
    tree_a.Refit([&](int i) { return moved[i]; }, refit);
    std::set<std::pair<int, int>> found, expected;
    tree_a.QueryPairs(refit, tree_b, [&](int i, int j) {
      EXPECT_TRUE(found.insert({i, j}).second);
    });
    for (int i = 0; i < 300; ++i) {
      for (int j = 0; j < 500; ++j) {
        if (moved[i].intersects(boxes_b[j])) expected.insert({i, j});
      }
    }
    EXPECT_FALSE(expected.empty());
    EXPECT_EQ(found, expected);
  }
}

TEST(AabbTree, BoxesSquaredDistanceMatchesEigen) {
  std::mt19937_64 rng(23);
  const auto boxes = MixedBoxes(rng, 200);
  for (size_t i = 0; i + 1 < boxes.size(); ++i) {
    EXPECT_NEAR(BoxesSquaredDistance(boxes[i], boxes[i + 1]),
                boxes[i].squaredExteriorDistance(boxes[i + 1]), 1e-12);
  }
}

}  // namespace
}  // namespace cfverify::geometry
