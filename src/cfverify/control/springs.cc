#include "cfverify/control/springs.h"

#include <algorithm>

namespace cfverify::control {

using Eigen::Vector3d;

std::string_view SpringRoleName(SpringRole role) {
  switch (role) {
    case SpringRole::kConstraining:
      return "constraining";
    case SpringRole::kRelaxation:
      return "relaxation";
    case SpringRole::kUnintended:
      return "unintended";
    case SpringRole::kGoal:
      return "goal";
  }
  return "?";
}

std::array<RoleSpec, kNumSpringRoles> MakeRoleTable(const ControllerParams& p) {
  std::array<RoleSpec, kNumSpringRoles> table;
  //                                          stiffness, rest length, push only, point-to-point
  table[static_cast<int>(SpringRole::kConstraining)] = {p.constraining_stiffness, 0.0, false,
                                                        false};
  table[static_cast<int>(SpringRole::kRelaxation)] = {p.relaxation_stiffness,
                                                      p.relaxation_rest_length, true, false};
  table[static_cast<int>(SpringRole::kUnintended)] = {p.unintended_stiffness, p.influence_distance,
                                                      true, false};
  table[static_cast<int>(SpringRole::kGoal)] = {p.goal_stiffness, 0.0, false, true};
  return table;
}

Spring MakeSpring(const RoleSpec& spec, SpringRole role, const Vector3d& p_A_W,
                  const Vector3d& p_B_W, const Vector3d& nhat_BA_W) {
  Spring s;
  s.role = role;
  s.p_A_W = p_A_W;
  s.p_B_W = p_B_W;
  s.nhat_BA_W = nhat_BA_W;
  s.distance = (p_A_W - p_B_W).dot(nhat_BA_W);
  s.stiffness = spec.stiffness;
  s.rest_length = spec.rest_length;
  s.push_only = spec.push_only;
  s.point_to_point = spec.point_to_point;
  return s;
}

namespace {

// The spring's stretch along its normal: f = k * Compression(s) * nhat; 0 for a slack spring.
double Compression(const Spring& s) {
  const double c = s.rest_length - s.distance;
  return s.push_only ? std::max(0.0, c) : c;
}

}  // namespace

Vector3d SpringForce(const Spring& s) {
  if (s.point_to_point) return s.stiffness * (s.p_B_W - s.p_A_W);
  return s.stiffness * Compression(s) * s.nhat_BA_W;
}

Vector6d SpringWrench(const Spring& s, const Vector3d& p_WC) {
  const Vector3d f = SpringForce(s);
  Vector6d w;
  w.head<3>() = f;
  w.tail<3>() = (s.p_A_W - p_WC).cross(f);
  return w;
}

void AccumulateSpring(const Spring& s, const Vector3d& p_WC, Vector6d* w, Matrix6d* K) {
  const Vector3d r = s.p_A_W - p_WC;
  if (w) *w += SpringWrench(s, p_WC);
  if (!K) return;
  if (s.point_to_point) {
    // G = [I, -[r]x]; G^T G = [[I, -[r]x], [[r]x, -[r]x [r]x]].
    Eigen::Matrix3d rx;
    rx << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
    K->topLeftCorner<3, 3>() += s.stiffness * Eigen::Matrix3d::Identity();
    K->topRightCorner<3, 3>() -= s.stiffness * rx;
    K->bottomLeftCorner<3, 3>() += s.stiffness * rx;
    K->bottomRightCorner<3, 3>() -= s.stiffness * rx * rx;
    return;
  }
  if (s.push_only && s.distance >= s.rest_length) return;  // slack: no force, no stiffness
  Vector6d u;
  u.head<3>() = s.nhat_BA_W;
  u.tail<3>() = r.cross(s.nhat_BA_W);
  K->noalias() += s.stiffness * u * u.transpose();
}

}  // namespace cfverify::control
