#include "cfverify/robot/kinematics.h"

#include <cmath>
#include <random>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "cfverify/common/error.h"
#include "cfverify/robot/test_util.h"

namespace cfverify::robot {
namespace {

using Eigen::AngleAxisd;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using ::testing::HasSubstr;
using testing::Kr16;
using testing::Kuka361;
using testing::Q;
using testing::RandomJointVector;

Matrix3d Rx(double a) { return AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix(); }
Matrix3d Ry(double a) { return AngleAxisd(a, Vector3d::UnitY()).toRotationMatrix(); }
Matrix3d Rz(double a) { return AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix(); }

// --- Kuka 361: the wrist-centre formula of docs/design.md section 7 ----------------------------

constexpr double kL1 = 1.020, kL2 = 0.480, kL3 = 0.645, kL6 = 0.120;

Vector3d Kuka361WristCentre(const Eigen::VectorXd& q) {
  const double dWv = kL2 * std::cos(q[1]) + kL3 * std::cos(q[1] + q[2]);
  const double dWh = kL2 * std::sin(q[1]) + kL3 * std::sin(q[1] + q[2]);
  return {-std::sin(q[0]) * dWh, std::cos(q[0]) * dWh, kL1 + dWv};
}

TEST(ForwardKinematics, Kuka361AtZeroPointsStraightUp) {
  RobotWorkspace ws(Kuka361());
  const Pose X = ForwardKinematics(Kuka361(), ws, Eigen::VectorXd::Zero(6));
  EXPECT_TRUE(X.translation().isApprox(Vector3d(0, 0, 2.265), 1e-15));
  EXPECT_TRUE(X.linear().isApprox(Matrix3d::Identity(), 1e-15));
}

TEST(ForwardKinematics, Kuka361ReproducesWristCentreFormula) {
  RobotWorkspace ws(Kuka361());
  std::mt19937_64 rng(361);
  for (int sample = 0; sample < 2000; ++sample) {
    const Eigen::VectorXd q = RandomJointVector(Kuka361(), rng);
    const Pose X = ForwardKinematics(Kuka361(), ws, q);
    // The flange is l6 beyond the wrist centre along the tool axis.
    const Vector3d wrist = X * Vector3d(0, 0, -kL6);
    ASSERT_LT((wrist - Kuka361WristCentre(q)).norm(), 1e-12) << q.transpose();
    // Full pose by hand: Rz(q1) Rx(-q2) Rx(-q3) Rz(q4) Rx(-q5) Rz(q6) (ZXXZXZ, x axes flipped).
    const Matrix3d R = Rz(q[0]) * Rx(-q[1]) * Rx(-q[2]) * Rz(q[3]) * Rx(-q[4]) * Rz(q[5]);
    ASSERT_LT((X.linear() - R).norm(), 1e-12) << q.transpose();
    ASSERT_LT((X.translation() - (wrist + kL6 * R.col(2))).norm(), 1e-12);
  }
}

// --- KR16-2: derived by hand from the URDF's numbers ---------------------------------------
// Joints at q = 0: A1 about -z at height 0.675; A2 about +y at x 0.26; A3 about +y at x 0.94;
// A4 about -x and A5 about +y and A6 about -x, all through the wrist centre (1.61, 0, 0.64)
// (A3 to A4: 0.67 along x, -0.035 along z); tool0 0.158 beyond along x, rotated
// rpy = (0, 1.57079632679, 0).

const double kToolPitch = 1.57079632679;  // the URDF's rounded pi/2

void ExpectPose(const Pose& X, const Vector3d& p, const Matrix3d& R) {
  EXPECT_LT((X.translation() - p).norm(), 1e-12) << X.translation().transpose();
  EXPECT_LT((X.linear() - R).norm(), 1e-12) << "\n" << X.linear();
}

TEST(ForwardKinematics, Kr16AtZero) {
  RobotWorkspace ws(Kr16());
  ExpectPose(ForwardKinematics(Kr16(), ws, Eigen::VectorXd::Zero(6)), {1.768, 0, 0.64},
             Ry(kToolPitch));
}

TEST(ForwardKinematics, Kr16A1QuarterTurnSwingsArmToMinusY) {
  // A1's axis is (0 0 -1): +90 deg turns x into -y.
  RobotWorkspace ws(Kr16());
  ExpectPose(ForwardKinematics(Kr16(), ws, Q({M_PI / 2, 0, 0, 0, 0, 0})), {0, -1.768, 0.64},
             Rz(-M_PI / 2) * Ry(kToolPitch));
}

TEST(ForwardKinematics, Kr16A2MinusQuarterTurnRaisesArm) {
  // Ry(-90 deg) maps x to +z and z to -x: elbow at (0.26, 0, 1.355), wrist centre
  // (0.26 + 0.035, 0, 1.355 + 0.67), tool 0.158 higher.
  RobotWorkspace ws(Kr16());
  ExpectPose(ForwardKinematics(Kr16(), ws, Q({0, -M_PI / 2, 0, 0, 0, 0})), {0.295, 0, 2.183},
             Ry(-M_PI / 2) * Ry(kToolPitch));
}

TEST(ForwardKinematics, Kr16A3QuarterTurnPointsForearmDown) {
  // Ry(90 deg) maps x to -z and z to +x: wrist centre (0.94 - 0.035, 0, 0.675 - 0.67).
  RobotWorkspace ws(Kr16());
  ExpectPose(ForwardKinematics(Kr16(), ws, Q({0, 0, M_PI / 2, 0, 0, 0})), {0.905, 0, -0.153},
             Ry(M_PI / 2) * Ry(kToolPitch));
}

TEST(ForwardKinematics, Kr16WristTurnsAboutItsCentre) {
  // A5 = 90 deg bends the flange down about the wrist centre (tool along -z). With A4 = 90 deg
  // first, Rx(-90 deg) turns that -z into -y. A6 = 90 deg rolls the flange about its own x.
  RobotWorkspace ws(Kr16());
  ExpectPose(ForwardKinematics(Kr16(), ws, Q({0, 0, 0, 0, M_PI / 2, 0})), {1.61, 0, 0.482},
             Ry(M_PI / 2) * Ry(kToolPitch));
  ExpectPose(ForwardKinematics(Kr16(), ws, Q({0, 0, 0, M_PI / 2, M_PI / 2, 0})),
             {1.61, -0.158, 0.64}, Rx(-M_PI / 2) * Ry(M_PI / 2) * Ry(kToolPitch));
  ExpectPose(ForwardKinematics(Kr16(), ws, Q({0, 0, 0, 0, 0, M_PI / 2})), {1.768, 0, 0.64},
             Rx(-M_PI / 2) * Ry(kToolPitch));
}

TEST(ForwardKinematics, GraspFrameIsComposedOnTheRight) {
  RobotWorkspace ws(Kr16());
  const Eigen::VectorXd q = Q({0.1, -0.5, 0.3, 0.2, 0.4, -0.6});
  Pose X_tip_A = Pose::Identity();
  X_tip_A.translate(Vector3d(0.01, 0.02, 0.1)).rotate(AngleAxisd(0.3, Vector3d::UnitX()));
  const Pose X_tip = ForwardKinematics(Kr16(), ws, q);
  EXPECT_TRUE(ForwardKinematics(Kr16(), ws, q, X_tip_A).isApprox(X_tip * X_tip_A, 1e-14));
}

TEST(ComputeLinkPoses, TipLinkMatchesForwardKinematics) {
  RobotWorkspace ws(Kr16());
  const Eigen::VectorXd q = Q({0.1, -0.5, 0.3, 0.2, 0.4, -0.6});
  const Pose X_tip = ForwardKinematics(Kr16(), ws, q);
  const std::vector<Pose>& X_links = ComputeLinkPoses(Kr16(), ws, q);
  ASSERT_EQ(X_links.size(), Kr16().links().size());
  EXPECT_TRUE(X_links[Kr16().tip_link_index()].isApprox(X_tip, 1e-14));
  EXPECT_TRUE(X_links[Kr16().FindLink("base")].isApprox(Pose::Identity()));
  // link_1's frame sits on A1's axis at height 0.675 whatever q.
  EXPECT_TRUE(X_links[Kr16().FindLink("link_1")].translation().isApprox(Vector3d(0, 0, 0.675)));
}

// cfverify's own FK (link poses, closed-form verification) against KDL's, on both robots and on
// a chain with every kind of segment: oblique axes, rotated origins, a fixed joint mid-chain,
// prismatic and continuous joints.
TEST(ComputeLinkPoses, TipMatchesKdlForwardKinematicsEverywhere) {
  const std::string odd = R"(<robot name="odd"><link name="l0"/><link name="l1"/><link name="l2"/>
    <link name="l3"/><link name="l4"/><link name="l5"/>
    <joint name="j1" type="revolute"><parent link="l0"/><child link="l1"/>
      <origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 0.1"/><axis xyz="1 1 0"/>
      <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    <joint name="f" type="fixed"><parent link="l1"/><child link="l2"/>
      <origin xyz="0 0.4 0" rpy="0 0.5 0"/></joint>
    <joint name="j2" type="prismatic"><parent link="l2"/><child link="l3"/>
      <origin xyz="0.2 0 0.1" rpy="0 0 0.7"/><axis xyz="0 0.6 0.8"/>
      <limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
    <joint name="j3" type="continuous"><parent link="l3"/><child link="l4"/>
      <origin xyz="0 0 0.3"/><axis xyz="0 -1 0"/></joint>
    <joint name="j4" type="revolute"><parent link="l4"/><child link="l5"/>
      <origin xyz="0.3 0 0" rpy="1 2 3"/><axis xyz="0.2 -0.3 0.9"/>
      <limit lower="-2" upper="2" effort="1" velocity="1"/></joint></robot>)";
  const RobotModel odd_model = RobotModel::FromUrdfString(odd, ".");
  for (const RobotModel* model : {&Kr16(), &Kuka361(), &odd_model}) {
    RobotWorkspace ws(*model);
    std::mt19937_64 rng(12345);
    for (int sample = 0; sample < 1000; ++sample) {
      const Eigen::VectorXd q = RandomJointVector(*model, rng);
      const Pose X_kdl = ForwardKinematics(*model, ws, q);
      const Pose X_own = ComputeLinkPoses(*model, ws, q)[model->tip_link_index()];
      ASSERT_LT((X_kdl.matrix() - X_own.matrix()).cwiseAbs().maxCoeff(), 1e-14)
          << model->name() << " q " << q.transpose();
    }
  }
}

// --- Jacobian ---------------------------------------------------------------------------------

// The rotation vector of R_plus R_minus^T (exact log; KDL::diff rounds small angles).
Vector3d LogRotation(const Matrix3d& R) {
  const AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Pose SomeGrasp() {
  Pose X_tip_A = Pose::Identity();
  X_tip_A.translate(Vector3d(0.03, -0.02, 0.15))
      .rotate(AngleAxisd(0.7, Vector3d(1, 2, 3).normalized()));
  return X_tip_A;
}

void CheckJacobianAgainstFiniteDifferences(const RobotModel& model, uint64_t seed) {
  RobotWorkspace ws(model);
  std::mt19937_64 rng(seed);
  const Pose X_tip_A = SomeGrasp();
  const double h = 1e-5;  // KDL::diff would need >= 1e-5; the exact log here works with it too
  Jacobian6Xd J;
  for (int sample = 0; sample < 200; ++sample) {
    const Eigen::VectorXd q = RandomJointVector(model, rng);
    ComputeJacobian(model, ws, q, X_tip_A, &J);
    ASSERT_EQ(J.cols(), model.num_joints());
    for (int i = 0; i < model.num_joints(); ++i) {
      Eigen::VectorXd qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Pose Xp = ForwardKinematics(model, ws, qp, X_tip_A);
      const Pose Xm = ForwardKinematics(model, ws, qm, X_tip_A);
      const Vector3d v = (Xp.translation() - Xm.translation()) / (2 * h);
      const Vector3d w = LogRotation(Xp.linear() * Xm.linear().transpose()) / (2 * h);
      // Central differences: truncation error ~ h^2 |d3/dq3| ~ 1e-10 for metre-scale arms.
      ASSERT_LT((J.col(i).head<3>() - v).norm(), 1e-8) << "joint " << i << " q " << q.transpose();
      ASSERT_LT((J.col(i).tail<3>() - w).norm(), 1e-8) << "joint " << i << " q " << q.transpose();
    }
  }
}

TEST(Jacobian, Kr16MatchesCentralFiniteDifferences) {
  CheckJacobianAgainstFiniteDifferences(Kr16(), 16);
}

TEST(Jacobian, Kuka361MatchesCentralFiniteDifferences) {
  CheckJacobianAgainstFiniteDifferences(Kuka361(), 361);
}

// Geometric construction from link poses only: joint i's frame is its child link's frame, so
// its axis is R_child * axis_J through p_child; column i = [z_i x (p_A - p_i); z_i].
void CheckJacobianAgainstGeometricConstruction(const RobotModel& model, uint64_t seed) {
  RobotWorkspace ws(model);
  std::mt19937_64 rng(seed);
  const Pose X_tip_A = SomeGrasp();
  Jacobian6Xd J;
  for (int sample = 0; sample < 200; ++sample) {
    const Eigen::VectorXd q = RandomJointVector(model, rng);
    const Pose X_base_A = ForwardKinematicsAndJacobian(model, ws, q, X_tip_A, &J);
    const std::vector<Pose> X_links = ComputeLinkPoses(model, ws, q);
    for (int i = 0; i < model.num_joints(); ++i) {
      const JointInfo& joint = model.joints()[i];
      const Pose& X_child = X_links[model.FindLink(joint.child_link)];
      const Vector3d z = X_child.linear() * joint.axis_J;
      Eigen::Matrix<double, 6, 1> column;
      if (joint.type == JointType::kPrismatic) {
        column << z, Vector3d::Zero();
      } else {
        column << z.cross(X_base_A.translation() - X_child.translation()), z;
      }
      ASSERT_LT((J.col(i) - column).norm(), 1e-12) << "joint " << i;
    }
  }
}

TEST(Jacobian, Kr16MatchesGeometricConstruction) {
  CheckJacobianAgainstGeometricConstruction(Kr16(), 1616);
}

TEST(Jacobian, Kuka361MatchesGeometricConstruction) {
  CheckJacobianAgainstGeometricConstruction(Kuka361(), 3613);
}

TEST(Jacobian, PrismaticColumnIsTheAxis) {
  const std::string urdf = R"(<robot name="slide"><link name="a"/><link name="b"/><link name="c"/>
    <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
      <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    <joint name="j2" type="prismatic"><parent link="b"/><child link="c"/>
      <origin xyz="0.5 0 0" rpy="0 0 0.3"/><axis xyz="1 0 0"/>
      <limit lower="0" upper="1" effort="1" velocity="1"/></joint></robot>)";
  const RobotModel m = RobotModel::FromUrdfString(urdf, ".");
  RobotWorkspace ws(m);
  const Eigen::VectorXd q = Q({0.4, 0.25});
  // By hand: c at Rz(0.4) ((0.5, 0, 0) + 0.25 Rz(0.3) x).
  const Pose X = ForwardKinematics(m, ws, q);
  const Vector3d p = Rz(0.4) * (Vector3d(0.5, 0, 0) + 0.25 * (Rz(0.3) * Vector3d::UnitX()));
  EXPECT_LT((X.translation() - p).norm(), 1e-14);
  CheckJacobianAgainstGeometricConstruction(m, 7);
  CheckJacobianAgainstFiniteDifferences(m, 8);
}

// --- Bad input and threads --------------------------------------------------------------------

TEST(ForwardKinematicsErrors, WrongNumberOfJointValues) {
  RobotWorkspace ws(Kr16());
  try {
    ForwardKinematics(Kr16(), ws, Eigen::VectorXd::Zero(5));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    EXPECT_THAT(e.what(), HasSubstr("expected 6 joint values, got 5"));
  }
}

TEST(ForwardKinematicsErrors, NaN) {
  RobotWorkspace ws(Kuka361());
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q[4] = std::nan("");
  try {
    Jacobian6Xd J;
    ComputeJacobian(Kuka361(), ws, q, Pose::Identity(), &J);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("joint value 5 (joint_5) is not finite"));
  }
}

TEST(ForwardKinematicsErrors, WorkspaceOfAnotherModel) {
  RobotWorkspace ws(Kr16());
  try {
    ForwardKinematics(Kuka361(), ws, Eigen::VectorXd::Zero(6));
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("RobotWorkspace was built for robot 'kuka_kr16_2'"));
  }
}

TEST(ForwardKinematics, ThreadsWithOwnWorkspacesAgree) {
  // One model, one workspace per thread (each owns its copy of the KDL chain).
  const RobotModel& model = Kr16();
  std::mt19937_64 rng(99);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < 500; ++i) qs.push_back(RandomJointVector(model, rng));
  std::vector<Pose> expected;
  {
    RobotWorkspace ws(model);
    for (const auto& q : qs) expected.push_back(ForwardKinematics(model, ws, q));
  }
  std::vector<int> mismatches(2, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      RobotWorkspace ws(model);
      for (int repeat = 0; repeat < 4; ++repeat) {
        for (size_t i = 0; i < qs.size(); ++i) {
          if (!ForwardKinematics(model, ws, qs[i]).isApprox(expected[i], 1e-15)) ++mismatches[t];
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(mismatches[0] + mismatches[1], 0);
}

TEST(ComputePoseError, SmallRotationIsNotRoundedAway) {
  Pose X = Pose::Identity();
  Pose Y = Pose::Identity();
  Y.rotate(AngleAxisd(3e-9, Vector3d::UnitZ()));
  Y.translation() = Vector3d(0, 4e-10, 0);
  const PoseError e = ComputePoseError(X, Y);
  EXPECT_NEAR(e.orientation, 3e-9, 1e-20);
  EXPECT_NEAR(e.position, 4e-10, 1e-22);
}

}  // namespace
}  // namespace cfverify::robot
