#include "cfverify/control/springs.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "cfverify/common/error.h"
#include "cfverify/control/controller.h"
#include "cfverify/control/params.h"
#include "cfverify/control/test_util.h"

namespace cfverify::control {
namespace {

using Eigen::Vector3d;
using testing::At;
using testing::BoxPart;

RoleSpec Spec(double k, double x0, bool push_only, bool point) { return {k, x0, push_only, point}; }

TEST(SpringWrench, ConstrainingSpringMatchesHandComputation) {
  // A constraining spring (k = 1000 N/m, rest 0) whose point on A is 1 mm above its point on
  // B along n = +z: x = 0.001, f = -k x n = (0, 0, -1) N. About C = (0, 0, 0.5) the lever is
  // r = (0.1, 0.2, -0.2) and the torque r x f = (0.2 * -1 - (-0.2) * 0, -0.2 * 0 - 0.1 * -1, 0)
  // = (-0.2, 0.1, 0) N m.
  const Spring s = MakeSpring(Spec(1000, 0, false, false), SpringRole::kConstraining,
                              {0.1, 0.2, 0.3}, {0.1, 0.2, 0.299}, Vector3d::UnitZ());
  EXPECT_NEAR(s.distance, 0.001, 1e-15);
  const Vector6d w = SpringWrench(s, {0, 0, 0.5});
  EXPECT_NEAR(w[0], 0.0, 1e-12);
  EXPECT_NEAR(w[1], 0.0, 1e-12);
  EXPECT_NEAR(w[2], -1.0, 1e-12);
  EXPECT_NEAR(w[3], -0.2, 1e-12);
  EXPECT_NEAR(w[4], 0.1, 1e-12);
  EXPECT_NEAR(w[5], 0.0, 1e-12);
}

TEST(SpringWrench, PushOnlySpringPushesBelowItsRestLengthOnly) {
  // Relaxation-like: k = 200, x0 = 5 mm, along n = (0, 1, 0). At x = 1 mm it pushes A with
  // 200 * 0.004 = 0.8 N along +y; at x = 6 mm it is slack.
  const RoleSpec spec = Spec(200, 0.005, true, false);
  const Spring near =
      MakeSpring(spec, SpringRole::kRelaxation, {1, 0.001, 0}, {1, 0, 0}, Vector3d::UnitY());
  const Vector3d f = SpringForce(near);
  EXPECT_NEAR(f.x(), 0.0, 1e-15);
  EXPECT_NEAR(f.y(), 0.8, 1e-12);
  EXPECT_NEAR(f.z(), 0.0, 1e-15);
  // Torque about the origin: (1, 0.001, 0) x (0, 0.8, 0) = (0, 0, 0.8).
  EXPECT_NEAR(SpringWrench(near, Vector3d::Zero())[5], 0.8, 1e-12);
  const Spring slack =
      MakeSpring(spec, SpringRole::kRelaxation, {1, 0.006, 0}, {1, 0, 0}, Vector3d::UnitY());
  EXPECT_EQ(SpringForce(slack), Vector3d::Zero());
  Vector6d w = Vector6d::Zero();
  Matrix6d K = Matrix6d::Zero();
  AccumulateSpring(slack, Vector3d::Zero(), &w, &K);
  EXPECT_EQ(w, Vector6d::Zero());
  EXPECT_EQ(K, Matrix6d::Zero());
}

TEST(SpringWrench, GoalSpringPullsPointToTarget) {
  // f = k (p_B - p_A) = 10 * (0.3, -0.1, 0.2) = (3, -1, 2) N, whatever the normal.
  const Spring s = MakeSpring(Spec(10, 0, false, true), SpringRole::kGoal, {0, 0, 0},
                              {0.3, -0.1, 0.2}, Vector3d::UnitX());
  const Vector3d f = SpringForce(s);
  EXPECT_NEAR(f.x(), 3.0, 1e-12);
  EXPECT_NEAR(f.y(), -1.0, 1e-12);
  EXPECT_NEAR(f.z(), 2.0, 1e-12);
}

// For a translation d of A (no rotation: the levers stay), -dw = K [d; 0] exactly for linear
// springs; K is symmetric and positive semi-definite.
TEST(SpringWrench, StiffnessMatchesTranslationalFiniteDifference) {
  const Vector3d c(0.02, -0.01, 0.03);
  const Vector3d n = Vector3d(0.3, -0.4, 0.8).normalized();
  for (const RoleSpec spec :
       {Spec(500, 0, false, false), Spec(50, 0.01, true, false), Spec(7, 0, false, true)}) {
    const Vector3d pA(0.1, 0.05, -0.02), pB(0.1, 0.05, -0.021);
    const Spring s = MakeSpring(spec, SpringRole::kConstraining, pA, pB, n);
    Matrix6d K = Matrix6d::Zero();
    AccumulateSpring(s, c, nullptr, &K);
    EXPECT_LT((K - K.transpose()).norm(), 1e-9 * K.norm());
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix6d>(K).eigenvalues()[0], -1e-9 * K.norm());
    const Vector3d d(1e-5, -2e-5, 3e-5);
    const Spring moved = MakeSpring(spec, SpringRole::kConstraining, pA + d, pB, n);
    // Compare the force rows (the torque rows also change through the lever).
    const Vector3d df = SpringForce(moved) - SpringForce(s);
    Vector6d dx = Vector6d::Zero();
    dx.head<3>() = d;
    const Vector6d predicted = -(K * dx);
    EXPECT_LT((df - predicted.head<3>()).norm(), 1e-9) << spec.stiffness;
  }
}

// A cube resting flat in the middle of a table, pressed 0.3 tolerance into it: the four
// vertex-face ECs of its face-face contact carry equal constraining springs, so their sum is
// a pure force 4 k (0.3 tol) up through the cube's centre: no torque.
TEST(SpringWrench, SymmetricFaceFaceSumHasNoTorque) {
  const auto cube = BoxPart(Vector3d::Constant(0.1));
  const auto table = BoxPart(Vector3d(1.0, 1.0, 0.1));
  ControllerModel model(cube, table, Pose::Identity());
  const double tol = model.params().contact_tolerance;
  const double k = model.params().constraining_stiffness;
  MotionState state;
  state.X_WA = At({0.0, 0.0, 0.1 - 0.3 * tol});
  const contact::ContactResult r =
      contact::DetectContacts(model.a(), model.b(), state.X_WA, model.X_WB(), {tol, false});
  ASSERT_EQ(r.cf.pcs.size(), 1u);
  ASSERT_EQ(r.cf.pcs[0].type, contact::PcType::kFaceFace);
  ASSERT_EQ(r.ecs.size(), 4u);
  MotionTask task;
  task.constraining = r.cf;
  task.avoid_unintended = false;
  task.goal_points = PoseGoalPoints(model, state.X_WA);  // zero-length goal springs
  ControllerWorkspace ws(model);
  EvaluateSprings(model, ws, task, StepCommand{}, state);
  int constraining = 0;
  for (const Spring& s : ws.springs) constraining += s.role == SpringRole::kConstraining;
  EXPECT_EQ(constraining, 4);
  const double fz = 4 * k * 0.3 * tol;
  EXPECT_NEAR(ws.wrench[2], fz, 1e-9 * fz);
  EXPECT_NEAR(ws.wrench[0], 0.0, 1e-9 * fz);
  EXPECT_NEAR(ws.wrench[1], 0.0, 1e-9 * fz);
  EXPECT_LT(ws.wrench.tail<3>().norm(), 1e-9 * fz * 0.1);
}

TEST(ControllerParams, DefaultsScaleWithTheTolerance) {
  ParamScales scales{1e-5, 0.2, 1.5};
  const ControllerParams p = ResolveParams({}, scales);
  EXPECT_DOUBLE_EQ(p.contact_tolerance, 1e-5);
  EXPECT_DOUBLE_EQ(p.influence_distance, 1e-4);
  EXPECT_DOUBLE_EQ(p.relaxation_rest_length, 5e-5);
  EXPECT_DOUBLE_EQ(p.break_distance, 2.5e-5);
  EXPECT_DOUBLE_EQ(p.radius_of_gyration, 0.1);
  EXPECT_DOUBLE_EQ(p.arm_length, 1.5);
  // The null space acts before the joint-limit springs do; gain 0 stays 0 (off).
  EXPECT_DOUBLE_EQ(p.null_space_margin, 3 * p.joint_limit_margin);
  ControllerParams off;
  off.null_space_gain = 0.0;
  EXPECT_EQ(ResolveParams(off, scales).null_space_gain, 0.0);
  // The saturated goal force moves A at exactly the largest step: f h / d = s.
  EXPECT_NEAR(p.goal_force * p.time_step / p.linear_damping, 0.25e-5, 1e-20);
  ControllerParams mine;
  mine.influence_distance = 3e-4;
  EXPECT_DOUBLE_EQ(ResolveParams(mine, scales).influence_distance, 3e-4);
}

TEST(ControllerParams, RejectsOutOfRangeValues) {
  ParamScales scales{1e-5, 0.2, 0.0};
  ControllerParams p;
  p.influence_distance = 5e-6;
  EXPECT_THAT([&] { ResolveParams(p, scales); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr(
                  "ControllerParams.influence_distance: expected a value > contact_tolerance")));
  p = {};
  p.max_step_fraction = 1.5;
  EXPECT_THAT([&] { ResolveParams(p, scales); },
              ::testing::ThrowsMessage<Error>(
                  ::testing::HasSubstr("max_step_fraction: expected a value in (0, 1), got 1.5")));
  p = {};
  p.null_space_gain = -1;
  EXPECT_THAT([&] { ResolveParams(p, scales); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr(
                  "ControllerParams.null_space_gain: expected a finite value >= 0, got -1")));
  p = {};
  p.null_space_margin = -0.1;
  EXPECT_THAT([&] { ResolveParams(p, scales); },
              ::testing::ThrowsMessage<Error>(
                  ::testing::HasSubstr("ControllerParams.null_space_margin: expected a finite")));
  p = {};
  p.mass = -1;
  EXPECT_THAT([&] { ResolveParams(p, scales); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("ControllerParams.mass")));
}

}  // namespace
}  // namespace cfverify::control
