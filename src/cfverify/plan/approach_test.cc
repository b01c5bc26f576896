#include "cfverify/plan/approach.h"

#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <numbers>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/common/hash.h"
#include "cfverify/robot/collision.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/robot/test_util.h"

namespace cfverify::plan {
namespace {

using Eigen::Vector3d;
using robot::CollisionScene;
using robot::CollisionSceneSpec;
using robot::CollisionWorkspace;
using robot::ObjectShape;
using robot::testing::At;
using robot::testing::Kuka361;
using robot::testing::Q;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

// Kuka 361 holding a 6 x 6 x 10 cm box A on its flange (its bottom face on the flange, 4.5 cm
// above the wrist sphere), A checked against every obstacle.
CollisionSceneSpec HoldingA(std::vector<robot::EnvironmentObject> obstacles) {
  CollisionSceneSpec spec;
  robot::HeldObject held;
  held.shape = ObjectShape::Box(Vector3d(0.06, 0.06, 0.1));
  held.X_tip_A = At(Vector3d(0, 0, 0.05));
  for (const auto& o : obstacles) held.check_against.push_back(o.name);
  spec.held = held;
  spec.environment = std::move(obstacles);
  return spec;
}

// Why q is not a valid approach state, checked without the planner's code: joint limits,
// FindFirstCollision for the self pairs, ComputeMinimumDistance for the others.
std::string IndependentProblem(const CollisionScene& scene, CollisionWorkspace& ws,
                               const Eigen::VectorXd& q, double clearance) {
  if (!scene.robot().IsWithinLimits(q)) return "beyond the joint limits";
  if (auto pair = robot::FindFirstCollision(scene, ws, q, robot::kSelfPairs)) {
    return StrCat(pair->first_name, " collides with ", pair->second_name);
  }
  const robot::DistanceReport d =
      robot::ComputeMinimumDistance(scene, ws, q, robot::kEnvironmentPairs | robot::kHeldPairs);
  if (d.distance < clearance) {
    return StrCat(d.pair.first_name, " and ", d.pair.second_name, " at ", d.distance);
  }
  return {};
}

// The first state of the straight joint-space line from a to b (checked every 0.005 rad) that
// is not valid, or the empty string.
std::string StraightLineProblem(const CollisionScene& scene, const Eigen::VectorXd& a,
                                const Eigen::VectorXd& b, double clearance) {
  CollisionWorkspace ws(scene);
  const int n = static_cast<int>(std::ceil((b - a).norm() / 0.005));
  for (int k = 0; k <= n; ++k) {
    const Eigen::VectorXd q = a + (b - a) * (static_cast<double>(k) / n);
    if (std::string problem = IndependentProblem(scene, ws, q, clearance); !problem.empty()) {
      return problem;
    }
  }
  return {};
}

double PathLength(const std::vector<Eigen::VectorXd>& path) {
  double length = 0.0;
  for (size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

// Every state independently valid, consecutive states at most `resolution` apart, the ends
// exactly the request's.
void ExpectValidPath(const CollisionScene& scene, const ApproachRequest& request,
                     const ApproachResult& result) {
  ASSERT_TRUE(result.ok) << result.message;
  ASSERT_GE(result.path.size(), 2u);
  EXPECT_TRUE(result.path.front() == request.q_start);
  EXPECT_TRUE(result.path.back() == request.q_goal);
  CollisionWorkspace ws(scene);
  int invalid = 0, long_steps = 0;
  for (size_t i = 0; i < result.path.size(); ++i) {
    const std::string problem = IndependentProblem(scene, ws, result.path[i], request.clearance);
    if (!problem.empty() && invalid++ < 5) ADD_FAILURE() << "state " << i << ": " << problem;
    if (i > 0 && (result.path[i] - result.path[i - 1]).norm() > request.resolution) {
      if (long_steps++ < 5) {
        ADD_FAILURE() << "step " << i << " is " << (result.path[i] - result.path[i - 1]).norm();
      }
    }
  }
  EXPECT_EQ(invalid, 0);
  EXPECT_EQ(long_steps, 0);
}

bool BitwiseEqual(const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].size() != b[i].size() ||
        std::memcmp(a[i].data(), b[i].data(), sizeof(double) * a[i].size()) != 0) {
      return false;
    }
  }
  return true;
}

// FNV-1a of the path's bytes: to compare paths planned in different processes.
std::uint64_t Fingerprint(const std::vector<Eigen::VectorXd>& path) {
  Fnv1aHash h;
  for (const Eigen::VectorXd& q : path) {
    h.AddBytes(
        std::string_view(reinterpret_cast<const char*>(q.data()), sizeof(double) * q.size()));
  }
  return h.value();
}

// --- A wall in the way ------------------------------------------------------------------------

// The arm leaning forward (q2 = 1, q3 = 0.5: the wrist centre 1.047 m from the axis of joint 1)
// swings about joint 1 from -1.2 to 1.2 rad. Half way (q1 = 0) its forearm crosses a wall at
// y 0.5..0.6, x -0.5..0.5, z 0.6..2.6. At both ends the arm is clear of the wall's side faces
// (|x| = 0.5): the elbow is at (+-0.377, 0.146), the wrist centre at (+-0.976, 0.379). To pass,
// the arm must draw back (dWh < 0.5 m or so) while |x| < 0.5.
CollisionSceneSpec WallScene() {
  return HoldingA(
      {{"wall", ObjectShape::Box(Vector3d(1.0, 0.1, 2.0)), At(Vector3d(0, 0.55, 1.6))}});
}

ApproachRequest WallRequest(std::uint64_t seed = 7) {
  ApproachRequest request;
  request.q_start = Q({-1.2, 1.0, 0.5, 0, 0, 0});
  request.q_goal = Q({1.2, 1.0, 0.5, 0, 0, 0});
  request.clearance = 0.01;
  request.resolution = 0.01;
  request.seed = seed;
  return request;
}

TEST(Approach, AroundAWall) {
  const CollisionScene scene(Kuka361(), WallScene());
  const ApproachRequest request = WallRequest();
  ASSERT_THAT(StraightLineProblem(scene, request.q_start, request.q_goal, request.clearance),
              HasSubstr("wall"));
  const auto start_time = std::chrono::steady_clock::now();
  const ApproachResult result = PlanApproach(scene, request);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  ExpectValidPath(scene, request, result);
  EXPECT_TRUE(result.message.empty()) << result.message;
  EXPECT_GT(result.iterations, 0);
  EXPECT_LE(result.iterations, request.max_iterations);
  EXPECT_GE(result.states_checked, static_cast<int>(result.path.size()));
  std::cout << "[ info     ] wall: " << seconds << " s, " << result.iterations << " iterations, "
            << result.states_checked << " states checked, " << result.path.size()
            << " states, length " << PathLength(result.path) << " rad (straight "
            << (request.q_goal - request.q_start).norm() << "), fingerprint " << std::hex
            << Fingerprint(result.path) << std::dec << "\n";
}

TEST(Approach, SameRequestSamePathBitForBit) {
  const ApproachRequest request = WallRequest(7);
  const CollisionScene scene(Kuka361(), WallScene());
  const ApproachResult first = PlanApproach(scene, request);
  ASSERT_TRUE(first.ok) << first.message;

  // Disturb whatever global state could leak in: another planning (another seed, another
  // scene), and OMPL's own generators (each new ompl::RNG advances OMPL's global seed sequence).
  const CollisionScene other_scene(Kuka361(), WallScene());
  const ApproachResult other = PlanApproach(other_scene, WallRequest(8));
  ASSERT_TRUE(other.ok) << other.message;
  for (int i = 0; i < 3; ++i) {
    ompl::RNG rng;
    for (int k = 0; k < 100; ++k) rng.uniform01();
  }

  const ApproachResult second = PlanApproach(scene, request);
  ASSERT_TRUE(second.ok) << second.message;
  EXPECT_TRUE(BitwiseEqual(first.path, second.path));
  EXPECT_EQ(first.iterations, second.iterations);
  EXPECT_EQ(first.states_checked, second.states_checked);
  // A scene built again from the same spec plans the same path too.
  const ApproachResult third = PlanApproach(other_scene, request);
  EXPECT_TRUE(BitwiseEqual(first.path, third.path));
  // Another seed may take another path (not asserted: it could happen to be the same).
  std::cout << "[ info     ] seed 8 gives "
            << (BitwiseEqual(first.path, other.path) ? "the same" : "another") << " path ("
            << other.path.size() << " vs " << first.path.size() << " states)\n";
}

TEST(Approach, ThreadsWithTheirOwnScenesDoNotInterfere) {
  std::vector<ApproachResult> alone;
  for (const std::uint64_t seed : {7, 8}) {
    const CollisionScene scene(Kuka361(), WallScene());
    alone.push_back(PlanApproach(scene, WallRequest(seed)));
  }
  std::vector<ApproachResult> together(2);
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&together, t] {
      const CollisionScene scene(Kuka361(), WallScene());
      together[t] = PlanApproach(scene, WallRequest(7 + t));
    });
  }
  for (auto& thread : threads) thread.join();
  for (int t = 0; t < 2; ++t) {
    ASSERT_TRUE(together[t].ok) << together[t].message;
    EXPECT_TRUE(BitwiseEqual(alone[t].path, together[t].path)) << "thread " << t;
  }
}

TEST(Approach, PlanningIsSilentOtherOmplOutputIsNot) {
  const CollisionScene scene(Kuka361(), WallScene());
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  const ApproachResult result = PlanApproach(scene, WallRequest());
  OMPL_WARN("a warning of the application's own");
  const std::string out = ::testing::internal::GetCapturedStdout();
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_TRUE(result.ok) << result.message;
  EXPECT_EQ(out, "");
  EXPECT_THAT(err, HasSubstr("a warning of the application's own"));
  EXPECT_THAT(err, Not(HasSubstr("RRTConnect")));
}

// --- Invalid ends and impossible goals ---------------------------------------------------------

TEST(Approach, HomeInCollisionIsNamed) {
  // The slab through the upper arm at q = 0 (robot collision tests).
  const CollisionScene scene(
      Kuka361(),
      HoldingA({{"table", ObjectShape::Box(Vector3d(0.4, 0.4, 0.1)), At(Vector3d(0, 0, 1.29))}}));
  ApproachRequest request = WallRequest();
  request.q_start = Eigen::VectorXd::Zero(6);
  const ApproachResult result = PlanApproach(scene, request);
  EXPECT_FALSE(result.ok);
  EXPECT_THAT(result.message, StartsWith("home: "));
  EXPECT_THAT(result.message, HasSubstr("link_2 collides with table"));
  EXPECT_TRUE(result.path.empty());
  EXPECT_EQ(result.iterations, 0);
}

TEST(Approach, HomeBeyondAJointLimitIsNamed) {
  const CollisionScene scene(Kuka361(), WallScene());
  ApproachRequest request = WallRequest();
  request.q_start[2] = 2.5;
  const ApproachResult result = PlanApproach(scene, request);
  EXPECT_FALSE(result.ok);
  EXPECT_EQ(result.message, "home: joint joint_3 = 2.5 is beyond its limits [-2.3911, 2.3911]");
}

TEST(Approach, GoalCloserThanTheClearanceIsNamed) {
  // At q = 0 A's top face is at z 2.365: a ball of radius 0.05 centred at z 2.42 is 5 mm away
  // (the flange disk, at z 2.265, is 0.105 m away).
  const CollisionScene scene(
      Kuka361(), HoldingA({{"ball", ObjectShape::Sphere(0.05), At(Vector3d(0, 0, 2.42))}}));
  ApproachRequest request = WallRequest();
  request.q_goal = Eigen::VectorXd::Zero(6);
  const ApproachResult result = PlanApproach(scene, request);
  EXPECT_FALSE(result.ok);
  EXPECT_EQ(result.message, "goal: A and ball are 0.005 m apart (less than the clearance 0.01 m)");
  // With a 4 mm clearance the goal is valid and a path is found.
  request.clearance = 0.004;
  ExpectValidPath(scene, request, PlanApproach(scene, request));
}

// A square frame (a 0.3 m hole, bars 0.1 m wide and 0.05 m thick) around the middle of link_4's
// tube at the posture `goal`, and a square plate A of the given side on the flange, 1 mm off
// it, checked against the bars.
CollisionSceneSpec FrameScene(const Eigen::VectorXd& goal, double plate_side) {
  robot::RobotWorkspace rws(Kuka361());
  const Pose X_link4 = robot::ComputeLinkPoses(Kuka361(), rws, goal)[Kuka361().FindLink("link_4")];
  CollisionSceneSpec spec;
  auto bar = [&](const char* name, const Vector3d& size, const Vector3d& at) {
    spec.environment.push_back({name, ObjectShape::Box(size), X_link4 * At(at)});
  };
  bar("bar_x+", Vector3d(0.1, 0.5, 0.05), Vector3d(0.2, 0, 0.1));
  bar("bar_x-", Vector3d(0.1, 0.5, 0.05), Vector3d(-0.2, 0, 0.1));
  bar("bar_y+", Vector3d(0.3, 0.1, 0.05), Vector3d(0, 0.2, 0.1));
  bar("bar_y-", Vector3d(0.3, 0.1, 0.05), Vector3d(0, -0.2, 0.1));
  robot::HeldObject plate;
  plate.shape = ObjectShape::Box(Vector3d(plate_side, plate_side, 0.02));
  plate.X_tip_A = At(Vector3d(0, 0, 0.011));
  plate.check_against = {"bar_x+", "bar_x-", "bar_y+", "bar_y-"};
  spec.held = plate;
  return spec;
}

TEST(Approach, ThreadedGoalIsNotReachedWithinTheBudget) {
  // At the goal the forearm (horizontal, toward +y) passes through a square frame (a 0.3 m
  // hole, bars 0.1 m wide and 0.05 m thick) around the middle of link_4's tube, and A is a
  // 0.45 m square plate beyond it. Every chord of the plate through its centre is >= 0.45 m,
  // longer than the hole's diagonal (0.424 m): the plate cannot pass through the hole, so the
  // arm cannot get out of (or into) the frame. No path exists from the upright home.
  const Eigen::VectorXd goal = Q({0, 1.2, std::numbers::pi / 2 - 1.2, 0, 0, 0});
  const CollisionScene scene(Kuka361(), FrameScene(goal, 0.45));

  ApproachRequest request;
  request.q_start = Eigen::VectorXd::Zero(6);
  request.q_goal = goal;
  request.resolution = 0.02;
  request.max_iterations = 1000;
  CollisionWorkspace ws(scene);
  ASSERT_EQ(ApproachStateProblem(scene, ws, request.q_start, request.clearance), "");
  ASSERT_EQ(ApproachStateProblem(scene, ws, request.q_goal, request.clearance), "");
  const ApproachResult result = PlanApproach(scene, request);
  EXPECT_FALSE(result.ok);
  EXPECT_THAT(result.message, StartsWith("no path found within 1000 planner iterations"));
  EXPECT_EQ(result.iterations, 1000);
  EXPECT_GT(result.states_checked, 1000);
  EXPECT_TRUE(result.path.empty());
}

// --- A free straight line -------------------------------------------------------------------

TEST(Approach, FreeStraightLineComesBackNearlyStraight) {
  // A crate behind the robot, far from both postures and the line between them.
  const CollisionScene scene(
      Kuka361(),
      HoldingA({{"crate", ObjectShape::Box(Vector3d::Constant(0.4)), At(Vector3d(0, -1.5, 0.5))}}));
  ApproachRequest request = WallRequest();
  request.q_start = Q({0.3, 0.4, 0.2, 0.1, 0.3, 0.0});
  request.q_goal = Q({-0.4, 0.7, 0.6, -0.5, 0.8, 0.6});
  ASSERT_EQ(StraightLineProblem(scene, request.q_start, request.q_goal, request.clearance), "");
  const ApproachResult result = PlanApproach(scene, request);
  ExpectValidPath(scene, request, result);
  const double straight = (request.q_goal - request.q_start).norm();
  EXPECT_LE(PathLength(result.path), 1.02 * straight);
}

TEST(Approach, StartEqualToGoalIsOneState) {
  const CollisionScene scene(Kuka361(), WallScene());
  ApproachRequest request = WallRequest();
  request.q_goal = request.q_start;
  const ApproachResult result = PlanApproach(scene, request);
  ASSERT_TRUE(result.ok) << result.message;
  ASSERT_EQ(result.path.size(), 1u);
  EXPECT_TRUE(result.path[0] == request.q_start);
}

// --- ApproachStateProblem ---------------------------------------------------------------------

TEST(ApproachStateProblem, NamesWhatIsWrong) {
  const CollisionScene scene(Kuka361(), WallScene());
  CollisionWorkspace ws(scene);
  EXPECT_EQ(ApproachStateProblem(scene, ws, Eigen::VectorXd::Zero(6), 0.01), "");
  // Folded onto its column (robot collision tests).
  EXPECT_THAT(ApproachStateProblem(scene, ws, Q({0, std::numbers::pi / 2, 2.39, 0, 0, 0}), 0.01),
              ::testing::MatchesRegex("link_[0-9] collides with [a-z_0-9]+"));
  EXPECT_EQ(ApproachStateProblem(scene, ws, Q({0, 0, 0, 0, 2.2, 0}), 0.01),
            "joint joint_5 = 2.2 is beyond its limits [-2.0944, 2.0944]");
  EXPECT_THAT(ApproachStateProblem(scene, ws, Q({0, 1.0, 0.5, 0, 0, 0}), 0.01),
              HasSubstr("collides with wall (the clearance is 0.01 m)"));
}

// --- Bad requests ---------------------------------------------------------------------------

TEST(Approach, BadRequestsThrow) {
  const CollisionScene scene(Kuka361(), WallScene());
  auto expect_invalid = [&](const ApproachRequest& request, const std::string& substring) {
    try {
      PlanApproach(scene, request);
      ADD_FAILURE() << "expected an error about " << substring;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
      EXPECT_THAT(e.what(), HasSubstr(substring));
    }
  };
  ApproachRequest r = WallRequest();
  r.q_start = Eigen::VectorXd::Zero(5);
  expect_invalid(r, "expected 6 joint values, got 5");
  r = WallRequest();
  r.q_goal = Eigen::VectorXd::Zero(7);
  expect_invalid(r, "got 7");
  for (const double clearance : {0.0, -0.01, std::nan("")}) {
    r = WallRequest();
    r.clearance = clearance;
    expect_invalid(r, "clearance");
  }
  for (const double resolution : {0.0, -1.0, std::numeric_limits<double>::infinity()}) {
    r = WallRequest();
    r.resolution = resolution;
    expect_invalid(r, "resolution");
  }
  r = WallRequest();
  r.max_iterations = -1;
  expect_invalid(r, "max_iterations");
  r = WallRequest();
  r.shortcut_attempts = -1;
  expect_invalid(r, "shortcut_attempts");
}

}  // namespace
}  // namespace cfverify::plan
