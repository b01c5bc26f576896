#include "cfverify/control/free_path.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <Eigen/Geometry>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/control/pose_newton_internal.h"

namespace cfverify::control {

using Eigen::Vector3d;
using Eigen::VectorXd;

namespace internal {

Pose InterpolatePose(const Pose& X_1, const Pose& X_2, double f) {
  const Eigen::Quaterniond q1(X_1.linear()), q2(X_2.linear());
  Pose X = Pose::Identity();
  X.linear() = q1.slerp(f, q2).normalized().toRotationMatrix();
  X.translation() = X_1.translation() + f * (X_2.translation() - X_1.translation());
  return X;
}

std::optional<VectorXd> SolveNear(const ControllerModel& m, ControllerWorkspace& ws,
                                  const VectorXd& q, const Pose& X_WC_target) {
  const HeldPart& held = *m.held();
  const double arm = m.params().arm_length;
  const double precision = 1e-3 * m.params().contact_tolerance;
  VectorXd q_new = q;
  for (int iteration = 0; iteration < 8; ++iteration) {
    const Pose X_WC = robot::ForwardKinematicsAndJacobian(held.robot(), *ws.robot_ws, q_new,
                                                          held.X_tip_C(), &ws.J);
    Vector6d err;
    err.head<3>() = X_WC_target.translation() - X_WC.translation();
    const Eigen::AngleAxisd dR(X_WC_target.linear() * X_WC.linear().transpose());
    err.tail<3>() = dR.angle() * dR.axis();
    if (err.head<3>().norm() + err.tail<3>().norm() * m.max_radius() < precision) return q_new;
    // Damped least squares on the scaled Jacobian (unitless rows), as the controller's step.
    ws.Js = ws.J;
    ws.Js.topRows<3>() /= arm;
    Vector6d err_s = err;
    err_s.head<3>() /= arm;
    Matrix6d A = ws.Js * ws.Js.transpose();
    A.diagonal().array() += 1e-12;
    ws.dls.compute(A);
    q_new += ws.Js.transpose() * ws.dls.solve(err_s);
  }
  return std::nullopt;
}

std::optional<std::pair<MotionStatus, std::string>> CheckArm(const ControllerModel& m,
                                                             ControllerWorkspace& ws,
                                                             const VectorXd& q,
                                                             std::string_view what,
                                                             Matrix6d* JsJst) {
  const HeldPart& arm = *m.held();
  const ControllerParams& P = m.params();
  if (!arm.robot().IsWithinLimits(q)) {
    return std::pair{MotionStatus::kJointLimit, StrCat(what, ": a joint is beyond its limits")};
  }
  robot::ComputeJacobian(arm.robot(), *ws.robot_ws, q, arm.X_tip_C(), &ws.J);
  const double sigma = ScaledJacobianSigmaMin(ws.J, P.arm_length, &ws.Js, JsJst);
  if (sigma < P.singular_value_min) {
    return std::pair{MotionStatus::kSingularity,
                     StrCat(what, ": the scaled Jacobian's smallest singular value ", sigma,
                            " is below ", P.singular_value_min)};
  }
  if (P.check_link_collisions) {
    if (auto hit = robot::FindFirstCollision(arm.scene(), *ws.collision_ws, q)) {
      return std::pair{
          MotionStatus::kLinkCollision,
          StrCat(what, ": link collision: '", hit->first_name, "' with '", hit->second_name, "'")};
    }
  }
  return std::nullopt;
}

}  // namespace internal

using internal::InterpolatePose;
using internal::SolveNear;

FreePathResult RunFreePath(const ControllerModel& m, ControllerWorkspace& ws,
                           const VectorXd& q_start, const std::vector<Pose>& X_WA_waypoints,
                           int phase, int max_steps) {
  if (!m.held()) {
    throw Error(ErrorCode::kInvalidArgument, "free path: expected a held-A controller model");
  }
  const HeldPart& arm = *m.held();
  arm.robot().CheckJointVector(q_start, "free path: q_start");
  const ControllerParams& P = m.params();
  const Pose X_AC = Pose(Eigen::Translation3d(m.p_AC()));
  FreePathResult res;
  VectorXd q = q_start;
  control::Matrix6d JsJst;

  // The checks of a controller step, with "no contact" as the CF; the distance to B, or false.
  auto check = [&](double* distance) -> bool {
    auto fail = [&](MotionStatus s, std::string message) {
      res.status = s;
      res.message = std::move(message);
      return false;
    };
    if (auto failed = internal::CheckArm(m, ws, q, "free path", &JsJst)) {
      return fail(failed->first, std::move(failed->second));
    }
    const Pose X_WA = arm.PoseOfA(*ws.robot_ws, q);
    contact::DetectContacts(m.a(), m.b(), X_WA, m.X_WB(),
                            contact::ContactOptions{P.contact_tolerance, true}, ws.contact_ws,
                            ws.contacts);
    if (ws.contacts.penetrating) {
      return fail(MotionStatus::kPenetration,
                  StrCat("free path: A penetrates B by ", ws.contacts.depth, " m"));
    }
    if (ws.contacts.in_contact()) {
      return fail(MotionStatus::kUnwantedContact,
                  StrCat("free path: unwanted contact ", ws.contacts.cf.ToString()));
    }
    *distance = ws.contacts.distance;
    res.trajectory.push_back({phase, X_WA, q, contact::ContactFormation()});
    return true;
  };

  double distance = 0.0;
  double next_bound = 0.0;  // the longest step the last one suggests (0: none yet)
  if (!check(&distance)) return res;
  for (const Pose& X_WA_goal : X_WA_waypoints) {
    const Pose X_WC_goal = X_WA_goal * X_AC;
    while (true) {
      const Pose X_WC = arm.PoseOfA(*ws.robot_ws, q) * X_AC;
      const double remaining = DisplacementBound(m, X_WC, X_WC_goal);
      if (remaining <= 1e-3 * P.contact_tolerance) break;
      if (res.steps >= max_steps) {
        res.status = MotionStatus::kStepBudget;
        res.message = StrCat("free path: step budget of ", max_steps, " steps used; the goal is ",
                             remaining, " m away");
        return res;
      }
      // No point of A moves farther than B is beyond the contact tolerance (at least
      // max_step), and no joint farther than kMaxJointStep: halve until both hold. The first
      // try is no longer than the last step scaled to 0.9 kMaxJointStep by its largest joint
      // step (at most doubled), so that where the joint limit binds one solve fits.
      double bound = std::max(m.max_step(), 0.9 * (distance - P.contact_tolerance));
      if (next_bound > 0.0) bound = std::min(bound, next_bound);
      std::optional<VectorXd> next;
      while (true) {
        const double f = std::min(1.0, bound / remaining);
        next = SolveNear(m, ws, q, InterpolatePose(X_WC, X_WC_goal, f));
        ++res.solves;
        if (next && (*next - q).lpNorm<Eigen::Infinity>() <= kMaxJointStep) {
          const Pose X_WC_next = arm.PoseOfA(*ws.robot_ws, *next) * X_AC;
          if (DisplacementBound(m, X_WC, X_WC_next) <= bound / 0.9 + 1e-12) break;
        }
        bound *= 0.5;
        if (bound < 1e-6 * m.max_step()) {
          res.status = MotionStatus::kSingularity;
          res.message = "free path: the joints cannot follow the straight path (a branch change)";
          return res;
        }
      }
      const double jump = (*next - q).lpNorm<Eigen::Infinity>();
      next_bound = bound * (jump > 0.45 * kMaxJointStep ? 0.9 * kMaxJointStep / jump : 2.0);
      q = *next;
      ++res.steps;
      if (!check(&distance)) return res;
    }
  }
  return res;
}

}  // namespace cfverify::control
