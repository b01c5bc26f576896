// Forward kinematics and Jacobians through KDL's solvers, on the workspace's copy of the chain.

#include "cfverify/robot/kinematics.h"

#include <cmath>

#include <Eigen/Geometry>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/robot/kinematics_internal.h"

namespace cfverify::robot {

RobotWorkspace::Impl::Impl(const RobotModel& model)
    : data(model.shared_data()),
      chain(model.data().chain),
      fk(chain),
      jac_solver(chain),
      q_kdl(chain.getNrOfJoints()),
      jac_kdl(chain.getNrOfJoints()),
      link_poses(model.links().size(), Pose::Identity()),
      lma_out(chain.getNrOfJoints()),
      q_scratch(chain.getNrOfJoints()),
      J_scratch(6, chain.getNrOfJoints()) {}

void RobotWorkspace::Impl::CheckModel(const RobotModel& model) const {
  if (model.shared_data() != data) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat("RobotWorkspace was built for robot '", data->name, "' (", data->source,
                       "), used with robot '", model.name(), "' (", model.source(), ")"));
  }
}

void RobotWorkspace::Impl::Load(const RobotModel& model, const Eigen::VectorXd& q) {
  CheckModel(model);
  model.CheckJointVector(q);
  q_kdl.data = q;  // same size: no allocation
}

KDL::Frame RobotWorkspace::Impl::TipFrame() {
  KDL::Frame X;
  const int status = fk.JntToCart(q_kdl, X);
  if (status < 0) {
    throw Error(ErrorCode::kInternal,
                StrCat("KDL forward kinematics failed: ", fk.strError(status)));
  }
  return X;
}

void RobotWorkspace::Impl::TipJacobian() {
  const int status = jac_solver.JntToJac(q_kdl, jac_kdl);
  if (status < 0) {
    throw Error(ErrorCode::kInternal,
                StrCat("KDL Jacobian solver failed: ", jac_solver.strError(status)));
  }
}

RobotWorkspace::RobotWorkspace(const RobotModel& model) : impl_(std::make_unique<Impl>(model)) {}
RobotWorkspace::~RobotWorkspace() = default;
RobotWorkspace::RobotWorkspace(RobotWorkspace&&) noexcept = default;
RobotWorkspace& RobotWorkspace::operator=(RobotWorkspace&&) noexcept = default;

namespace {

// Writes J_F from KDL's tip Jacobian: v_F = v_tip + w x (p_F - p_tip).
void FillJacobian(const KDL::Jacobian& jac_tip, const Eigen::Vector3d& p_tip_to_F_base,
                  Jacobian6Xd* J) {
  const Eigen::Index n = jac_tip.columns();
  if (J->cols() != n) J->resize(6, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d v = jac_tip.data.block<3, 1>(0, i);
    const Eigen::Vector3d w = jac_tip.data.block<3, 1>(3, i);
    J->block<3, 1>(0, i) = v + w.cross(p_tip_to_F_base);
    J->block<3, 1>(3, i) = w;
  }
}

}  // namespace

Pose ForwardKinematics(const RobotModel& model, RobotWorkspace& ws, const Eigen::VectorXd& q) {
  RobotWorkspace::Impl& w = ws.impl();
  w.Load(model, q);
  return internal::ToPose(w.TipFrame());
}

Pose ForwardKinematics(const RobotModel& model, RobotWorkspace& ws, const Eigen::VectorXd& q,
                       const Pose& X_tip_F) {
  return ForwardKinematics(model, ws, q) * X_tip_F;
}

void ComputeJacobian(const RobotModel& model, RobotWorkspace& ws, const Eigen::VectorXd& q,
                     const Pose& X_tip_F, Jacobian6Xd* J) {
  ForwardKinematicsAndJacobian(model, ws, q, X_tip_F, J);
}

Pose ForwardKinematicsAndJacobian(const RobotModel& model, RobotWorkspace& ws,
                                  const Eigen::VectorXd& q, const Pose& X_tip_F, Jacobian6Xd* J) {
  RobotWorkspace::Impl& w = ws.impl();
  w.Load(model, q);
  const Pose X_base_tip = internal::ToPose(w.TipFrame());
  w.TipJacobian();
  FillJacobian(w.jac_kdl, X_base_tip.linear() * X_tip_F.translation(), J);
  return X_base_tip * X_tip_F;
}

const std::vector<Pose>& ComputeLinkPoses(const RobotModel& model, RobotWorkspace& ws,
                                          const Eigen::VectorXd& q) {
  RobotWorkspace::Impl& w = ws.impl();
  w.Load(model, q);
  internal::ComputeLinkPoses(model.data(), q, &w.link_poses);
  return w.link_poses;
}

PoseError ComputePoseError(const Pose& X, const Pose& X_goal) {
  PoseError e;
  e.position = (X_goal.translation() - X.translation()).norm();
  // Angle of R^T R_goal from its quaternion: 2 atan2(|v|, |w|) is accurate for small angles.
  const Eigen::Quaterniond dq(Eigen::Matrix3d(X.linear().transpose() * X_goal.linear()));
  e.orientation = 2.0 * std::atan2(dq.vec().norm(), std::abs(dq.w()));
  return e;
}

namespace internal {

void ApplySegment(const FastSegment& segment, double q, Pose* X) {
  auto R = X->linear();  // a writable view
  X->translation() += R * segment.p_pj;
  if (!segment.identity_rotation) R = R * segment.R_pj;
  switch (segment.type) {
    case FastSegment::kFixed:
      return;
    case FastSegment::kPrismatic:
      X->translation() += (R * segment.axis_J) * q;
      return;
    case FastSegment::kRevolute:
      break;
  }
  const double c = std::cos(q);
  if (segment.axis_index >= 0) {
    // R * Rot(+-e_k, q) only mixes the two columns (a, b) = (k + 1, k + 2) mod 3.
    const double s = segment.axis_sign * std::sin(q);
    const int a = (segment.axis_index + 1) % 3;
    const int b = (segment.axis_index + 2) % 3;
    const Eigen::Vector3d Ra = R.col(a);
    const Eigen::Vector3d Rb = R.col(b);
    R.col(a) = c * Ra + s * Rb;
    R.col(b) = c * Rb - s * Ra;
    return;
  }
  const double s = std::sin(q);
  const Eigen::Vector3d& w = segment.axis_J;
  Eigen::Matrix3d Rot = (1.0 - c) * (w * w.transpose());
  Rot.diagonal().array() += c;
  Rot(0, 1) -= s * w.z();
  Rot(0, 2) += s * w.y();
  Rot(1, 0) += s * w.z();
  Rot(1, 2) -= s * w.x();
  Rot(2, 0) -= s * w.y();
  Rot(2, 1) += s * w.x();
  R = R * Rot;
}

void ComputeLinkPoses(const RobotModelData& data, const Eigen::VectorXd& q,
                      std::vector<Pose>* X_base_link) {
  X_base_link->resize(data.links.size());
  Pose X = Pose::Identity();
  (*X_base_link)[0] = X;
  const size_t num_segments = data.fast_segments.size();
  for (size_t k = 0; k < num_segments; ++k) {
    const FastSegment& segment = data.fast_segments[k];
    ApplySegment(segment, segment.joint >= 0 ? q[segment.joint] : 0.0, &X);
    (*X_base_link)[k + 1] = X;
  }
  // Links hanging off the chain come after their parents.
  for (size_t i = num_segments + 1; i < data.links.size(); ++i) {
    (*X_base_link)[i] = (*X_base_link)[data.links[i].parent] * data.X_parent_link[i];
  }
}

}  // namespace internal
}  // namespace cfverify::robot
