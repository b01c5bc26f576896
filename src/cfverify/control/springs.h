#pragma once

// The spring model of the virtual compliant controller (paper, section IV and Table I;
// docs/control.md, "Springs"). One model for the free and the held A.
//
// A contact spring lies along an EC's normal through its contact point. With the signed
// distance x = (p_A - p_B) . nhat_BA (positive apart) and rest length x0, the force on A is
//     f = k (x0 - x) nhat_BA             (both ways: constraining springs, x0 = 0)
//     f = k max(0, x0 - x) nhat_BA       (push only: relaxation and unintended springs)
// A goal spring is a zero-length 3-D spring between a point of A and its target:
//     f = k (p_B - p_A).
// Its wrench about A's reference point C (both in W) is w = [f; (p_A - C) x f], and its
// stiffness matrix, the derivative of -w with respect to a small displacement (twist times
// time) of A about C, is k u u^T with u = [nhat; (p_A - C) x nhat] for a contact spring that
// is stretched or compressed (zero when a push-only spring is slack), and k G^T G with
// G = [I, -[p_A - C]x] for a goal spring. The controller uses it to integrate implicitly.

#include <array>
#include <cstdint>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cfverify/control/params.h"

namespace cfverify::control {

using Vector6d = Eigen::Matrix<double, 6, 1>;  // [force; torque] or [v; w]
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// The function of a spring (paper, section IV.B).
enum class SpringRole : std::uint8_t {
  kConstraining,  // keeps an EC the CF requires
  kRelaxation,    // pushes apart an EC being broken
  kUnintended,    // pushes away every other near EC
  kGoal,          // pulls a point of A toward the goal configuration
};
inline constexpr int kNumSpringRoles = 4;

// "constraining", "relaxation", "unintended", "goal".
std::string_view SpringRoleName(SpringRole role);

// One row of Table I.
struct RoleSpec {
  double stiffness = 0.0;       // N/m
  double rest_length = 0.0;     // m
  bool push_only = false;       // a compressed spring that never pulls
  bool point_to_point = false;  // 3-D spring between two points (goal) instead of along a normal
};

// Table I with the values of `params` (resolved), indexed by SpringRole.
std::array<RoleSpec, kNumSpringRoles> MakeRoleTable(const ControllerParams& params);

// One spring acting on A. Points and normal in W.
struct Spring {
  SpringRole role = SpringRole::kConstraining;
  Eigen::Vector3d p_A_W = Eigen::Vector3d::Zero();       // where it holds A
  Eigen::Vector3d p_B_W = Eigen::Vector3d::Zero();       // where it holds B (goal: the target)
  Eigen::Vector3d nhat_BA_W = Eigen::Vector3d::UnitZ();  // line of action, unit, B into A
  double distance = 0.0;                                 // x, m (contact springs)
  double stiffness = 0.0;                                // N/m
  double rest_length = 0.0;                              // m
  bool push_only = false;
  bool point_to_point = false;
};

// A spring of `role` from the table, at the given points (x is computed from them).
Spring MakeSpring(const RoleSpec& spec, SpringRole role, const Eigen::Vector3d& p_A_W,
                  const Eigen::Vector3d& p_B_W, const Eigen::Vector3d& nhat_BA_W);

// The force on A (N, in W), by the formulas above.
Eigen::Vector3d SpringForce(const Spring& spring);

// The wrench [f; (p_A - C) x f] on A about the reference point p_WC (N, N m, in W).
Vector6d SpringWrench(const Spring& spring, const Eigen::Vector3d& p_WC);

// Adds the spring's wrench to *w and its stiffness matrix to *K (either may be null).
// No allocation.
void AccumulateSpring(const Spring& spring, const Eigen::Vector3d& p_WC, Vector6d* w, Matrix6d* K);

}  // namespace cfverify::control
