#pragma once

// The RobotWorkspace's insides (robot layer only).

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>

#include "cfverify/robot/kinematics.h"
#include "cfverify/robot/robot_model_internal.h"

namespace cfverify::robot {

struct RobotWorkspace::Impl {
  explicit Impl(const RobotModel& model);

  // Throws Error(kInvalidArgument) unless this workspace was built for `model`.
  void CheckModel(const RobotModel& model) const;
  // Checks q and copies it into q_kdl (no allocation).
  void Load(const RobotModel& model, const Eigen::VectorXd& q);
  // X_base_tip for the joint values in q_kdl.
  KDL::Frame TipFrame();
  // Base-frame Jacobian at the tip (KDL convention) for q_kdl into jac_kdl.
  void TipJacobian();

  std::shared_ptr<const internal::RobotModelData> data;  // keeps the model alive
  KDL::Chain chain;  // this workspace's own copy (KDL::Joint has mutable caches)
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainJntToJacSolver jac_solver;
  KDL::JntArray q_kdl;
  KDL::Jacobian jac_kdl;
  std::vector<Pose> link_poses;

  // Numerical IK scratch (ik.cc): the LMA solver is built on first use and rebuilt only when
  // its parameters change.
  std::unique_ptr<KDL::ChainIkSolverPos_LMA> lma;
  int lma_max_iterations = -1;
  double lma_eps = -1.0;
  KDL::JntArray lma_out;
  Eigen::VectorXd q_scratch;
  Jacobian6Xd J_scratch;
  std::vector<std::pair<double, int>> copy_values;  // per joint: first 2 pi copy, count
  // Closed-form verification: the pose after joints 1-3 for prefix_q (ik.cc).
  bool prefix_valid = false;
  double prefix_q[3] = {0, 0, 0};
  Pose prefix_pose = Pose::Identity();
  size_t prefix_end = 0;
};

}  // namespace cfverify::robot
