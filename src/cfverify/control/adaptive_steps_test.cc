// Adaptive steps (docs/control.md, "Adaptive steps"): long steps far from unwanted contacts,
// the fixed step near them, and no contact skipped between two recorded states.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cfverify/control/controller.h"
#include "cfverify/control/test_util.h"

namespace cfverify::control {
namespace {

using contact::ContactFormation;
using Eigen::AngleAxisd;
using Eigen::Vector3d;
using testing::At;
using testing::BoxPart;
using testing::PoseDistance;

ControllerParams Adaptive() {
  ControllerParams p;
  p.adaptive_steps = true;
  return p;
}

// Pose interpolation of A's reference frame: C on the segment, the rotation by slerp.
Pose Interpolate(const ControllerModel& m, const Pose& X0, const Pose& X1, double t) {
  const Vector3d c0 = X0 * m.p_AC(), c1 = X1 * m.p_AC();
  const Eigen::Quaterniond q0(X0.linear()), q1(X1.linear());
  Pose X = Pose::Identity();
  X.linear() = q0.slerp(t, q1).toRotationMatrix();
  X.translation() = (1 - t) * c0 + t * c1 - X.linear() * m.p_AC();
  return X;
}

// Replays every recorded step at sub-steps of max_step / 4: no state between two recorded
// ones may penetrate or touch B outside the closure of `allowed` (the contact query at the
// contact tolerance, as the controller's own check). Returns the number of long steps (steps
// longer than max_step).
int ExpectNothingSkipped(const ControllerModel& m, const std::vector<TrajectoryPoint>& trajectory,
                         const ContactFormation& allowed) {
  int long_steps = 0;
  contact::ContactWorkspace ws;
  contact::ContactResult r;
  const double tol = m.params().contact_tolerance;
  for (size_t i = 1; i < trajectory.size(); ++i) {
    const Pose& X0 = trajectory[i - 1].X_WA;
    const Pose& X1 = trajectory[i].X_WA;
    const double d = PoseDistance(m, X0, X1);
    EXPECT_LE(d, m.params().max_long_step * (1 + 1e-6)) << "step " << i;
    if (d <= m.max_step() * (1 + 1e-6)) continue;
    ++long_steps;
    const int parts = static_cast<int>(std::ceil(4.0 * d / m.max_step()));
    for (int k = 1; k < parts; ++k) {
      const Pose X = Interpolate(m, X0, X1, static_cast<double>(k) / parts);
      contact::DetectContacts(m.a(), m.b(), X, m.X_WB(), {tol, false}, ws, r);
      EXPECT_FALSE(r.penetrating) << "step " << i << " part " << k << ": depth " << r.depth;
      for (const auto& pc : r.cf.pcs) {
        EXPECT_TRUE(contact::PairInClosure(m.a(), m.b(), pc.a, pc.b, allowed))
            << "step " << i << " part " << k << ": " << r.cf.ToString() << " skipped";
      }
    }
  }
  return long_steps;
}

// ---- A free cube slides on a table, away from anything else ----

TEST(AdaptiveSteps, CubeSlidesToItsGoalInFarFewerSteps) {
  const auto cube = BoxPart(Vector3d::Constant(0.1));
  const auto table = BoxPart(Vector3d(1.0, 1.0, 0.1));
  const ControllerModel fixed(cube, table, Pose::Identity());
  const ControllerModel adaptive(cube, table, Pose::Identity(), Adaptive());
  const Pose start = At({-0.01, 0.0, 0.1});
  const Pose goal = At({0.012, 0.008, 0.1}, AngleAxisd(0.05, Vector3d::UnitZ()).toRotationMatrix());
  int steps[2] = {0, 0};
  for (const ControllerModel* m : {&fixed, &adaptive}) {
    ContactFormation cf;
    MotionTask task;
    task.goal_points = GoalEcPoints(*m, goal, &cf);
    task.constraining = cf;
    MotionState state;
    state.X_WA = start;
    ControllerWorkspace ws(*m);
    std::mt19937_64 rng(1);
    std::vector<TrajectoryPoint> trajectory;
    const MotionResult r = RunMotion(*m, ws, task, state, rng, &trajectory);
    ASSERT_TRUE(r.ok()) << MotionStatusName(r.status) << ": " << r.message;
    for (size_t i = 0; i < trajectory.size(); ++i) {
      ASSERT_EQ(trajectory[i].cf, cf) << "step " << i << ": " << trajectory[i].cf.ToString();
    }
    EXPECT_LT(PoseDistance(*m, state.X_WA, goal), 2 * m->params().goal_tolerance);
    if (m == &adaptive) {
      EXPECT_GT(ExpectNothingSkipped(*m, trajectory, cf), 0);
    }
    steps[m == &adaptive] = r.steps;
  }
  // 2.7 cm of travel: thousands of steps of max_step, tens of long steps (up to 1.7 mm).
  ::testing::Test::RecordProperty("fixed_steps", steps[0]);
  ::testing::Test::RecordProperty("adaptive_steps", steps[1]);
  EXPECT_GT(steps[0], 5000);
  EXPECT_LT(steps[1], steps[0] / 20) << "fixed " << steps[0] << ", adaptive " << steps[1];
}

// ---- Toward a wall: long steps far from it, the fixed step within the influence zone ----

TEST(AdaptiveSteps, StepsShrinkNearAWallAndNoContactIsSkipped) {
  // The cube slides on a slab (top z = 0) toward a post 6 cm ahead (its face at x = 0.08); its
  // goal is inside the post, so it must stop in front of it (the unintended springs hold it in
  // the influence zone).
  const auto cube = BoxPart(Vector3d::Constant(0.1));
  const auto table = testing::Part(testing::MakeBlockOnSlab({-0.3, -0.3, -0.1}, {0.3, 0.3, 0.0},
                                                            {0.08, -0.1, 0.0}, {0.12, 0.1, 0.05}));
  const ControllerModel m(cube, table, Pose::Identity(), Adaptive());
  const Pose start = At({-0.03, 0.0, 0.05});
  ContactFormation cf;
  GoalEcPoints(m, start, &cf);
  ASSERT_EQ(cf.pcs.size(), 1u);
  MotionTask task;
  task.constraining = cf;
  task.goal_points = PoseGoalPoints(m, At({0.06, 0.0, 0.05}));
  task.escapes = false;
  MotionState state;
  state.X_WA = start;
  ControllerWorkspace ws(m);
  std::mt19937_64 rng(1);
  std::vector<TrajectoryPoint> trajectory;
  const MotionResult r = RunMotion(m, ws, task, state, rng, &trajectory);
  EXPECT_EQ(r.status, MotionStatus::kLocalMinimum) << r.message;
  EXPECT_GT(ExpectNothingSkipped(m, trajectory, cf), 0);
  // The cube's +x face (x = 0.05 + x_C) stops short of the post (x = 0.08) by less than the
  // influence distance, and every step that ended within influence + the skin of the post was
  // at most max_step.
  const auto& P = m.params();
  const double gap = 0.08 - (state.X_WA.translation().x() + 0.05);
  EXPECT_GT(gap, P.contact_tolerance);
  EXPECT_LT(gap, P.influence_distance);
  for (size_t i = 1; i < trajectory.size(); ++i) {
    const double gap_i = 0.08 - (trajectory[i].X_WA.translation().x() + 0.05);
    if (gap_i < P.influence_distance) {
      EXPECT_LE(PoseDistance(m, trajectory[i - 1].X_WA, trajectory[i].X_WA),
                m.max_step() * (1 + 1e-6))
          << "step " << i << " at " << gap_i << " m from the post";
    }
  }
}

}  // namespace
}  // namespace cfverify::control
