// Forward kinematics of the UR5e and the Panda against their makers' published DH tables: an
// independent path to the tip pose (the URDFs' joint origins are not DH frames).

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "cfverify/robot/kinematics.h"
#include "cfverify/robot/test_util.h"

namespace cfverify::robot {
namespace {

using Eigen::AngleAxisd;
using Eigen::Vector3d;
using testing::Panda;
using testing::RandomJointVector;
using testing::Ur5e;

constexpr double kPi = std::numbers::pi;

Pose RotZ(double t) { return Pose(AngleAxisd(t, Vector3d::UnitZ())); }
Pose RotX(double t) { return Pose(AngleAxisd(t, Vector3d::UnitX())); }
Pose Trans(double x, double y, double z) { return testing::At(Vector3d(x, y, z)); }

// Standard DH (Denavit-Hartenberg): T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i).
Pose StandardDh(double theta, double d, double a, double alpha) {
  return RotZ(theta) * Trans(0, 0, d) * Trans(a, 0, 0) * RotX(alpha);
}

// Modified DH (Craig): T_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i).
Pose ModifiedDh(double a, double d, double alpha, double theta) {
  return RotX(alpha) * Trans(a, 0, 0) * RotZ(theta) * Trans(0, 0, d);
}

TEST(DhForwardKinematics, Ur5eMatchesUniversalRobotsTable) {
  // Universal Robots' published UR5e table (theta_i = q_i, no offsets). DH frame 0 is UR's
  // "base" frame, which the URDF's base_link has rotated by pi about z (base_link -> base is
  // Rz(pi) in the URDF: REP-103 x forward against UR's x backward); DH frame 6 is tool0 (the
  // URDF's flange -> tool0 rotation takes ROS's x-forward flange convention back to DH's).
  // So X_base_link_tool0(q) = Rz(pi) * DH(q).
  const double d[6] = {0.1625, 0, 0, 0.1333, 0.0997, 0.0996};
  const double a[6] = {0, -0.425, -0.3922, 0, 0, 0};
  const double alpha[6] = {kPi / 2, 0, 0, kPi / 2, -kPi / 2, 0};
  const RobotModel& model = Ur5e();
  ASSERT_EQ(model.num_joints(), 6);
  ASSERT_EQ(model.tip_link(), "tool0");
  RobotWorkspace ws(model);
  std::mt19937_64 rng(5150);
  PoseError worst;
  for (int sample = 0; sample < 500; ++sample) {
    const Eigen::VectorXd q = RandomJointVector(model, rng);
    Pose X_dh = RotZ(kPi);
    for (int i = 0; i < 6; ++i) X_dh = X_dh * StandardDh(q[i], d[i], a[i], alpha[i]);
    const PoseError e = ComputePoseError(ForwardKinematics(model, ws, q), X_dh);
    EXPECT_LE(e.position, 1e-9) << q.transpose();
    EXPECT_LE(e.orientation, 1e-9) << q.transpose();
    worst.position = std::max(worst.position, e.position);
    worst.orientation = std::max(worst.orientation, e.orientation);
  }
  // The URDF's 1.570796327 rolls and 2e-11 m offsets (default_kinematics.yaml, as shipped)
  // keep it from matching to rounding: a few 1e-10.
  std::printf("[ DH ] UR5e: worst %.2e m, %.2e rad over 500 poses\n", worst.position,
              worst.orientation);
}

TEST(DhForwardKinematics, PandaMatchesFrankaTable) {
  // Franka's modified DH table; the flange (panda_link8) is a last row with d = 0.107,
  // theta = 0. panda_link0 is DH frame 0 and panda_link8 the flange frame: no constant
  // transform on either side.
  const double a[8] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088, 0};
  const double d[8] = {0.333, 0, 0.316, 0, 0.384, 0, 0, 0.107};
  const double alpha[8] = {0, -kPi / 2, kPi / 2, kPi / 2, -kPi / 2, kPi / 2, kPi / 2, 0};
  const RobotModel& model = Panda();
  ASSERT_EQ(model.num_joints(), 7);
  ASSERT_EQ(model.tip_link(), "panda_link8");
  RobotWorkspace ws(model);
  std::mt19937_64 rng(7007);
  for (int sample = 0; sample < 500; ++sample) {
    const Eigen::VectorXd q = RandomJointVector(model, rng);
    Pose X_dh = Pose::Identity();
    for (int i = 0; i < 8; ++i) X_dh = X_dh * ModifiedDh(a[i], d[i], alpha[i], i < 7 ? q[i] : 0.0);
    const PoseError e = ComputePoseError(ForwardKinematics(model, ws, q), X_dh);
    EXPECT_LE(e.position, 1e-9) << q.transpose();
    EXPECT_LE(e.orientation, 1e-9) << q.transpose();
  }
}

}  // namespace
}  // namespace cfverify::robot
