// The null-space motion of a redundant arm (docs/control.md, "Null space"): the Franka Panda
// (7 joints) holding a 5 cm cube on a table.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include <Eigen/SVD>

#include <gtest/gtest.h>

#include "cfverify/control/controller.h"
#include "cfverify/control/test_cases.h"
#include "cfverify/control/test_util.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/robot/test_util.h"

namespace cfverify::control {
namespace {

using contact::ContactFormation;
using Eigen::AngleAxisd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using testing::At;
using testing::BoxPart;
using testing::PoseDistance;

MotionResult RunHeld(const ControllerModel& m, const MotionTask& task, const VectorXd& q,
                     std::vector<TrajectoryPoint>* trajectory) {
  MotionState state;
  state.q = q;
  robot::RobotWorkspace rws(m.held()->robot());
  state.X_WA = m.held()->PoseOfA(rws, q);
  ControllerWorkspace ws(m);
  std::mt19937_64 rng(1);
  return RunMotion(m, ws, task, state, rng, trajectory);
}

ControllerModel WithGain(const ControllerModel& m, double gain) {
  ControllerParams p = m.params();
  p.null_space_gain = gain;
  return m.WithParams(p);
}

// What every held motion here must show: A only ever moved as the arm moved it, within the
// limits, face-face with the table at every step, no point of A more than max_step per step,
// and the joint steps' null-space part within max_null_step.
void ExpectAValidHeldMotion(const ControllerModel& m, const std::vector<TrajectoryPoint>& traj) {
  const robot::RobotModel& r = m.held()->robot();
  robot::RobotWorkspace rws(r);
  robot::Jacobian6Xd J(6, r.num_joints());
  ASSERT_FALSE(traj.empty());
  for (size_t i = 0; i < traj.size(); ++i) {
    ASSERT_TRUE(r.IsWithinLimits(traj[i].q)) << "step " << i;
    ASSERT_EQ(traj[i].cf, traj.front().cf) << "step " << i << ": " << traj[i].cf.ToString();
    if (i == 0) continue;
    ASSERT_LE(PoseDistance(m, traj[i - 1].X_WA, traj[i].X_WA), 1.01 * m.max_step()) << i;
    const VectorXd dq = traj[i].q - traj[i - 1].q;
    ASSERT_LE(dq.cwiseAbs().maxCoeff(), kMaxJointStep) << i;
    // Its part in the null space of J (exact projector, SVD).
    robot::ComputeJacobian(r, rws, traj[i - 1].q, m.held()->X_tip_C(), &J);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
    const VectorXd n = svd.matrixV().col(r.num_joints() - 1);
    ASSERT_LE(std::abs(n.dot(dq)), m.max_null_step() * (1 + 1e-9) + 1e-12) << i;
  }
}

// panda_joint2 starts 0.05 rad from its lower limit, inside the joint-limit torsion spring's
// margin (0.1 rad), and the cube slides 2 mm on the table. With the null space the arm moves
// the joint out of the margin and the cube gets to its goal. Without it the cube gets there
// too: the limit spring guards the limit only nearer than where the motion starts, so it
// neither pushes A nor lets the joint come nearer its limit.
TEST(HeldNullSpace, MovesAJointNearItsLimitAwayFromIt) {
  int k = -1;
  const testing::PandaOnTable s = testing::PandaNearALimit(0.05, &k);
  ASSERT_EQ(k, 1) << "panda_joint2 reaches its limit first";
  const ControllerModel m = s.Model();
  ASSERT_EQ(m.params().null_space_gain, 4.0);
  ASSERT_NEAR(m.params().null_space_margin, 0.3, 1e-15);
  const MotionTask task = s.Slide(m, 0.002);
  ASSERT_EQ(task.constraining.pcs.size(), 1u);
  ASSERT_EQ(task.goal_points.size(), 4u);
  std::vector<TrajectoryPoint> traj;
  const MotionResult r = RunHeld(m, task, s.q_start, &traj);
  ASSERT_TRUE(r.ok()) << MotionStatusName(r.status) << ": " << r.message;
  ExpectAValidHeldMotion(m, traj);
  const robot::RobotModel& panda = testing::Panda();
  const double d0 = testing::LimitDistance(panda, s.q_start, k),
               d1 = testing::LimitDistance(panda, traj.back().q, k);
  std::printf("[ null space ] joint %d: %.4f -> %.4f rad from its limit in %d steps\n", k + 1, d0,
              d1, r.steps);
  EXPECT_GT(d1, m.params().joint_limit_margin) << "out of the limit spring's margin";
  // No joint went nearer a limit than the one that started nearest.
  for (const TrajectoryPoint& p : traj) {
    for (int i = 0; i < panda.num_joints(); ++i)
      ASSERT_GE(testing::LimitDistance(panda, p.q, i), d0 - 1e-9);
  }

  std::vector<TrajectoryPoint> traj0;
  const MotionResult r0 = RunHeld(WithGain(m, 0.0), task, s.q_start, &traj0);
  ASSERT_TRUE(r0.ok()) << MotionStatusName(r0.status) << ": " << r0.message;
  ExpectAValidHeldMotion(m, traj0);
  double nearest = d0;
  for (const TrajectoryPoint& p : traj0) {
    nearest = std::min(nearest, testing::LimitDistance(panda, p.q, k));
  }
  std::printf("[ null space ] without: %d steps, joint %d at least %.6f rad from its limit\n",
              r0.steps, k + 1, nearest);
  EXPECT_GT(nearest, d0 - 1e-3) << "the limit spring lets the joint no nearer its limit";
}

// panda_joint2 starts 0.2 rad from its limit: within the null-space margin (0.3 rad), outside
// the limit spring's (0.1 rad). The null-space motion moves it away without changing A's
// motion: A's poses step by step are those of the same motion without it, to a small fraction
// of the contact tolerance (second-order terms of the forward kinematics).
TEST(HeldNullSpace, LeavesTheMotionOfAAlone) {
  int k = -1;
  const testing::PandaOnTable s = testing::PandaNearALimit(0.2, &k);
  ASSERT_EQ(k, 1);
  const ControllerModel m = s.Model();
  const ControllerModel m0 = WithGain(m, 0.0);
  const MotionTask task = s.Slide(m, 0.002);
  std::vector<TrajectoryPoint> with, without;
  const MotionResult r = RunHeld(m, task, s.q_start, &with);
  const MotionResult r0 = RunHeld(m0, task, s.q_start, &without);
  ASSERT_TRUE(r.ok()) << MotionStatusName(r.status) << ": " << r.message;
  ASSERT_TRUE(r0.ok()) << MotionStatusName(r0.status) << ": " << r0.message;
  ExpectAValidHeldMotion(m, with);
  ExpectAValidHeldMotion(m0, without);
  double deviation = 0.0;
  for (size_t i = 0; i < std::min(with.size(), without.size()); ++i) {
    deviation = std::max(deviation, PoseDistance(m, with[i].X_WA, without[i].X_WA));
  }
  const robot::RobotModel& panda = testing::Panda();
  const double d0 = testing::LimitDistance(panda, s.q_start, k);
  const double d1 = testing::LimitDistance(panda, with.back().q, k);
  const double d1_without = testing::LimitDistance(panda, without.back().q, k);
  std::printf(
      "[ null space ] joint %d: %.4f -> %.4f rad (without: %.4f); steps %d / %d; A's "
      "largest deviation %.3g m (tol %.3g)\n",
      k + 1, d0, d1, d1_without, r.steps, r0.steps, deviation, m.params().contact_tolerance);
  EXPECT_GT(d1, d0 + 0.02);
  EXPECT_GT(d1, d1_without + 0.02);
  EXPECT_LT(deviation, 0.1 * m.params().contact_tolerance);
  EXPECT_NEAR(r.steps, r0.steps, 2);
  EXPECT_LT(PoseDistance(m, with.back().X_WA, without.back().X_WA), 2 * m.params().goal_tolerance);
}

// With every joint farther than the margin from its limits (the ready configuration) the
// null-space motion is exactly zero: the same motion bit for bit with and without it.
TEST(HeldNullSpace, AwayFromTheLimitsChangesNothingBitForBit) {
  const testing::PandaOnTable s(testing::PandaReady());
  const ControllerModel m = s.Model();
  for (int i = 0; i < 7; ++i) {
    ASSERT_GT(testing::LimitDistance(testing::Panda(), s.q_start, i),
              m.params().null_space_margin + 0.1);
  }
  const MotionTask task = s.Slide(m, 0.001);
  std::vector<TrajectoryPoint> a, b;
  const MotionResult ra = RunHeld(m, task, s.q_start, &a);
  const MotionResult rb = RunHeld(WithGain(m, 0.0), task, s.q_start, &b);
  ASSERT_TRUE(ra.ok()) << ra.message;
  ASSERT_TRUE(rb.ok()) << rb.message;
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) ASSERT_TRUE(a[i].q == b[i].q) << i;
}

// A 6-joint arm has no null space: the Kuka 361's held relaxation is the same bit for bit
// whatever the gain.
TEST(HeldNullSpace, SixJointsChangeNothingBitForBit) {
  const testing::PegInHole peg;
  const ControllerModel m = peg.Model();
  ASSERT_EQ(m.max_null_step(), 0.0);
  MotionTask task = peg.Task(m);
  task.max_steps = 400;
  const VectorXd q = peg.StartQ();
  std::vector<TrajectoryPoint> a, b;
  RunHeld(m, task, q, &a);
  ControllerParams p = m.params();
  p.null_space_gain = 50.0;
  p.null_space_margin = 10.0;  // every joint "near a limit"
  RunHeld(m.WithParams(p), task, q, &b);
  ASSERT_GT(a.size(), 100u);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) ASSERT_TRUE(a[i].q == b[i].q) << i;
}

// At random configurations with a joint in the margin: the null-space step does not move A
// (central differences of the forward kinematics along it, and J dq), lowers the cost (it is
// a descent direction) and is within max_null_step.
TEST(HeldNullSpace, StepIsInTheNullSpaceOfTheJacobian) {
  const testing::PandaOnTable s(testing::PandaReady());
  const ControllerModel m = s.Model();
  const robot::RobotModel& r = testing::Panda();
  ControllerWorkspace ws(m);
  robot::RobotWorkspace rws(r);
  robot::Jacobian6Xd J(6, 7), Js;
  std::mt19937_64 rng(5);
  const double arm = m.params().arm_length, margin = m.params().null_space_margin;
  int tested = 0;
  for (int trial = 0; trial < 200 && tested < 40; ++trial) {
    VectorXd q = robot::testing::RandomJointVector(r, rng, 0.01);
    const int k = static_cast<int>(rng() % 7);
    const double d = 0.01 + 0.28 * static_cast<double>(rng() % 1000) / 1000.0;
    q[k] = (rng() % 2) ? r.lower_limits()[k] + d : r.upper_limits()[k] - d;
    robot::ComputeJacobian(r, rws, q, m.held()->X_tip_C(), &J);
    Matrix6d JJt;
    if (ScaledJacobianSigmaMin(J, arm, &Js, &JJt) < m.params().dls_threshold) continue;  // damped
    VectorXd dq;
    ASSERT_TRUE(NullSpaceStep(m, ws, q, &dq)) << trial;
    ++tested;
    ASSERT_GT(dq.norm(), 0.0);
    EXPECT_LE(dq.norm(), m.max_null_step() * (1 + 1e-12));
    // The cost sum c_i^2 / 2 decreases along dq: -grad = c / margin, so c . dq > 0.
    VectorXd c = VectorXd::Zero(7);
    for (int i = 0; i < 7; ++i) {
      c[i] = std::max(0.0, (margin - (q[i] - r.lower_limits()[i])) / margin) -
             std::max(0.0, (margin - (r.upper_limits()[i] - q[i])) / margin);
    }
    EXPECT_GT(c.dot(dq), 0.0) << trial;
    // J dq = 0, scaled rows, relative to what the same step would do outside the null space.
    Vector6d sjdq = J * dq;
    sjdq.head<3>() /= arm;
    EXPECT_LT(sjdq.norm(), 1e-9 * dq.norm()) << trial;
    // Central differences of the pose of C along u = dq / |dq| (h = 1e-5: KDL's rounding).
    const VectorXd u = dq.normalized();
    const double h = 1e-5;
    const Pose Xp = robot::ForwardKinematics(r, rws, VectorXd(q + h * u)) * m.held()->X_tip_C();
    const Pose Xm = robot::ForwardKinematics(r, rws, VectorXd(q - h * u)) * m.held()->X_tip_C();
    const Vector3d v = (Xp.translation() - Xm.translation()) / (2 * h);
    const Eigen::AngleAxisd w(Xp.linear() * Xm.linear().transpose());
    EXPECT_LT(v.norm() / arm + w.angle() / (2 * h), 1e-6) << trial;
    // Versus a unit joint motion outside the null space: of order 1.
    Vector6d sj = J * VectorXd::Unit(7, k);
    sj.head<3>() /= arm;
    EXPECT_GT(sj.norm(), 1e-3) << trial;
  }
  EXPECT_GE(tested, 30);
  // Outside every margin, and with gain 0, there is none.
  VectorXd dq;
  EXPECT_FALSE(NullSpaceStep(m, ws, testing::PandaReady(), &dq));
  EXPECT_EQ(dq, VectorXd::Zero(7));
  const ControllerModel off = WithGain(m, 0.0);
  ControllerWorkspace ws_off(off);
  VectorXd q = testing::PandaReady();
  q[1] = r.lower_limits()[1] + 0.05;
  EXPECT_TRUE(NullSpaceStep(m, ws, q, &dq));
  EXPECT_FALSE(NullSpaceStep(off, ws_off, q, &dq));
}

}  // namespace
}  // namespace cfverify::control
