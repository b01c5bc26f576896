// The sampled set of a 7-joint chain (family C in ik.cc) on the Franka Panda: classification,
// verification and limits of every solution, how close the set comes to the joint vector a pose
// was made from, and the errors.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cfverify/common/error.h"
#include "cfverify/robot/ik.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/robot/test_util.h"

namespace cfverify::robot {
namespace {

using testing::CheckSolutions;
using ::testing::HasSubstr;
using testing::Panda;
using testing::RandomJointVector;

TEST(RedundantIk, PandaIsClassifiedRedundant) {
  const RobotModel& m = Panda();
  EXPECT_EQ(m.ik_kind(), IkKind::kRedundant);
  EXPECT_THAT(m.ik_reason(), HasSubstr("redundant"));
  EXPECT_THAT(m.ik_reason(), HasSubstr("panda_joint7"));
  EXPECT_EQ(m.redundant_info().default_sampled_joint, 6);
}

// The criterion: for random reachable poses (random q within the limits -> FK), some
// returned solution is within 0.05 rad of q in every joint, for at least 95 % of the poses.
TEST(RedundantIk, SampledSetCoversTheOriginalAndEverySolutionIsVerified) {
  const RobotModel& m = Panda();
  RobotWorkspace ws(m);
  std::mt19937_64 rng(2021), ik_rng(2022);
  constexpr int kPoses = 200;
  int covered = 0, empty = 0;
  size_t total = 0;
  double seconds = 0.0;
  for (int pose = 0; pose < kPoses; ++pose) {
    const Eigen::VectorXd q = RandomJointVector(m, rng);
    const Pose X = ForwardKinematics(m, ws, q);
    const auto start = std::chrono::steady_clock::now();
    const IkResult result = SolveIk(m, ws, X, ik_rng);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(result.method, IkMethod::kSampledRedundancy);
    EXPECT_FALSE(result.complete);
    EXPECT_EQ(result.sampled_joint, 6);
    EXPECT_EQ(result.redundancy_samples, IkOptions{}.redundancy_samples);
    CheckSolutions(m, ws, X, result);
    total += result.solutions.size();
    empty += result.solutions.empty() ? 1 : 0;
    double nearest = INFINITY;
    for (const Eigen::VectorXd& s : result.solutions) {
      nearest = std::min(nearest, (s - q).cwiseAbs().maxCoeff());
    }
    covered += nearest <= 0.05 ? 1 : 0;
  }
  EXPECT_EQ(empty, 0);
  EXPECT_GE(covered, kPoses * 95 / 100);
  ::testing::Test::RecordProperty("covered_within_0_05_rad", covered);
  std::printf(
      "[ IK sampled ] Panda: original within 0.05 rad (max over joints) of a solution for %d of "
      "%d poses; %.0f solutions per pose; %.1f ms per pose\n",
      covered, kPoses, double(total) / kPoses, 1e3 * seconds / kPoses);
}

TEST(RedundantIk, OtherJointCanBeSwept) {
  const RobotModel& m = Panda();
  RobotWorkspace ws(m);
  std::mt19937_64 rng(7);
  Eigen::VectorXd q(7);
  q << 0.3, -0.4, 0.5, -1.8, 0.4, 1.6, 0.7;
  const Pose X = ForwardKinematics(m, ws, q);
  IkOptions options;
  options.redundancy_joint = 2;  // panda_joint3
  options.redundancy_samples = 32;
  const IkResult result = SolveIk(m, ws, X, rng, options);
  EXPECT_EQ(result.sampled_joint, 2);
  EXPECT_EQ(result.status, IkStatus::kSolved);
  CheckSolutions(m, ws, X, result);
  // Discovery fixes joint 3 at the sampled values and every curve starts from such a point.
  int on_grid = 0;
  for (const Eigen::VectorXd& s : result.solutions) {
    const double t =
        (s[2] - m.lower_limits()[2]) / (m.upper_limits()[2] - m.lower_limits()[2]) * 31;
    on_grid += std::abs(t - std::round(t)) < 1e-9 ? 1 : 0;
  }
  EXPECT_GT(on_grid, 0);
}

TEST(RedundantIk, SampledMethodNeedsSevenJointsAndClosedFormDoesNotApply) {
  std::mt19937_64 rng(8);
  {
    RobotWorkspace ws(testing::Kr16());
    IkOptions options;
    options.method = IkMethod::kSampledRedundancy;
    EXPECT_THAT([&] { SolveIk(testing::Kr16(), ws, Pose::Identity(), rng, options); },
                ::testing::ThrowsMessage<Error>(HasSubstr("needs 7 revolute joints")));
  }
  RobotWorkspace ws(Panda());
  IkOptions closed;
  closed.method = IkMethod::kClosedForm;
  EXPECT_THAT([&] { SolveIk(Panda(), ws, Pose::Identity(), rng, closed); },
              ::testing::ThrowsMessage<Error>(HasSubstr("closed-form IK does not apply")));
  IkOptions bad;
  bad.redundancy_joint = 7;
  EXPECT_THAT([&] { SolveIk(Panda(), ws, Pose::Identity(), rng, bad); },
              ::testing::ThrowsMessage<Error>(HasSubstr("redundancy_joint < 7")));
}

TEST(RedundantIk, UnreachablePoseGivesNotFound) {
  RobotWorkspace ws(Panda());
  std::mt19937_64 rng(9);
  IkOptions options;
  options.redundancy_samples = 8;
  const IkResult result =
      SolveIk(Panda(), ws, testing::At(Eigen::Vector3d(2, 0, 0.5)), rng, options);
  EXPECT_TRUE(result.solutions.empty());
  EXPECT_EQ(result.status, IkStatus::kNotFound);
}

}  // namespace
}  // namespace cfverify::robot
