#include "cfverify/plan/time_parameterization.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "cfverify/common/random.h"
#include "cfverify/common/testing.h"

namespace cfverify::plan {
namespace {

using Eigen::VectorXd;
using ::testing::HasSubstr;

constexpr double kPi = std::numbers::pi;
// The promise of the header: every row within its limits to this relative excess.
constexpr double kLimitTolerance = 1e-9;

PathLimits Limits(const VectorXd& v, const VectorXd& a) { return {v, a}; }

PathLimits UniformLimits(int joints, double v, double a) {
  return {VectorXd::Constant(joints, v), VectorXd::Constant(joints, a)};
}

VectorXd Vec(std::initializer_list<double> values) {
  VectorXd v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (const double x : values) v[i++] = x;
  return v;
}

// n waypoints evenly spaced on the segment from..to.
std::vector<VectorXd> Line(const VectorXd& from, const VectorXd& to, int n) {
  std::vector<VectorXd> w;
  for (int i = 0; i < n; ++i) w.push_back(from + (to - from) * (static_cast<double>(i) / (n - 1)));
  return w;
}

// Rest-to-rest minimum time over a distance d at speed <= v and acceleration <= a: the
// trapezoid d / v + v / a when d > v^2 / a, else the triangle 2 sqrt(d / a).
double AnalyticTime(double d, double v, double a) {
  return d > v * v / a ? d / v + v / a : 2.0 * std::sqrt(d / a);
}

// Upper bound on the grid's excess time over the analytic optimum on a line (q' = unit
// direction, q'' = 0). On the grid, |x_{i+1} - x_i| <= 2 a h and x_i <= v^2 give x_i <=
// x*(s_i), x* = min(2 a s, v^2, 2 a (D - s)) the continuous optimum (so the grid is never
// faster), and the samples x*(s_i) are feasible on the grid, so they are its optimum. On an
// interval where x* is linear the grid's time 2 h / (sqrt x_i + sqrt x_{i+1}) is the exact
// kinematics; only the intervals holding a kink of x* (two for the trapezoid, one for the
// triangle) are slower. On such an interval every x lies in [x_peak - 2 a h, x_peak]
// (|dx*/ds| <= 2 a), so both times lie in [h / sqrt(x_peak), h / sqrt(x_peak - 2 a h)]: the
// excess is O(a h^2 / x_peak^1.5). Plus round-off in the sum of the times.
double GridTimeExcess(double d, double v, double a, double h) {
  const double x_peak = std::min(v * v, a * d);
  const double per_kink = h * (1.0 / std::sqrt(x_peak - 2.0 * a * h) - 1.0 / std::sqrt(x_peak));
  return 2.0 * per_kink + 1e-12 * AnalyticTime(d, v, a);
}

// The checks every result must pass: one row per kept waypoint in order, q the waypoint given,
// t and s from 0 and strictly increasing, s the cumulative chord, rest at both ends, every
// velocity and acceleration finite and within its limit (relative kLimitTolerance).
void ExpectValidRows(const std::vector<TimedPoint>& rows, const std::vector<VectorXd>& waypoints,
                     const PathLimits& limits) {
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows.front().waypoint, 0);
  EXPECT_EQ(rows.front().t, 0.0);
  EXPECT_EQ(rows.front().s, 0.0);
  EXPECT_EQ(rows.front().qd.norm(), 0.0);
  EXPECT_EQ(rows.back().qd.norm(), 0.0);
  const Eigen::Index m = limits.max_velocity.size();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const TimedPoint& r = rows[k];
    ASSERT_GE(r.waypoint, 0);
    ASSERT_LT(r.waypoint, static_cast<int>(waypoints.size()));
    ASSERT_EQ(r.q, waypoints[r.waypoint]) << k;
    ASSERT_EQ(r.qd.size(), m);
    ASSERT_EQ(r.qdd.size(), m);
    ASSERT_TRUE(std::isfinite(r.t)) << k;
    ASSERT_TRUE(r.qd.allFinite()) << k;
    ASSERT_TRUE(r.qdd.allFinite()) << k;
    for (Eigen::Index j = 0; j < m; ++j) {
      ASSERT_LE(std::abs(r.qd[j]), limits.max_velocity[j] * (1.0 + kLimitTolerance))
          << "row " << k << " joint " << j;
      ASSERT_LE(std::abs(r.qdd[j]), limits.max_acceleration[j] * (1.0 + kLimitTolerance))
          << "row " << k << " joint " << j;
    }
    if (k > 0) {
      const TimedPoint& prev = rows[k - 1];
      ASSERT_GT(r.waypoint, prev.waypoint) << k;
      ASSERT_GT(r.t, prev.t) << k;
      ASSERT_GT(r.s, prev.s) << k;
      const double chord = (r.q - prev.q).norm();
      ASSERT_NEAR(r.s - prev.s, chord, 1e-12 * (1.0 + r.s)) << k;
    }
  }
}

// --- Straight lines --------------------------------------------------------------------------

// One joint, D = 1 at v = 0.45, a = 1: v^2 / a = 0.2025 < D, the trapezoid. The kinks of the
// optimal profile (s = v^2 / 2a = 0.10125 and D - 0.10125) fall between the waypoints.
TEST(TimeParameterization, StraightLineTrapezoidTakesTheAnalyticTime) {
  const double d = 1.0, v = 0.45, a = 1.0;
  const int n = 1001;
  const double h = d / (n - 1);
  const std::vector<VectorXd> w = Line(Vec({0.3}), Vec({0.3 + d}), n);
  const PathLimits limits = UniformLimits(1, v, a);
  const std::vector<TimedPoint> rows = TimeParameterize(w, limits);
  ExpectValidRows(rows, w, limits);
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(n));
  const double exact = AnalyticTime(d, v, a);
  EXPECT_GE(rows.back().t, exact * (1.0 - 1e-12));
  EXPECT_LE(rows.back().t, exact + GridTimeExcess(d, v, a, h));
  EXPECT_NEAR(rows.back().s, d, 1e-12);
  // The cruise is at the velocity limit.
  EXPECT_NEAR(rows[n / 2].qd[0], v, 1e-12);
}

// One joint going down, D = 0.2 at v = 0.5, a = 1: v^2 / a = 0.25 > D, the triangle, peak at
// s = 0.1, midway between two waypoints (999 intervals).
TEST(TimeParameterization, StraightLineTriangleTakesTheAnalyticTime) {
  const double d = 0.2, v = 0.5, a = 1.0;
  const int n = 1000;
  const double h = d / (n - 1);
  const std::vector<VectorXd> w = Line(Vec({0.0}), Vec({-d}), n);
  const PathLimits limits = UniformLimits(1, v, a);
  const std::vector<TimedPoint> rows = TimeParameterize(w, limits);
  ExpectValidRows(rows, w, limits);
  const double exact = AnalyticTime(d, v, a);
  EXPECT_GE(rows.back().t, exact * (1.0 - 1e-12));
  EXPECT_LE(rows.back().t, exact + GridTimeExcess(d, v, a, h));
  // Moving in -q: negative velocities. The peak x = sdot^2 is within 2 a h of a D (the
  // waypoints next to the peak are within h of it), so sdot within 2 a h / (2 sqrt(a D - 2 a h)).
  double peak = 0.0;
  for (const TimedPoint& r : rows) {
    EXPECT_LE(r.qd[0], 0.0);
    peak = std::max(peak, -r.qd[0]);
  }
  EXPECT_LE(peak, std::sqrt(a * d) * (1.0 + 1e-12));
  EXPECT_GE(peak, std::sqrt(a * d) - a * h / std::sqrt(a * d - 2.0 * a * h));
}

// Four joints on a line: travels (1, -2, 0.5, 0). Limit-to-travel ratios: joint 0 v/D = 1,
// a/D = 2; joint 1 v/D = 0.5, a/D = 1; joint 2 v/D = 0.8, a/D = 1.6; joint 3 does not move (its
// q' is 0: no constraint). Joint 1 governs: the time is its own rest-to-rest optimum over 2 rad
// at (1, 2), it reaches its limits, the others stay under theirs.
TEST(TimeParameterization, MultiJointLineIsGovernedByTheTightestJoint) {
  const VectorXd from = Vec({0.1, 0.2, -0.3, 0.7});
  const VectorXd travel = Vec({1.0, -2.0, 0.5, 0.0});
  const int n = 2001;
  const std::vector<VectorXd> w = Line(from, from + travel, n);
  const PathLimits limits = Limits(Vec({1.0, 1.0, 0.4, 0.01}), Vec({2.0, 2.0, 0.8, 0.01}));
  const std::vector<TimedPoint> rows = TimeParameterize(w, limits);
  ExpectValidRows(rows, w, limits);
  const double length = travel.norm();
  const double h = length / (n - 1);
  // In path terms: sdot <= v_1 / |e_1|, sddot <= a_1 / |e_1|, e = travel / length; the
  // governing joint's own time is the path's time. The grid excess scales the same way.
  const double e1 = 2.0 / length;
  const double exact = AnalyticTime(2.0, 1.0, 2.0);
  EXPECT_NEAR(exact, AnalyticTime(length, 1.0 / e1, 2.0 / e1), 1e-12);
  EXPECT_GE(rows.back().t, exact * (1.0 - 1e-12));
  EXPECT_LE(rows.back().t, exact + GridTimeExcess(length, 1.0 / e1, 2.0 / e1, h));
  Eigen::VectorXd peak_v = Eigen::VectorXd::Zero(4), peak_a = Eigen::VectorXd::Zero(4);
  for (const TimedPoint& r : rows) {
    peak_v = peak_v.cwiseMax(r.qd.cwiseAbs());
    peak_a = peak_a.cwiseMax(r.qdd.cwiseAbs());
  }
  EXPECT_NEAR(peak_v[1], 1.0, 1e-9);
  EXPECT_NEAR(peak_a[1], 2.0, 1e-9);
  EXPECT_NEAR(peak_v[0], 0.5, 1e-9);  // half of joint 1's travel
  EXPECT_NEAR(peak_v[2], 0.25, 1e-9);
  EXPECT_LT(peak_v[3], 1e-12);
}

// --- Curves ------------------------------------------------------------------------------------

// n waypoints on a circle of radius r about the origin in two joints, from angle 0 through
// `turns` turns.
std::vector<VectorXd> Circle(double r, double turns, int n) {
  std::vector<VectorXd> w;
  for (int i = 0; i < n; ++i) {
    const double theta = 2.0 * kPi * turns * i / (n - 1);
    w.push_back(Vec({r * std::cos(theta), r * std::sin(theta)}));
  }
  return w;
}

// The curve r(x) = (x, kAmp sin(pi x), kRise x), x in [0, 2], in three joints: smooth, curved,
// and straight at both ends (r'' = 0 at x = 0 and 2), where the natural spline's q'' = 0 is
// then right.
constexpr double kAmp = 0.3;
constexpr double kRise = 0.1;

VectorXd SineCurve(double x) { return Vec({x, kAmp * std::sin(kPi * x), kRise * x}); }

// Its derivatives by its arc length s at x: with r' = dr/dx, g = |r'|, d/ds = (1/g) d/dx:
// q_ss = r'' / g^2 - r' (r'.r'') / g^4; q_sss by a central difference of q_ss in x (step 1e-5,
// error ~1e-10 relative, far below the margins it is used with).
VectorXd SineCurveQss(double x) {
  const VectorXd r1 = Vec({1.0, kAmp * kPi * std::cos(kPi * x), kRise});
  const VectorXd r2 = Vec({0.0, -kAmp * kPi * kPi * std::sin(kPi * x), 0.0});
  const double g2 = r1.squaredNorm();
  return r2 / g2 - r1 * (r1.dot(r2) / (g2 * g2));
}

VectorXd SineCurveQsss(double x) {
  const double step = 1e-5;
  const double g = std::sqrt(1.0 + std::pow(kAmp * kPi * std::cos(kPi * x), 2) + kRise * kRise);
  return (SineCurveQss(x + step) - SineCurveQss(x - step)) / (2.0 * step * g);
}

// The finite-difference accelerations of the rows, (qd_{k+1} - qd_k) / dt, are within the
// limits: TimeParameterize bounds them (the interval's mean acceleration, exactly linear in
// sdot_k sdot_{k+1} on the spline). To round-off: 1e-9 of the limit, and the rounding of qd
// (~1e-12 of vmax, a clamp of a round-off excess included) divided by dt.
void ExpectFiniteDifferenceAccelerationsWithinLimits(const std::vector<TimedPoint>& rows,
                                                     const PathLimits& limits) {
  for (std::size_t k = 0; k + 1 < rows.size(); ++k) {
    const double dt = rows[k + 1].t - rows[k].t;
    for (Eigen::Index j = 0; j < limits.max_velocity.size(); ++j) {
      const double fd = (rows[k + 1].qd[j] - rows[k].qd[j]) / dt;
      const double amax = limits.max_acceleration[j];
      ASSERT_LE(std::abs(fd), amax * (1.0 + 1e-9) + 1e-12 * limits.max_velocity[j] / dt)
          << "interval " << k << " joint " << j;
    }
  }
}

// Finite differences on the dense sine curve (5001 waypoints, h ~ 5e-4). On an interval the
// timed motion is q(t) = Q(s(t)), Q the spline's cubic piece and s(t) with the constant path
// acceleration u, and qd_k, qd_{k+1} are its exact velocities at the ends, so by the error of
// the trapezoid rule
//   |(q_{k+1} - q_k) / dt - (qd_k + qd_{k+1}) / 2| <= dt^2 / 12 max |d3q/dt3|,
// d3q/dt3 = Q''' sdot^3 + 3 Q'' sdot u, i.e. <= (dt^2 sig^3 |Q'''| + 3 dt sig |dsdot| |Q''|) / 12,
// sig the larger sdot of the interval and dsdot = sdot_{k+1} - sdot_k = u dt. The spline's
// derivatives are the curve's to O(h^2) relative (the natural end condition being right here)
// and |Q'| = 1 to O(h^2), so the bound takes the curve's derivatives and sdot = |qd|, with a
// factor 2 for these approximations, plus 1e-11 of round-off. The accelerations: within the
// limits (ExpectFiniteDifferenceAccelerationsWithinLimits).
TEST(TimeParameterization, FiniteDifferencesAgreeOnASmoothCurve) {
  const int n = 5001;
  std::vector<VectorXd> w;
  for (int i = 0; i < n; ++i) w.push_back(SineCurve(2.0 * i / (n - 1)));
  const PathLimits limits = UniformLimits(3, 1.0, 2.0);
  const std::vector<TimedPoint> rows = TimeParameterize(w, limits);
  ExpectValidRows(rows, w, limits);
  ExpectFiniteDifferenceAccelerationsWithinLimits(rows, limits);
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(n));
  for (int k = 0; k + 1 < n; ++k) {
    const TimedPoint& a = rows[k];
    const TimedPoint& b = rows[k + 1];
    const double dt = b.t - a.t;
    const double sig = std::max(a.qd.norm(), b.qd.norm());
    const double dsdot = std::abs(b.qd.norm() - a.qd.norm()) + 1e-5 * sig;
    const VectorXd q2 = SineCurveQss(a.q[0]).cwiseAbs().cwiseMax(SineCurveQss(b.q[0]).cwiseAbs());
    const VectorXd q3 = SineCurveQsss(a.q[0]).cwiseAbs().cwiseMax(SineCurveQsss(b.q[0]).cwiseAbs());
    for (int j = 0; j < 3; ++j) {
      const double bound =
          2.0 * (dt * dt * sig * sig * sig * q3[j] + 3.0 * dt * sig * dsdot * q2[j]) / 12.0 + 1e-11;
      const double error = std::abs((b.q[j] - a.q[j]) / dt - 0.5 * (a.qd[j] + b.qd[j]));
      ASSERT_LE(error, bound) << "interval " << k << " joint " << j;
    }
  }
}

// A circle of radius R = 0.5 in two joints, three turns, amax = 1, vmax far away. With s the
// arc length, q' = (-sin, cos), q'' = -(cos, sin) / R and qdd = q' u + q'' sdot^2:
// - |qdd|^2 = u^2 + sdot^4 / R^2 <= 2 amax^2 everywhere: sdot <= 2^(1/4) sqrt(amax R);
// - where a joint's q' is 0 (theta a multiple of pi / 2) its qdd is -sdot^2 / R whatever u is:
//   sdot <= sqrt(amax R) there;
// - x = sdot^2 = amax R (1 - exp(-2 min(s, L - s) / R)) is feasible (|qdd_j| <= |u| + x / R
//   <= amax), so the optimum takes at most L / sqrt(amax R) + 2 ln 2 sqrt(R / amax) (each ramp
//   loses R / sqrt(amax R) times integral_0^inf ((1 - e^(-2y))^(-1/2) - 1) dy = ln 2), and at
//   least L / (2^(1/4) sqrt(amax R)).
// The spline is the circle to O(h^2) (h / R = 2e-3): 1e-3 on the pointwise bounds; the grid's
// x is linear between waypoints and meets the constraints there (and in each interval's mean),
// not everywhere: O(h / R) on the time, 1%.
TEST(TimeParameterization, CircleSpeedIsLimitedBySqrtOfAccelerationTimesRadius) {
  const double r = 0.5, amax = 1.0;
  const int quarter = 785;  // waypoints per quarter turn: arc step 1.0e-3
  const int n = 12 * quarter + 1;
  const std::vector<VectorXd> w = Circle(r, 3.0, n);
  const PathLimits limits = UniformLimits(2, 100.0, amax);
  const std::vector<TimedPoint> rows = TimeParameterize(w, limits);
  ExpectValidRows(rows, w, limits);
  ExpectFiniteDifferenceAccelerationsWithinLimits(rows, limits);
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(n));
  const double v_circle = std::sqrt(amax * r);
  for (int k = 0; k < n; ++k) {
    const double sdot = rows[k].qd.norm();
    ASSERT_LE(sdot, std::pow(2.0, 0.25) * v_circle * (1.0 + 1e-3)) << k;
    if (k % quarter == 0) {
      ASSERT_LE(sdot, v_circle * (1.0 + 1e-3)) << k;
    }
  }
  const double length = 6.0 * kPi * r;
  const double t = rows.back().t;
  EXPECT_GE(t, length / (std::pow(2.0, 0.25) * v_circle) * (1.0 - 1e-3));
  EXPECT_LE(t, (length / v_circle + 2.0 * std::log(2.0) * std::sqrt(r / amax)) * 1.01);
}

// --- The path-speed cap ----------------------------------------------------------------------

// A line of length 2 along (0.6, 0.8), vmax 10 (far), amax 1: the path acceleration is at most
// A = min(1 / 0.6, 1 / 0.8) = 1.25. Caps 0.3 at waypoint 500 and 0.5 at 1200, none elsewhere:
// sdot (= |qd|, q' being the unit direction) is at most the cap there and reaches it (2 A s
// exceeds 0.3^2 at s = 0.5 and 0.3^2 + 2 A 0.7 exceeds 0.5^2); everywhere sdot^2 <= cap^2 +
// 2 A |s - s_cap| for each cap (the acceleration limit).
TEST(TimeParameterization, PathSpeedCapBoundsSdotAtTheCappedWaypoints) {
  const int n = 2001;
  const std::vector<VectorXd> w = Line(Vec({0.0, 0.0}), Vec({1.2, 1.6}), n);
  const PathLimits limits = UniformLimits(2, 10.0, 1.0);
  std::vector<double> caps(n, std::numeric_limits<double>::infinity());
  caps[500] = 0.3;
  caps[1200] = 0.5;
  const std::vector<TimedPoint> rows = TimeParameterize(w, limits, caps);
  ExpectValidRows(rows, w, limits);
  const double accel = 1.25;
  for (const int c : {500, 1200}) {
    const double sdot = rows[c].qd.norm();
    EXPECT_LE(sdot, caps[c] * (1.0 + 1e-9)) << c;
    EXPECT_GE(sdot, caps[c] * (1.0 - 1e-9)) << c;
    for (int k = 0; k < n; ++k) {
      const double x = rows[k].qd.squaredNorm();
      const double reach = caps[c] * caps[c] + 2.0 * accel * std::abs(rows[k].s - rows[c].s);
      ASSERT_LE(x, reach * (1.0 + 1e-9)) << k << " vs the cap at " << c;
    }
  }
}

// A uniform cap c = 0.4 on the same line: c is the speed limit, the time the trapezoid
// length / c + c / A, to the grid's excess (GridTimeExcess).
TEST(TimeParameterization, UniformCapGivesLengthOverCapPlusTheRamps) {
  const int n = 2001;
  const double length = 2.0, cap = 0.4, accel = 1.25;
  const std::vector<VectorXd> w = Line(Vec({0.0, 0.0}), Vec({1.2, 1.6}), n);
  const PathLimits limits = UniformLimits(2, 10.0, 1.0);
  const std::vector<TimedPoint> rows = TimeParameterize(w, limits, std::vector<double>(n, cap));
  ExpectValidRows(rows, w, limits);
  const double exact = AnalyticTime(length, cap, accel);
  EXPECT_GE(rows.back().t, exact * (1.0 - 1e-12));
  EXPECT_LE(rows.back().t, exact + GridTimeExcess(length, cap, accel, length / (n - 1)));
  for (const TimedPoint& r : rows) EXPECT_LE(r.qd.norm(), cap * (1.0 + 1e-9));
}

// --- Irregular paths -------------------------------------------------------------------------

// A dense path like a compliant controller's: 20000 steps of 1e-3 along a line in 6 joints with
// a random zigzag of +-1e-4 on every joint (seeded). Its spline's q'' is large (~1e-4 / h^2):
// slow, but every row within the limits, finite and monotone, and so are the finite-difference
// accelerations (without the bound on the mean acceleration they go up to 76 % over).
TEST(TimeParameterization, NoisyDensePathStaysWithinTheLimits) {
  std::mt19937_64 rng(20240611);
  const VectorXd dir = VectorXd::LinSpaced(6, 1.0, 2.0).normalized();
  std::vector<VectorXd> w;
  for (int i = 0; i < 20000; ++i) {
    VectorXd q = dir * (1e-3 * i);
    for (int j = 0; j < 6; ++j) q[j] += 1e-4 * (2.0 * Uniform01(rng) - 1.0);
    w.push_back(q);
  }
  const PathLimits limits =
      Limits(Vec({1.0, 1.0, 2.0, 2.0, 3.0, 3.0}), Vec({2.0, 2.0, 4.0, 4.0, 8.0, 8.0}));
  const std::vector<TimedPoint> rows = TimeParameterize(w, limits);
  ExpectValidRows(rows, w, limits);
  ExpectFiniteDifferenceAccelerationsWithinLimits(rows, limits);
  EXPECT_EQ(rows.size(), w.size());
}

// Waypoints crowding towards a point on a curve in two joints (gaps shrinking geometrically
// from 1e-3 by 0.3 a step, to ~1e-24), then moving on: the gaps below kMinWaypointGap merge, the
// tiny intervals kept sit next to normal ones and the spline is wild there; still valid.
TEST(TimeParameterization, CrowdedWaypointsStayWithinTheLimits) {
  std::vector<VectorXd> w{Vec({0.0, 0.0})};
  double x = 0.0;
  for (int i = 0; i < 200; ++i) w.push_back(Vec({x += 1e-3, std::sin(x)}));
  double gap = 1e-3;
  for (int i = 0; i < 40; ++i) w.push_back(Vec({x += (gap *= 0.3), std::sin(x)}));
  for (int i = 0; i < 200; ++i) w.push_back(Vec({x += 1e-3, std::sin(x)}));
  const PathLimits limits = UniformLimits(2, 1.0, 2.0);
  const std::vector<TimedPoint> rows = TimeParameterize(w, limits);
  ExpectValidRows(rows, w, limits);
  ExpectFiniteDifferenceAccelerationsWithinLimits(rows, limits);
  // 1e-3 0.3^k >= ~1e-12 (the chord being a little longer than the x step) for k <= 17.
  EXPECT_GE(rows.size(), 200u + 17u + 200u);
  EXPECT_LT(rows.size(), w.size());
}

// A planner-like path: 30 random waypoints in 6 joints, steps up to 0.2 rad per joint, ending
// with a reversal (A, B, A, B) and with a joint that never moves (q' = 0 throughout).
TEST(TimeParameterization, CoarseRandomPathStaysWithinTheLimits) {
  std::mt19937_64 rng(7);
  std::vector<VectorXd> w;
  VectorXd q = VectorXd::Zero(6);
  for (int i = 0; i < 30; ++i) {
    for (int j = 0; j < 5; ++j) q[j] += 0.2 * (2.0 * Uniform01(rng) - 1.0);
    w.push_back(q);
  }
  w.push_back(w[w.size() - 2]);
  w.push_back(w[w.size() - 2]);
  const PathLimits limits =
      Limits(Vec({1.0, 1.5, 2.0, 1.0, 3.0, 0.5}), Vec({2.0, 3.0, 1.0, 5.0, 8.0, 0.1}));
  const std::vector<TimedPoint> rows = TimeParameterize(w, limits);
  ExpectValidRows(rows, w, limits);
  ExpectFiniteDifferenceAccelerationsWithinLimits(rows, limits);
  EXPECT_EQ(rows.size(), w.size());
  for (const TimedPoint& r : rows) EXPECT_EQ(r.qd[5], 0.0);
}

// --- Merged and degenerate paths -------------------------------------------------------------

// Collinear waypoints (q' is the unit direction, sdot = |qd|) with duplicates: a run keeps its
// first waypoint; a cap given on a merged waypoint holds at the kept one (the run's smallest).
TEST(TimeParameterization, DuplicateWaypointsAreMergedIntoTheFirstOfTheirRun) {
  const VectorXd p0 = Vec({0.0, 0.0}), p1 = Vec({0.1, 0.0}), p2 = Vec({0.3, 0.0});
  const VectorXd tiny = Vec({0.5e-12, 0.5e-12});  // norm 7.1e-13 < kMinWaypointGap
  const std::vector<VectorXd> w{p0, p0, p1, p1 + tiny, p2, p2};
  const PathLimits limits = UniformLimits(2, 1.0, 1.0);
  const std::vector<TimedPoint> rows = TimeParameterize(w, limits);
  ExpectValidRows(rows, w, limits);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].waypoint, 0);
  EXPECT_EQ(rows[1].waypoint, 2);
  EXPECT_EQ(rows[2].waypoint, 4);
  EXPECT_NEAR(rows[2].s, 0.3, 1e-15);
  EXPECT_GT(rows[1].qd.norm(), 0.1);
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<double> caps{inf, inf, inf, 0.01, inf, inf};
  const std::vector<TimedPoint> capped = TimeParameterize(w, limits, caps);
  ExpectValidRows(capped, w, limits);
  ASSERT_EQ(capped.size(), 3u);
  EXPECT_LE(capped[1].qd.norm(), 0.01 * (1.0 + 1e-9));
  EXPECT_GT(capped.back().t, rows.back().t);
}

// A gap just over kMinWaypointGap is kept: a 2e-12 interval inside a normal path, valid.
TEST(TimeParameterization, AGapJustOverTheMinimumIsKept) {
  const VectorXd p1 = Vec({0.1, 0.0});
  const std::vector<VectorXd> w{Vec({0.0, 0.0}), p1, p1 + Vec({0.0, 2e-12}), Vec({0.1, 0.1}),
                                Vec({0.2, 0.2})};
  const PathLimits limits = UniformLimits(2, 1.0, 1.0);
  const std::vector<TimedPoint> rows = TimeParameterize(w, limits);
  ExpectValidRows(rows, w, limits);
  EXPECT_EQ(rows.size(), 5u);
}

TEST(TimeParameterization, ASingleWaypointGivesOnePointAtTimeZero) {
  const PathLimits limits = UniformLimits(3, 1.0, 1.0);
  for (const std::vector<VectorXd>& w :
       {std::vector<VectorXd>{Vec({0.1, 0.2, 0.3})},
        std::vector<VectorXd>{Vec({0.1, 0.2, 0.3}), Vec({0.1, 0.2, 0.3}),
                              Vec({0.1, 0.2, 0.3 + 1e-13})}}) {
    const std::vector<TimedPoint> rows = TimeParameterize(w, limits);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0].waypoint, 0);
    EXPECT_EQ(rows[0].t, 0.0);
    EXPECT_EQ(rows[0].s, 0.0);
    EXPECT_EQ(rows[0].q, w[0]);
    EXPECT_EQ(rows[0].qd, VectorXd::Zero(3));
    EXPECT_EQ(rows[0].qdd, VectorXd::Zero(3));
  }
}

// Two waypoints: one interval at rest at both ends, which the grid cannot time (x = 0 at both
// of its ends); it takes the rest-to-rest optimum of the line, in path terms sdot <=
// min_j vmax_j / |e_j| (and the caps), sddot <= min_j amax_j / |e_j|, e the unit direction.
// Travel (0.3, 0.4), length 0.5, e = (0.6, 0.8): triangle at vmax 1 (A = min(2 / 0.6, 1 / 0.8)
// = 1.25), trapezoid with a cap 0.2.
TEST(TimeParameterization, TwoWaypointsTakeTheRestToRestTimeOfTheLine) {
  const std::vector<VectorXd> w{Vec({1.0, 1.0}), Vec({1.3, 1.4})};
  const PathLimits limits = Limits(Vec({1.0, 1.0}), Vec({2.0, 1.0}));
  const std::vector<TimedPoint> rows = TimeParameterize(w, limits);
  ExpectValidRows(rows, w, limits);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_NEAR(rows[1].t, AnalyticTime(0.5, 1.0 / 0.8, 1.25), 1e-12);
  EXPECT_NEAR(rows[1].s, 0.5, 1e-15);
  const std::vector<TimedPoint> capped = TimeParameterize(w, limits, {0.2, 0.3});
  ASSERT_EQ(capped.size(), 2u);
  EXPECT_NEAR(capped[1].t, AnalyticTime(0.5, 0.2, 1.25), 1e-12);
}

// --- Invalid arguments -----------------------------------------------------------------------

TEST(TimeParameterization, InvalidArgumentsThrow) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<VectorXd> w{Vec({0.0, 0.0}), Vec({0.1, 0.0}), Vec({0.2, 0.1})};
  const PathLimits ok = UniformLimits(2, 1.0, 1.0);
  const auto invalid = ErrorCode::kInvalidArgument;
  EXPECT_NO_THROW(TimeParameterize(w, ok, {inf, 1.0, inf}));

  // Limits.
  for (const double bad : {0.0, -1.0, nan, inf}) {
    PathLimits l = ok;
    l.max_velocity[1] = bad;
    EXPECT_CFV_ERROR(TimeParameterize(w, l), invalid, HasSubstr("max_velocity[1]"));
    l = ok;
    l.max_acceleration[0] = bad;
    EXPECT_CFV_ERROR(TimeParameterize(w, l), invalid, HasSubstr("max_acceleration[0]"));
  }
  EXPECT_CFV_ERROR(TimeParameterize(w, UniformLimits(3, 1.0, 1.0)), invalid,
                   HasSubstr("waypoint 0 has 2 joints, the limits have 3"));
  EXPECT_CFV_ERROR(TimeParameterize(w, Limits(Vec({1.0, 1.0}), Vec({1.0}))), invalid,
                   HasSubstr("max_acceleration has 1 joints, max_velocity 2"));

  // Waypoints.
  EXPECT_CFV_ERROR(TimeParameterize({}, ok), invalid, HasSubstr("no waypoints"));
  std::vector<VectorXd> bad = w;
  bad[2] = Vec({0.0, 0.0, 0.0});
  EXPECT_CFV_ERROR(TimeParameterize(bad, ok), invalid,
                   HasSubstr("waypoint 2 has 3 joints, the limits have 2"));
  for (const double value : {nan, inf, -inf}) {
    bad = w;
    bad[1][1] = value;
    EXPECT_CFV_ERROR(TimeParameterize(bad, ok), invalid, HasSubstr("waypoint 1, joint 1"));
  }

  // Caps.
  for (const double cap : {0.0, -0.5, nan, -inf}) {
    EXPECT_CFV_ERROR(TimeParameterize(w, ok, {1.0, cap, 1.0}), invalid,
                     HasSubstr("max_path_speed[1]"));
  }
  EXPECT_CFV_ERROR(TimeParameterize(w, ok, {1.0, 1.0}), invalid,
                   HasSubstr("max_path_speed has 2 values, expected 0 or one per waypoint (3)"));
}

}  // namespace
}  // namespace cfverify::plan
