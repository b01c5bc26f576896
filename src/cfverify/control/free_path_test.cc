#include "cfverify/control/free_path.h"

#include <gtest/gtest.h>

#include "cfverify/contact/contact_detector.h"
#include "cfverify/control/test_cases.h"
#include "cfverify/control/test_util.h"

namespace cfverify::control {
namespace {

using namespace control::testing;
using Eigen::Vector3d;

// The held cube 1 cm above the table top (HeldTable: top at z = 0.6), lifted 5 cm, then moved
// 5 cm along +x: the path ends at the last waypoint, every state is free of contact, no joint
// steps by kMaxJointStep or more, and the step grows with the clearance (far fewer steps than
// the path's length over max_step).
TEST(FreePath, FollowsTheWaypointsInFreeSpaceWithStepsThatGrowWithTheClearance) {
  const ControllerModel m = Held(HeldTable());
  const HeldPart& arm = *m.held();
  const Pose start = DownAt({0.1, 0.85, 0.66});
  const Eigen::VectorXd q0 = testing::SolveHeldKuka(arm, start);
  const std::vector<Pose> waypoints{DownAt({0.1, 0.85, 0.71}), DownAt({0.15, 0.85, 0.71})};
  ControllerWorkspace ws(m);
  const FreePathResult r = RunFreePath(m, ws, q0, waypoints, 0, 100000);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(static_cast<int>(r.trajectory.size()), r.steps + 1);
  EXPECT_EQ(r.trajectory.front().q, q0);
  robot::RobotWorkspace rws(arm.robot());
  const Pose end = arm.PoseOfA(rws, r.trajectory.back().q);
  EXPECT_LT((end.translation() - waypoints.back().translation()).norm(),
            1e-3 * m.params().contact_tolerance);
  for (size_t i = 0; i < r.trajectory.size(); ++i) {
    const TrajectoryPoint& p = r.trajectory[i];
    const contact::ContactResult c = contact::DetectContacts(
        m.a(), m.b(), arm.PoseOfA(rws, p.q), m.X_WB(), {m.params().contact_tolerance, false});
    ASSERT_FALSE(c.in_contact()) << i;
    ASSERT_TRUE(p.cf.empty());
    if (i > 0) {
      ASSERT_LE((p.q - r.trajectory[i - 1].q).cwiseAbs().maxCoeff(), kMaxJointStep) << i;
    }
  }
  EXPECT_LT(r.steps, 0.1 * 0.1 / m.max_step());
}

// Straight down into the table: the path stops at the first state within the contact tolerance
// of B, unwanted contact, and no recorded state penetrates.
TEST(FreePath, StopsAtTheFirstContact) {
  const ControllerModel m = Held(HeldTable());
  const HeldPart& arm = *m.held();
  const Eigen::VectorXd q0 = testing::SolveHeldKuka(arm, DownAt({0.1, 0.85, 0.66}));
  ControllerWorkspace ws(m);
  const FreePathResult r = RunFreePath(m, ws, q0, {DownAt({0.1, 0.85, 0.64})}, 0, 100000);
  EXPECT_EQ(r.status, MotionStatus::kUnwantedContact) << r.message;
  ASSERT_GT(r.steps, 1);
  ASSERT_EQ(static_cast<int>(r.trajectory.size()), r.steps);  // the failing state is not kept
  robot::RobotWorkspace rws(arm.robot());
  const double tol = m.params().contact_tolerance;
  for (const TrajectoryPoint& p : r.trajectory) {
    const contact::ContactResult c =
        contact::DetectContacts(m.a(), m.b(), arm.PoseOfA(rws, p.q), m.X_WB(), {tol, true});
    EXPECT_FALSE(c.penetrating);
    EXPECT_GT(c.distance, tol);  // every recorded state is free; the failing one is not kept
  }
  // It got within a few tolerances of the table top (z = 0.6): the cube's bottom at z - 0.05.
  const Pose last = arm.PoseOfA(rws, r.trajectory.back().q);
  EXPECT_LT(last.translation().z() - 0.05 - 0.6, 5 * tol);
}

// A half turn about the vertical, 5 cm above the table: the joint step limits every step, not
// the clearance. The path ends at the waypoint with no joint jump, and each step takes about
// one Newton solve (the step starts from the length the last one suggests instead of halving
// down from the clearance every time: 11 solves a step before).
TEST(FreePath, TurnsFarFromBWithAboutOneSolveAStep) {
  const ControllerModel m = Held(HeldTable());
  const HeldPart& arm = *m.held();
  const Pose start = DownAt({0.1, 0.85, 0.71});
  const Eigen::VectorXd q0 = testing::SolveHeldKuka(arm, start);
  Pose turned = start;
  turned.linear() =
      Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitZ()).toRotationMatrix() * start.linear();
  ControllerWorkspace ws(m);
  const FreePathResult r = RunFreePath(m, ws, q0, {turned}, 0, 100000);
  ASSERT_TRUE(r.ok()) << r.message;
  robot::RobotWorkspace rws(arm.robot());
  const Pose end = arm.PoseOfA(rws, r.trajectory.back().q);
  EXPECT_LT(Eigen::AngleAxisd(end.linear().transpose() * turned.linear()).angle(), 1e-6);
  double joint_travel = 0.0;
  for (size_t i = 1; i < r.trajectory.size(); ++i) {
    const double jump = (r.trajectory[i].q - r.trajectory[i - 1].q).cwiseAbs().maxCoeff();
    ASSERT_LE(jump, kMaxJointStep) << i;
    joint_travel += jump;
  }
  EXPECT_GT(joint_travel, 1.5);  // the wrist turns by about pi / 2: the joint limit binds
  EXPECT_GE(r.steps, joint_travel / kMaxJointStep);
  EXPECT_LT(r.solves, 1.2 * r.steps);
}

TEST(FreePath, RejectsAFreeModel) {
  const ControllerModel free = Free(HeldTable());
  ControllerWorkspace ws(free);
  EXPECT_THROW(RunFreePath(free, ws, Eigen::VectorXd::Zero(6), {}, 0, 10), Error);
}

}  // namespace
}  // namespace cfverify::control
