// Inverse kinematics: closed forms for two 6R families detected from the chain's geometry
// (parallel axes 2-3 with a spherical wrist; parallel axes 2-3-4, the UR family), the sampled set
// of a 7-joint chain, and KDL's LMA as the numerical fallback.
//
// Both closed forms use the product of exponentials, everything at q = 0 in the base frame:
//   X(q) = T1(q1) T2(q2) ... T6(q6) X(0),  Ti(t) p = r_i + Rot(w_i, t) (p - r_i),
// with w_i the unit axis of joint i (its URDF sign included) and r_i a point on it. Joint zero
// offsets and axis signs are thereby part of the measured w_i, r_i, X(0); nothing is assumed
// about DH parameters.
//
// A. Spherical wrist (axes 2, 3 parallel; axes 4, 5, 6 meet in W0).
//  1. Wrist centre. T4 T5 T6 fix W0, so the goal's wrist centre is W = X_goal * p_tip_W
//     (p_tip_W: W0 in the tip frame at q = 0) and W = T1(q1) T2 T3 W0.
//  2. q1. T2 and T3 rotate about lines parallel to u = w_2, so they keep u . p. Hence
//     u . T1(q1)^-1 W = u . W0, i.e. A cos q1 + B sin q1 = C with
//       A = (u - (w1.u) w1) . d,  B = (w1 x u) . d,  C = u.W0 - u.r1 - (w1.u)(w1.d),  d = W - r1:
//     two solutions q1 = atan2(B, A) +- acos(C / hypot(A, B)) (shoulder front / back).
//  3. q3. With W1 = T1(q1)^-1 W, the planar two-link problem in the plane normal to u: the
//     distance from axis 2 to W1, |P(W1 - r2)| (P: projection on the plane), must equal
//     |a + Rot(w3, q3) v| with a = P(r3 - r2), v = P(W0 - r3):
//       2 a.v cos q3 + 2 a.(w3 x v) sin q3 = |P(W1 - r2)|^2 - |a|^2 - |v|^2  (elbow up / down).
//  4. q2: the rotation about u taking P(T3(q3) W0 - r2) to P(W1 - r2).
//  5. Wrist: R_G = (R1 R2 R3)^T R_goal R(0)^T = Rot(w4, q4) Rot(w5, q5) Rot(w6, q6). Then
//     t = R_G w6 = Rot(w4, q4) Rot(w5, q5) w6 (Paden-Kahan subproblem 2): c = Rot(w5, q5) w6
//     satisfies w4.c = w4.t, w5.c = w5.w6, |c| = 1, two solutions c = alpha w4 + beta w5 +-
//     gamma (w4 x w5); q5 rotates w6 to c about w5, q4 rotates c to t about w4, q6 follows
//     from Rot(w6, q6) = (Rot(w4, q4) Rot(w5, q5))^T R_G (wrist flip / no flip).
// Singular sets, where the solution set is not finite: W on axis 1 (A = B = 0), the two
// shoulder roots merging (|C| = hypot(A, B)), the arm stretched or folded (elbow roots merge),
// axis 6 aligned with axis 4 (t parallel to w4). There the answer is an empty list (kSingular).
//
// B. Parallel middle axes (axes 2, 3, 4 parallel to u, axis 1 and axis 5 not parallel to u,
//    axes 5 and 6 meet in a point W0 and are not parallel: UR3/5/10/16 and e-series).
//  1. q1. T6 fixes W0 (on axis 6) and T5 fixes it too (on axis 5), so
//     T2 T3 T4 W0 = T1(q1)^-1 W with W = X_goal * p_tip_W, and T2, T3, T4 keep u . p: the same
//     equation as A.2, u . T1(q1)^-1 W = u . W0, two roots (shoulder left / right). For a UR
//     this is the familiar "wrist-2 point at distance d4 from the plane through axis 1".
//  2. q5. With R_G1 = R1^T R_goal R(0)^T = R2 R3 R4 R5 R6 and R2 R3 R4 a rotation about u
//     (R_i = Rot(w_i, q_i), w_i = +-u), the u-component of R_G1 w6 = R2 R3 R4 R5 w6 is that of
//     R5 w6: u . Rot(w5, q5) w6 = u . t1 (t1 = R_G1 w6), i.e.
//       A5 cos q5 + B5 sin q5 = u.t1 - K5,  A5 = u.w6 - (w5.w6)(w5.u),  B5 = u.(w5 x w6),
//       K5 = (w5.w6)(w5.u):  two roots (wrist up / down). They merge when axis 6 is parallel to
//     u, i.e. to axis 4 (UR: q5 = 0, the wrist singularity: only q4 + q6 is determined).
//  3. q6. u^T R_G1 = u^T R5 R6 (u^T R2 R3 R4 = u^T), so Rot(w6, q6) m = R5^T u with
//     m = R_G1^T u: the angle about w6 from m to R5^T u (both have the same component along w6
//     by step 2, so the problem is well posed whenever R5^T u is not along w6).
//  4. q2, q3, q4. G = T2 T3 T4 = T1^-1 X_goal X(0)^-1 T6^-1 T5^-1 is now known. T4 fixes r4,
//     so T2 T3 r4 = G r4: the planar two-link problem of A.3 and A.4 with W1 = G r4 and
//     v = P(r4 - r3) (elbow up / down); then q4 is the angle about w4 taking n4 (any unit
//     vector normal to u) to R3^T R2^T R_G n4, R_G the rotation of G.
//  So up to 2 (shoulder) x 2 (wrist) x 2 (elbow) = 8 branches. Singular sets: W0 on axis 1
//  or the shoulder roots merging (step 1), axis 6 parallel to axis 4 (step 2), the arm stretched
//  or folded (step 4), axis 4 on axis 2 (q2 undetermined).
//
// C. 7 joints (sampled redundancy): see SolveSampledRedundancy.

#include "cfverify/robot/ik.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/robot/kinematics_internal.h"

namespace cfverify::robot {

using Eigen::Vector3d;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using internal::ClosedFormGeometry;
using internal::RobotModelData;

std::string_view IkStatusName(IkStatus status) {
  switch (status) {
    case IkStatus::kSolved:
      return "solved";
    case IkStatus::kUnreachable:
      return "unreachable";
    case IkStatus::kSingular:
      return "singular";
    case IkStatus::kOutsideLimits:
      return "outside_limits";
    case IkStatus::kNotFound:
      return "not_found";
  }
  return "not_found";
}

std::string_view IkMethodName(IkMethod method) {
  switch (method) {
    case IkMethod::kAuto:
      return "auto";
    case IkMethod::kClosedForm:
      return "closed_form";
    case IkMethod::kNumerical:
      return "numerical";
    case IkMethod::kSampledRedundancy:
      return "sampled_redundancy";
  }
  return "auto";
}

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Joint values within this of a limit (pure rounding) are moved onto it (rad or m).
constexpr double kLimitSlack = 1e-12;
// Newton iterations of a continuation step's corrector (7 joints): the predictor lands within
// about max_gap^2 of the curve, which quadratic convergence reaches 1e-9 from in 3-4.
constexpr int kCorrectorIterations = 8;
// Geometric tolerance of the closed-form detection, relative to the arm's length (the closed
// form's small residual errors are removed by the Newton refinement).
constexpr double kDetectRelTolerance = 1e-7;

// Angle in [-pi, pi).
double WrapAngle(double a) {
  if (a >= -kPi && a < kPi) return a;
  const double w = a - kTwoPi * std::floor((a + kPi) / kTwoPi);
  return w < kPi ? w : w - kTwoPi;  // guard the rounding at the upper end
}

// Closest points of the lines (p1, d1) and (p2, d2), unit directions, not parallel.
void ClosestPoints(const Vector3d& p1, const Vector3d& d1, const Vector3d& p2, const Vector3d& d2,
                   Vector3d* c1, Vector3d* c2) {
  const Vector3d r = p1 - p2;
  const double b = d1.dot(d2);
  const double d = d1.dot(r);
  const double e = d2.dot(r);
  const double den = 1.0 - b * b;
  const double s = (b * e - d) / den;
  const double t = (e - b * d) / den;
  *c1 = p1 + s * d1;
  *c2 = p2 + t * d2;
}

double DistanceToLine(const Vector3d& p, const Vector3d& point, const Vector3d& dir) {
  const Vector3d d = p - point;
  return (d - dir.dot(d) * dir).norm();
}

// The rotation vector w with Rot(w) R = R_goal (base frame), for the Newton steps.
Vector3d RotationError(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_goal) {
  const Eigen::AngleAxisd aa(Eigen::Matrix3d(R_goal * R.transpose()));
  return aa.angle() * aa.axis();
}

}  // namespace

namespace internal {

namespace {

// The joint axes (w) and a point of each (r) at q = 0, in the base frame, for every movable
// joint; returns the tip's pose there and the summed segment lengths. The chain is still
// private to the loader here, so evaluating its segments (which touches KDL's mutable joint
// caches) is safe.
Pose MeasureAxes(const RobotModelData& data, std::vector<Vector3d>* w, std::vector<Vector3d>* r,
                 double* length) {
  KDL::Frame T = KDL::Frame::Identity();
  for (unsigned k = 0; k < data.chain.getNrOfSegments(); ++k) {
    const KDL::Segment& segment = data.chain.getSegment(k);
    if (segment.getJoint().getType() != KDL::Joint::Fixed) {
      const KDL::Vector axis = T.M * segment.getJoint().JointAxis();
      const KDL::Vector origin = T * segment.getJoint().JointOrigin();
      w->push_back(Vector3d(axis.x(), axis.y(), axis.z()).normalized());
      r->push_back(Vector3d(origin.x(), origin.y(), origin.z()));
    }
    const KDL::Frame step = segment.pose(0.0);
    *length += step.p.Norm();
    T = T * step;
  }
  return ToPose(T);
}

// MeasureAxes for a 6-joint chain, into the closed form's arrays.
Pose AxesAtZero(const RobotModelData& data, ClosedFormGeometry* g, double* length) {
  std::vector<Vector3d> w, r;
  const Pose X0 = MeasureAxes(data, &w, &r, length);
  for (int i = 0; i < 6; ++i) {
    g->w[i] = w[i];
    g->r[i] = r[i];
  }
  return X0;
}

// Family A (spherical wrist) on the axes measured by AxesAtZero.
bool DetectSphericalWrist(const Pose& X0, double length, ClosedFormGeometry* g,
                          ClosedFormIkInfo* info, std::string* reason) {
  const double tol = kDetectRelTolerance * std::max(length, 1e-3);
  const double angle_tol = kDetectRelTolerance;
  const auto& w = g->w;
  const auto& r = g->r;
  if (w[1].cross(w[2]).norm() > angle_tol) {
    *reason = StrCat("axes 2 and 3 are not parallel (angle ",
                     std::asin(std::min(1.0, w[1].cross(w[2]).norm())), " rad)");
    return false;
  }
  if (w[0].cross(w[1]).norm() < 1e-6) {
    *reason = "axis 1 is parallel to axes 2 and 3 (a planar arm)";
    return false;
  }
  if (w[3].cross(w[4]).norm() < 1e-6) {
    *reason = "axes 4 and 5 are parallel: not a spherical wrist";
    return false;
  }
  if (w[4].cross(w[5]).norm() < 1e-6) {
    *reason = "axes 5 and 6 are parallel: not a spherical wrist";
    return false;
  }
  Vector3d c4, c5;
  ClosestPoints(r[3], w[3], r[4], w[4], &c4, &c5);
  if ((c4 - c5).norm() > tol) {
    *reason = StrCat("axes 4, 5, 6 do not meet in a point (axes 4 and 5 are ", (c4 - c5).norm(),
                     " m apart): not a spherical wrist");
    return false;
  }
  const Vector3d W0 = 0.5 * (c4 + c5);
  const double d6 = DistanceToLine(W0, r[5], w[5]);
  if (d6 > tol) {
    *reason = StrCat("axes 4, 5, 6 do not meet in a point (axis 6 passes ", d6,
                     " m from where axes 4 and 5 meet): not a spherical wrist");
    return false;
  }
  const Vector3d u = w[1];
  auto P = [&u](const Vector3d& x) -> Vector3d { return x - u.dot(x) * u; };
  g->a = P(r[2] - r[1]);
  g->v = P(W0 - r[2]);
  if (g->a.norm() < tol || g->v.norm() < tol) {
    *reason = StrCat("degenerate arm: axis 2 to axis 3 is ", g->a.norm(),
                     " m, axis 3 to the wrist centre ", g->v.norm(), " m");
    return false;
  }
  g->family = ClosedFormFamily::kSphericalWrist;
  info->family = ClosedFormFamily::kSphericalWrist;
  g->r[3] = g->r[4] = g->r[5] = W0;
  g->W0 = W0;
  g->p_tip_W = X0.inverse() * W0;
  g->R0 = X0.linear();
  g->c = u.dot(W0);
  g->scale = g->a.norm() + g->v.norm();
  // Any unit vector perpendicular to w6.
  const Vector3d trial = std::abs(w[5].x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  g->n6 = (trial - w[5].dot(trial) * w[5]).normalized();

  info->shoulder_axes_perpendicular = std::abs(w[0].dot(w[1])) < angle_tol;
  info->wrist_centre_base = W0;
  Vector3d foot1, foot2;
  ClosestPoints(r[0], w[0], r[1], w[1], &foot1, &foot2);
  info->shoulder_offset = (foot1 - foot2).norm();
  info->upper_arm = g->a.norm();
  info->forearm = g->v.norm();
  info->elbow_offset = std::abs((W0 - r[1]).dot(u.cross(g->a).normalized()));
  info->lateral_offset = u.dot(W0 - foot2);
  *reason = info->shoulder_axes_perpendicular
                ? "closed form: ortho-parallel arm with a spherical wrist"
                : "closed form: parallel axes 2-3 (axis 1 oblique) with a spherical wrist";
  return true;
}

// Family B (parallel middle axes 2, 3, 4) on the axes measured by AxesAtZero; `g` may hold
// family A's partial results, everything it needs is set here.
bool DetectParallelMiddleAxes(const Pose& X0, double length, ClosedFormGeometry* g,
                              ClosedFormIkInfo* info, std::string* reason) {
  const double tol = kDetectRelTolerance * std::max(length, 1e-3);
  const double angle_tol = kDetectRelTolerance;
  const auto& w = g->w;
  const Vector3d u = w[1];
  if (w[1].cross(w[2]).norm() > angle_tol || w[1].cross(w[3]).norm() > angle_tol) {
    *reason = StrCat("axes 2, 3, 4 are not parallel (angles ",
                     std::asin(std::min(1.0, w[1].cross(w[2]).norm())), " and ",
                     std::asin(std::min(1.0, w[1].cross(w[3]).norm())), " rad)");
    return false;
  }
  if (w[0].cross(u).norm() < 1e-6) {
    *reason = "axis 1 is parallel to axes 2, 3, 4 (a planar arm)";
    return false;
  }
  if (w[4].cross(u).norm() < 1e-6) {
    *reason = "axis 5 is parallel to axes 2, 3, 4";
    return false;
  }
  if (w[4].cross(w[5]).norm() < 1e-6) {
    *reason = "axes 5 and 6 are parallel";
    return false;
  }
  Vector3d c5, c6;
  ClosestPoints(g->r[4], w[4], g->r[5], w[5], &c5, &c6);
  if ((c5 - c6).norm() > tol) {
    *reason = StrCat("axes 5 and 6 do not meet (they are ", (c5 - c6).norm(), " m apart)");
    return false;
  }
  const Vector3d W0 = 0.5 * (c5 + c6);
  auto P = [&u](const Vector3d& x) -> Vector3d { return x - u.dot(x) * u; };
  g->a = P(g->r[2] - g->r[1]);
  g->v = P(g->r[3] - g->r[2]);
  if (g->a.norm() < tol || g->v.norm() < tol) {
    *reason = StrCat("degenerate arm: axis 2 to axis 3 is ", g->a.norm(), " m, axis 3 to axis 4 ",
                     g->v.norm(), " m");
    return false;
  }
  g->family = ClosedFormFamily::kParallelMiddleAxes;
  g->r[4] = g->r[5] = W0;
  g->W0 = W0;
  g->p_tip_W = X0.inverse() * W0;
  g->R0 = X0.linear();
  g->X0_inverse = X0.inverse();
  g->c = u.dot(W0);
  g->scale = g->a.norm() + g->v.norm();
  const Vector3d trial6 = std::abs(w[5].x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  g->n6 = (trial6 - w[5].dot(trial6) * w[5]).normalized();
  g->n4 = g->a.normalized();
  const double k56 = w[4].dot(w[5]);
  g->A5 = u.dot(w[5]) - k56 * w[4].dot(u);
  g->B5 = u.dot(w[4].cross(w[5]));
  g->K5 = k56 * w[4].dot(u);
  if (std::hypot(g->A5, g->B5) < 1e-6) {
    *reason = "axis 6 keeps its direction along axes 2, 3, 4 when joint 5 turns";
    return false;
  }

  info->family = ClosedFormFamily::kParallelMiddleAxes;
  info->shoulder_axes_perpendicular = std::abs(w[0].dot(u)) < angle_tol;
  info->wrist_centre_base = W0;
  Vector3d foot1, foot2;
  ClosestPoints(g->r[0], w[0], g->r[1], w[1], &foot1, &foot2);
  info->shoulder_offset = (foot1 - foot2).norm();
  info->upper_arm = g->a.norm();
  info->forearm = g->v.norm();
  info->elbow_offset = std::abs((g->r[3] - g->r[1]).dot(u.cross(g->a).normalized()));
  info->lateral_offset = u.dot(W0 - foot2);
  info->wrist_offset = DistanceToLine(W0, g->r[3], w[3]);
  *reason = StrCat("closed form: three parallel middle axes (2, 3, 4), axis 1 ",
                   info->shoulder_axes_perpendicular ? "perpendicular" : "oblique",
                   " to them, axes 5 and 6 meeting in a point (a UR-type offset wrist, not "
                   "spherical)");
  return true;
}

}  // namespace

IkKind ClassifyIk(const RobotModelData& data, ClosedFormGeometry* g, ClosedFormIkInfo* info,
                  RedundantIkInfo* redundant, std::string* reason) {
  const int n = static_cast<int>(data.joints.size());
  for (const JointInfo& j : data.joints) {
    if (j.type == JointType::kPrismatic) {
      *reason = StrCat("the closed form needs 6 revolute joints; joint '", j.name,
                       "' is prismatic; numerical IK");
      return IkKind::kNumerical;
    }
  }
  if (n == 7) {
    redundant->default_sampled_joint = 6;
    // The shoulder dual (RedundantIkInfo::shoulder_dual), measured like the closed forms.
    std::vector<Vector3d> w, r;
    double length = 0.0;
    MeasureAxes(data, &w, &r, &length);
    const double tol = kDetectRelTolerance * std::max(length, 1e-3);
    redundant->shoulder_dual = std::abs(w[0].dot(w[1])) < kDetectRelTolerance &&
                               w[0].cross(w[2]).norm() < kDetectRelTolerance &&
                               DistanceToLine(r[1], r[0], w[0]) < tol &&
                               DistanceToLine(r[2], r[0], w[0]) < tol;
    *reason = StrCat(
        "7 revolute joints: redundant (one joint more than a pose needs), so a reachable pose has "
        "infinitely many solutions (curves in joint space) and no finite list holds them all; the "
        "IK returns a sampled set, not complete: points along every such curve it finds, the "
        "curves found with joint 7 (",
        data.joints[6].name, ") fixed at values over its range",
        redundant->shoulder_dual ? "; axes 1-3 form a spherical shoulder, so each solution has "
                                   "a dual (q1 + pi, -q2, q3 + pi)"
                                 : "");
    return IkKind::kRedundant;
  }
  if (n != 6) {
    *reason = StrCat("the closed form needs 6 revolute joints; the chain has ", n, " joints");
    return IkKind::kNumerical;
  }
  double length = 0.0;
  const Pose X0 = AxesAtZero(data, g, &length);
  const std::array<Vector3d, 6> r_measured = g->r;
  std::string why_not_spherical;
  if (DetectSphericalWrist(X0, length, g, info, &why_not_spherical)) {
    *reason = why_not_spherical;
    return IkKind::kClosedForm;
  }
  g->r = r_measured;  // family A may have moved r[3..5]
  std::string why_not_parallel;
  if (DetectParallelMiddleAxes(X0, length, g, info, &why_not_parallel)) {
    *reason = why_not_parallel;
    return IkKind::kClosedForm;
  }
  *reason = StrCat(why_not_spherical, "; nor three parallel middle axes: ", why_not_parallel);
  return IkKind::kNumerical;
}

}  // namespace internal

namespace {

// A rotation angle with its cosine and sine (the closed form carries them along so that no
// rotation matrix needs sin/cos again).
struct Angle {
  double value = 0.0;
  double c = 1.0;
  double s = 0.0;
};

// Rodrigues on a vector: Rot(w, angle) v = c v + s (w x v) + (1 - c) (w . v) w. Pass -s for
// the inverse rotation.
Vector3d Rotate(const Vector3d& w, double c, double s, const Vector3d& v) {
  return c * v + s * w.cross(v) + ((1.0 - c) * w.dot(v)) * w;
}

// The angle about unit `axis` taking the part of x normal to the axis onto that of y; false when
// either part is shorter than min_norm.
bool AngleBetween(const Vector3d& axis, const Vector3d& x, const Vector3d& y, Angle* angle,
                  double min_norm = 1e-12) {
  const Vector3d xp = x - axis.dot(x) * axis;
  const Vector3d yp = y - axis.dot(y) * axis;
  const double n2 = xp.squaredNorm() * yp.squaredNorm();
  if (!(n2 >= min_norm * min_norm * min_norm * min_norm)) return false;
  const double inv = 1.0 / std::sqrt(n2);
  angle->c = xp.dot(yp) * inv;
  angle->s = axis.dot(xp.cross(yp)) * inv;
  angle->value = std::atan2(angle->s, angle->c);
  return true;
}

// The two roots of A cos t + B sin t = C, as phi +- delta with cos phi = A / R, sin phi = B / R,
// cos delta = C / R (R = hypot(A, B) > 0, |C| < R).
void TwoRoots(double A, double B, double C, double R, Angle roots[2]) {
  const double cp = A / R, sp = B / R, cd = C / R;
  const double sd = std::sqrt(std::max(0.0, 1.0 - cd * cd));
  for (int k = 0; k < 2; ++k) {
    const double sign = k == 0 ? 1.0 : -1.0;
    roots[k].c = cp * cd - sign * sp * sd;
    roots[k].s = sp * cd + sign * cp * sd;
    roots[k].value = std::atan2(roots[k].s, roots[k].c);
  }
}

// Both families' q1: the two roots of A cos q1 + B sin q1 = C that keep u . T1(q1)^-1 W =
// u . W0 (W: the goal's point X_goal * p_tip_W, fixed by the joints after 3 (family A) or on
// axes 5 and 6 (family B)). False, with *singular set when the goal is at a singularity, when
// there are no two distinct roots (W on axis 1, the roots merging, or out of reach).
bool ShoulderRoots(const ClosedFormGeometry& g, const Vector3d& W, double sing_tol, Angle q1s[2],
                   bool* singular) {
  const auto& w = g.w;
  const Vector3d& u = w[1];
  const double L = g.scale;
  const Vector3d d = W - g.r[0];
  const double k01 = w[0].dot(u);
  const double A1 = (u - k01 * w[0]).dot(d);
  const double B1 = w[0].cross(u).dot(d);
  const double C1 = g.c - u.dot(g.r[0]) - k01 * w[0].dot(d);
  const double R1 = std::hypot(A1, B1);
  if (R1 < sing_tol * L) {
    *singular = std::abs(C1) < sing_tol * L;  // on axis 1: any q1 would do
    return false;
  }
  if (std::abs(C1) > R1 * (1.0 + sing_tol)) return false;  // lateral offset out of reach
  if (std::abs(C1) > R1 * (1.0 - sing_tol)) {
    *singular = true;  // the two shoulder roots merge
    return false;
  }
  TwoRoots(A1, B1, C1, R1, q1s);
  return true;
}

// Up to 8 candidate joint vectors of the closed form for the tip goal (steps 1-5 above). Sets
// *singular when some branch was dropped at a singularity. One function on purpose: the steps
// nest (2 shoulders x 2 elbows x 2 wrists) and share a dozen quantities computed once per goal;
// split, each step would take them all as arguments, and the derivation above would no longer
// read top to bottom beside the code.
int ClosedFormBranches(const ClosedFormGeometry& g, const Pose& X_goal, double sing_tol,
                       std::array<Vector6d, 8>* out, bool* singular) {
  const auto& w = g.w;
  const auto& r = g.r;
  const Vector3d& u = w[1];
  const double L = g.scale;
  const Vector3d W = X_goal * g.p_tip_W;

  // Step 2: q1.
  Angle q1s[2];
  if (!ShoulderRoots(g, W, sing_tol, q1s, singular)) return 0;
  const Vector3d d = W - r[0];

  const double aa = g.a.squaredNorm();
  const double vv = g.v.squaredNorm();
  const double A3 = 2.0 * g.a.dot(g.v);
  const double B3 = 2.0 * g.a.dot(w[2].cross(g.v));
  const double R3 = std::hypot(A3, B3);
  // Only two columns of R_G = (R1 R2 R3)^T R_goal R(0)^T are needed: t = R_G w6 and R_G n6.
  const Eigen::Matrix3d RT_goal = X_goal.linear() * g.R0.transpose();
  const Vector3d goal_w6 = RT_goal * w[5];
  const Vector3d goal_n6 = RT_goal * g.n6;
  const Vector3d W0_r2 = g.W0 - r[2];
  const double k = w[3].dot(w[4]);
  const double den = 1.0 - k * k;
  const double k56 = w[4].dot(w[5]);
  const Vector3d w45 = w[3].cross(w[4]);

  int count = 0;
  for (const Angle& q1 : q1s) {
    const Vector3d W1 = r[0] + Rotate(w[0], q1.c, -q1.s, d);
    const Vector3d t1 = Rotate(w[0], q1.c, -q1.s, goal_w6);
    const Vector3d n1 = Rotate(w[0], q1.c, -q1.s, goal_n6);
    Vector3d y = W1 - r[1];
    y -= u.dot(y) * u;
    // Step 3: q3.
    const double C3 = y.squaredNorm() - aa - vv;
    if (std::abs(C3) > R3 * (1.0 + sing_tol)) continue;  // out of reach for this shoulder
    if (std::abs(C3) > R3 * (1.0 - sing_tol)) {
      *singular = true;  // stretched or folded
      continue;
    }
    Angle q3s[2];
    TwoRoots(A3, B3, C3, R3, q3s);
    for (const Angle& q3 : q3s) {
      // Step 4: q2.
      const Vector3d p = r[2] + Rotate(w[2], q3.c, q3.s, W0_r2);
      Angle q2;
      if (!AngleBetween(u, p - r[1], W1 - r[1], &q2, sing_tol * L)) {
        *singular = true;
        continue;
      }
      // Step 5: the wrist. t = R_G w6, nG = R_G n6.
      const Vector3d t = Rotate(w[2], q3.c, -q3.s, Rotate(w[1], q2.c, -q2.s, t1));
      const Vector3d nG = Rotate(w[2], q3.c, -q3.s, Rotate(w[1], q2.c, -q2.s, n1));
      if (w[3].cross(t).norm() < sing_tol) {
        *singular = true;  // axes 4 and 6 aligned
        continue;
      }
      const double t4 = w[3].dot(t);
      const double alpha = (t4 - k * k56) / den;
      const double beta = (k56 - k * t4) / den;
      const double gamma2 = (1.0 - alpha * alpha - beta * beta - 2.0 * alpha * beta * k) / den;
      if (gamma2 < -1e-12) continue;  // orientation out of the wrist's reach
      const double gamma = std::sqrt(std::max(gamma2, 0.0));
      if (gamma < sing_tol) {
        *singular = true;  // the two wrist roots merge
        continue;
      }
      for (double sign : {1.0, -1.0}) {
        const Vector3d c = alpha * w[3] + beta * w[4] + sign * gamma * w45;
        Angle q4, q5, q6;
        if (!AngleBetween(w[4], w[5], c, &q5) || !AngleBetween(w[3], c, t, &q4)) {
          *singular = true;
          continue;
        }
        // Rot(w6, q6) = (R4 R5)^T R_G maps n6 to R5^T R4^T nG.
        const Vector3d m = Rotate(w[4], q5.c, -q5.s, Rotate(w[3], q4.c, -q4.s, nG));
        if (!AngleBetween(w[5], g.n6, m, &q6)) {
          *singular = true;
          continue;
        }
        Vector6d q;
        q << q1.value, q2.value, q3.value, q4.value, q5.value, q6.value;
        (*out)[count++] = q;
      }
    }
  }
  return count;
}

// Up to 8 candidate joint vectors of the parallel-middle-axes closed form (family B, steps 1-4
// at the top of this file). Sets *singular when some branch was dropped at a singularity. One
// function for the same reason as ClosedFormBranches.
int ParallelAxesBranches(const ClosedFormGeometry& g, const Pose& X_goal, double sing_tol,
                         std::array<Vector6d, 8>* out, bool* singular) {
  const auto& w = g.w;
  const auto& r = g.r;
  const Vector3d& u = w[1];
  const double L = g.scale;
  const Vector3d W = X_goal * g.p_tip_W;

  // Step 1: q1, as in family A.
  Angle q1s[2];
  if (!ShoulderRoots(g, W, sing_tol, q1s, singular)) return 0;

  const double R5 = std::hypot(g.A5, g.B5);
  const double aa = g.a.squaredNorm();
  const double vv = g.v.squaredNorm();
  const double A3 = 2.0 * g.a.dot(g.v);
  const double B3 = 2.0 * g.a.dot(w[2].cross(g.v));
  const double R3 = std::hypot(A3, B3);
  const Eigen::Matrix3d RT_goal = X_goal.linear() * g.R0.transpose();  // R_goal R(0)^T
  const Vector3d goal_w6 = RT_goal * w[5];
  const Vector3d r4_r3 = r[3] - r[2];

  int count = 0;
  for (const Angle& q1 : q1s) {
    // Step 2: q5 from u . Rot(w5, q5) w6 = u . t1, t1 = R_G1 w6.
    const Vector3d t1 = Rotate(w[0], q1.c, -q1.s, goal_w6);
    const double C5 = u.dot(t1) - g.K5;
    if (std::abs(C5) > R5 * (1.0 + sing_tol)) continue;  // orientation out of reach
    if (std::abs(C5) > R5 * (1.0 - sing_tol)) {
      *singular = true;  // axis 6 parallel to axis 4: only a combination of q4, q6 is fixed
      continue;
    }
    Angle q5s[2];
    TwoRoots(g.A5, g.B5, C5, R5, q5s);
    // m = R_G1^T u = R(0) R_goal^T R1 u.
    const Vector3d m = RT_goal.transpose() * Rotate(w[0], q1.c, q1.s, u);
    for (const Angle& q5 : q5s) {
      // Step 3: q6, the angle about w6 taking m to R5^T u.
      Angle q6;
      if (!AngleBetween(w[5], m, Rotate(w[4], q5.c, -q5.s, u), &q6, sing_tol)) {
        *singular = true;
        continue;
      }
      // Step 4: G = T1^-1 X_goal X(0)^-1 T6^-1 T5^-1; Y = G r4, R_G n4.
      const Vector3d x5 = r[4] + Rotate(w[4], q5.c, -q5.s, r[3] - r[4]);
      const Vector3d x6 = r[5] + Rotate(w[5], q6.c, -q6.s, x5 - r[5]);
      const Vector3d Z = X_goal * (g.X0_inverse * x6);
      const Vector3d Y = r[0] + Rotate(w[0], q1.c, -q1.s, Z - r[0]);
      const Vector3d n5 = Rotate(w[4], q5.c, -q5.s, g.n4);
      const Vector3d n_goal = RT_goal * Rotate(w[5], q6.c, -q6.s, n5);
      const Vector3d nG = Rotate(w[0], q1.c, -q1.s, n_goal);
      Vector3d y = Y - r[1];
      y -= u.dot(y) * u;
      const double C3 = y.squaredNorm() - aa - vv;
      if (std::abs(C3) > R3 * (1.0 + sing_tol)) continue;  // out of reach on this branch
      if (std::abs(C3) > R3 * (1.0 - sing_tol)) {
        *singular = true;  // stretched or folded
        continue;
      }
      Angle q3s[2];
      TwoRoots(A3, B3, C3, R3, q3s);
      for (const Angle& q3 : q3s) {
        const Vector3d p = r[2] + Rotate(w[2], q3.c, q3.s, r4_r3);
        Angle q2, q4;
        if (!AngleBetween(u, p - r[1], Y - r[1], &q2, sing_tol * L)) {
          *singular = true;  // axis 4 on axis 2
          continue;
        }
        const Vector3d n4 = Rotate(w[2], q3.c, -q3.s, Rotate(w[1], q2.c, -q2.s, nG));
        if (!AngleBetween(w[3], g.n4, n4, &q4)) {
          *singular = true;
          continue;
        }
        Vector6d q;
        q << q1.value, q2.value, q3.value, q4.value, q5.value, q6.value;
        (*out)[count++] = q;
      }
    }
  }
  return count;
}

// Same configuration: every joint within `tolerance`, revolute and continuous joints compared
// modulo 2 pi (their 2 pi copies are added afterwards, from one representative).
template <typename A, typename B>
bool SameConfiguration(const RobotModel& model, const A& a, const B& b, double tolerance) {
  for (int i = 0; i < a.size(); ++i) {
    const double d =
        model.joints()[i].type == JointType::kPrismatic ? a[i] - b[i] : WrapAngle(a[i] - b[i]);
    if (std::abs(d) >= tolerance) return false;
  }
  return true;
}

// Appends q unless the list holds the same configuration; returns whether it was appended.
bool AddUniqueConfiguration(const RobotModel& model, std::vector<Eigen::VectorXd>* list,
                            const Eigen::VectorXd& q, double tolerance) {
  for (const auto& s : *list) {
    if (SameConfiguration(model, s, q, tolerance)) return false;
  }
  list->push_back(q);
  return true;
}

// Squared thresholds for MeetsTolerances: |p - p_goal|^2, and |R - R_goal|_F^2, which equals
// 8 sin^2(angle / 2) exactly.
struct SquaredTolerances {
  explicit SquaredTolerances(const IkOptions& options) {
    const double s = std::sin(0.5 * std::min(options.orientation_tolerance, kPi));
    position = options.position_tolerance * options.position_tolerance;
    rotation = 8.0 * s * s;
  }
  double position;
  double rotation;
};

// Whether X is within the tolerances of X_goal, without trigonometry.
bool MeetsTolerances(const Pose& X, const Pose& X_goal, const SquaredTolerances& tol) {
  const double p2 = (X.translation() - X_goal.translation()).squaredNorm();
  const double r2 = (X.linear() - X_goal.linear()).squaredNorm();
  return p2 <= tol.position && r2 <= tol.rotation;
}

// The tip pose of a closed-form candidate by forward kinematics (internal::ApplySegment, tested
// equal to KDL's), reusing the pose after joints 1-3 when the candidate shares q1..q3 with the
// previous one (branches come grouped by shoulder and elbow).
Pose CandidateTipPose(const RobotModelData& data, RobotWorkspace::Impl& w,
                      const Eigen::VectorXd& q) {
  const size_t num_segments = data.fast_segments.size();
  if (!w.prefix_valid || w.prefix_q[0] != q[0] || w.prefix_q[1] != q[1] || w.prefix_q[2] != q[2]) {
    Pose X = Pose::Identity();
    size_t k = 0;
    for (; k < num_segments && data.fast_segments[k].joint < 3; ++k) {
      const int j = data.fast_segments[k].joint;
      internal::ApplySegment(data.fast_segments[k], j >= 0 ? q[j] : 0.0, &X);
    }
    w.prefix_pose = X;
    w.prefix_end = k;
    for (int i = 0; i < 3; ++i) w.prefix_q[i] = q[i];
    w.prefix_valid = true;
  }
  Pose X = w.prefix_pose;
  for (size_t k = w.prefix_end; k < num_segments; ++k) {
    const int j = data.fast_segments[k].joint;
    internal::ApplySegment(data.fast_segments[k], j >= 0 ? q[j] : 0.0, &X);
  }
  return X;
}

// Newton-refines q toward X_goal (exact pose error, damped least squares so that any number of
// joints works) until it meets the tolerances; returns whether it does.
bool RefineAndVerify(const RobotModel& model, RobotWorkspace& ws, const Pose& X_goal,
                     const IkOptions& options, Eigen::VectorXd* q) {
  RobotWorkspace::Impl& w = ws.impl();
  for (int iteration = 0;; ++iteration) {
    if (!q->allFinite()) return false;
    Pose X = ForwardKinematics(model, ws, *q);
    const PoseError e = ComputePoseError(X, X_goal);
    if (e.position <= options.position_tolerance &&
        e.orientation <= options.orientation_tolerance) {
      return true;
    }
    if (iteration >= options.refine_iterations) return false;
    X = ForwardKinematicsAndJacobian(model, ws, *q, Pose::Identity(), &w.J_scratch);
    Vector6d err;
    err.head<3>() = X_goal.translation() - X.translation();
    err.tail<3>() = RotationError(X.linear(), X_goal.linear());
    const Jacobian6Xd& J = w.J_scratch;
    Eigen::Matrix<double, 6, 6> JJt = J * J.transpose();
    JJt.diagonal().array() += 1e-18;
    *q += J.transpose() * JJt.partialPivLu().solve(err);
  }
}

// Maps a verified solution into the joint limits and appends it (and, if asked, its 2 pi
// copies) to `solutions`; callers pass representatives that are distinct modulo 2 pi.
// Returns false when some joint has no copy within its limits. `scratch` holds, per joint, the
// first copy and the number of copies (reused between calls).
bool AppendWithinLimits(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                        const IkOptions& options, std::vector<std::pair<double, int>>* scratch,
                        std::vector<Eigen::VectorXd>* solutions) {
  const int n = model.num_joints();
  const std::vector<JointInfo>& joints = model.joints();
  scratch->resize(n);
  size_t product = 1;
  for (int i = 0; i < n; ++i) {
    const JointInfo& joint = joints[i];
    const double lo = joint.lower;
    const double hi = joint.upper;
    auto& [first, copies] = (*scratch)[i];
    if (joint.type == JointType::kContinuous) {
      first = WrapAngle(q[i]);
      copies = 1;
    } else if (joint.type == JointType::kPrismatic) {
      if (q[i] < lo - kLimitSlack || q[i] > hi + kLimitSlack) return false;
      first = std::clamp(q[i], lo, hi);
      copies = 1;
    } else {
      const double base = WrapAngle(q[i]);
      const double k_min = std::ceil((lo - kLimitSlack - base) / kTwoPi);
      const double k_max = std::floor((hi + kLimitSlack - base) / kTwoPi);
      if (k_max < k_min) return false;
      first = base + k_min * kTwoPi;
      copies = static_cast<int>(k_max - k_min) + 1;
      if (!options.include_turn_copies && copies > 1) {
        // The copy nearest the middle of the range.
        const double k_mid = std::round((0.5 * (lo + hi) - base) / kTwoPi);
        first = base + std::clamp(k_mid, k_min, k_max) * kTwoPi;
        copies = 1;
      }
    }
    product *= static_cast<size_t>(copies);
  }
  // Cartesian product of the per-joint copies (an odometer), clamped onto the limits against
  // rounding.
  std::array<int, 64> index{};
  if (n > 64) throw Error(ErrorCode::kInternal, "IK: more than 64 joints");
  const Eigen::VectorXd& lower = model.lower_limits();
  const Eigen::VectorXd& upper = model.upper_limits();
  if (solutions->capacity() < solutions->size() + product) {
    solutions->reserve(2 * (solutions->size() + product));
  }
  for (size_t m = 0; m < product; ++m) {
    Eigen::VectorXd& s = solutions->emplace_back(n);
    for (int i = 0; i < n; ++i) {
      s[i] = std::clamp((*scratch)[i].first + index[i] * kTwoPi, lower[i], upper[i]);
    }
    for (int i = n - 1; i >= 0 && ++index[i] == (*scratch)[i].second; --i) index[i] = 0;
  }
  return true;
}

// Whether every joint value of the closed-form candidate q (revolute or continuous joints) has a
// copy q_i + 2 pi k within its limits. Newton refinement moves a candidate by rounding-level
// amounts only, so the answer does not change after it (the limit slack covers the rest).
bool HasCopyWithinLimits(const RobotModel& model, const Vector6d& q) {
  for (int i = 0; i < 6; ++i) {
    const double lo = model.lower_limits()[i];
    const double hi = model.upper_limits()[i];
    if (!std::isfinite(lo) || !std::isfinite(hi)) continue;
    const double base = WrapAngle(q[i]);
    if (std::floor((hi + 1e-9 - base) / kTwoPi) < std::ceil((lo - 1e-9 - base) / kTwoPi)) {
      return false;
    }
  }
  return true;
}

void CheckOptions(const IkOptions& options) {
  if (!(options.position_tolerance > 0) || !(options.orientation_tolerance > 0) ||
      !(options.duplicate_tolerance > 0) || !(options.singularity_tolerance >= 0) ||
      options.refine_iterations < 0 || options.restarts < 0 || options.max_solutions < 0 ||
      options.lma_max_iterations <= 0 || !(options.lma_eps > 0)) {
    throw Error(ErrorCode::kInvalidArgument,
                "IkOptions: tolerances must be > 0 and counts >= 0 (lma_max_iterations > 0)");
  }
}

IkResult SolveClosedForm(const RobotModel& model, RobotWorkspace& ws, const Pose& X_goal,
                         const IkOptions& options) {
  IkResult result;
  result.method = IkMethod::kClosedForm;
  std::array<Vector6d, 8> branches;
  bool singular = false;
  const ClosedFormGeometry& geometry = model.data().closed_form;
  const int count = geometry.family == ClosedFormFamily::kSphericalWrist
                        ? ClosedFormBranches(geometry, X_goal, options.singularity_tolerance,
                                             &branches, &singular)
                        : ParallelAxesBranches(geometry, X_goal, options.singularity_tolerance,
                                               &branches, &singular);
  result.candidates = count;
  result.singular_branch = singular;
  if (singular && !options.keep_regular_branches_at_singularity) {
    result.status = IkStatus::kSingular;
    return result;
  }
  // Verified candidates, distinct modulo 2 pi.
  std::array<Vector6d, 8> verified;
  int num_verified = 0;
  const SquaredTolerances tolerances(options);
  Eigen::VectorXd& q = ws.impl().q_scratch;
  ws.impl().prefix_valid = false;
  // Candidates with no 2 pi copy inside the limits are verified only when no candidate has one
  // (to tell kOutsideLimits from kUnreachable): verification is the expensive part.
  bool in_limits[8];
  bool any_in_limits = false;
  for (int b = 0; b < count; ++b) {
    in_limits[b] = HasCopyWithinLimits(model, branches[b]);
    any_in_limits = any_in_limits || in_limits[b];
  }
  for (int b = 0; b < count; ++b) {
    if (any_in_limits && !in_limits[b]) continue;
    for (int i = 0; i < 6; ++i) q[i] = WrapAngle(branches[b][i]);
    // Verified by forward kinematics; Newton steps only for a candidate that misses.
    const bool exact =
        MeetsTolerances(CandidateTipPose(model.data(), ws.impl(), q), X_goal, tolerances);
    if (!exact && !RefineAndVerify(model, ws, X_goal, options, &q)) {
      ++result.rejected;
      continue;
    }
    for (int i = 0; i < 6; ++i) q[i] = WrapAngle(q[i]);
    bool duplicate = false;
    for (int v = 0; v < num_verified && !duplicate; ++v) {
      duplicate = SameConfiguration(model, verified[v], q, options.duplicate_tolerance);
    }
    if (!duplicate) verified[num_verified++] = q;
  }
  for (int v = 0; v < num_verified; ++v) {
    AppendWithinLimits(model, verified[v], options, &ws.impl().copy_values, &result.solutions);
  }
  result.complete = !singular;  // dropped singular branches make the list partial
  if (!result.solutions.empty()) {
    result.status = IkStatus::kSolved;
  } else if (num_verified > 0) {
    result.status = IkStatus::kOutsideLimits;
  } else {
    result.status = singular ? IkStatus::kSingular : IkStatus::kUnreachable;
  }
  return result;
}

IkResult SolveNumerical(const RobotModel& model, RobotWorkspace& ws, const Pose& X_goal,
                        std::mt19937_64& rng, const IkOptions& options) {
  RobotWorkspace::Impl& w = ws.impl();
  const int n = model.num_joints();
  for (size_t i = 0; i < options.seeds.size(); ++i) {
    model.CheckJointVector(options.seeds[i], StrCat("IkOptions::seeds[", i, "]"));
  }
  if (!w.lma || w.lma_eps != options.lma_eps ||
      w.lma_max_iterations != options.lma_max_iterations) {
    const Eigen::Matrix<double, 6, 1> unit_weights = Eigen::Matrix<double, 6, 1>::Ones();
    w.lma = std::make_unique<KDL::ChainIkSolverPos_LMA>(w.chain, unit_weights, options.lma_eps,
                                                        options.lma_max_iterations, 1e-15);
    w.lma_eps = options.lma_eps;
    w.lma_max_iterations = options.lma_max_iterations;
  }
  IkResult result;
  result.method = IkMethod::kNumerical;
  const KDL::Frame goal = internal::ToKdl(X_goal);
  const int total = static_cast<int>(options.seeds.size()) + options.restarts;
  bool some_outside_limits = false;
  std::vector<Eigen::VectorXd> representatives;  // verified, distinct modulo 2 pi
  Eigen::VectorXd seed(n);
  Eigen::VectorXd q(n);
  for (int attempt = 0; attempt < total; ++attempt) {
    if (attempt < static_cast<int>(options.seeds.size())) {
      seed = options.seeds[attempt];
    } else {
      for (int i = 0; i < n; ++i) {
        double lo = model.lower_limits()[i];
        double hi = model.upper_limits()[i];
        if (!std::isfinite(lo) || !std::isfinite(hi)) {
          lo = -kPi;
          hi = kPi;
        }
        seed[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
      }
    }
    ++result.candidates;
    w.q_kdl.data = seed;
    w.lma->CartToJnt(w.q_kdl, goal, w.lma_out);  // any exit code: the verification decides
    q = w.lma_out.data;
    if (!RefineAndVerify(model, ws, X_goal, options, &q)) {
      ++result.rejected;
      continue;
    }
    if (!AddUniqueConfiguration(model, &representatives, q, options.duplicate_tolerance)) continue;
    if (!AppendWithinLimits(model, q, options, &w.copy_values, &result.solutions)) {
      some_outside_limits = true;
    }
    if (options.max_solutions > 0 &&
        static_cast<int>(result.solutions.size()) >= options.max_solutions) {
      result.solutions.resize(options.max_solutions);
      break;
    }
  }
  if (!result.solutions.empty()) {
    result.status = IkStatus::kSolved;
  } else {
    result.status = some_outside_limits ? IkStatus::kOutsideLimits : IkStatus::kNotFound;
  }
  return result;
}

// Damped Newton steps on every joint but `locked` toward X_goal (exact pose error; damping
// lambda^2 = |e|^2 / 2, so steps are Gauss-Newton near the goal and short far from it; no joint
// moves more than 0.5 rad a step). Returns whether q meets the tolerances within `iterations`.
bool SolveWithLockedJoint(const RobotModel& model, RobotWorkspace& ws, const Pose& X_goal,
                          int locked, int iterations, const SquaredTolerances& tolerances,
                          Eigen::VectorXd* q) {
  RobotWorkspace::Impl& w = ws.impl();
  const int n = model.num_joints();
  Eigen::Matrix<double, 6, 6> J6;
  for (int iteration = 0;; ++iteration) {
    if (!q->allFinite()) return false;
    const Pose X = ForwardKinematicsAndJacobian(model, ws, *q, Pose::Identity(), &w.J_scratch);
    if (MeetsTolerances(X, X_goal, tolerances)) return true;
    if (iteration >= iterations) return false;
    Vector6d err;
    err.head<3>() = X_goal.translation() - X.translation();
    err.tail<3>() = RotationError(X.linear(), X_goal.linear());
    for (int i = 0, c = 0; i < n; ++i) {
      if (i != locked) J6.col(c++) = w.J_scratch.col(i);
    }
    Eigen::Matrix<double, 6, 6> H = J6.transpose() * J6;
    H.diagonal().array() += 0.5 * err.squaredNorm() + 1e-18;
    Vector6d step = H.ldlt().solve(J6.transpose() * err);
    const double biggest = step.cwiseAbs().maxCoeff();
    if (!(biggest <= 0.5)) step *= 0.5 / biggest;  // also catches NaN (then q is not finite)
    for (int i = 0, c = 0; i < n; ++i) {
      if (i != locked) (*q)[i] += step[c++];
    }
  }
}

// Minimum-norm Newton steps on all joints toward X_goal (the corrector of TraceSelfMotion):
// dq = J^T (J J^T)^-1 e, which for a 7-joint chain moves q perpendicular to the self-motion.
// Returns whether q meets the tolerances within `iterations`.
bool CorrectOntoGoal(const RobotModel& model, RobotWorkspace& ws, const Pose& X_goal,
                     int iterations, const SquaredTolerances& tolerances, Eigen::VectorXd* q) {
  RobotWorkspace::Impl& w = ws.impl();
  for (int iteration = 0;; ++iteration) {
    if (!q->allFinite()) return false;
    const Pose X = ForwardKinematicsAndJacobian(model, ws, *q, Pose::Identity(), &w.J_scratch);
    if (MeetsTolerances(X, X_goal, tolerances)) return true;
    if (iteration >= iterations) return false;
    Vector6d err;
    err.head<3>() = X_goal.translation() - X.translation();
    err.tail<3>() = RotationError(X.linear(), X_goal.linear());
    Eigen::Matrix<double, 6, 6> JJt = w.J_scratch * w.J_scratch.transpose();
    JJt.diagonal().array() += 1e-12;
    *q += w.J_scratch.transpose() * JJt.ldlt().solve(err);
  }
}

// Family C: a 7-joint chain. The solutions of a pose form closed curves in joint space (the
// self-motion manifold: one-dimensional where the 6 x 7 Jacobian has full rank). The set
// returned is points along every curve found, at most redundancy_max_gap apart in every joint:
//  1. Discovery: the joint `j` is fixed at N values evenly spaced over its range and the other
//     six joints solved from `redundancy_restarts` random seeds each (SolveWithLockedJoint),
//     plus the shoulder dual of every solution when the chain has one.
//  2. Tracing: a solution that is not within max_gap of a point already traced starts a new
//     curve, followed in both directions by pseudo-arclength continuation: the tangent is the
//     Jacobian's null vector (oriented like the previous one), the predictor a step along it of
//     max_gap in the fastest joint, the corrector CorrectOntoGoal; a step that fails is halved
//     (redundancy_max_halvings times) before the direction is given up. A curve ends when it
//     comes back to its start (closed) or after redundancy_max_trace_steps steps. Folds in q_j,
//     where a curve turns back in that joint, are passed like any other point, which sampling
//     q_j alone cannot do.
// Every point meets the pose tolerances (the corrector stops only on the tolerance test:
// FK-verified by construction) and is reported only if within the limits (2 pi copies as for
// the closed form); curves are traced outside the limits too, since they may come back. The
// set is finite and not complete: between two of its points lie infinitely many solutions, and
// a curve that no discovery seed lands on is missed.
IkResult SolveSampledRedundancy(const RobotModel& model, RobotWorkspace& ws, const Pose& X_goal,
                                std::mt19937_64& rng, const IkOptions& options) {
  const int n = model.num_joints();
  const std::vector<JointInfo>& joints = model.joints();
  bool all_revolute = true;
  for (const JointInfo& joint : joints) all_revolute &= joint.type != JointType::kPrismatic;
  if (n != 7 || !all_revolute) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat("sampled-redundancy IK needs 7 revolute joints; robot '", model.name(),
                       "' has ", n, " joints", all_revolute ? "" : ", some prismatic"));
  }
  const int j = options.redundancy_joint < 0 ? model.redundant_info().default_sampled_joint
                                             : options.redundancy_joint;
  if (j >= n || options.redundancy_samples < 2 || options.redundancy_restarts < 0 ||
      options.redundancy_restart_iterations < 0 || options.redundancy_max_halvings < 0 ||
      options.redundancy_max_trace_steps < 0 || !(options.redundancy_max_gap > 0)) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat("IkOptions: expected redundancy_joint < ", n,
                       ", redundancy_samples >= 2, redundancy_max_gap > 0 and counts >= 0, got "
                       "joint ",
                       j, ", ", options.redundancy_samples, " samples"));
  }
  const int N = options.redundancy_samples;
  const double gap_max = options.redundancy_max_gap;
  auto range = [&](int i) {
    const double lo = model.lower_limits()[i], hi = model.upper_limits()[i];
    if (!std::isfinite(lo) || !std::isfinite(hi)) return std::pair<double, double>{-kPi, kPi};
    return std::pair<double, double>{lo, hi};
  };
  const auto [lo_j, hi_j] = range(j);
  const bool periodic = joints[j].type == JointType::kContinuous;

  IkResult result;
  result.method = IkMethod::kSampledRedundancy;
  result.sampled_joint = j;
  result.redundancy_samples = N;
  const SquaredTolerances tolerances(options);
  RobotWorkspace::Impl& w = ws.impl();
  std::vector<Eigen::VectorXd> points;  // every traced point (any joint range), wrapped
  auto wrap = [&](Eigen::VectorXd* q) {
    for (int i = 0; i < n; ++i) (*q)[i] = WrapAngle((*q)[i]);
  };
  auto gap = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    double g = 0.0;
    for (int i = 0; i < n; ++i) g = std::max(g, std::abs(WrapAngle(a[i] - b[i])));
    return g;
  };
  auto traced = [&](const Eigen::VectorXd& q) {
    for (const Eigen::VectorXd& p : points) {
      if (std::abs(WrapAngle(p[j] - q[j])) < gap_max && gap(p, q) < gap_max) return true;
    }
    return false;
  };
  // The unit null vector of the Jacobian at q (J_scratch must hold it).
  auto tangent = [&]() -> Eigen::Matrix<double, 7, 1> {
    const Eigen::Matrix<double, 6, 7> J = w.J_scratch;
    Eigen::JacobiSVD<Eigen::Matrix<double, 6, 7>> svd(J, Eigen::ComputeFullV);
    return svd.matrixV().col(6);
  };
  // Traces the curve through the solution q0 (see step 2), appending to `points`.
  auto trace = [&](const Eigen::VectorXd& q0) {
    points.push_back(q0);
    Eigen::VectorXd q(n), next(n);
    for (double direction : {1.0, -1.0}) {
      q = q0;
      Eigen::Matrix<double, 7, 1> t_prev = Eigen::Matrix<double, 7, 1>::Zero();
      for (int step = 0; step < options.redundancy_max_trace_steps; ++step) {
        ForwardKinematicsAndJacobian(model, ws, q, Pose::Identity(), &w.J_scratch);
        Eigen::Matrix<double, 7, 1> t = tangent();
        if (step == 0) {
          // Orient the first tangent along +-(the largest component), by direction.
          Eigen::Index big = 0;
          t.cwiseAbs().maxCoeff(&big);
          if (direction * t[big] < 0) t = -t;
        } else if (t.dot(t_prev) < 0) {
          t = -t;
        }
        double h = gap_max / t.cwiseAbs().maxCoeff();
        bool moved = false;
        for (int halving = 0; halving <= options.redundancy_max_halvings; ++halving, h *= 0.5) {
          next = q + h * t;
          ++result.candidates;
          if (CorrectOntoGoal(model, ws, X_goal, kCorrectorIterations, tolerances, &next) &&
              gap(next, q) <= 1.5 * gap_max) {
            moved = true;
            break;
          }
          ++result.rejected;
        }
        if (!moved) break;
        wrap(&next);
        t_prev = t;
        q = next;
        if (step > 1 && gap(q, q0) < 0.75 * gap_max) return;  // the curve closed
        points.push_back(q);
      }
    }
  };
  Eigen::VectorXd q(n), dual(n);
  const bool shoulder_dual = model.redundant_info().shoulder_dual;
  for (int k = 0; k < N; ++k) {
    const double value =
        periodic ? lo_j + (hi_j - lo_j) * k / N : lo_j + (hi_j - lo_j) * k / (N - 1);
    for (int restart = 0; restart < options.redundancy_restarts; ++restart) {
      for (int i = 0; i < n; ++i) {
        const auto [lo, hi] = range(i);
        q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
      }
      q[j] = value;
      ++result.candidates;
      if (!SolveWithLockedJoint(model, ws, X_goal, j, options.redundancy_restart_iterations,
                                tolerances, &q)) {
        ++result.rejected;
        continue;
      }
      wrap(&q);
      if (!traced(q)) trace(q);
      if (!shoulder_dual) continue;
      // (q1 + pi, -q2, q3 + pi): exact up to rounding, verified like every other point.
      dual = q;
      dual[0] += kPi;
      dual[1] = -dual[1];
      dual[2] += kPi;
      wrap(&dual);
      if (CorrectOntoGoal(model, ws, X_goal, 2, tolerances, &dual) && !traced(dual)) trace(dual);
    }
  }
  bool some_outside_limits = false;
  for (const Eigen::VectorXd& s : points) {
    if (!AppendWithinLimits(model, s, options, &w.copy_values, &result.solutions)) {
      some_outside_limits = true;
    }
  }
  if (!result.solutions.empty()) {
    result.status = IkStatus::kSolved;
  } else {
    result.status = some_outside_limits ? IkStatus::kOutsideLimits : IkStatus::kNotFound;
  }
  return result;
}

}  // namespace

IkResult SolveIk(const RobotModel& model, RobotWorkspace& ws, const Pose& X_base_tip_goal,
                 std::mt19937_64& rng, const IkOptions& options) {
  ws.impl().CheckModel(model);
  CheckOptions(options);
  if (!X_base_tip_goal.matrix().allFinite()) {
    throw Error(ErrorCode::kInvalidArgument, "IK goal pose has a non-finite value");
  }
  IkMethod method = options.method;
  if (method == IkMethod::kAuto) {
    switch (model.ik_kind()) {
      case IkKind::kClosedForm:
        method = IkMethod::kClosedForm;
        break;
      case IkKind::kRedundant:
        method = IkMethod::kSampledRedundancy;
        break;
      case IkKind::kNumerical:
        method = IkMethod::kNumerical;
        break;
    }
  }
  if (method == IkMethod::kSampledRedundancy) {
    return SolveSampledRedundancy(model, ws, X_base_tip_goal, rng, options);
  }
  if (method == IkMethod::kClosedForm) {
    if (model.ik_kind() != IkKind::kClosedForm) {
      throw Error(ErrorCode::kInvalidArgument, StrCat("closed-form IK does not apply to robot '",
                                                      model.name(), "': ", model.ik_reason()));
    }
    return SolveClosedForm(model, ws, X_base_tip_goal, options);
  }
  return SolveNumerical(model, ws, X_base_tip_goal, rng, options);
}

IkResult SolveIkForFrame(const RobotModel& model, RobotWorkspace& ws, const Pose& X_base_F_goal,
                         const Pose& X_tip_F, std::mt19937_64& rng, const IkOptions& options) {
  return SolveIk(model, ws, X_base_F_goal * X_tip_F.inverse(), rng, options);
}

int NearestSolution(const std::vector<Eigen::VectorXd>& solutions, const Eigen::VectorXd& q_ref) {
  int best = -1;
  double best_distance = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < solutions.size(); ++i) {
    const double d = (solutions[i] - q_ref).norm();
    if (d < best_distance) {
      best_distance = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

}  // namespace cfverify::robot
