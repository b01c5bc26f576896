// Self-motions of the held A (docs/control.md, "Self-motions"): the Franka Panda (7 joints)
// moving its joints while its cube stays on a table, and the Kuka 361 (6 joints), which has no
// self-motion.
#include "cfverify/control/self_motion.h"

#include <cmath>
#include <cstdio>

#include <Eigen/SVD>

#include <gtest/gtest.h>

#include "cfverify/contact/contact_detector.h"
#include "cfverify/control/test_cases.h"
#include "cfverify/control/test_util.h"
#include "cfverify/robot/ik.h"
#include "cfverify/robot/kinematics.h"

namespace cfverify::control {
namespace {

using Eigen::VectorXd;
using testing::DownAt;
using testing::Free;
using testing::Held;
using testing::HeldTable;
using testing::PoseDistance;
using testing::Table;

// From q, `steps` steps of 1e-3 rad along the null vector of the Panda's Jacobian (PandaGrasp's
// frame), the first in the direction that brings joint `toward_limit` nearer its limit (-1: the
// null vector's own sign), each followed by Newton steps back onto q's pose of that frame: a
// joint vector on q's self-motion, `steps` mrad of arc away. Limits are not enforced.
VectorXd AlongSelfMotion(const VectorXd& q0, int steps, int toward_limit = -1) {
  const robot::RobotModel& r = testing::Panda();
  robot::RobotWorkspace ws(r);
  robot::Jacobian6Xd J(6, r.num_joints());
  const Pose X_goal = robot::ForwardKinematics(r, ws, q0) * testing::PandaGrasp();
  VectorXd q = q0, previous;
  for (int k = 0; k < steps; ++k) {
    robot::ComputeJacobian(r, ws, q, testing::PandaGrasp(), &J);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
    VectorXd n = svd.matrixV().col(r.num_joints() - 1);
    if (previous.size() > 0) {
      if (n.dot(previous) < 0) n = -n;
    } else if (toward_limit >= 0 && testing::LimitDistance(r, q + 1e-3 * n, toward_limit) >
                                        testing::LimitDistance(r, q, toward_limit)) {
      n = -n;
    }
    previous = n;
    q += 1e-3 * n;
    for (int it = 0; it < 10; ++it) {
      const Pose X = robot::ForwardKinematics(r, ws, q) * testing::PandaGrasp();
      Vector6d err;
      err.head<3>() = X_goal.translation() - X.translation();
      const Eigen::AngleAxisd dR(X_goal.linear() * X.linear().transpose());
      err.tail<3>() = dR.angle() * dR.axis();
      if (err.norm() < 1e-14) break;
      robot::ComputeJacobian(r, ws, q, testing::PandaGrasp(), &J);
      svd.compute(J, Eigen::ComputeThinU | Eigen::ComputeThinV);
      q += svd.solve(err);
    }
  }
  return q;
}

contact::ContactFormation CfAt(const ControllerModel& m, const VectorXd& q) {
  robot::RobotWorkspace rws(m.held()->robot());
  return contact::DetectContacts(m.a(), m.b(), m.held()->PoseOfA(rws, q), m.X_WB(),
                                 {m.params().contact_tolerance, false})
      .cf;
}

// The cube face-face on the table; the goal 0.15 rad of arc along the self-motion: the joints
// get there exactly, A stays put (to the Newton steps' precision) and in its CF at every state,
// re-detected here, and no joint steps by more than kMaxJointStep.
TEST(SelfMotion, MovesTheJointsWhileAStaysInItsContacts) {
  const testing::PandaOnTable s(testing::PandaReady());
  const ControllerModel m = s.Model();
  const contact::ContactFormation cf = CfAt(m, s.q_start);
  ASSERT_EQ(cf.pcs.size(), 1u);
  ASSERT_EQ(cf.pcs[0].type, contact::PcType::kFaceFace);
  const VectorXd q_goal = AlongSelfMotion(s.q_start, 150);
  ASSERT_TRUE(m.held()->robot().IsWithinLimits(q_goal));
  const double apart = (q_goal - s.q_start).lpNorm<Eigen::Infinity>();
  ASSERT_GT(apart, 0.05);
  ControllerWorkspace ws(m);
  const SelfMotionResult r = RunSelfMotion(m, ws, s.q_start, q_goal, cf, 7, 10000);
  ASSERT_TRUE(r.ok()) << MotionStatusName(r.status) << ": " << r.message;
  ASSERT_EQ(static_cast<int>(r.trajectory.size()), r.steps + 1);
  EXPECT_EQ(r.trajectory.front().q, s.q_start);
  EXPECT_EQ(r.trajectory.back().q, q_goal);
  EXPECT_GE(r.steps, apart / kMaxJointStep);
  EXPECT_LT(r.steps, 3 * 0.15 / kMaxJointStep);
  const robot::RobotModel& panda = m.held()->robot();
  robot::RobotWorkspace rws(panda);
  double drift = 0.0;
  for (size_t i = 0; i < r.trajectory.size(); ++i) {
    const TrajectoryPoint& p = r.trajectory[i];
    ASSERT_TRUE(panda.IsWithinLimits(p.q)) << i;
    EXPECT_EQ(p.phase, 7);
    const Pose X_WA = m.held()->PoseOfA(rws, p.q);
    const contact::ContactResult c = contact::DetectContacts(m.a(), m.b(), X_WA, m.X_WB(),
                                                             {m.params().contact_tolerance, false});
    ASSERT_FALSE(c.penetrating) << i;
    ASSERT_EQ(c.cf, cf) << i << ": " << c.cf.ToString();
    ASSERT_EQ(p.cf, cf) << i;
    drift = std::max(drift, PoseDistance(m, X_WA, s.X_WA_start));
    if (i > 0) {
      ASSERT_LE((p.q - r.trajectory[i - 1].q).cwiseAbs().maxCoeff(), kMaxJointStep) << i;
    }
  }
  std::printf("[ self-motion ] %.3f rad (largest joint) in %d steps; A moved %.3g m (tol %.3g)\n",
              apart, r.steps, drift, m.params().contact_tolerance);
  EXPECT_LT(drift, 2e-3 * m.params().contact_tolerance);
}

// panda_joint2 0.05 rad from its lower limit, the goal 0.3 rad of arc farther along the
// self-motion toward it (beyond the limit): the motion stops at the limit, every state it kept
// within the limits, the last one at the limit but for a step.
TEST(SelfMotion, StopsAtAJointLimit) {
  int k = -1;
  const testing::PandaOnTable s = testing::PandaNearALimit(0.05, &k);
  ASSERT_EQ(k, 1);
  const ControllerModel m = s.Model();
  const robot::RobotModel& panda = m.held()->robot();
  const VectorXd q_goal = AlongSelfMotion(s.q_start, 300, k);
  ASSERT_LT(q_goal[k], panda.lower_limits()[k] - 0.02) << "the goal lies beyond the limit";
  ControllerWorkspace ws(m);
  const SelfMotionResult r = RunSelfMotion(m, ws, s.q_start, q_goal, CfAt(m, s.q_start), 0, 10000);
  EXPECT_EQ(r.status, MotionStatus::kJointLimit) << r.message;
  ASSERT_FALSE(r.trajectory.empty());
  for (const TrajectoryPoint& p : r.trajectory) ASSERT_TRUE(panda.IsWithinLimits(p.q));
  EXPECT_LT(testing::LimitDistance(panda, r.trajectory.back().q, k), 2 * kMaxJointStep);
}

// The Kuka 361 (6 joints) holding the cube above its table: another IK branch of the same pose
// is no self-motion away (local_minimum, the arm never leaves its branch), and a goal whose pose
// differs is refused (invalid_start).
TEST(SelfMotion, ASixJointArmHasNone) {
  const ControllerModel m = Held(HeldTable());
  const HeldPart& arm = *m.held();
  const Pose X_WA = DownAt({0.1, 0.85, 0.66});
  const VectorXd q0 = testing::SolveHeldKuka(arm, X_WA);
  robot::RobotWorkspace rws(arm.robot());
  std::mt19937_64 rng(0);
  const robot::IkResult ik = robot::SolveIkForFrame(arm.robot(), rws, X_WA, arm.X_tip_A(), rng);
  int other = -1;
  for (size_t i = 0; i < ik.solutions.size(); ++i) {
    const double d = (ik.solutions[i] - q0).norm();
    if (d > 0.1 && (other < 0 || d < (ik.solutions[other] - q0).norm()))
      other = static_cast<int>(i);
  }
  ASSERT_GE(other, 0);
  ControllerWorkspace ws(m);
  const SelfMotionResult r = RunSelfMotion(m, ws, q0, ik.solutions[other], {}, 0, 10000);
  EXPECT_EQ(r.status, MotionStatus::kLocalMinimum) << r.message;
  for (const TrajectoryPoint& p : r.trajectory) ASSERT_LT((p.q - q0).norm(), 1e-6);

  VectorXd q1 = q0;
  q1[5] += 0.01;
  const SelfMotionResult r1 = RunSelfMotion(m, ws, q0, q1, {}, 0, 10000);
  EXPECT_EQ(r1.status, MotionStatus::kInvalidStart) << r1.message;
  EXPECT_TRUE(r1.trajectory.empty());
}

TEST(SelfMotion, RefusesAFreeModel) {
  const ControllerModel m = Free(Table());
  ControllerWorkspace ws(m);
  EXPECT_THROW(RunSelfMotion(m, ws, VectorXd::Zero(7), VectorXd::Zero(7), {}, 0, 10),
               cfverify::Error);
}

}  // namespace
}  // namespace cfverify::control
