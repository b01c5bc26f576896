#include "cfverify/geometry/primitives.h"

#include <random>

#include <gtest/gtest.h>

namespace cfverify::geometry {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

TEST(SegmentSegmentClosest, SkewSegmentsMatchHandDerivation) {
  // x-axis segment and a segment parallel to y at height 2 crossing above x = 0.5.
  double s, t;
  Vector3d cp, cq;
  const double d =
      SegmentSegmentClosest({0, 0, 0}, {1, 0, 0}, {0.5, -1, 2}, {0.5, 1, 2}, &s, &t, &cp, &cq);
  EXPECT_NEAR(d, 2.0, 1e-15);
  EXPECT_NEAR(s, 0.5, 1e-15);
  EXPECT_NEAR(t, 0.5, 1e-15);
}

TEST(SegmentSegmentClosest, ParallelAndEndpointCases) {
  EXPECT_NEAR(SegmentSegmentClosest({0, 0, 0}, {1, 0, 0}, {2, 1, 0}, {3, 1, 0}, nullptr, nullptr,
                                    nullptr, nullptr),
              std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(SegmentSegmentClosest({0, 0, 0}, {1, 0, 0}, {0.2, 1, 0}, {0.8, 1, 0}, nullptr,
                                    nullptr, nullptr, nullptr),
              1.0, 1e-15);
}

TEST(SegmentSegmentClosest, NeverBeatenBySampling) {
  // Invariant: no sampled pair of points is closer than the reported minimum.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3d p0(u(rng), u(rng), u(rng)), p1(u(rng), u(rng), u(rng));
    const Vector3d q0(u(rng), u(rng), u(rng)), q1(u(rng), u(rng), u(rng));
    const double d = SegmentSegmentClosest(p0, p1, q0, q1, nullptr, nullptr, nullptr, nullptr);
    for (int i = 0; i <= 20; ++i) {
      for (int j = 0; j <= 20; ++j) {
        const Vector3d a = p0 + (i / 20.0) * (p1 - p0), b = q0 + (j / 20.0) * (q1 - q0);
        ASSERT_GE((a - b).norm(), d - 1e-12);
      }
    }
  }
}

TEST(SegmentCapsuleInterval2d, MatchesHandDerivation) {
  // Horizontal line y = 0.5 from x = -2 to 2 against the capsule of radius 1 around
  // [(0,0), (1,0)]: inside for x in [-sqrt(0.75), 1 + sqrt(0.75)].
  double t0, t1;
  ASSERT_TRUE(SegmentCapsuleInterval2d({-2, 0.5}, {2, 0.5}, {0, 0}, {1, 0}, 1.0, &t0, &t1));
  EXPECT_NEAR(-2 + 4 * t0, -std::sqrt(0.75), 1e-12);
  EXPECT_NEAR(-2 + 4 * t1, 1 + std::sqrt(0.75), 1e-12);
  EXPECT_FALSE(SegmentCapsuleInterval2d({-2, 1.5}, {2, 1.5}, {0, 0}, {1, 0}, 1.0, &t0, &t1));
}

TEST(ClipConvexPolygon2d, OverlapOfTwoSquares) {
  const std::vector<Vector2d> a = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  const std::vector<Vector2d> b = {{1, 1}, {3, 1}, {3, 3}, {1, 3}};
  std::vector<Vector2d> out, scratch;
  ClipConvexPolygon2d(a, b, out, scratch);
  EXPECT_NEAR(std::abs(PolygonArea2d(out)), 1.0, 1e-15);
  // Clockwise subject gives the same area.
  const std::vector<Vector2d> a_cw = {{0, 0}, {0, 2}, {2, 2}, {2, 0}};
  ClipConvexPolygon2d(a_cw, b, out, scratch);
  EXPECT_NEAR(std::abs(PolygonArea2d(out)), 1.0, 1e-15);
}

TEST(MeasureMinus, SubtractsMergedIntervals) {
  std::vector<std::pair<double, double>> removed = {{0.5, 0.7}, {0.1, 0.2}, {0.6, 0.9}};
  EXPECT_NEAR(MeasureMinus({{0.0, 1.0}}, removed), 1.0 - 0.1 - 0.4, 1e-15);
}

}  // namespace
}  // namespace cfverify::geometry
