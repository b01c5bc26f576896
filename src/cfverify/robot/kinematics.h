#pragma once

// Forward kinematics and Jacobians of a RobotModel. Every call takes the immutable model and a
// per-thread RobotWorkspace: N threads need N workspaces and nothing else. After the workspace
// is built, ForwardKinematics, ComputeJacobian and ForwardKinematicsAndJacobian allocate no
// memory (cfverify_robot_noalloc_test proves it), unless they throw on bad input.
//
// Jacobian convention (used throughout cfverify): for a frame F rigidly attached to the tip,
// X_base_F = X_base_tip * X_tip_F, the 6 x n matrix J_F maps joint velocities to the twist
// of F, expressed in the base frame, with reference point F's origin:
//     [ v_F ]         v_F = d/dt p_base_F       (m/s, rows 0-2: linear)
//     [ w_F ] = J qdot  w_F = angular velocity of F (rad/s, rows 3-5)
// Column i of a revolute joint is [z_i x (p_F - p_i); z_i] (z_i its unit axis, p_i a point
// on it, both in base); of a prismatic joint [z_i; 0].

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "cfverify/common/pose.h"
#include "cfverify/robot/robot_model.h"

namespace cfverify::robot {

// 6 x n Jacobian, rows [linear; angular].
using Jacobian6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;

// Mutable scratch space for one thread: KDL solvers bound to the workspace's own copy of the
// chain, preallocated joint arrays, link pose buffers, the LMA solver of the numerical IK.
// Construction allocates; move-only. A workspace may only be used with the model it was built
// for (checked on every call).
class RobotWorkspace {
 public:
  explicit RobotWorkspace(const RobotModel& model);
  ~RobotWorkspace();
  RobotWorkspace(RobotWorkspace&&) noexcept;
  RobotWorkspace& operator=(RobotWorkspace&&) noexcept;
  RobotWorkspace(const RobotWorkspace&) = delete;
  RobotWorkspace& operator=(const RobotWorkspace&) = delete;

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// X_base_tip at joint vector q (rad, m). q is checked (size, finite; limits are not checked:
// FK is defined outside them). Cost: about 0.3 us for 6 joints.
Pose ForwardKinematics(const RobotModel& model, RobotWorkspace& ws, const Eigen::VectorXd& q);

// X_base_F = X_base_tip(q) * X_tip_F.
Pose ForwardKinematics(const RobotModel& model, RobotWorkspace& ws, const Eigen::VectorXd& q,
                       const Pose& X_tip_F);

// J_F at q (see the convention above). `J` is resized to 6 x n if it has another size (the only
// allocation; pass the same matrix again to avoid it). Cost: about 1 us for 6 joints.
void ComputeJacobian(const RobotModel& model, RobotWorkspace& ws, const Eigen::VectorXd& q,
                     const Pose& X_tip_F, Jacobian6Xd* J);

// Both in one call (what the controller needs each step); returns X_base_F.
Pose ForwardKinematicsAndJacobian(const RobotModel& model, RobotWorkspace& ws,
                                  const Eigen::VectorXd& q, const Pose& X_tip_F, Jacobian6Xd* J);

// Pose of every link (indexed like model.links()) at q, in a buffer owned by the workspace:
// valid until the next call with the same workspace. No allocation after the first call.
const std::vector<Pose>& ComputeLinkPoses(const RobotModel& model, RobotWorkspace& ws,
                                          const Eigen::VectorXd& q);

// The pose error of X relative to the goal: position distance (m) and rotation angle of
// R^T R_goal (rad), accurate to ~1e-16 for small angles (unlike KDL::diff, which rounds
// rotations below ~5e-7 rad to zero).
struct PoseError {
  double position = 0.0;     // m
  double orientation = 0.0;  // rad, in [0, pi]
};
PoseError ComputePoseError(const Pose& X, const Pose& X_goal);

}  // namespace cfverify::robot
