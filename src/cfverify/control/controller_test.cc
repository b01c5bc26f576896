#include "cfverify/control/controller.h"

#include <cmath>
#include <random>

#include <Eigen/SVD>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cfverify/common/error.h"
#include "cfverify/control/test_cases.h"
#include "cfverify/control/test_util.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/robot/test_util.h"

namespace cfverify::control {
namespace {

using contact::ContactFormation;
using Eigen::AngleAxisd;
using Eigen::Vector3d;
using testing::At;
using testing::BoxPart;
using testing::PoseDistance;

// ---- A free cube slides on a table ----

class FreeCubeOnTable : public ::testing::Test {
 protected:
  std::shared_ptr<const contact::ContactGeometry> cube_ = BoxPart(Vector3d::Constant(0.1));
  std::shared_ptr<const contact::ContactGeometry> table_ = BoxPart(Vector3d(1.0, 1.0, 0.1));
  ControllerModel model_{cube_, table_, Pose::Identity()};
};

// A motion from `start` that keeps the CF found there (written to *cf), pulled by springs on A's
// corners toward `goal`, without escapes; `state` ends where the motion ends.
MotionResult PullKeepingTheStartCf(const ControllerModel& m, const Pose& start, const Pose& goal,
                                   MotionState& state, ContactFormation* cf,
                                   bool avoid_unintended = true,
                                   std::vector<TrajectoryPoint>* trajectory = nullptr) {
  GoalEcPoints(m, start, cf);
  MotionTask task;
  task.constraining = *cf;
  task.goal_points = PoseGoalPoints(m, goal);
  task.avoid_unintended = avoid_unintended;
  task.escapes = false;
  state.X_WA = start;
  ControllerWorkspace ws(m);
  std::mt19937_64 rng(1);
  return RunMotion(m, ws, task, state, rng, trajectory);
}

TEST_F(FreeCubeOnTable, SlidesToGoalKeepingFaceFaceEveryStep) {
  const Pose start = At({-0.01, 0.0, 0.1});
  const Pose goal = At({0.012, 0.008, 0.1}, AngleAxisd(0.05, Vector3d::UnitZ()).toRotationMatrix());
  ContactFormation cf_start, cf_goal;
  MotionTask task;
  task.goal_points = GoalEcPoints(model_, goal, &cf_goal);
  GoalEcPoints(model_, start, &cf_start);
  ASSERT_EQ(cf_start.pcs.size(), 1u);
  ASSERT_EQ(cf_start.pcs[0].type, contact::PcType::kFaceFace);
  ASSERT_EQ(cf_goal, cf_start);            // the same faces touch at the goal
  ASSERT_EQ(task.goal_points.size(), 4u);  // the four bottom corners: they fix the pose
  task.constraining = cf_start;
  MotionState state;
  state.X_WA = start;
  ControllerWorkspace ws(model_);
  std::mt19937_64 rng(1);
  std::vector<TrajectoryPoint> trajectory;
  const MotionResult r = RunMotion(model_, ws, task, state, rng, &trajectory);
  ASSERT_TRUE(r.ok()) << MotionStatusName(r.status) << ": " << r.message;
  EXPECT_EQ(r.escapes, 0);
  ASSERT_EQ(trajectory.size(), static_cast<size_t>(r.steps) + 1);
  for (size_t i = 0; i < trajectory.size(); ++i) {
    ASSERT_EQ(trajectory[i].cf, cf_start) << "step " << i << ": " << trajectory[i].cf.ToString();
  }
  // Every goal point within the goal tolerance: the pose is the goal's to that accuracy.
  EXPECT_LT(PoseDistance(model_, state.X_WA, goal), 2 * model_.params().goal_tolerance);
  // The step limit held: no corner moved more than max_step between recorded states (the
  // anchors are A's bounding-box corners, i.e. its vertices).
  double largest = 0.0;
  for (size_t i = 1; i < trajectory.size(); ++i) {
    largest = std::max(largest, PoseDistance(model_, trajectory[i - 1].X_WA, trajectory[i].X_WA));
  }
  EXPECT_LE(largest, model_.max_step() * (1 + 1e-6));
  EXPECT_GT(largest, 0.5 * model_.max_step());  // and it did move at speed
}

TEST_F(FreeCubeOnTable, GoalSpringsCannotPullTheCubeOffTheTable) {
  // A goal above the table: the saturated goal springs pull A up, but the constraining
  // springs are 1000 times stiffer: A stays on the table and stalls short of the goal.
  ContactFormation cf;
  MotionState state;
  const MotionResult r =
      PullKeepingTheStartCf(model_, At({0.0, 0.0, 0.1}), At({0.0, 0.0, 0.1 + 0.5}), state, &cf);
  // The goal force (1 N) against 4 constraining springs of 100 f / tol: A rises by
  // 1 / (4 * 100 / tol) = tol / 400 and stops.
  EXPECT_EQ(r.status, MotionStatus::kLocalMinimum) << r.message;
  EXPECT_LT(state.X_WA.translation().z() - 0.1, model_.params().contact_tolerance / 100);
}

TEST_F(FreeCubeOnTable, StepBudgetIsReported) {
  const Pose start = At({0.0, 0.0, 0.1});
  ContactFormation cf;
  MotionTask task;
  task.goal_points = GoalEcPoints(model_, At({0.05, 0.0, 0.1}), &cf);
  task.constraining = cf;
  task.max_steps = 50;
  MotionState state;
  state.X_WA = start;
  ControllerWorkspace ws(model_);
  std::mt19937_64 rng(1);
  std::vector<TrajectoryPoint> trajectory;
  const MotionResult r = RunMotion(model_, ws, task, state, rng, &trajectory);
  EXPECT_EQ(r.status, MotionStatus::kStepBudget);
  EXPECT_EQ(r.steps, 50);
  EXPECT_THAT(r.message, ::testing::HasSubstr("step budget of 50 steps"));
  // The motion ends at the last state it checked (the last one recorded), where final_cf
  // was measured; not at the unchecked state its last step moved A to.
  ASSERT_FALSE(trajectory.empty());
  EXPECT_TRUE(state.X_WA.isApprox(trajectory.back().X_WA, 1e-15));
  EXPECT_GT(PoseDistance(model_, start, state.X_WA), 10 * model_.max_step());
  EXPECT_EQ(r.final_cf, trajectory.back().cf);
  const contact::ContactResult at_end = contact::DetectContacts(
      model_.a(), model_.b(), state.X_WA, Pose::Identity(), {model_.params().contact_tolerance});
  EXPECT_EQ(at_end.cf, r.final_cf);
}

// A motion that fails a check says where it last passed one: the cube, pulled across the floor
// into a block 1 mm ahead with no springs to hold it off, touches the block; the state before
// that step still has the floor's CF alone, one step from where the motion failed. The state
// backed off from it is the latest recorded state at least 4 tolerances back, the cube that
// much farther from the block.
TEST(FreeCubeOnFloor, AFailedMotionKeepsTheLastStateThatPassedItsChecks) {
  const auto cube = BoxPart(Vector3d::Constant(0.1));
  const auto floor = testing::Part(testing::MakeBlockOnSlab({-0.3, -0.3, -0.05}, {0.3, 0.3, 0.0},
                                                            {0.051, -0.1, 0.0}, {0.07, 0.1, 0.15}));
  const ControllerModel model(cube, floor, Pose::Identity());
  ContactFormation cf;
  MotionState state;
  std::vector<TrajectoryPoint> trajectory;
  const MotionResult r = PullKeepingTheStartCf(model, At({0.0, 0.0, 0.05}), At({0.03, 0.0, 0.05}),
                                               state, &cf, /*avoid_unintended=*/false, &trajectory);
  ASSERT_EQ(cf.pcs.size(), 1u);
  ASSERT_EQ(r.status, MotionStatus::kUnwantedContact) << r.message;
  const double tol = model.params().contact_tolerance;
  auto detect = [&](const Pose& X_WA) {
    return contact::DetectContacts(model.a(), model.b(), X_WA, Pose::Identity(), {tol});
  };
  // Where it failed: the block's face touches.
  const contact::ContactResult failed = detect(state.X_WA);
  EXPECT_EQ(failed.cf, r.final_cf);
  EXPECT_GT(failed.cf.pcs.size(), 1u) << failed.cf.ToString();
  // Where it last passed: the floor's CF alone, not penetrating, the cube within one step of
  // the block's reach and most of the gap crossed.
  const contact::ContactResult passed = detect(r.X_WA_passed);
  EXPECT_FALSE(passed.penetrating);
  EXPECT_EQ(passed.cf, cf) << passed.cf.ToString();
  EXPECT_LE(PoseDistance(model, r.X_WA_passed, state.X_WA), model.max_step() * (1 + 1e-6));
  EXPECT_GT(PoseDistance(model, r.X_WA_passed, state.X_WA), 0.0);
  EXPECT_GT(r.X_WA_passed.translation().x(), 0.001 - tol - model.max_step());
  // Backed off: a recorded state (the last one is the failing state), the latest that lies 4
  // tolerances or more from the last good one; the floor's CF alone there too.
  const double back = MotionResult::kBackoffTolerances * tol;
  int k = static_cast<int>(trajectory.size()) - 2;
  while (k >= 0 && PoseDistance(model, trajectory[k].X_WA, r.X_WA_passed) < back) --k;
  ASSERT_GE(k, 0);
  EXPECT_TRUE(r.X_WA_backed_off.isApprox(trajectory[k].X_WA, 1e-15));
  EXPECT_GE(r.X_WA_passed.translation().x() - r.X_WA_backed_off.translation().x(),
            back * (1 - 1e-9));
  const contact::ContactResult backed = detect(r.X_WA_backed_off);
  EXPECT_FALSE(backed.penetrating);
  EXPECT_EQ(backed.cf, cf) << backed.cf.ToString();
}

// A motion that comes to rest ends at a checked state too: the cube pressed into a table
// corner by a goal beyond it stops, and its CF is the one detected where it stopped.
TEST_F(FreeCubeOnTable, ARestingMotionEndsWhereItsContactsWereMeasured) {
  ContactFormation cf;
  MotionState state;
  std::vector<TrajectoryPoint> trajectory;
  const MotionResult r = PullKeepingTheStartCf(model_, At({0.0, 0.0, 0.1}),
                                               At({0.0, 0.0, 0.1 - 0.05}),  // inside the table
                                               state, &cf, true, &trajectory);
  ASSERT_EQ(r.status, MotionStatus::kLocalMinimum) << r.message;
  EXPECT_TRUE(state.X_WA.isApprox(trajectory.back().X_WA, 1e-15));
  const contact::ContactResult at_end = contact::DetectContacts(
      model_.a(), model_.b(), state.X_WA, Pose::Identity(), {model_.params().contact_tolerance});
  EXPECT_FALSE(at_end.penetrating);
  EXPECT_EQ(at_end.cf, r.final_cf);
  EXPECT_EQ(r.final_cf, cf);
}

TEST_F(FreeCubeOnTable, RejectsTasksThatDoNotFit) {
  MotionTask task;  // GoalReached without goal points
  MotionState state;
  state.X_WA = At({0.0, 0.0, 0.1});
  ControllerWorkspace ws(model_);
  EXPECT_THAT([&] { BeginMotion(model_, ws, task, state); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("expected goal points")));
  task.goal_points = PoseGoalPoints(model_, state.X_WA);
  task.q_goal = Eigen::VectorXd::Zero(6);
  EXPECT_THAT([&] { BeginMotion(model_, ws, task, state); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("expected none for a free A")));
}

// ---- A trap: a goal behind a post ----
//
// A 20 mm cube slides on a floor toward a goal 60 mm ahead, behind a post 4 mm wide standing
// between them. The straight pull presses the cube's front face flat against the post's
// front face: all the contact normals point straight back, so nothing turns the cube aside and
// it stalls in the influence zone (a local minimum). The cube must move sideways by more than
// 2 + 10 mm to pass, which the random escape forces do sooner or later.
class PostTrap : public ::testing::Test {
 protected:
  static ControllerParams Params(int escapes) {
    ControllerParams p;
    p.contact_tolerance = 5e-5;  // 0.25 % of the cube, so the test takes few steps
    p.max_escape_attempts = escapes;
    return p;
  }
  std::shared_ptr<const contact::ContactGeometry> cube_ = BoxPart(Vector3d::Constant(0.02));
  std::shared_ptr<const contact::ContactGeometry> floor_ = testing::Part(testing::MakeBlockOnSlab(
      {-0.1, -0.1, -0.02}, {0.15, 0.1, 0.0}, {0.02, -0.002, 0.0}, {0.024, 0.002, 0.012}));
  const Pose start_ = At({-0.01, 0.0, 0.01});
  const Pose goal_ = At({0.05, 0.0, 0.01});

  MotionResult Run(const ControllerModel& model, std::uint64_t seed,
                   std::vector<TrajectoryPoint>* trajectory, MotionState* end = nullptr) {
    ContactFormation cf;
    MotionTask task;
    task.goal_points = GoalEcPoints(model, goal_, &cf);
    task.constraining = cf;
    EXPECT_EQ(task.goal_points.size(), 4u);
    MotionState state;
    state.X_WA = start_;
    ControllerWorkspace ws(model);
    std::mt19937_64 rng(seed);
    MotionResult r = RunMotion(model, ws, task, state, rng, trajectory);
    if (end) *end = state;
    return r;
  }
};

TEST_F(PostTrap, WithoutEscapesTheMotionStallsInALocalMinimum) {
  const ControllerModel model(cube_, floor_, Pose::Identity(), Params(0));
  MotionState end;
  const MotionResult r = Run(model, 1, nullptr, &end);
  EXPECT_EQ(r.status, MotionStatus::kLocalMinimum) << r.message;
  EXPECT_EQ(r.escapes, 0);
  // Stalled in front of the post: the cube's front face (x + 10 mm) within the influence
  // distance of the post's face at x = 20 mm, not touching it.
  const double front = end.X_WA.translation().x() + 0.01;
  EXPECT_LT(front, 0.02 - model.params().contact_tolerance);
  EXPECT_GT(front, 0.02 - model.params().influence_distance);
  EXPECT_NEAR(end.X_WA.translation().y(), 0.0, 1e-9);
}

TEST_F(PostTrap, EscapesGetTheCubeAroundThePost) {
  const ControllerModel model(cube_, floor_, Pose::Identity(), Params(30));
  std::vector<TrajectoryPoint> trajectory;
  MotionState end;
  const MotionResult r = Run(model, 7, &trajectory, &end);
  ASSERT_TRUE(r.ok()) << MotionStatusName(r.status) << ": " << r.message;
  EXPECT_GE(r.escapes, 1);
  EXPECT_LT(PoseDistance(model, end.X_WA, goal_), 2 * model.params().goal_tolerance);
  // It went around: at some step the cube was entirely beside the post (|y| > 2 + 10 mm).
  double widest = 0.0;
  for (const auto& p : trajectory) widest = std::max(widest, std::abs(p.X_WA.translation().y()));
  EXPECT_GT(widest, 0.012);
  // And the face-face contact with the floor held throughout.
  for (const auto& p : trajectory) ASSERT_EQ(p.cf, trajectory.front().cf);
}

TEST_F(PostTrap, SameSeedGivesTheSameMotionBitForBit) {
  const ControllerModel model(cube_, floor_, Pose::Identity(), Params(30));
  std::vector<TrajectoryPoint> a, b, c;
  const MotionResult ra = Run(model, 11, &a);
  const MotionResult rb = Run(model, 11, &b);
  const MotionResult rc = Run(model, 12, &c);
  ASSERT_TRUE(ra.ok()) << ra.message;
  ASSERT_GE(ra.escapes, 1);  // randomness was used
  EXPECT_EQ(ra.steps, rb.steps);
  EXPECT_EQ(ra.escapes, rb.escapes);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_TRUE(a[i].X_WA.matrix() == b[i].X_WA.matrix()) << "step " << i;
    ASSERT_EQ(a[i].cf, b[i].cf);
  }
  // Another seed takes another way around.
  bool differs = a.size() != c.size();
  for (size_t i = 0; !differs && i < a.size(); ++i)
    differs = !(a[i].X_WA.matrix() == c[i].X_WA.matrix());
  EXPECT_TRUE(differs);
}

// ---- Models with other parameters; the singular value both checks use ----

TEST(ControllerModelWithParams, SharesThePartsAndResolvesTheNewParameters) {
  const testing::Scene scene = testing::HeldTable();
  const ControllerModel m = testing::Held(scene);
  ControllerParams p = m.params();
  p.max_step_fraction = 2.0 * m.params().max_step_fraction;
  p.linear_damping = 0.0;  // 0: scaled again, to the new largest step
  const ControllerModel other = m.WithParams(p);
  EXPECT_EQ(&other.a(), &m.a());
  EXPECT_EQ(&other.b(), &m.b());
  EXPECT_TRUE(other.held());
  EXPECT_EQ(other.held(), m.held()) << "the held part is shared, not copied";
  EXPECT_DOUBLE_EQ(other.max_step(), 2.0 * m.max_step());
  EXPECT_GT(other.params().linear_damping, 0.0);
  EXPECT_NE(other.params().linear_damping, m.params().linear_damping);
  EXPECT_EQ(other.max_radius(), m.max_radius());
  // The same parameters give the same resolved model.
  const ControllerModel same = m.WithParams(m.params());
  EXPECT_EQ(same.max_step(), m.max_step());
  EXPECT_EQ(same.params().linear_damping, m.params().linear_damping);
  p.contact_tolerance = -1.0;
  EXPECT_THROW(m.WithParams(p), Error);
}

TEST(ScaledJacobianSigmaMin, IsTheSmallestSingularValueOfTheScaledJacobian) {
  const robot::RobotModel& robot = robot::testing::Kuka361();
  robot::RobotWorkspace ws(robot);
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = robot::testing::RandomJointVector(robot, rng, 0.05);
    robot::Jacobian6Xd J(6, robot.num_joints()), Js;
    robot::ComputeJacobian(robot, ws, q, Pose::Identity(), &J);
    const double arm_length = 0.5 + 0.1 * trial;
    Matrix6d JsJst;
    const double sigma = ScaledJacobianSigmaMin(J, arm_length, &Js, &JsJst);
    // Independently: the SVD of diag(I3 / arm_length, I3) J.
    Eigen::MatrixXd S = Eigen::MatrixXd::Identity(6, 6);
    S.topLeftCorner<3, 3>() /= arm_length;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(S * J);
    EXPECT_NEAR(sigma, svd.singularValues().minCoeff(), 1e-9) << trial;
    EXPECT_TRUE(Js.isApprox(S * J, 1e-14)) << trial;
    EXPECT_TRUE(JsJst.isApprox(Js * Js.transpose(), 1e-12)) << trial;
  }
}

}  // namespace
}  // namespace cfverify::control
