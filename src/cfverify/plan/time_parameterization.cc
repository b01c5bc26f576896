#include "cfverify/plan/time_parameterization.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <tuple>
#include <utility>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"

namespace cfverify::plan {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Slack granted to each acceleration constraint of a forward step, relative to its size
// (max_acceleration + |q''| x), used only when the step's constraints contradict each other by
// round-off (x_i a hair above its controllable bound).
constexpr double kStepSlack = 1e-13;

// Largest excess of acceleration (relative to the constraint's size) a forward step accepts to
// land exactly on the controllable bound of the next waypoint, and largest overshoot of that
// bound (relative) it accepts instead to keep to the acceleration.
constexpr double kLandTolerance = 1e-12;

// An output velocity or acceleration over its limit by at most kRoundOff of the limit is
// round-off and is clamped to the limit (the excess seen is < 1e-12); one over by more than
// kLimitTolerance (the promise: every row within its limits to that) is a broken invariant,
// Error kInternal; in between it is left as it is.
constexpr double kRoundOff = 1e-11;
constexpr double kLimitTolerance = 1e-9;

// The waypoints kept (the first of each merged run) and the spline through them.
struct KeptPath {
  std::vector<int> index;   // index of each kept waypoint in the waypoints given
  std::vector<double> cap;  // cap on sdot (+inf: none), the smallest of the merged run
  Eigen::MatrixXd q;        // joints x kept
  Eigen::VectorXd h;        // chord length of each interval (kept - 1)
  Eigen::MatrixXd d1;       // q'(s_i)
  Eigen::MatrixXd d2;       // q''(s_i)
};

void ValidateInputs(const std::vector<Eigen::VectorXd>& waypoints, const PathLimits& limits,
                    const std::vector<double>& max_path_speed) {
  const Eigen::Index m = limits.max_velocity.size();
  if (limits.max_acceleration.size() != m) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat("TimeParameterize: max_acceleration has ", limits.max_acceleration.size(),
                       " joints, max_velocity ", m));
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    for (const auto& [name, value] : {std::pair{"max_velocity", limits.max_velocity[j]},
                                      std::pair{"max_acceleration", limits.max_acceleration[j]}}) {
      if (!(value > 0.0) || !std::isfinite(value)) {
        throw Error(ErrorCode::kInvalidArgument, StrCat("TimeParameterize: ", name, "[", j,
                                                        "] = ", value, " is not > 0 and finite"));
      }
    }
  }
  if (waypoints.empty()) {
    throw Error(ErrorCode::kInvalidArgument, "TimeParameterize: no waypoints");
  }
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    if (waypoints[i].size() != m) {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat("TimeParameterize: waypoint ", i, " has ", waypoints[i].size(),
                         " joints, the limits have ", m));
    }
    for (Eigen::Index j = 0; j < m; ++j) {
      if (!std::isfinite(waypoints[i][j])) {
        throw Error(ErrorCode::kInvalidArgument,
                    StrCat("TimeParameterize: waypoint ", i, ", joint ", j, " = ", waypoints[i][j],
                           " is not finite"));
      }
    }
  }
  if (!max_path_speed.empty() && max_path_speed.size() != waypoints.size()) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat("TimeParameterize: max_path_speed has ", max_path_speed.size(),
                       " values, expected 0 or one per waypoint (", waypoints.size(), ")"));
  }
  for (std::size_t i = 0; i < max_path_speed.size(); ++i) {
    if (!(max_path_speed[i] > 0.0)) {
      throw Error(ErrorCode::kInvalidArgument, StrCat("TimeParameterize: max_path_speed[", i,
                                                      "] = ", max_path_speed[i], " is not > 0"));
    }
  }
}

// Merges the waypoints closer than kMinWaypointGap to the previous kept one; the interval
// lengths are the norms of the differences themselves (not differences of cumulative sums).
KeptPath KeepWaypoints(const std::vector<Eigen::VectorXd>& waypoints,
                       const std::vector<double>& max_path_speed) {
  const Eigen::Index m = waypoints.front().size();
  const int n_given = static_cast<int>(waypoints.size());
  KeptPath p;
  std::vector<double> h;
  p.index.reserve(waypoints.size());
  p.cap.reserve(waypoints.size());
  h.reserve(waypoints.size());
  p.index.push_back(0);
  p.cap.push_back(max_path_speed.empty() ? kInf : max_path_speed[0]);
  for (int i = 1; i < n_given; ++i) {
    const double gap = (waypoints[i] - waypoints[p.index.back()]).norm();
    const double cap = max_path_speed.empty() ? kInf : max_path_speed[i];
    if (gap < kMinWaypointGap) {
      p.cap.back() = std::min(p.cap.back(), cap);
      continue;
    }
    p.index.push_back(i);
    p.cap.push_back(cap);
    h.push_back(gap);
  }
  const Eigen::Index n = static_cast<Eigen::Index>(p.index.size());
  p.q.resize(m, n);
  for (Eigen::Index i = 0; i < n; ++i) p.q.col(i) = waypoints[p.index[i]];
  p.h = Eigen::Map<const Eigen::VectorXd>(h.data(), static_cast<Eigen::Index>(h.size()));
  return p;
}

// The natural cubic spline through (s_i, q_i) of every joint: its second derivatives M_i solve
//   h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (delta_i - delta_{i-1}),
// M_0 = M_{n-1} = 0, delta_i = (q_{i+1} - q_i) / h_i (Thomas algorithm, one factorization for
// all joints); the first derivatives follow from M. Two waypoints: the line, q'' = 0.
void FitSpline(KeptPath& p) {
  const Eigen::Index m = p.q.rows();
  const Eigen::Index n = p.q.cols();
  if (n < 2) {
    p.d1 = Eigen::MatrixXd::Zero(m, n);
    p.d2 = Eigen::MatrixXd::Zero(m, n);
    return;
  }
  p.d1.resize(m, n);  // every column written below
  p.d2.resize(m, n);
  p.d2.col(0).setZero();
  p.d2.col(n - 1).setZero();
  // d1 holds delta_i until the end (one buffer less of the path's size).
  for (Eigen::Index i = 0; i + 1 < n; ++i) p.d1.col(i) = (p.q.col(i + 1) - p.q.col(i)) / p.h[i];
  if (n >= 3) {
    Eigen::VectorXd super(n);  // the eliminated super-diagonal, c'_i
    for (Eigen::Index i = 1; i + 1 < n; ++i) {
      const double sub = p.h[i - 1];
      double diag = 2.0 * (p.h[i - 1] + p.h[i]);
      p.d2.col(i) = 6.0 * (p.d1.col(i) - p.d1.col(i - 1));
      if (i > 1) {
        diag -= sub * super[i - 1];
        p.d2.col(i) -= sub * p.d2.col(i - 1);
      }
      super[i] = p.h[i] / diag;
      p.d2.col(i) /= diag;
    }
    for (Eigen::Index i = n - 3; i >= 1; --i) p.d2.col(i) -= super[i] * p.d2.col(i + 1);
  }
  p.d1.col(n - 1) = p.d1.col(n - 2) + p.h[n - 2] / 6.0 * (p.d2.col(n - 2) + 2.0 * p.d2.col(n - 1));
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    p.d1.col(i) -= p.h[i] / 6.0 * (2.0 * p.d2.col(i) + p.d2.col(i + 1));
  }
}

// Largest x = sdot^2 at each waypoint allowed by the velocity limits and the cap.
Eigen::VectorXd VelocityBounds(const KeptPath& p, const PathLimits& limits) {
  const Eigen::Index n = p.q.cols();
  Eigen::VectorXd bound(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    double b = p.cap[i] * p.cap[i];
    for (Eigen::Index j = 0; j < p.q.rows(); ++j) {
      const double g = std::abs(p.d1(j, i));
      if (g > 0.0) b = std::min(b, (limits.max_velocity[j] / g) * (limits.max_velocity[j] / g));
    }
    bound[i] = b;
  }
  return bound;
}

// A linear constraint of interval i on (a, u), a = x_i and u the interval's path acceleration
// (x_{i+1} = a + 2 h u), scaled so that u's coefficient c is > 0: an upper bound on u,
// c u + d a <= e, or a lower bound, -c u + d a <= e. Always e >= 0: (0, 0) is feasible.
struct Row {
  double c;
  double d;
  double e;
};

// The acceleration constraints of one interval: at both of its ends, and on its mean.
class IntervalRows {
 public:
  explicit IntervalRows(Eigen::Index joints) {
    upper_.reserve(4 * joints + 1);
    lower_.reserve(4 * joints + 1);
  }

  // For every joint j, |row| <= max_acceleration_j for these rows, with x_{i+1} = a + 2 h u
  // (well conditioned however small h is):
  // - at both ends, q'_k u + q''_k x_k for k = i and i + 1; at the far end that is
  //   (q'_{i+1} + 2 h q''_{i+1}) u + q''_{i+1} a;
  // - the mean over the interval, (qd_{i+1} - qd_i) / dt, which is what finite differences of
  //   the rows see: on the spline's cubic piece (q'' linear, mean Mbar, so q'_{i+1} = q'_i +
  //   h Mbar) it is exactly q'_i u + Mbar (x_{i+1} + g) / 2 with g = sdot_i sdot_{i+1} in
  //   [0, (a + x_{i+1}) / 2]; linear in g, so bounded at g = 0, (q'_i + h Mbar) u + Mbar a / 2,
  //   and at g = (a + x_{i+1}) / 2, (q'_i + 1.5 h Mbar) u + Mbar a. On a smooth path this adds
  //   next to nothing; on a noisy one, where the spline bends hard between waypoints, it keeps
  //   the mean acceleration between two rows within the limits too.
  // `a_bound` starts at the bound on a from the velocity limits and the cap, and takes the rows
  // in which u has no part.
  void Build(const KeptPath& p, const PathLimits& limits, Eigen::Index i, double a_bound) {
    upper_.clear();
    lower_.clear();
    a_bound_ = a_bound;
    const double h = p.h[i];
    for (Eigen::Index j = 0; j < p.q.rows(); ++j) {
      const double amax = limits.max_acceleration[j];
      const double mbar = 0.5 * (p.d2(j, i) + p.d2(j, i + 1));
      AddTwoSided(p.d1(j, i), p.d2(j, i), amax);
      AddTwoSided(p.d1(j, i + 1) + 2.0 * h * p.d2(j, i + 1), p.d2(j, i + 1), amax);
      AddTwoSided(p.d1(j, i) + h * mbar, 0.5 * mbar, amax);
      AddTwoSided(p.d1(j, i) + 1.5 * h * mbar, mbar, amax);
    }
  }

  // The largest a from which some u keeps x_{i+1} = a + 2 h u in [0, k_next], the rows
  // x_{i+1} <= k_next and x_{i+1} >= 0 included: the largest root of the concave, piecewise
  // linear g(a) = min upper(a) - max lower(a) (g(0) >= 0). Newton's method from a_bound, each
  // step to where the two active rows cross, decreases to it in a few steps, exactly (a
  // vertex); Fourier-Motzkin elimination (every pair) is the fallback, should round-off stall it.
  double MaxStart(double h, double k_next) {
    upper_.push_back({2.0 * h, 1.0, k_next});
    lower_.push_back({2.0 * h, -1.0, 0.0});
    const double a = MaxStartByNewton();
    const double best = a >= 0.0 ? a : MaxStartByElimination();
    upper_.pop_back();
    lower_.pop_back();
    return std::max(best, 0.0);
  }

  // One step of the forward pass from a = x_i: the path acceleration u of the interval and
  // x_{i+1} = a + 2 h u, the largest the acceleration rows allow, but at most k_next. On the
  // controllable bound x_{i+1} is k_next exactly: following it forward by a + 2 h u would
  // amplify the round-off of the backward pass at every step (the deceleration profile is
  // unstable forward).
  std::pair<double, double> Step(double a, double h, double k_next) const {
    URange range = AccelerationRange(a, 0.0);
    if (range.lo > range.hi) range = AccelerationRange(a, kStepSlack);
    const double u_land = (k_next - a) / (2.0 * h);  // the u that lands on k_next
    if (range.hi < u_land) {
      const double u = std::max(range.hi, -a / (2.0 * h));
      return {u, std::max(a + 2.0 * h * u, 0.0)};
    }
    if (range.lo <= u_land) return {u_land, k_next};
    // a is a hair above k_i (round-off): landing on k_next takes (lo - u_land) c more of the
    // lower bound's acceleration. Land when that is round-off; else (a tiny h) keep to the
    // acceleration if that overshoots k_next by round-off only. Anything else is not round-off:
    // land, and the check of the rows reports the excess.
    if ((range.lo - u_land) * range.lo_c <= kLandTolerance * range.lo_size) return {u_land, k_next};
    const double x_next = a + 2.0 * h * range.lo;
    if (x_next <= k_next * (1.0 + kLandTolerance)) return {range.lo, x_next};
    return {u_land, k_next};
  }

 private:
  // Newton's method for MaxStart; -1 when it cannot decide (no finite start, a step that does
  // not go down, too many steps).
  double MaxStartByNewton() const {
    double a = a_bound_;
    if (!std::isfinite(a)) return -1.0;
    for (int step = 0; step < 64; ++step) {
      const Row* up = nullptr;
      const Row* lo = nullptr;
      double u_hi = kInf;
      double u_lo = -kInf;
      for (const Row& r : upper_) {
        const double v = (r.e - r.d * a) / r.c;
        if (v < u_hi) {
          u_hi = v;
          up = &r;
        }
      }
      for (const Row& r : lower_) {
        const double v = (r.d * a - r.e) / r.c;
        if (v > u_lo) {
          u_lo = v;
          lo = &r;
        }
      }
      if (u_lo <= u_hi) return a;
      if (up == nullptr || lo == nullptr) return -1.0;
      // Where the two active rows cross (as in MaxStartByElimination).
      const double coef = lo->c * up->d + up->c * lo->d;
      const double rhs = lo->c * up->e + up->c * lo->e;
      if (!(coef > 0.0)) return -1.0;
      const double next = std::max(rhs / coef, 0.0);
      if (next == a) return a;  // stalled by round-off: a is the root to round-off
      if (!(next < a)) return -1.0;
      a = next;
    }
    return -1.0;
  }

  // Fourier-Motzkin elimination of u for MaxStart: each upper row against each lower row.
  double MaxStartByElimination() const {
    double best = a_bound_;
    for (const Row& up : upper_) {
      for (const Row& lo : lower_) {
        // lo.c (up row) + up.c (lo row): (lo.c up.d + up.c lo.d) a <= lo.c up.e + up.c lo.e.
        const double coef = lo.c * up.d + up.c * lo.d;
        if (coef <= 0.0) continue;  // holds for every a >= 0, the right side being >= 0
        const double rhs = lo.c * up.e + up.c * lo.e;
        if (rhs < best * coef) best = rhs / coef;
      }
    }
    return best;
  }

  // The range of u the acceleration rows allow at a, each row relaxed by `slack` of its size
  // e + |d| a; lo_c and lo_size: the u coefficient and the size of the row setting lo.
  struct URange {
    double lo = -kInf;
    double hi = kInf;
    double lo_c = 0.0;
    double lo_size = 0.0;
  };
  URange AccelerationRange(double a, double slack) const {
    URange range;
    for (const Row& r : upper_) {
      range.hi = std::min(range.hi, (r.e - r.d * a + slack * (r.e + std::abs(r.d) * a)) / r.c);
    }
    for (const Row& r : lower_) {
      const double size = r.e + std::abs(r.d) * a;
      const double lo = (r.d * a - r.e - slack * size) / r.c;
      if (lo > range.lo) range = {lo, range.hi, r.c, size};
    }
    return range;
  }

  // Adds |c u + d a| <= e; a row without u bounds a alone.
  void AddTwoSided(double c, double d, double e) {
    if (c > 0.0) {
      upper_.push_back({c, d, e});
      lower_.push_back({c, -d, e});
    } else if (c < 0.0) {
      upper_.push_back({-c, -d, e});
      lower_.push_back({-c, d, e});
    } else if (d != 0.0) {
      a_bound_ = std::min(a_bound_, e / std::abs(d));
    }
  }

  std::vector<Row> upper_;
  std::vector<Row> lower_;
  double a_bound_ = kInf;
};

// Time of interval i when sdot is zero at both of its ends (a path of two waypoints, or x
// underflowing to 0): rest to rest as on a line with the larger |q'_j| of the two ends, under
// the path acceleration and speed this allows (triangle or trapezoid). Never 0 or infinite.
double RestToRestTime(const KeptPath& p, const PathLimits& limits, Eigen::Index i) {
  double u = kInf;
  double v = std::min(p.cap[i], p.cap[i + 1]);
  for (Eigen::Index j = 0; j < p.q.rows(); ++j) {
    const double g = std::max(std::abs(p.d1(j, i)), std::abs(p.d1(j, i + 1)));
    if (g > 0.0) {
      u = std::min(u, limits.max_acceleration[j] / g);
      v = std::min(v, limits.max_velocity[j] / g);
    }
  }
  if (!(u < kInf)) u = limits.max_acceleration.minCoeff();  // q' = 0 at both ends: not a path
  if (!(v < kInf)) v = limits.max_velocity.minCoeff();
  const double h = p.h[i];
  return h > v * v / u ? h / v + v / u : 2.0 * std::sqrt(h / u);
}

// Clamps `value` to [-limit, limit] when it is over by round-off; throws kInternal when it is
// over by more than kLimitTolerance (or not a number): never hidden.
double ClampToLimit(double value, double limit, const char* what, int waypoint, Eigen::Index j) {
  const double excess = std::abs(value) - limit;
  if (excess <= 0.0) return value;
  if (excess <= kRoundOff * limit) return std::copysign(limit, value);
  if (excess <= kLimitTolerance * limit) return value;
  throw Error(ErrorCode::kInternal,
              StrCat("TimeParameterize: ", what, " of joint ", j, " at waypoint ", waypoint, " = ",
                     value, " exceeds its limit ", limit));
}

}  // namespace

std::vector<TimedPoint> TimeParameterize(const std::vector<Eigen::VectorXd>& waypoints,
                                         const PathLimits& limits,
                                         const std::vector<double>& max_path_speed) {
  ValidateInputs(waypoints, limits, max_path_speed);
  KeptPath p = KeepWaypoints(waypoints, max_path_speed);
  FitSpline(p);
  const Eigen::Index m = p.q.rows();
  const Eigen::Index n = p.q.cols();

  // Backward pass: k_i, the largest x_i from which the rest of the path can still come to rest.
  const Eigen::VectorXd x_bound = VelocityBounds(p, limits);
  Eigen::VectorXd k(n);
  k[n - 1] = 0.0;
  IntervalRows rows(m);
  for (Eigen::Index i = n - 2; i >= 0; --i) {
    rows.Build(p, limits, i, x_bound[i]);
    k[i] = rows.MaxStart(p.h[i], k[i + 1]);
    if (!std::isfinite(k[i])) {
      throw Error(ErrorCode::kInternal,
                  StrCat("TimeParameterize: no bound on the path speed at waypoint ", p.index[i]));
    }
  }

  // Forward pass: from rest, the largest x every step allows within the controllable bounds.
  Eigen::VectorXd x(n);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(std::max<Eigen::Index>(n - 1, 1));
  x[0] = 0.0;
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    rows.Build(p, limits, i, x_bound[i]);
    std::tie(u[i], x[i + 1]) = rows.Step(x[i], p.h[i], k[i + 1]);
    if (i + 2 == n) x[i + 1] = 0.0;
  }

  // Times, s and the rows.
  std::vector<TimedPoint> out(static_cast<std::size_t>(n));
  double t = 0.0;
  double s = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    TimedPoint& pt = out[static_cast<std::size_t>(i)];
    pt.waypoint = p.index[i];
    pt.t = t;
    pt.s = s;
    pt.q = waypoints[p.index[i]];
    const double sdot = std::sqrt(x[i]);
    const double ui = n == 1 ? 0.0 : u[std::min(i, n - 2)];
    pt.qd = p.d1.col(i) * sdot;
    pt.qdd = p.d1.col(i) * ui + p.d2.col(i) * x[i];
    for (Eigen::Index j = 0; j < m; ++j) {
      pt.qd[j] = ClampToLimit(pt.qd[j], limits.max_velocity[j], "velocity", pt.waypoint, j);
      pt.qdd[j] =
          ClampToLimit(pt.qdd[j], limits.max_acceleration[j], "acceleration", pt.waypoint, j);
    }
    if (i + 1 == n) break;
    // dt = h / mean sdot, sdot being linear in t on the interval.
    const double root_sum = sdot + std::sqrt(x[i + 1]);
    double dt = 2.0 * p.h[i] / root_sum;
    if (!(root_sum > 0.0) || !std::isfinite(dt)) dt = RestToRestTime(p, limits, i);
    // A step below the resolution of t still moves t on by one ulp: t strictly increases.
    t = std::max(t + dt, std::nextafter(t, kInf));
    s += p.h[i];
  }
  return out;
}

}  // namespace cfverify::plan
