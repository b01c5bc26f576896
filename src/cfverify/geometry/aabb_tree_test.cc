#include "cfverify/geometry/aabb_tree.h"

#include <random>
#include <set>

#include <gtest/gtest.h>

namespace cfverify::geometry {
namespace {

TEST(AabbTree, QueryFindsExactlyTheOverlappingBoxes) {
  // Against a brute-force scan, on random boxes.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 10), s(0, 0.5);
  std::vector<Eigen::AlignedBox3d> boxes;
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d lo(u(rng), u(rng), u(rng));
    boxes.emplace_back(lo, lo + Eigen::Vector3d(s(rng), s(rng), s(rng)));
  }
  const AabbTree tree(boxes);
  for (int q = 0; q < 100; ++q) {
    const Eigen::Vector3d lo(u(rng), u(rng), u(rng));
    const Eigen::AlignedBox3d query(lo, lo + Eigen::Vector3d::Constant(1.0));
    std::set<int> found, expected;
    tree.Query(query, [&](int i) { EXPECT_TRUE(found.insert(i).second); });
    for (int i = 0; i < 1000; ++i) {
      if (boxes[i].intersects(query)) expected.insert(i);
    }
    EXPECT_EQ(found, expected);
  }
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

}  // namespace
}  // namespace cfverify::geometry
