#pragma once

// Straight paths of the held A in free space (docs/control.md, "Free paths"): A's reference
// point moves on straight segments through Cartesian waypoints while A turns uniformly (slerp),
// the joints follow by Newton steps on the Jacobian of A's reference frame from the previous
// joint vector (so the arm keeps its branch), and every state is checked as a controller step
// checks it, with "no contact with B" as the CF. The step adapts to the clearance: no point of
// A moves more than the distance to B beyond the contact tolerance (at least max_step), and no
// joint more than kMaxJointStep (controller.h), so no contact is skipped. A step first tries
// the length the step before suggests (scaled by its largest joint step), so that where the
// joint limit binds (a turn far from B) it does not start from the clearance and halve down
// every time. No randomness.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "cfverify/common/pose.h"
#include "cfverify/control/controller.h"

namespace cfverify::control {

struct FreePathResult {
  MotionStatus status = MotionStatus::kSuccess;
  std::string message;
  int steps = 0;
  int solves = 0;  // Newton solves tried (a step halves its length until one fits)
  // Every evaluated state (phase `phase`, CF empty), from q_start to the last waypoint.
  std::vector<TrajectoryPoint> trajectory;
  bool ok() const { return status == MotionStatus::kSuccess; }
};

// Moves the held A from q_start through X_WA_waypoints (A's poses in W), ending exactly (to
// Newton's precision) at the last one. Fails with the first failed check (joint_limit,
// singularity, link_collision, unwanted_contact when A comes within the contact tolerance of
// B, penetration), with singularity when a step would need a joint jump (a branch change), or
// with step_budget after max_steps. Throws Error(kInvalidArgument) for a free model or a q of
// the wrong size.
FreePathResult RunFreePath(const ControllerModel& held, ControllerWorkspace& ws,
                           const Eigen::VectorXd& q_start, const std::vector<Pose>& X_WA_waypoints,
                           int phase, int max_steps);

}  // namespace cfverify::control
