#pragma once

// The approach (docs/plan.md, "Approach"): a collision-free joint-space motion of the robot
// holding A, from its home posture to a configuration of the free state, planned with OMPL
// (RRTConnect in the joint space within the joint limits; continuous joints within
// [-2 pi, 2 pi]), then shortened (seeded random shortcuts) and smoothed (OMPL's B-spline). A
// state is valid when it is within the joint limits, no two links collide (self-collision) and
// every other checked pair of the collision scene (links against the environment, A against the
// links and the environment) is at least `clearance` apart (robot::FindFirstWithin).
// Deterministic: every random draw comes from a generator seeded by `seed` and the budget counts
// iterations, so the same request gives the same path, bit for bit, in any process and whatever
// ran before. OMPL's console output is suppressed on the planning thread (only there).
// Thread-safe: concurrent calls share nothing mutable (each has its own collision workspace).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cfverify/robot/collision.h"

namespace cfverify::plan {

struct ApproachRequest {
  Eigen::VectorXd q_start;  // home
  Eigen::VectorXd q_goal;   // a configuration of the free state
  double clearance = 0.01;  // m, > 0
  // Largest joint-space distance (norm, rad) between two states checked along a motion, and
  // between two consecutive states of the returned path.
  double resolution = 0.01;
  std::uint64_t seed = 1;
  int max_iterations = 20000;   // planner iterations before giving up (a deterministic budget)
  int shortcut_attempts = 100;  // random shortcuts tried on the planner's path
};

struct ApproachResult {
  bool ok = false;
  // Why it failed: the start or the goal invalid (naming the pair and its distance, or the
  // joint beyond its limit), or no path within the iteration budget.
  std::string message;
  // From q_start to q_goal (both exactly), consecutive states at most `resolution` apart, every
  // state valid. One state when q_start == q_goal; empty when !ok.
  std::vector<Eigen::VectorXd> path;
  int iterations = 0;      // planner iterations run
  int states_checked = 0;  // validity checks (the ends, the planner's, the shortening's)
};

// Why a joint vector is not a valid approach state ("link_3 and table are 0.004 m apart (less
// than the clearance 0.01 m)", "link_5 collides with link_2", "joint a3 = 2.5 is beyond its
// limits [-2.39, 2.39]"), or the empty string when it is valid. Checks the joint limits, then
// self-collision, then the clearance. Throws Error(kInvalidArgument) for a q of the wrong size or
// not finite, or a clearance that is not >= 0.
std::string ApproachStateProblem(const robot::CollisionScene& scene, robot::CollisionWorkspace& ws,
                                 const Eigen::VectorXd& q, double clearance);

// Throws Error(kInvalidArgument) for q vectors of the wrong size or not finite, a clearance or
// resolution that is not a finite number > 0 (or a resolution below 1e-12 of the joint space's
// extent), or budgets < 0. An invalid start or goal, or no path within the budget, is not an
// error: ok = false and the message says which ("home: ...", "goal: ...", "no path found within
// N planner iterations ...").
ApproachResult PlanApproach(const robot::CollisionScene& scene, const ApproachRequest& request);

}  // namespace cfverify::plan
