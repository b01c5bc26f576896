#pragma once

// Time parameterization of a joint-space path (docs/plan.md, "Time"): the joint vectors of a
// path, passed in order from rest to rest as fast as the joint velocity and acceleration limits
// (and an optional cap on the path speed at each waypoint) allow.
//
// The path q(s) is the natural cubic spline through the waypoints, parameterized by the chord
// length s in joint space (consecutive waypoints closer than kMinWaypointGap are merged). Its
// timing is the time-optimal one on the waypoint grid (a phase-plane method in the style of
// TOPP-RA): x = sdot^2 is linear in s between two waypoints, the path acceleration u = sddot
// constant on each interval, and at both ends of every interval
//   |q'_j(s) sdot| <= max_velocity_j,  |q'_j(s) u + q''_j(s) sdot^2| <= max_acceleration_j,
//   sdot <= max_path_speed (when given, at the waypoints);
// also the interval's mean acceleration, (qd_{i+1} - qd_i) / (t_{i+1} - t_i), is within
// max_acceleration (a linear bound on it: time_parameterization.cc, IntervalRows::Build).
// A backward pass finds, per waypoint, the largest x from which the rest of the path can still
// come to rest (exactly: u eliminated from the interval's linear constraints); a forward pass
// then takes the largest x every step allows. O(waypoints x joints^2); no randomness.
//
// So every row is within the limits, and so are the finite-difference accelerations between
// rows (to round-off). The finite-difference velocities (q_{i+1} - q_i) / dt match
// (qd_i + qd_{i+1}) / 2 to O(h^2) on a smooth dense path (h the spacing), less well where the
// spline bends hard between waypoints (a noisy path, a coarse one): the rows are exact samples
// of the motion along the spline, not along the chords (time_parameterization_test.cc).

#include <vector>

#include <Eigen/Core>

namespace cfverify::plan {

// Waypoints closer than this (joint-space norm, rad) are one waypoint.
inline constexpr double kMinWaypointGap = 1e-12;

struct PathLimits {
  Eigen::VectorXd max_velocity;      // per joint, > 0 (rad/s, m/s)
  Eigen::VectorXd max_acceleration;  // per joint, > 0 (rad/s^2, m/s^2)
};

// One waypoint of the timed path.
struct TimedPoint {
  int waypoint = 0;    // index into the waypoints given
  double t = 0.0;      // s, from the path's start
  double s = 0.0;      // chord length from the start (rad)
  Eigen::VectorXd q;   // = the waypoint
  Eigen::VectorXd qd;  // q'(s) sdot
  // q'(s) u + q''(s) sdot^2, u of the interval that starts here (of the last interval at the
  // last point; 0 on a path of two waypoints).
  Eigen::VectorXd qdd;
};

// Times the path through `waypoints` (at least one; all of the same size as the limits) from
// rest to rest. `max_path_speed` is empty or holds one cap per waypoint (rad/s of s; +inf: none;
// > 0); a merged waypoint's cap applies to the one kept (the smallest of the run). Returns one
// TimedPoint per waypoint kept (the first of each merged run), t strictly increasing, qd
// zero at both ends; a single (or all-merged) waypoint gives one point at t = 0. Two waypoints
// are one interval at rest at both ends, which the grid cannot time: it takes the rest-to-rest
// optimum along the line (triangle or trapezoid), qd = qdd = 0 in both rows (which finite
// differences cannot reproduce: densify such a path first if that matters).
// Throws Error(kInvalidArgument) for limits that are not > 0 and finite or not of the
// waypoints' size, no waypoints, a waypoint of the wrong size or not finite, a cap that is not
// > 0, or caps not one per waypoint; Error(kInternal) should a row exceed a limit by more than
// 1e-9 of it (a broken invariant, never expected; round-off is clamped).
std::vector<TimedPoint> TimeParameterize(const std::vector<Eigen::VectorXd>& waypoints,
                                         const PathLimits& limits,
                                         const std::vector<double>& max_path_speed = {});

}  // namespace cfverify::plan
