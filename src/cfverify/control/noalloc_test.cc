// Proves that a controller step allocates no memory once BeginMotion has sized the workspace:
// for a free A, for A held by the Kuka 361 and by the 7-joint Panda (contact query,
// unintended-EC refreshes, FK and Jacobian, eigenvalues, damped least squares, null-space
// motion, collision query, integration). Allocations are counted by common/malloc_counter
// (Eigen, KDL and FCL included); under AddressSanitizer, which owns malloc, the tests skip
// themselves.

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cfverify/common/malloc_counter.h"

#include "cfverify/control/controller.h"
#include "cfverify/control/test_cases.h"
#include "cfverify/control/test_util.h"

namespace cfverify::control {
namespace {

using ::cfverify::testing::CountAllocations;

// Runs `steps` steps of `task` from `state` (restarting from the start when the motion ends),
// counting allocations after a BeginMotion. Returns the number of steps that moved A.
int CountSteps(const ControllerModel& m, const MotionTask& task, const MotionState& start,
               int steps, long* allocations) {
  ControllerWorkspace ws(m);
  MotionState state = start;
  BeginMotion(m, ws, task, state);
  StepCommand command;
  command.random_force_W = Eigen::Vector3d(0.3, -0.2, 0.0);  // exercise every term
  int moved = 0;
  bool failed = false;
  *allocations = CountAllocations([&] {
    for (int i = 0; i < steps; ++i) {
      const StepOutcome o = Step(m, ws, task, command, state);
      if (o.status == StepStatus::kContinue) {
        ++moved;
      } else {
        failed = failed || o.status == StepStatus::kFailed;
        state.X_WA = start.X_WA;  // restart (the vectors keep their size: no allocation)
        state.q = start.q;
        state.twist.setZero();
      }
    }
  });
  EXPECT_FALSE(failed);
  return moved;
}

TEST(NoAllocation, FreeStep) {
  if (!CFVERIFY_COUNT_MALLOC) GTEST_SKIP() << "malloc is owned by the sanitizer";
  const testing::PegInHole peg;
  const ControllerModel m = peg.FreeModel();
  const MotionTask task = peg.Task(m);
  MotionState start;
  start.X_WA = peg.start;
  long n = 0;
  const int moved = CountSteps(m, task, start, 300, &n);
  EXPECT_EQ(n, 0) << "allocations in 300 free steps";
  EXPECT_GT(moved, 250);
}

TEST(NoAllocation, HeldStepWithTheKuka361) {
  if (!CFVERIFY_COUNT_MALLOC) GTEST_SKIP() << "malloc is owned by the sanitizer";
  const testing::PegInHole peg;
  const ControllerModel m = peg.Model();
  const MotionTask task = peg.Task(m);
  MotionState start;
  start.q = peg.StartQ();
  start.X_WA = m.held()->PoseOfA(*ControllerWorkspace(m).robot_ws, start.q);
  long n = 0;
  const int moved = CountSteps(m, task, start, 300, &n);
  EXPECT_EQ(n, 0) << "allocations in 300 held steps (contact, refreshes, FK + Jacobian, "
                     "eigenvalues, damped least squares, collision query, integration)";
  EXPECT_GT(moved, 250);
}

TEST(NoAllocation, HeldStepNearJointLimitsAndWithAJointGoal) {
  // The torsion-spring paths: a joint goal, and the start within the joint-limit margin of
  // joint 4 (its limits narrowed around the start by URDF).
  if (!CFVERIFY_COUNT_MALLOC) GTEST_SKIP() << "malloc is owned by the sanitizer";
  const testing::PegInHole peg;
  const Eigen::VectorXd q0 = peg.StartQ();
  const robot::RobotModel robot = testing::Kuka361WithLimits(3, q0[3] - 0.05, q0[3] + 1.0);
  HeldSetup held{MakeHeldScene(robot, *peg.peg, *peg.block, peg.X_tip_A, peg.X_WB), peg.X_tip_A};
  const ControllerModel m(peg.peg, peg.block, peg.X_WB, std::move(held));
  MotionTask task = peg.Task(m);
  task.goal_point_springs = false;
  task.q_goal = testing::SolveHeld(robot, peg.goal, peg.X_tip_A, q0);
  MotionState start;
  start.q = q0;
  start.X_WA = m.held()->PoseOfA(*ControllerWorkspace(m).robot_ws, start.q);
  long n = 0;
  const int moved = CountSteps(m, task, start, 200, &n);
  EXPECT_EQ(n, 0) << "allocations in 200 held steps with torsion springs";
  EXPECT_GT(moved, 150);
}

TEST(NoAllocation, HeldStepOfASevenJointArmWithItsNullSpace) {
  // The Panda's null-space motion acting: panda_joint2 starts 0.05 rad from its limit.
  if (!CFVERIFY_COUNT_MALLOC) GTEST_SKIP() << "malloc is owned by the sanitizer";
  int joint = -1;
  const testing::PandaOnTable s = testing::PandaNearALimit(0.05, &joint);
  const ControllerModel m = s.Model();
  const MotionTask task = s.Slide(m, 0.002);
  MotionState start;
  start.q = s.q_start;
  start.X_WA = s.X_WA_start;
  long n = 0;
  const int moved = CountSteps(m, task, start, 300, &n);
  EXPECT_EQ(n, 0) << "allocations in 300 held steps with the null-space motion";
  EXPECT_GT(moved, 250);
}

}  // namespace
}  // namespace cfverify::control
