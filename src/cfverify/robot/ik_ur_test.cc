// The parallel-middle-axes closed form (family B in ik.cc) on the UR5e: detection, round trips,
// the branch count, 2 pi copies, the three singularities, and a variant with other zero offsets
// and axis signs.

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cfverify/robot/ik.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/robot/test_util.h"

namespace cfverify::robot {
namespace {

using Eigen::Vector3d;
using testing::CheckSolutions;
using testing::Contains;
using ::testing::HasSubstr;
using testing::RandomJointVector;
using testing::ReadFile;
using testing::ReplaceOnce;
using testing::RoundTripsFound;
using testing::SmallestSingularValue;
using testing::Ur5e;

TEST(UrClosedForm, DetectedFromTheUr5eGeometry) {
  const RobotModel& m = Ur5e();
  ASSERT_EQ(m.ik_kind(), IkKind::kClosedForm) << m.ik_reason();
  const ClosedFormIkInfo& info = m.closed_form_info();
  EXPECT_EQ(info.family, ClosedFormFamily::kParallelMiddleAxes);
  EXPECT_THAT(m.ik_reason(), HasSubstr("three parallel middle axes (2, 3, 4)"));
  EXPECT_TRUE(info.shoulder_axes_perpendicular);
  // Published UR5e numbers; the URDF's 1.570796327 rolls move them by ~1e-10 m.
  EXPECT_NEAR(info.shoulder_offset, 0.0, 1e-9);
  EXPECT_NEAR(info.upper_arm, 0.425, 1e-9);
  EXPECT_NEAR(info.forearm, 0.3922, 1e-9);
  EXPECT_NEAR(info.elbow_offset, 0.0, 1e-9);
  EXPECT_NEAR(std::abs(info.lateral_offset), 0.1333, 1e-9);
  EXPECT_NEAR(info.wrist_offset, 0.0997, 1e-9);
}

// Random joint vectors within the limits -> FK -> IK: the original among the solutions, every
// solution verified and within the limits.
TEST(UrClosedForm, RoundTripFindsTheOriginal) {
  const RobotModel& m = Ur5e();
  RobotWorkspace ws(m);
  std::mt19937_64 rng(55), ik_rng(56);
  int non_singular = 0, found = 0, total = 0, rejected = 0;
  PoseError worst;
  for (int sample = 0; sample < 1000; ++sample) {
    const Eigen::VectorXd q = RandomJointVector(m, rng);
    const Pose X = ForwardKinematics(m, ws, q);
    const IkResult result = SolveIk(m, ws, X, ik_rng);
    EXPECT_EQ(result.method, IkMethod::kClosedForm);
    const PoseError e = CheckSolutions(m, ws, X, result);
    worst.position = std::max(worst.position, e.position);
    worst.orientation = std::max(worst.orientation, e.orientation);
    total += static_cast<int>(result.solutions.size());
    rejected += result.rejected;
    if (SmallestSingularValue(m, ws, q) < 1e-6) continue;
    ++non_singular;
    if (Contains(result.solutions, q)) {
      ++found;
    } else {
      ADD_FAILURE() << "original not among " << result.solutions.size() << " solutions (status "
                    << IkStatusName(result.status) << ") q " << q.transpose();
    }
  }
  EXPECT_GE(found, non_singular * 999 / 1000);
  ::testing::Test::RecordProperty("non_singular_samples", non_singular);
  ::testing::Test::RecordProperty("original_found", found);
  std::printf(
      "[ IK round trip ] UR5e: closed form found the original in %d of %d non-singular samples, "
      "%.1f solutions per pose with 2 pi copies, %d branches rejected, worst error %.2e m "
      "%.2e rad\n",
      found, non_singular, double(total) / 1000, rejected, worst.position, worst.orientation);
}

TEST(UrClosedForm, EightBranchesOnAGenericPoseAndTheirTurnCopies) {
  const RobotModel& m = Ur5e();
  RobotWorkspace ws(m);
  std::mt19937_64 rng(1);
  Eigen::VectorXd q(6);
  q << 0.4, -1.1, 1.3, -0.9, 1.2, 0.5;
  const Pose X = ForwardKinematics(m, ws, q);
  IkOptions no_copies;
  no_copies.include_turn_copies = false;
  const IkResult result = SolveIk(m, ws, X, rng, no_copies);
  EXPECT_EQ(result.status, IkStatus::kSolved);
  EXPECT_TRUE(result.complete);
  EXPECT_EQ(result.candidates, 8);
  EXPECT_EQ(result.rejected, 0);
  EXPECT_EQ(result.solutions.size(), 8u);
  EXPECT_TRUE(Contains(result.solutions, q));
  CheckSolutions(m, ws, X, result);
  // With copies: five joints span +-2 pi (two copies of every value), the elbow +-pi (one).
  const IkResult all = SolveIk(m, ws, X, rng);
  EXPECT_EQ(all.solutions.size(), 8u * 32u);
  CheckSolutions(m, ws, X, all);
  Eigen::VectorXd copy = q;
  copy[0] -= 2 * M_PI;
  copy[5] -= 2 * M_PI;
  EXPECT_TRUE(Contains(all.solutions, copy));
}

TEST(UrClosedForm, WristSingularityQ5ZeroIsSingular) {
  const RobotModel& m = Ur5e();
  RobotWorkspace ws(m);
  std::mt19937_64 rng(2);
  Eigen::VectorXd q(6);
  q << 0.4, -1.1, 1.3, -0.9, 0.0, 0.5;  // q5 = 0: axes 4 and 6 parallel
  const Pose X = ForwardKinematics(m, ws, q);
  const IkResult result = SolveIk(m, ws, X, rng);
  EXPECT_TRUE(result.solutions.empty());
  EXPECT_EQ(result.status, IkStatus::kSingular);
  // The other shoulder branch is regular: asked for, its solutions come back (not q).
  IkOptions keep;
  keep.keep_regular_branches_at_singularity = true;
  const IkResult regular = SolveIk(m, ws, X, rng, keep);
  EXPECT_TRUE(regular.singular_branch);
  EXPECT_FALSE(regular.complete);
  EXPECT_FALSE(regular.solutions.empty());
  CheckSolutions(m, ws, X, regular);
  EXPECT_FALSE(Contains(regular.solutions, q));
}

TEST(UrClosedForm, StretchedArmIsSingular) {
  const RobotModel& m = Ur5e();
  RobotWorkspace ws(m);
  std::mt19937_64 rng(3);
  Eigen::VectorXd q(6);
  q << 0.4, -1.1, 0.0, -0.9, 1.2, 0.5;  // elbow q3 = 0: axes 2, 3, 4 in one plane
  const IkResult result = SolveIk(m, ws, ForwardKinematics(m, ws, q), rng);
  EXPECT_TRUE(result.solutions.empty());
  EXPECT_EQ(result.status, IkStatus::kSingular);
}

TEST(UrClosedForm, ShoulderSingularityIsSingular) {
  // The point where axes 5 and 6 meet (0.0996 m back from tool0 along its z) on the cylinder of
  // radius d4 = 0.1333 about axis 1, i.e. above the shoulder in the arm's plane: the two q1
  // roots merge. With q1 = 0 the arm's plane holds base_link's x and z axes, so bisect q2 for
  // that point's x = 0.
  const RobotModel& m = Ur5e();
  RobotWorkspace ws(m);
  auto wrist_x = [&](double q2) {
    Eigen::VectorXd q(6);
    q << 0.0, q2, 1.0, -0.7, 1.1, 0.4;
    const Pose X = ForwardKinematics(m, ws, q);
    return (X.translation() - 0.0996 * X.linear().col(2)).x();
  };
  double lo = -2.5, hi = -0.5;
  ASSERT_LT(wrist_x(lo) * wrist_x(hi), 0.0);
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    (wrist_x(mid) * wrist_x(lo) > 0 ? lo : hi) = mid;
  }
  Eigen::VectorXd q(6);
  q << 0.0, 0.5 * (lo + hi), 1.0, -0.7, 1.1, 0.4;
  const Pose X = ForwardKinematics(m, ws, q);
  const Vector3d p = X.translation() - 0.0996 * X.linear().col(2);
  ASSERT_NEAR(std::hypot(p.x(), p.y()), 0.1333, 1e-9);
  std::mt19937_64 rng(4);
  const IkResult result = SolveIk(m, ws, X, rng);
  EXPECT_TRUE(result.solutions.empty());
  EXPECT_EQ(result.status, IkStatus::kSingular);
}

TEST(UrClosedForm, UnreachablePose) {
  const RobotModel& m = Ur5e();
  RobotWorkspace ws(m);
  std::mt19937_64 rng(5);
  const IkResult result = SolveIk(m, ws, testing::At(Vector3d(2.0, 0.0, 0.3)), rng);
  EXPECT_TRUE(result.solutions.empty());
  EXPECT_EQ(result.status, IkStatus::kUnreachable);
}

TEST(UrClosedForm, DetectedFromGeometryNotFromNames) {
  // The UR5e on a tilted mounting, with a 5 cm shoulder offset between axes 1 and 2, the axis
  // signs of the elbow and wrist 2 flipped and zero offsets of 0.3 rad on the elbow and 0.2 rad
  // on wrist 1: still family B, still solved in closed form.
  std::string urdf = ReadFile(testing::Ur5eUrdf());
  urdf = ReplaceOnce(urdf, R"(<origin xyz="0 0 0.1625" rpy="0 0 0"/>)",
                     R"(<origin xyz="0.1 -0.2 0.1625" rpy="0.3 -0.2 0.5"/>)");
  urdf = ReplaceOnce(urdf, R"(<origin xyz="0 0 0" rpy="1.570796327 0 0"/>)",
                     R"(<origin xyz="0.05 0 0" rpy="1.570796327 0 0"/>)");
  urdf = ReplaceOnce(urdf, R"(<origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>)",
                     R"(<origin xyz="-0.425 0 0" rpy="0 0 0.3"/>
    <axis xyz="0 0 -1"/>)");
  urdf = ReplaceOnce(urdf, R"(<origin xyz="-0.3922 0 0.1333" rpy="0 0 0"/>)",
                     R"(<origin xyz="-0.3922 0 0.1333" rpy="0 0 0.2"/>)");
  urdf = ReplaceOnce(urdf, R"(<origin xyz="0 -0.0997 -2.044881182297852e-11" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>)",
                     R"(<origin xyz="0 -0.0997 -2.044881182297852e-11" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 -1"/>)");
  ASSERT_NE(urdf, ReadFile(testing::Ur5eUrdf()));
  RobotLoadOptions options;
  options.load_collision = false;
  const RobotModel m = RobotModel::FromUrdfString(urdf, ".", options);
  ASSERT_EQ(m.ik_kind(), IkKind::kClosedForm) << m.ik_reason();
  EXPECT_EQ(m.closed_form_info().family, ClosedFormFamily::kParallelMiddleAxes);
  EXPECT_NEAR(m.closed_form_info().shoulder_offset, 0.05, 1e-9);
  EXPECT_GE(RoundTripsFound(m, 200, 9), 199);
}

TEST(UrClosedForm, AxesFiveAndSixApartFallBackToNumerical) {
  // wrist_3 moved 2 cm off axis 5: axes 5 and 6 no longer meet.
  const std::string urdf =
      ReplaceOnce(ReadFile(testing::Ur5eUrdf()), R"(<origin xyz="0 0.0996 -2.042830148012698e-11")",
                  R"(<origin xyz="0.02 0.0996 -2.042830148012698e-11")");
  RobotLoadOptions options;
  options.load_collision = false;
  const RobotModel m = RobotModel::FromUrdfString(urdf, ".", options);
  EXPECT_EQ(m.ik_kind(), IkKind::kNumerical);
  EXPECT_THAT(m.ik_reason(), HasSubstr("axes 5 and 6 do not meet"));
}

}  // namespace
}  // namespace cfverify::robot
