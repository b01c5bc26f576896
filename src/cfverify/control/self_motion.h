#pragma once

// Self-motions of the held A (docs/control.md, "Self-motions"): the joints of a redundant arm
// (more than 6 joints) move from one joint vector to another of (nearly) the same pose of A,
// along the null space of the Jacobian, while A stays where it is. Each step is a predictor
// (the joints' remaining difference projected on the null space of the Jacobian of A's
// reference frame) and a corrector (Newton steps back onto A's pose, which moves by at most
// max_step a step from the start's pose to the goal's), and every state is checked as a
// controller step checks it, with the given CF as the one A must be in. No randomness.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "cfverify/contact/contact_types.h"
#include "cfverify/control/controller.h"

namespace cfverify::control {

struct SelfMotionResult {
  MotionStatus status = MotionStatus::kSuccess;
  std::string message;
  int steps = 0;
  // Every evaluated state (phase `phase`, CF `cf`), from q_start to q_goal exactly.
  std::vector<TrajectoryPoint> trajectory;
  bool ok() const { return status == MotionStatus::kSuccess; }
};

// Moves the joints from q_start to q_goal, ending exactly at q_goal. The poses of A at the two
// must be within the contact tolerance of each other (DisplacementBound of A's reference frame),
// else kInvalidStart; A moves from the one to the other by at most max_step a step, no joint
// by more than kMaxJointStep a step, and each state must be within the limits, off the
// singularities (the scaled Jacobian's smallest singular value at least singular_value_min),
// free of link collisions, not penetrating B and in contact formation `cf` exactly (empty:
// no contact with B): else the first failed check (joint_limit, singularity, link_collision,
// penetration, lost_contact or unwanted_contact). Fails with local_minimum when the joints
// stop getting nearer q_goal (it lies on another part of the pose's self-motion, or the arm
// has no null space: 6 joints or fewer), with step_budget after max_steps. Throws
// Error(kInvalidArgument) for a free model or a joint vector of the wrong size.
SelfMotionResult RunSelfMotion(const ControllerModel& held, ControllerWorkspace& ws,
                               const Eigen::VectorXd& q_start, const Eigen::VectorXd& q_goal,
                               const contact::ContactFormation& cf, int phase, int max_steps);

}  // namespace cfverify::control
