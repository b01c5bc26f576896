#pragma once

// Shared by free_path.cc and self_motion.cc; not part of the library's interface.

#include <optional>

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

}  // namespace cfverify::control::internal
