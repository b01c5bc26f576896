#pragma once

// A pose of the closing tests (closing_test.cc, verify_test.cc): a cube's edge crossing a box's
// edge at a given distance from the box's vertex, with a given gap.

#include <cmath>

#include "cfverify/common/pose.h"

namespace cfverify::contact::testing {

// X_BA for a cube A of half side `cube_half` (its frame at its centre, edges along its axes)
// and a box B of half sizes `box_half` (its frame at its centre). A's edge along its y axis at
// local (x, z) = (-h, -h) lies along t = (-1, 0, 1)/sqrt(2), tangent to B's top edge along y
// at (x, z) = (box_half.x, box_half.z), the gap g along that edge's outward bisector
// n = (1, 0, 1)/sqrt(2), crossing it a distance s from B's vertex
// v = (box_half.x, -box_half.y, box_half.z). A's body lies on the +n side. While g is open, v
// is sqrt(s^2 + g^2) from A's edge; once it is closed, s.
inline Pose CubeEdgeAcrossBoxEdge(const Eigen::Vector3d& box_half, double cube_half, double s,
                                  double g) {
  const double r = std::sqrt(0.5);
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0.5, r, 0.5);   // A's x
  R.col(1) = Eigen::Vector3d(-r, 0.0, r);    // A's y: the edge, t
  R.col(2) = Eigen::Vector3d(0.5, -r, 0.5);  // A's z
  const Eigen::Vector3d n(r, 0.0, r);
  const Eigen::Vector3d crossing(box_half.x(), -box_half.y() + s, box_half.z());
  Pose X = Pose::Identity();
  X.linear() = R;
  // A's edge point at local y = 0 is X * (-h, 0, -h) = -h (1, 0, 1) + the translation.
  X.translation() = crossing + g * n + cube_half * Eigen::Vector3d(1, 0, 1);
  return X;
}

}  // namespace cfverify::contact::testing
