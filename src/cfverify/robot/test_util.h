#pragma once

// Shared helpers of the robot layer's tests: the shipped robots, seeded random joint vectors.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include <Eigen/Core>

#include "cfverify/common/data_dir.h"
#include "cfverify/common/pose.h"
#include "cfverify/robot/robot_model.h"

namespace cfverify::robot::testing {

inline std::filesystem::path DataDir() { return RepositoryDataDir(); }
inline std::filesystem::path Kr16Urdf() { return DataDir() / "robots/kuka_kr16_2/kr16_2.urdf"; }
inline std::filesystem::path Kuka361Urdf() { return DataDir() / "robots/kuka361/kuka361.urdf"; }

inline const RobotModel& Kr16() {
  static const RobotModel model = RobotModel::FromUrdfFile(Kr16Urdf());
  return model;
}

inline const RobotModel& Kuka361() {
  static const RobotModel model = RobotModel::FromUrdfFile(Kuka361Urdf());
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

}  // namespace cfverify::robot::testing
