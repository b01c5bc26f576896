#pragma once

// Internal to the robot layer (and its benchmarks): the data behind a RobotModel, with KDL and
// FCL types. Other layers include robot_model.h only; they do not link KDL or FCL.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <fcl/geometry/collision_geometry.h>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <kdl/chain.hpp>
#include <kdl/frames.hpp>

#include "cfverify/robot/robot_model.h"

namespace cfverify::robot::internal {

// Constants of the closed-form inverse kinematics, measured once on the chain at q = 0 in the
// base frame (product-of-exponentials form: X(q) = T1(q1) ... T6(q6) X(0), Ti(t) the rotation
// by t about the line (w[i], r[i])). See ik.cc for the derivations of both families.
struct ClosedFormGeometry {
  ClosedFormFamily family = ClosedFormFamily::kSphericalWrist;
  std::array<Eigen::Vector3d, 6> w;  // unit joint axes (URDF sign included)
  std::array<Eigen::Vector3d, 6> r;  // one point on each axis
  // kSphericalWrist: the wrist centre (where axes 4, 5, 6 meet). kParallelMiddleAxes: the point
  // where axes 5 and 6 meet; r[4] and r[5] are moved onto it.
  Eigen::Vector3d W0;
  Eigen::Vector3d p_tip_W;  // W0 in the tip frame (constant)
  Eigen::Matrix3d R0;       // R_base_tip at q = 0
  Pose X0_inverse;          // X_base_tip at q = 0, inverted
  double c = 0.0;           // w[1] . W0: W0's coordinate along axis 2
  Eigen::Vector3d a;        // axis 2 -> axis 3, projected on the plane normal to w[1]
  // kSphericalWrist: axis 3 -> W0; kParallelMiddleAxes: axis 3 -> axis 4; projected likewise.
  Eigen::Vector3d v;
  Eigen::Vector3d n6;  // a unit vector perpendicular to w[5]
  Eigen::Vector3d n4;  // kParallelMiddleAxes: a unit vector perpendicular to w[1]
  // kParallelMiddleAxes: u . Rot(w5, q5) w6 = A5 cos q5 + B5 sin q5 + K5 (u = w[1]).
  double A5 = 0.0, B5 = 0.0, K5 = 0.0;
  double scale = 1.0;  // |a| + |v|: length scale for tolerances (m)
};

// One collision shape of a link; the geometry is shared by every workspace, never modified
// (FCL's geometry+transform collide/distance overloads take it const).
struct ShapeData {
  int link = 0;
  std::shared_ptr<const fcl::CollisionGeometryd> geometry;
  Pose X_link_shape = Pose::Identity();
  Eigen::Vector3d aabb_center_S = Eigen::Vector3d::Zero();  // local AABB, shape frame S
  Eigen::Vector3d aabb_half_S = Eigen::Vector3d::Zero();
};

// One segment of the chain for cfverify's own forward kinematics (an Eigen product of the URDF
// joint transforms, tested equal to KDL's ChainFkSolverPos_recursive to 1e-14): child link
// frame = parent frame * X_parent_joint * motion(q). Used for link poses (collision) and for
// verifying closed-form IK candidates, where KDL's per-segment cost dominated. Public
// ForwardKinematics stays on KDL.
struct FastSegment {
  enum Type { kFixed, kRevolute, kPrismatic };
  Type type = kFixed;
  int joint = -1;                                      // movable joint index, -1 for fixed
  Eigen::Matrix3d R_pj = Eigen::Matrix3d::Identity();  // joint origin in the parent link
  Eigen::Vector3d p_pj = Eigen::Vector3d::Zero();
  bool identity_rotation = true;  // R_pj == I (the common case: skip the product)
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitZ();  // unit axis in the joint frame
  int axis_index = -1;  // 0, 1, 2 when axis_J is +-x, +-y, +-z (a two-column update), else -1
  double axis_sign = 1.0;
};

// X = X * segment(q), q ignored for fixed segments.
void ApplySegment(const FastSegment& segment, double q, Pose* X);

struct RobotModelData {
  std::string name;
  std::string source;
  std::string base_link;
  std::string tip_link;
  std::vector<JointInfo> joints;
  std::vector<LinkInfo> links;
  // For links that are not on the chain: their pose in their parent link (fixed joints only).
  std::vector<Pose> X_parent_link;
  // The chain from base to tip; segment k has child link links[k + 1]. A master copy: every
  // workspace copies it, because KDL::Joint caches its last pose in mutable members, so one
  // chain must never be evaluated from two threads.
  KDL::Chain chain;
  std::vector<int> segment_joint;  // movable joint index of segment k, -1 for fixed segments
  std::vector<FastSegment> fast_segments;  // the same segments for ApplySegment
  int tip_link_index = 0;
  Eigen::VectorXd lower;
  Eigen::VectorXd upper;
  std::vector<CollisionShapeInfo> shape_info;
  std::vector<ShapeData> shapes;
  IkKind ik_kind = IkKind::kNumerical;
  ClosedFormIkInfo closed_form_info;
  ClosedFormGeometry closed_form;
  RedundantIkInfo redundant_info;
  std::string ik_reason;
};

inline Pose ToPose(const KDL::Frame& F) {
  Pose X = Pose::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) X.linear()(i, j) = F.M(i, j);
    X.translation()[i] = F.p[i];
  }
  return X;
}

inline KDL::Frame ToKdl(const Pose& X) {
  const Eigen::Matrix3d& R = X.linear();
  const Eigen::Vector3d p = X.translation();
  return KDL::Frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0),
                                  R(2, 1), R(2, 2)),
                    KDL::Vector(p.x(), p.y(), p.z()));
}

// Fills `X_base_link` (resized to links.size()) with every link's pose at q (ApplySegment).
// q must have been checked. Touches no shared mutable state.
void ComputeLinkPoses(const RobotModelData& data, const Eigen::VectorXd& q,
                      std::vector<Pose>* X_base_link);

// Classifies the chain's inverse kinematics (ik.cc): the closed form of either family (filling
// `geometry` and `info`), the sampled set of a 7-joint chain (filling `redundant`), or the
// numerical fallback; `reason` says which and why, or why not.
IkKind ClassifyIk(const RobotModelData& data, ClosedFormGeometry* geometry, ClosedFormIkInfo* info,
                  RedundantIkInfo* redundant, std::string* reason);

}  // namespace cfverify::robot::internal
