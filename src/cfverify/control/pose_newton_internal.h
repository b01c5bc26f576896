#pragma once

// Shared by free_path.cc and self_motion.cc; not part of the library's interface.

#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include <Eigen/Core>

#include "cfverify/common/pose.h"
#include "cfverify/control/controller.h"

namespace cfverify::control::internal {

// The pose a fraction f of the way from X_1 to X_2 (the origin on the segment, the rotation by
// slerp).
Pose InterpolatePose(const Pose& X_1, const Pose& X_2, double f);

// Newton steps from q toward the pose X_WC_target of A's reference frame (damped least squares
// on the scaled Jacobian, at most 8 iterations). Returns the joint vector reached within 1e-3
// of the contact tolerance (a bound of every point's displacement), or nothing.
std::optional<Eigen::VectorXd> SolveNear(const ControllerModel& m, ControllerWorkspace& ws,
                                         const Eigen::VectorXd& q, const Pose& X_WC_target);

// The robot's checks of a controller step at q, in order: joint limits, the scaled Jacobian's
// smallest singular value, link collisions. Leaves the Jacobian of A's frame at q in ws.J, its
// scaled form in ws.Js and Js Js^T in *JsJst. Returns the first failed check with its message
// (which starts with `what`, the motion's name), or nothing.
std::optional<std::pair<MotionStatus, std::string>> CheckArm(const ControllerModel& m,
                                                             ControllerWorkspace& ws,
                                                             const Eigen::VectorXd& q,
                                                             std::string_view what,
                                                             Matrix6d* JsJst);

}  // namespace cfverify::control::internal
