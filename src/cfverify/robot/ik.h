#pragma once

// Inverse kinematics returning every solution within the joint limits (closed form), or a
// documented subset of them (numerical, sampled).
//
// Closed form (RobotModel::ik_kind() == kClosedForm), two families detected from the chain's
// geometry at load time (ClosedFormFamily): 6R chains whose axes 2 and 3 are parallel, axis 1
// not parallel to them, and axes 4, 5, 6 meet in a point (kSphericalWrist: KR16-2, Kuka 361,
// most six-axis industrial arms); 6R chains whose axes 2, 3, 4 are parallel, axes 1 and 5 not
// parallel to them, and axes 5 and 6 meet (kParallelMiddleAxes: UR3/5/10/16 and e-series).
// Joint zero offsets, axis signs and every link offset are part of the measured geometry. Up
// to 2 x 2 x 2 = 8 branches, each refined by Newton steps if needed and verified by forward
// kinematics, then every copy q_i + 2 pi k of a revolute joint that fits its limits
// (continuous joints: the value in [-pi, pi)). IkResult::complete is true.
//
// Sampled redundancy (7 revolute joints, IkKind::kRedundant): the solutions of a pose form
// curves in joint space. Curves are found by fixing IkOptions::redundancy_joint at
// redundancy_samples values over its range and solving the other six from random seeds, then
// traced by continuation with points at most redundancy_max_gap apart. The result is a finite
// subset, IkResult::complete = false; docs/robot.md gives how close it comes to an arbitrary
// solution (on the Panda: within 0.05 rad for 99 % of random poses).
//
// Numerical (any other chain, or on request): KDL's ChainIkSolverPos_LMA with unit weights and
// a tight tolerance, from the given seeds and then random seeds drawn in the limits from the
// caller's generator, each result refined by Newton steps with an exact rotation error,
// verified by forward kinematics, mapped into the limits and deduplicated. It finds the
// solutions its restarts happen to converge to, not necessarily all of them.
//
// Every returned solution satisfies |p_fk - p_goal| <= position_tolerance and
// angle(R_fk^T R_goal) <= orientation_tolerance, and lies within the URDF limits. A pose at a
// singularity of the closed form on any branch (wrist centre on axis 1, shoulder roots merging,
// arm stretched or folded, wrist axes 4 and 6 aligned: infinitely many solutions) or out of
// reach gives an empty list and says why (IkOptions::keep_regular_branches_at_singularity
// relaxes the first); never a wrong solution. docs/robot.md has the derivations, the
// conventions and the measured success rates.

#include <random>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "cfverify/common/pose.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/robot/robot_model.h"

namespace cfverify::robot {

enum class IkMethod {
  kAuto,        // the closed form when the chain admits it, the sampled set for a 7-joint chain
                // (IkKind::kRedundant), else numerical
  kClosedForm,  // throws Error(kInvalidArgument) when the chain does not admit it
  kNumerical,   // KDL LMA from seeded restarts, for any chain
  kSampledRedundancy,  // 7 revolute joints only (else Error(kInvalidArgument)): one joint swept
                       // over its range at redundancy_samples values, the other six solved
};

// "auto", "closed_form", "numerical", "sampled_redundancy".
std::string_view IkMethodName(IkMethod method);

struct IkOptions {
  IkMethod method = IkMethod::kAuto;
  // Verification: a candidate is kept only if its forward kinematics is this close to the goal.
  double position_tolerance = 1e-9;     // m
  double orientation_tolerance = 1e-9;  // rad
  // Newton steps (6 x 6 solve, exact pose error) applied to a candidate that misses the
  // tolerances, before it is verified again and dropped if it still misses.
  int refine_iterations = 4;
  // Closed form: a pose closer than this to a singular set gives kSingular (unitless: sines of
  // the wrist angle, relative distances to the shoulder axis and to the elbow's reach limits).
  double singularity_tolerance = 1e-10;
  // Closed form: when the goal is singular for some branches only (e.g. the wrist aligned on
  // one elbow branch while the other elbow branch is regular), false (the default) returns an
  // empty list with kSingular; true returns the finite solutions of the regular branches.
  bool keep_regular_branches_at_singularity = false;
  // Two solutions whose joint values all differ by less than this are reported once (rad, m).
  double duplicate_tolerance = 1e-7;
  // Report every q_i + 2 pi k of revolute joints that fits the limits (false: only the copy
  // nearest the middle of each joint's range).
  bool include_turn_copies = true;
  // Numerical: seeds tried first (each must have num_joints() values), then `restarts` random
  // seeds drawn uniformly in the limits (continuous joints: [-pi, pi)).
  std::vector<Eigen::VectorXd> seeds;
  int restarts = 24;
  // Numerical: stop after this many distinct solutions (0: run every restart).
  int max_solutions = 0;
  // KDL LMA parameters: iteration cap, and tolerance on the norm of the (unit-weighted) pose
  // error. KDL's rotation error is rounded to zero below ~5e-7 rad, so the Newton refinement
  // above finishes the job.
  int lma_max_iterations = 500;
  double lma_eps = 1e-12;
  // Sampled redundancy (7 joints; ik.cc, SolveSampledRedundancy): solutions are found by fixing
  // joint `redundancy_joint` (index from 0; -1: RedundantIkInfo::default_sampled_joint, the
  // last joint) at `redundancy_samples` values evenly spaced over its limits, ends included
  // (continuous joints: over [-pi, pi)), and solving the other six from `redundancy_restarts`
  // random seeds each (damped Newton, `redundancy_restart_iterations` steps). Each solution
  // not already covered starts a curve of solutions (the self-motion), traced through joint
  // space in both directions with points at most `redundancy_max_gap` apart in every joint
  // (rad); a step that fails is halved at most `redundancy_max_halvings` times; a curve stops
  // after `redundancy_max_trace_steps` steps each way unless it closes first. Every traced
  // point within the limits is returned. Cost grows with samples x restarts (discovery) and
  // with the curves' length / max_gap (tracing).
  int redundancy_joint = -1;
  int redundancy_samples = 48;
  int redundancy_restarts = 3;
  int redundancy_restart_iterations = 60;
  double redundancy_max_gap = 0.08;
  int redundancy_max_halvings = 4;
  int redundancy_max_trace_steps = 4000;
};

enum class IkStatus {
  kSolved,         // at least one solution
  kUnreachable,    // no real solution of the closed form (position or orientation out of reach)
  kSingular,       // the goal is at a singularity of the closed form
  kOutsideLimits,  // solutions exist, none within the joint limits
  kNotFound,       // numerical or sampled: no restart converged to a verified solution
};
std::string_view IkStatusName(IkStatus status);  // "solved", "unreachable", ...

struct IkResult {
  std::vector<Eigen::VectorXd> solutions;  // each within limits, verified, distinct
  IkStatus status = IkStatus::kNotFound;
  IkMethod method = IkMethod::kClosedForm;  // the method that ran (never kAuto)
  // Branches (closed form), restarts (numerical), or Newton solves (sampled: discovery seeds
  // and continuation steps) tried.
  int candidates = 0;
  int rejected = 0;              // candidates that failed the verification after refinement
  bool singular_branch = false;  // closed form: some branch was at a singularity
  // True only for the closed form: the list holds every solution within the limits. Numerical
  // and sampled results hold the solutions found, not necessarily all (a 7-joint chain has
  // infinitely many).
  bool complete = false;
  // kSampledRedundancy: the joint swept and the number of its values tried (0 otherwise).
  int sampled_joint = -1;
  int redundancy_samples = 0;
};

// All solutions for the tip pose X_base_tip_goal. `rng` seeds the numerical restarts (unused by
// the closed form; pass a seeded std::mt19937_64 for reproducible results). Throws
// Error(kInvalidArgument) on a non-finite goal, a seed of the wrong size or kClosedForm on a
// chain that does not admit it. Cost: closed form a few us (UR with every 2 pi copy: ~15 us,
// mostly building the 256-entry list); numerical about (seeds + restarts) x 100 us; sampled
// set (Panda, defaults) about 20 ms.
IkResult SolveIk(const RobotModel& model, RobotWorkspace& ws, const Pose& X_base_tip_goal,
                 std::mt19937_64& rng, const IkOptions& options = {});

// Same for the goal of a frame F rigidly attached to the tip (the held A: X_tip_F = X_tip_A):
// solves for X_base_tip = X_base_F_goal * X_tip_F^-1.
IkResult SolveIkForFrame(const RobotModel& model, RobotWorkspace& ws, const Pose& X_base_F_goal,
                         const Pose& X_tip_F, std::mt19937_64& rng, const IkOptions& options = {});

// The solution nearest `q_ref` (Euclidean norm of the difference), or -1 for an empty list.
int NearestSolution(const std::vector<Eigen::VectorXd>& solutions, const Eigen::VectorXd& q_ref);

}  // namespace cfverify::robot
