#pragma once

// Shared helpers of the robot layer's tests: the shipped robots, seeded random joint vectors.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>
#include <Eigen/SVD>

#include "cfverify/common/data_dir.h"
#include "cfverify/common/pose.h"
#include "cfverify/robot/ik.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/robot/robot_model.h"

namespace cfverify::robot::testing {

inline std::filesystem::path DataDir() { return RepositoryDataDir(); }
inline std::filesystem::path Kr16Urdf() { return DataDir() / "robots/kuka_kr16_2/kr16_2.urdf"; }
inline std::filesystem::path Kuka361Urdf() { return DataDir() / "robots/kuka361/kuka361.urdf"; }

inline std::filesystem::path Ur5eUrdf() { return DataDir() / "robots/ur5e/ur5e.urdf"; }
inline std::filesystem::path PandaUrdf() { return DataDir() / "robots/franka_panda/panda.urdf"; }

inline const RobotModel& Kr16() {
  static const RobotModel model = RobotModel::FromUrdfFile(Kr16Urdf());
  return model;
}

inline const RobotModel& Kuka361() {
  static const RobotModel model = RobotModel::FromUrdfFile(Kuka361Urdf());
  return model;
}

// base_link -> tool0 (the default tip: the only leaf behind a movable joint).
inline const RobotModel& Ur5e() {
  static const RobotModel model = RobotModel::FromUrdfFile(Ur5eUrdf());
  return model;
}

// panda_link0 -> panda_link8 (the flange; the URDF has no hand).
inline const RobotModel& Panda() {
  static const RobotModel model = RobotModel::FromUrdfFile(PandaUrdf());
  return model;
}

inline std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// A joint vector from its values: Q({0, 0.5, 1}).
inline Eigen::VectorXd Q(std::initializer_list<double> values) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(values.size()));
  int i = 0;
  for (double v : values) q[i++] = v;
  return q;
}

// A pure translation.
inline Pose At(const Eigen::Vector3d& p) {
  Pose X = Pose::Identity();
  X.translation() = p;
  return X;
}

// Uniform in [lower + margin, upper - margin] per joint; continuous joints in [-pi, pi).
inline Eigen::VectorXd RandomJointVector(const RobotModel& model, std::mt19937_64& rng,
                                         double margin = 1e-6) {
  Eigen::VectorXd q(model.num_joints());
  for (int i = 0; i < model.num_joints(); ++i) {
    double lo = model.lower_limits()[i];
    double hi = model.upper_limits()[i];
    if (!std::isfinite(lo) || !std::isfinite(hi)) {
      lo = -std::numbers::pi;
      hi = std::numbers::pi;
    }
    q[i] = std::uniform_real_distribution<double>(lo + margin, hi - margin)(rng);
  }
  return q;
}

// Replaces the first occurrence of `from` in `text` (the test fails loudly through the model
// loader if `from` is absent and the text stays unchanged).
inline std::string ReplaceOnce(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The IK's verification tolerances (IkOptions' defaults).
constexpr double kPositionTolerance = 1e-9;     // m
constexpr double kOrientationTolerance = 1e-9;  // rad

// Whether some solution equals q to `tolerance` in every joint.
inline bool Contains(const std::vector<Eigen::VectorXd>& solutions, const Eigen::VectorXd& q,
                     double tolerance = 1e-6) {
  for (const Eigen::VectorXd& s : solutions) {
    if ((s - q).cwiseAbs().maxCoeff() < tolerance) return true;
  }
  return false;
}

// Every solution within limits and on the goal to 1e-9 m / 1e-9 rad; returns the worst error.
inline PoseError CheckSolutions(const RobotModel& model, RobotWorkspace& ws, const Pose& X_goal,
                                const IkResult& result) {
  PoseError worst;
  for (const Eigen::VectorXd& s : result.solutions) {
    EXPECT_TRUE(model.IsWithinLimits(s)) << s.transpose();
    const PoseError e = ComputePoseError(ForwardKinematics(model, ws, s), X_goal);
    EXPECT_LE(e.position, kPositionTolerance) << s.transpose();
    EXPECT_LE(e.orientation, kOrientationTolerance) << s.transpose();
    worst.position = std::max(worst.position, e.position);
    worst.orientation = std::max(worst.orientation, e.orientation);
  }
  return worst;
}

// Random joint vectors within the limits -> FK -> IK, `samples` times (generators seeded with
// `seed` and seed + 1): every result checked by CheckSolutions; returns how many times the
// original joint vector was among the solutions.
inline int RoundTripsFound(const RobotModel& model, int samples, std::uint64_t seed) {
  RobotWorkspace ws(model);
  std::mt19937_64 rng(seed), ik_rng(seed + 1);
  int found = 0;
  for (int sample = 0; sample < samples; ++sample) {
    const Eigen::VectorXd q = RandomJointVector(model, rng);
    const Pose X = ForwardKinematics(model, ws, q);
    const IkResult result = SolveIk(model, ws, X, ik_rng);
    CheckSolutions(model, ws, X, result);
    found += Contains(result.solutions, q) ? 1 : 0;
  }
  return found;
}

inline double SmallestSingularValue(const RobotModel& model, RobotWorkspace& ws,
                                    const Eigen::VectorXd& q) {
  Jacobian6Xd J;
  ComputeJacobian(model, ws, q, Pose::Identity(), &J);
  return Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues().minCoeff();
}

}  // namespace cfverify::robot::testing
