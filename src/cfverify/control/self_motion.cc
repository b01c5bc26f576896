#include "cfverify/control/self_motion.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <Eigen/Geometry>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/control/pose_newton_internal.h"

namespace cfverify::control {

using Eigen::VectorXd;
using internal::InterpolatePose;
using internal::SolveNear;

namespace {

constexpr int kStallSteps = 20;  // steps without getting nearer q_goal before giving up
// A step that brings the joints less than this fraction of kMaxJointStep nearer q_goal (2-norm)
// makes no progress.
constexpr double kStallProgress = 0.01;

}  // namespace

SelfMotionResult RunSelfMotion(const ControllerModel& m, ControllerWorkspace& ws,
                               const VectorXd& q_start, const VectorXd& q_goal,
                               const contact::ContactFormation& cf_in, int phase, int max_steps) {
  if (!m.held()) {
    throw Error(ErrorCode::kInvalidArgument, "self-motion: expected a held-A controller model");
  }
  const HeldPart& arm = *m.held();
  arm.robot().CheckJointVector(q_start, "self-motion: q_start");
  arm.robot().CheckJointVector(q_goal, "self-motion: q_goal");
  const ControllerParams& P = m.params();
  contact::ContactFormation cf = cf_in;
  cf.Canonicalize();
  const Pose X_AC = Pose(Eigen::Translation3d(m.p_AC()));
  SelfMotionResult res;
  VectorXd q = q_start;
  Matrix6d JsJst;

  auto fail = [&](MotionStatus s, std::string message) {
    res.status = s;
    res.message = std::move(message);
    return false;
  };
  // The checks of a controller step, with `cf` as the CF A must be in. Leaves the scaled
  // Jacobian at q and its Gram matrix in ws.Js, JsJst.
  auto check = [&]() -> bool {
    if (auto failed = internal::CheckArm(m, ws, q, "self-motion", &JsJst)) {
      return fail(failed->first, std::move(failed->second));
    }
    const Pose X_WA = arm.PoseOfA(*ws.robot_ws, q);
    contact::DetectContacts(m.a(), m.b(), X_WA, m.X_WB(),
                            contact::ContactOptions{P.contact_tolerance, false}, ws.contact_ws,
                            ws.contacts);
    if (ws.contacts.penetrating) {
      return fail(MotionStatus::kPenetration,
                  StrCat("self-motion: A penetrates B by ", ws.contacts.depth, " m"));
    }
    if (!(ws.contacts.cf == cf)) {
      const bool lost = std::any_of(cf.pcs.begin(), cf.pcs.end(), [&](const auto& pc) {
        return std::find(ws.contacts.cf.pcs.begin(), ws.contacts.cf.pcs.end(), pc) ==
               ws.contacts.cf.pcs.end();
      });
      return fail(
          lost ? MotionStatus::kLostContact : MotionStatus::kUnwantedContact,
          StrCat("self-motion: A is in ", ws.contacts.cf.ToString(), ", not ", cf.ToString()));
    }
    res.trajectory.push_back({phase, X_WA, q, cf});
    return true;
  };

  const Pose X_WC_goal = arm.PoseOfA(*ws.robot_ws, q_goal) * X_AC;
  const double pose_gap =
      DisplacementBound(m, arm.PoseOfA(*ws.robot_ws, q_start) * X_AC, X_WC_goal);
  if (pose_gap > P.contact_tolerance) {
    fail(MotionStatus::kInvalidStart,
         StrCat("self-motion: A's poses at q_start and q_goal are ", pose_gap,
                " m apart, more than the contact tolerance ", P.contact_tolerance));
    return res;
  }
  if (!check()) return res;
  if (q == q_goal) return res;
  const bool redundant = arm.robot().num_joints() > 6;
  double nearest = (q_goal - q).norm();
  int stalled = 0;
  while (true) {
    const VectorXd d = q_goal - q;
    const Pose X_WC = arm.PoseOfA(*ws.robot_ws, q) * X_AC;
    const double pose_left = DisplacementBound(m, X_WC, X_WC_goal);
    // The last step: onto q_goal itself, when no joint and no point of A moves too far.
    if (d.lpNorm<Eigen::Infinity>() <= kMaxJointStep && pose_left <= m.max_step()) {
      q = q_goal;
      ++res.steps;
      check();
      return res;
    }
    if (res.steps >= max_steps) {
      fail(MotionStatus::kStepBudget,
           StrCat("self-motion: step budget of ", max_steps, " steps used; the joints are ",
                  d.norm(), " rad from the goal"));
      return res;
    }
    // Predictor: d's part in the null space, N d = d - Js^T (Js Js^T)^-1 Js d (Js, JsJst at q
    // from the check; off the singularities JsJst is well conditioned). Scaled so that no joint
    // moves more than kMaxJointStep; zero where there is no null space.
    VectorXd dn = VectorXd::Zero(d.size());
    if (redundant) {
      ws.dls.compute(JsJst);
      dn = d - ws.Js.transpose() * ws.dls.solve(ws.Js * d);
      if (dn.norm() <= 1e-9 * d.norm()) dn.setZero();
    }
    const double dn_max = dn.lpNorm<Eigen::Infinity>();
    double scale = dn_max > kMaxJointStep ? kMaxJointStep / dn_max : 1.0;
    // Corrector: Newton steps onto A's pose, moved at most max_step toward the goal's.
    const Pose X_WC_target =
        pose_left > 0 ? InterpolatePose(X_WC, X_WC_goal, std::min(1.0, m.max_step() / pose_left))
                      : X_WC_goal;
    std::optional<VectorXd> next;
    while (true) {
      next = SolveNear(m, ws, q + scale * dn, X_WC_target);
      if (next && (*next - q).lpNorm<Eigen::Infinity>() <= kMaxJointStep &&
          DisplacementBound(m, X_WC, arm.PoseOfA(*ws.robot_ws, *next) * X_AC) <=
              m.max_step() + 1e-3 * P.contact_tolerance) {
        break;
      }
      scale *= 0.5;
      if (scale < 1e-6) {
        fail(MotionStatus::kSingularity,
             "self-motion: the joints cannot follow the null space (a joint jump)");
        return res;
      }
    }
    q = *next;
    ++res.steps;
    if (!check()) return res;
    // Progress: once A is at the goal's pose, each step must bring the joints nearer q_goal.
    const double distance = (q_goal - q).norm();
    if (pose_left <= m.max_step() && distance > nearest - kStallProgress * kMaxJointStep) {
      if (++stalled >= kStallSteps) {
        fail(MotionStatus::kLocalMinimum,
             StrCat("self-motion: the joints stopped ", distance,
                    " rad from the goal (not on this part of the self-motion",
                    redundant ? "" : "; the arm has no null space", ")"));
        return res;
      }
    } else {
      stalled = 0;
    }
    nearest = std::min(nearest, distance);
  }
}

}  // namespace cfverify::control
