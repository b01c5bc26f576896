// Proves that forward kinematics and the Jacobian allocate no memory once the workspace exists.
// Allocations are counted by common/malloc_counter (KDL and Eigen included); under
// AddressSanitizer, which owns malloc, the tests skip themselves.

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cfverify/common/malloc_counter.h"

#include "cfverify/robot/collision.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/robot/test_util.h"

namespace cfverify::robot {
namespace {

using ::cfverify::testing::CountAllocations;

void ExpectNoAllocation(const RobotModel& model) {
  if (!CFVERIFY_COUNT_MALLOC) GTEST_SKIP() << "malloc is owned by the sanitizer";
  RobotWorkspace ws(model);
  std::mt19937_64 rng(5);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < 200; ++i) qs.push_back(testing::RandomJointVector(model, rng));
  Jacobian6Xd J(6, model.num_joints());
  Pose X_tip_A = Pose::Identity();
  X_tip_A.translation() = Eigen::Vector3d(0.01, 0.02, 0.1);
  ComputeLinkPoses(model, ws, qs[0]);  // first call sizes the buffer
  double sink = 0.0;
  const long n = CountAllocations([&] {
    for (const Eigen::VectorXd& q : qs) {
      sink += ForwardKinematics(model, ws, q).translation().x();
      sink += ForwardKinematicsAndJacobian(model, ws, q, X_tip_A, &J).translation().y();
      ComputeJacobian(model, ws, q, X_tip_A, &J);
      sink += J(0, 0);
      sink += ComputeLinkPoses(model, ws, q)[1].translation().z();
    }
  });
  EXPECT_EQ(n, 0) << "allocations in " << qs.size() << " FK + Jacobian rounds";
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(NoAllocation, Kr16ForwardKinematicsAndJacobian) { ExpectNoAllocation(testing::Kr16()); }

TEST(NoAllocation, Kuka361ForwardKinematicsAndJacobian) { ExpectNoAllocation(testing::Kuka361()); }

TEST(NoAllocation, CollisionCheckIsMeasured) {
  // Not a promise (FCL's narrow phase is FCL's), only measured and recorded.
  if (!CFVERIFY_COUNT_MALLOC) GTEST_SKIP() << "malloc is owned by the sanitizer";
  CollisionSceneSpec spec;
  spec.environment.push_back(
      {"B", ObjectShape::Box(Eigen::Vector3d(0.3, 0.3, 0.3)), Pose::Identity()});
  CollisionScene scene(testing::Kr16(), spec);
  CollisionWorkspace ws(scene);
  std::mt19937_64 rng(6);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < 100; ++i) qs.push_back(testing::RandomJointVector(testing::Kr16(), rng));
  FindFirstCollision(scene, ws, qs[0]);
  int hits = 0;
  const long n = CountAllocations([&] {
    for (const auto& q : qs) hits += FindFirstCollision(scene, ws, q).has_value() ? 1 : 0;
  });
  RecordProperty("allocations_per_collision_check", std::to_string(double(n) / qs.size()));
  std::printf("[ collision ] %.2f allocations per FindFirstCollision (%d of %zu in collision)\n",
              double(n) / qs.size(), hits, qs.size());
}

}  // namespace
}  // namespace cfverify::robot
