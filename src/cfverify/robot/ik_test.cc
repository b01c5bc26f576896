#include "cfverify/robot/ik.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "cfverify/common/error.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/robot/test_util.h"

namespace cfverify::robot {
namespace {

using Eigen::Vector3d;
using ::testing::HasSubstr;
using testing::Kr16;
using testing::Kuka361;
using testing::RandomJointVector;
using testing::ReadFile;
using testing::ReplaceOnce;
using testing::RoundTripsFound;

using testing::CheckSolutions;
using testing::Contains;
using testing::kOrientationTolerance;
using testing::kPositionTolerance;

using testing::SmallestSingularValue;

// The IK round trip of the issue: FK of random in-limit vectors, then IK of that pose.
void RoundTrip(const RobotModel& model, const char* robot, uint64_t seed, int num_samples,
               int num_numerical_samples) {
  RobotWorkspace ws(model);
  std::mt19937_64 rng(seed);
  std::mt19937_64 ik_rng(seed + 1);
  int non_singular = 0, found = 0, total_solutions = 0, max_solutions = 0, rejected = 0;
  int lma_samples = 0, lma_found_any = 0, lma_found_original = 0, lma_solutions = 0;
  PoseError worst;
  IkOptions numerical;
  numerical.method = IkMethod::kNumerical;
  for (int sample = 0; sample < num_samples; ++sample) {
    const Eigen::VectorXd q = RandomJointVector(model, rng);
    const Pose X_goal = ForwardKinematics(model, ws, q);
    const bool singular = SmallestSingularValue(model, ws, q) < 1e-6;
    const IkResult result = SolveIk(model, ws, X_goal, ik_rng);
    EXPECT_EQ(result.method, IkMethod::kClosedForm);
    const PoseError e = CheckSolutions(model, ws, X_goal, result);
    worst.position = std::max(worst.position, e.position);
    worst.orientation = std::max(worst.orientation, e.orientation);
    total_solutions += static_cast<int>(result.solutions.size());
    max_solutions = std::max(max_solutions, static_cast<int>(result.solutions.size()));
    rejected += result.rejected;
    if (!singular) {
      ++non_singular;
      if (Contains(result.solutions, q)) {
        ++found;
      } else {
        ADD_FAILURE() << robot << ": original not among " << result.solutions.size()
                      << " solutions (status " << IkStatusName(result.status) << ") q "
                      << q.transpose();
      }
    }
    if (sample < num_numerical_samples) {
      // The numerical fallback on the same pose.
      ++lma_samples;
      const IkResult lma = SolveIk(model, ws, X_goal, ik_rng, numerical);
      EXPECT_EQ(lma.method, IkMethod::kNumerical);
      CheckSolutions(model, ws, X_goal, lma);
      lma_found_any += lma.solutions.empty() ? 0 : 1;
      lma_found_original += Contains(lma.solutions, q) ? 1 : 0;
      lma_solutions += static_cast<int>(lma.solutions.size());
    }
  }
  const double closed_rate = 100.0 * found / std::max(1, non_singular);
  const double lma_any_rate = 100.0 * lma_found_any / std::max(1, lma_samples);
  const double lma_original_rate = 100.0 * lma_found_original / std::max(1, lma_samples);
  EXPECT_GE(closed_rate, 99.9);
  // Not a requirement of the issue (which asks for the rate to be reported), but a broken
  // fallback must not pass silently.
  EXPECT_GE(lma_any_rate, 80.0);
  ::testing::Test::RecordProperty("samples", num_samples);
  ::testing::Test::RecordProperty("non_singular_samples", non_singular);
  ::testing::Test::RecordProperty("closed_form_original_found_percent",
                                  std::to_string(closed_rate));
  ::testing::Test::RecordProperty("closed_form_mean_solutions",
                                  std::to_string(double(total_solutions) / num_samples));
  ::testing::Test::RecordProperty("closed_form_branches_rejected", rejected);
  ::testing::Test::RecordProperty("numerical_samples", lma_samples);
  ::testing::Test::RecordProperty("numerical_found_any_percent", std::to_string(lma_any_rate));
  ::testing::Test::RecordProperty("numerical_found_original_percent",
                                  std::to_string(lma_original_rate));
  std::printf(
      "[ IK round trip ] %s: closed form found the original in %d of %d non-singular samples "
      "(%.2f%%), %.2f solutions per pose (max %d), %d branches rejected, worst error %.2e m "
      "%.2e rad; numerical (LMA, %d restarts) on the first %d poses: >= 1 solution %.1f%%, "
      "original found %.1f%%, %.2f solutions per pose\n",
      robot, found, non_singular, closed_rate, double(total_solutions) / num_samples, max_solutions,
      rejected, worst.position, worst.orientation, numerical.restarts, lma_samples, lma_any_rate,
      lma_original_rate, double(lma_solutions) / std::max(1, lma_samples));
}

// 1000 closed-form samples per robot, as the issue asks; the numerical fallback (about 2 ms a
// pose with its 24 restarts) on the first 150 of the same poses to keep the suite quick under
// sanitizers.
TEST(IkRoundTrip, Kr16ClosedFormFindsOriginalAndNumericalIsReported) {
  RoundTrip(Kr16(), "KR16-2", 20240616, 1000, 150);
}

TEST(IkRoundTrip, Kuka361ClosedFormFindsOriginalAndNumericalIsReported) {
  RoundTrip(Kuka361(), "Kuka 361", 361361, 1000, 150);
}

TEST(ClosedFormIk, ReturnsEightBranchesForAGenericKuka361Pose) {
  // Joint 1's +-191 deg and joints 4, 6's +-267.5 deg add 2 pi copies; without them a generic
  // pose well inside the limits shows all 8 branches.
  RobotWorkspace ws(Kuka361());
  std::mt19937_64 rng(1);
  Eigen::VectorXd q(6);
  q << 0.3, 0.4, 0.5, 0.2, 0.6, 0.1;
  const Pose X = ForwardKinematics(Kuka361(), ws, q);
  IkOptions options;
  options.include_turn_copies = false;
  const IkResult result = SolveIk(Kuka361(), ws, X, rng, options);
  EXPECT_EQ(result.candidates, 8);
  EXPECT_EQ(result.solutions.size(), 8u);
  EXPECT_TRUE(Contains(result.solutions, q));
}

TEST(ClosedFormIk, IncludesTwoPiCopiesWithinLimits) {
  // KR16's A4 and A6 span +-350 deg: q4 = 0.5 also exists as 0.5 - 2 pi (but 0.5 + 2 pi is
  // beyond +350 deg), q6 = -0.5 also as -0.5 + 2 pi.
  RobotWorkspace ws(Kr16());
  std::mt19937_64 rng(2);
  Eigen::VectorXd q(6);
  q << 0.2, -1.0, 0.5, 0.5, 0.7, -0.5;
  const Pose X = ForwardKinematics(Kr16(), ws, q);
  const IkResult result = SolveIk(Kr16(), ws, X, rng);
  CheckSolutions(Kr16(), ws, X, result);
  for (double d4 : {-2 * M_PI, 0.0, 2 * M_PI}) {
    for (double d6 : {-2 * M_PI, 0.0, 2 * M_PI}) {
      Eigen::VectorXd copy = q;
      copy[3] += d4;
      copy[5] += d6;
      EXPECT_EQ(Contains(result.solutions, copy), d4 <= 0 && d6 >= 0) << copy.transpose();
    }
  }
  IkOptions no_copies;
  no_copies.include_turn_copies = false;
  const IkResult fewer = SolveIk(Kr16(), ws, X, rng, no_copies);
  EXPECT_LT(fewer.solutions.size(), result.solutions.size());
  EXPECT_TRUE(Contains(fewer.solutions, q));
}

TEST(ClosedFormIk, GraspFrameGoal) {
  RobotWorkspace ws(Kr16());
  std::mt19937_64 rng(3);
  Pose X_tip_A = Pose::Identity();
  X_tip_A.translate(Vector3d(0.02, 0.0, 0.2)).rotate(Eigen::AngleAxisd(0.4, Vector3d::UnitY()));
  Eigen::VectorXd q(6);
  q << -0.4, -1.2, 0.9, 1.0, -0.8, 2.0;
  const Pose X_base_A = ForwardKinematics(Kr16(), ws, q, X_tip_A);
  const IkResult result = SolveIkForFrame(Kr16(), ws, X_base_A, X_tip_A, rng);
  EXPECT_TRUE(Contains(result.solutions, q));
  for (const auto& s : result.solutions) {
    const PoseError e = ComputePoseError(ForwardKinematics(Kr16(), ws, s, X_tip_A), X_base_A);
    EXPECT_LE(e.position, kPositionTolerance);
    EXPECT_LE(e.orientation, kOrientationTolerance);
  }
}

TEST(ClosedFormIk, WristSingularityGivesEmptyList) {
  RobotWorkspace ws(Kr16());
  std::mt19937_64 rng(4);
  Eigen::VectorXd q(6);
  q << 0.3, -1.0, 0.4, 0.5, 0.0, 0.2;  // A5 = 0: A4 and A6 aligned
  const Pose X = ForwardKinematics(Kr16(), ws, q);
  const IkResult result = SolveIk(Kr16(), ws, X, rng);
  EXPECT_TRUE(result.solutions.empty());
  EXPECT_EQ(result.status, IkStatus::kSingular);
  EXPECT_TRUE(result.singular_branch);
  // On request, the finite solutions of the other (regular) branches come back.
  IkOptions keep;
  keep.keep_regular_branches_at_singularity = true;
  const IkResult regular = SolveIk(Kr16(), ws, X, rng, keep);
  EXPECT_FALSE(regular.solutions.empty());
  EXPECT_TRUE(regular.singular_branch);
  CheckSolutions(Kr16(), ws, X, regular);
  EXPECT_FALSE(Contains(regular.solutions, q));  // q itself lies on the singular branch
}

TEST(ClosedFormIk, ShoulderSingularityGivesEmptyList) {
  // Kuka 361 with the wrist centre on axis 1 (q2 = q3 = 0): any q1 would do.
  RobotWorkspace ws(Kuka361());
  std::mt19937_64 rng(5);
  Eigen::VectorXd q(6);
  q << 0.0, 0.0, 0.0, 0.3, 0.5, 0.2;
  const IkResult result = SolveIk(Kuka361(), ws, ForwardKinematics(Kuka361(), ws, q), rng);
  EXPECT_TRUE(result.solutions.empty());
  EXPECT_EQ(result.status, IkStatus::kSingular);
}

TEST(ClosedFormIk, StretchedArmGivesEmptyList) {
  RobotWorkspace ws(Kuka361());
  std::mt19937_64 rng(6);
  Eigen::VectorXd q(6);
  q << 0.2, 0.7, 0.0, 0.3, 0.5, 0.2;  // q3 = 0: stretched
  const IkResult result = SolveIk(Kuka361(), ws, ForwardKinematics(Kuka361(), ws, q), rng);
  EXPECT_TRUE(result.solutions.empty());
  EXPECT_EQ(result.status, IkStatus::kSingular);
}

TEST(ClosedFormIk, UnreachablePoseGivesEmptyList) {
  RobotWorkspace ws(Kr16());
  std::mt19937_64 rng(7);
  Pose X = Pose::Identity();
  X.translation() = Vector3d(5.0, 0.0, 1.0);
  const IkResult result = SolveIk(Kr16(), ws, X, rng);
  EXPECT_TRUE(result.solutions.empty());
  EXPECT_EQ(result.status, IkStatus::kUnreachable);
}

TEST(ClosedFormIk, SolutionsOutsideLimitsAreDropped) {
  // Joint 1 narrowed to +-0.1 rad: a pose reached with q1 = 2 (and its shoulder twin
  // q1 = 2 - pi) has no solution within limits.
  const std::string urdf =
      ReplaceOnce(ReadFile(testing::Kuka361Urdf()),
                  R"(<limit lower="-3.3335788713091694" upper="3.3335788713091694")",
                  R"(<limit lower="-0.1" upper="0.1")");
  RobotLoadOptions options;
  options.load_collision = false;
  const RobotModel narrow = RobotModel::FromUrdfString(urdf, ".", options);
  RobotWorkspace ws(narrow), ws_full(Kuka361());
  std::mt19937_64 rng(8);
  Eigen::VectorXd q(6);
  q << 2.0, 0.4, 0.5, 0.2, 0.6, 0.1;
  const IkResult result = SolveIk(narrow, ws, ForwardKinematics(Kuka361(), ws_full, q), rng);
  EXPECT_TRUE(result.solutions.empty());
  EXPECT_EQ(result.status, IkStatus::kOutsideLimits);
}

TEST(ClosedFormIk, DetectedFromGeometryNotFromNames) {
  // The KR16 set on a tilted mounting, with A2's axis sign flipped and a zero offset of 0.3 rad
  // on A3 and 0.2 rad on A5: still the same kind of arm, still solved in closed form.
  std::string urdf = ReadFile(testing::Kr16Urdf());
  urdf = ReplaceOnce(urdf, R"(<joint name="joint_a1" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 0.675"/>)",
                     R"(<joint name="joint_a1" type="revolute">
    <origin rpy="0.3 -0.2 0.5" xyz="0.1 0.2 0.675"/>)");
  urdf = ReplaceOnce(urdf, R"(<origin rpy="0 0 0" xyz="0.26 0 0"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0 1 0"/>)",
                     R"(<origin rpy="0 0 0" xyz="0.26 0 0"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0 -1 0"/>)");
  urdf = ReplaceOnce(urdf, R"(<origin rpy="0 0 0" xyz="0.68 0 0"/>)",
                     R"(<origin rpy="0 0.3 0" xyz="0.68 0 0"/>)");
  urdf = ReplaceOnce(urdf, R"(<joint name="joint_a5" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 0"/>)",
                     R"(<joint name="joint_a5" type="revolute">
    <origin rpy="0 0.2 0" xyz="0 0 0"/>)");
  RobotLoadOptions options;
  options.load_collision = false;
  const RobotModel m = RobotModel::FromUrdfString(urdf, ".", options);
  ASSERT_EQ(m.ik_kind(), IkKind::kClosedForm) << m.ik_reason();
  EXPECT_NE(urdf, ReadFile(testing::Kr16Urdf()));
  EXPECT_GE(RoundTripsFound(m, 200, 9), 199);
}

TEST(NumericalIk, SolvesAChainWithoutClosedForm) {
  // A 5-joint chain (Kuka 361 up to link_5) has no closed form; a pose it reaches is found.
  RobotLoadOptions options;
  options.tip_link = "link_5";
  const RobotModel m = RobotModel::FromUrdfFile(testing::Kuka361Urdf(), options);
  ASSERT_EQ(m.ik_kind(), IkKind::kNumerical);
  RobotWorkspace ws(m);
  std::mt19937_64 rng(11), ik_rng(12);
  int solved = 0;
  for (int sample = 0; sample < 20; ++sample) {
    const Eigen::VectorXd q = RandomJointVector(m, rng);
    const Pose X = ForwardKinematics(m, ws, q);
    const IkResult result = SolveIk(m, ws, X, ik_rng);
    EXPECT_EQ(result.method, IkMethod::kNumerical);
    CheckSolutions(m, ws, X, result);
    solved += result.solutions.empty() ? 0 : 1;
  }
  EXPECT_GE(solved, 18);
}

TEST(NumericalIk, SeedIsTriedFirstAndMaxSolutionsStops) {
  RobotWorkspace ws(Kr16());
  std::mt19937_64 rng(13);
  Eigen::VectorXd q(6);
  q << 0.2, -1.0, 0.5, 0.1, 0.7, -0.05;
  const Pose X = ForwardKinematics(Kr16(), ws, q);
  IkOptions options;
  options.method = IkMethod::kNumerical;
  options.seeds = {q + Eigen::VectorXd::Constant(6, 0.01)};
  options.restarts = 0;
  options.include_turn_copies = false;
  options.max_solutions = 1;
  const IkResult result = SolveIk(Kr16(), ws, X, rng, options);
  ASSERT_EQ(result.solutions.size(), 1u);
  EXPECT_TRUE(Contains(result.solutions, q));
  EXPECT_EQ(result.candidates, 1);
}

TEST(NumericalIk, SameGeneratorSeedSameAnswer) {
  RobotWorkspace ws(Kuka361());
  Eigen::VectorXd q(6);
  q << 0.3, 0.4, 0.5, 0.2, 0.6, 0.1;
  const Pose X = ForwardKinematics(Kuka361(), ws, q);
  IkOptions options;
  options.method = IkMethod::kNumerical;
  options.restarts = 8;
  std::mt19937_64 a(42), b(42);
  const IkResult ra = SolveIk(Kuka361(), ws, X, a, options);
  const IkResult rb = SolveIk(Kuka361(), ws, X, b, options);
  ASSERT_EQ(ra.solutions.size(), rb.solutions.size());
  for (size_t i = 0; i < ra.solutions.size(); ++i) {
    EXPECT_EQ(ra.solutions[i], rb.solutions[i]);
  }
}

TEST(IkErrors, ClosedFormOnChainWithoutIt) {
  RobotLoadOptions options;
  options.tip_link = "link_5";
  const RobotModel m = RobotModel::FromUrdfFile(testing::Kuka361Urdf(), options);
  RobotWorkspace ws(m);
  std::mt19937_64 rng(14);
  IkOptions closed;
  closed.method = IkMethod::kClosedForm;
  try {
    SolveIk(m, ws, Pose::Identity(), rng, closed);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    EXPECT_THAT(e.what(), HasSubstr("closed-form IK does not apply"));
    EXPECT_THAT(e.what(), HasSubstr("6 revolute joints"));
  }
}

TEST(IkErrors, NonFiniteGoalAndBadSeed) {
  RobotWorkspace ws(Kr16());
  std::mt19937_64 rng(15);
  Pose X = Pose::Identity();
  X.translation().x() = std::nan("");
  EXPECT_THROW(SolveIk(Kr16(), ws, X, rng), Error);
  IkOptions options;
  options.method = IkMethod::kNumerical;
  options.seeds = {Eigen::VectorXd::Zero(5)};
  try {
    SolveIk(Kr16(), ws, Pose::Identity(), rng, options);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("IkOptions::seeds[0]: expected 6 joint values, got 5"));
  }
}

TEST(NearestSolution, PicksClosest) {
  std::vector<Eigen::VectorXd> s = {Eigen::Vector2d(1, 1), Eigen::Vector2d(0.1, 0),
                                    Eigen::Vector2d(-3, 0)};
  EXPECT_EQ(NearestSolution(s, Eigen::Vector2d(0, 0)), 1);
  EXPECT_EQ(NearestSolution({}, Eigen::Vector2d(0, 0)), -1);
}

}  // namespace
}  // namespace cfverify::robot
