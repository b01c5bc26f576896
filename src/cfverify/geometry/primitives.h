#pragma once

// Small exact geometric primitives on points, segments and polygons, used by contact
// detection. All are allocation-free unless they take an output vector.

#include <algorithm>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace cfverify::geometry {

// Closest point to p on segment [a, b]; t in [0, 1] is its parameter (a + t (b - a)).
Eigen::Vector3d ClosestPointOnSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                      const Eigen::Vector3d& b, double* t = nullptr);

// Closest points between segments [p0, p1] and [q0, q1]: c_p = p0 + s (p1 - p0),
// c_q = q0 + t (q1 - q0), with s, t in [0, 1]. Returns the distance |c_p - c_q|. Handles
// parallel and degenerate segments (Ericson, Real-Time Collision Detection, 5.1.9).
double SegmentSegmentClosest(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                             const Eigen::Vector3d& q0, const Eigen::Vector3d& q1, double* s,
                             double* t, Eigen::Vector3d* c_p, Eigen::Vector3d* c_q);

// Distance from the 2-D point q to the segment [a, b], and its square (for comparisons
// against a squared tolerance, without a square root).
double PointSegmentDistance2d(const Eigen::Vector2d& q, const Eigen::Vector2d& a,
                              const Eigen::Vector2d& b);
// Inline: the contact rules call it in their inner loops.
inline double PointSegmentSquaredDistance2d(const Eigen::Vector2d& q, const Eigen::Vector2d& a,
                                            const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - q).squaredNorm();
}

// Proper crossing of the 2-D segments [p0, p1] and [q0, q1]: true when they intersect at a
// single point; s and t are the parameters of that point on each. Parallel segments never
// cross properly.
bool SegmentCrossing2d(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                       const Eigen::Vector2d& q0, const Eigen::Vector2d& q1, double* s, double* t);

// The interval of t in [0, 1] where the point a + t (b - a) lies within distance r of the
// segment [c, d] (the intersection of a line with a capsule, which is convex). Returns false
// when it is empty.
bool SegmentCapsuleInterval2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                              const Eigen::Vector2d& c, const Eigen::Vector2d& d, double r,
                              double* t0, double* t1);

// Clips the polygon `subject` (any orientation, convex) against the convex counter-clockwise
// polygon `clip` (Sutherland-Hodgman); the result goes to `out`, `scratch` is working space
// (neither allocates once their capacity suffices).
void ClipConvexPolygon2d(const std::vector<Eigen::Vector2d>& subject,
                         const std::vector<Eigen::Vector2d>& clip,
                         std::vector<Eigen::Vector2d>& out, std::vector<Eigen::Vector2d>& scratch);

// Signed area of a 2-D polygon (positive when counter-clockwise).
double PolygonArea2d(const std::vector<Eigen::Vector2d>& polygon);

// Total length of `intervals` minus their overlap with `removed`, both lists of [t0, t1]
// intervals; `removed` is sorted and merged in place.
double MeasureMinus(const std::vector<std::pair<double, double>>& intervals,
                    std::vector<std::pair<double, double>>& removed);

}  // namespace cfverify::geometry
