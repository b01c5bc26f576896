#pragma once

// Parameters of the virtual compliant controller (docs/control.md, "Parameters").
//
// A plain struct: every field has a name, a unit and a documented default. Fields whose default
// depends on the parts' size are 0 here, meaning "scaled to the parts"; ResolveParams (called by
// the ControllerModel constructors) replaces each 0 by its formula and validates everything, so
// `ControllerModel::params()` always holds the values actually used. Override any field by
// setting it before building the model.
//
// Symbols used in the formulas: tol = contact_tolerance, L = the size of A (its bounding-box
// diagonal), rg = radius_of_gyration, f = goal_force, h = time_step, s = the largest step of a
// point of A (max_step_fraction * tol), l_arm = arm_length.

#include <nlohmann/json_fwd.hpp>

namespace cfverify::control {

struct ControllerParams {
  // ---- Distances (m) ----
  // Two elements closer than this are in contact: the CF, penetration and unwanted contacts
  // are judged with it. Default: contact::DefaultTolerance(A, B), 1e-4 x the smaller part's
  // bounding-box diagonal (10 um for a 10 cm part).
  double contact_tolerance = 0.0;
  // ECs closer than this get springs; the rest length of unintended springs ("high").
  // Default 10 tol.
  double influence_distance = 0.0;
  // Rest length of relaxation springs ("medium"). Default 5 tol.
  double relaxation_rest_length = 0.0;
  // A relaxation EC counts as broken once its elements are farther apart than this; the
  // instantaneous relaxation ends when every one is broken and the CF is the target.
  // Default 2.5 tol.
  double break_distance = 0.0;
  // A goal is reached when every goal point of A is this close to its target. Default 0.5 tol.
  double goal_tolerance = 0.0;
  // Radius of gyration of A about its reference point (the centre of its bounding box); sets the
  // rotational inertia and damping. Default L / 2.
  double radius_of_gyration = 0.0;

  // ---- Step size ----
  // No point of A moves more than max_step_fraction * tol per step (unitless, in (0, 1)).
  double max_step_fraction = 0.25;
  // Time step of the integration (s). Only ratios of times matter: the damping defaults are
  // scaled with it.
  double time_step = 1e-3;

  // ---- Forces and rigid-body dynamics of A: sum w = M tdot + D t ----
  // The largest total goal force (N); the force unit of every default below.
  double goal_force = 1.0;
  // Viscous damping of the reference point's velocity (N s/m). Default f h / s: the saturated
  // goal force moves A at exactly the largest step.
  double linear_damping = 0.0;
  // Viscous damping of the angular velocity (N m s/rad). Default linear_damping rg^2.
  double angular_damping = 0.0;
  // Mass of A (kg); its rotational inertia is mass rg^2 about every axis. Default
  // 5 h linear_damping: a velocity decays over about 5 steps (overdamped).
  double mass = 0.0;

  // ---- Spring stiffnesses (the paper's Table I), N/m ----
  // Constraining ECs: "high", rest length 0, pulling and pushing. Default 100 f / tol: the
  // largest goal force deflects one constraining EC by 1 % of the tolerance.
  double constraining_stiffness = 0.0;
  // Relaxation ECs: "medium", rest length relaxation_rest_length, pushing only. Default
  // 0.2 f / tol: each pushes with f when its elements touch.
  double relaxation_stiffness = 0.0;
  // Unintended ECs: "medium", rest length influence_distance, pushing only. Default
  // 2 f / influence_distance: the largest goal force stops A halfway through the influence zone.
  double unintended_stiffness = 0.0;
  // Goal ECs and goal points: "low", rest length 0, a 3-D point-to-point spring each. Default
  // 0.1 f / tol (four points saturate the goal force 2.5 tol from the goal).
  double goal_stiffness = 0.0;

  // ---- Held A (ignored for a free A) ----
  // Lever that turns joint-space quantities into Cartesian ones (m): the scaled Jacobian
  // divides its linear rows by it, and the joint stiffness defaults use it. Default: the
  // largest linear Jacobian column of A's reference frame at q = 0 (the longest lever of a
  // joint axis about A; 1.445 m for the Kuka 361 holding A 0.2 m beyond the flange).
  double arm_length = 0.0;
  // Torsion springs push a joint away from a limit closer than this (rad; m for prismatic).
  double joint_limit_margin = 0.1;
  // Joint-limit torsion springs (N m/rad; N/m for prismatic), rest at the margin. Default
  // 2 f l_arm / margin: at the limit the spring holds twice the largest goal force at the arm's
  // lever, so goal attractors stop short of limits while relaxation springs can push through.
  double joint_limit_stiffness = 0.0;
  // Goal torsion springs toward the goal joint values (N m/rad). Default 0.4 f l_arm^2 / tol
  // (about the Cartesian stiffness of four goal points).
  double joint_goal_stiffness = 0.0;
  // Damped least squares: below this smallest singular value of the scaled Jacobian the
  // damping factor grows from 0 to dls_max_damping (unitless).
  double dls_threshold = 0.05;
  double dls_max_damping = 0.05;
  // Redundancy (chains of more than 6 joints; docs/control.md, "Null space"): each step adds a
  // joint motion in the null space of the Jacobian that moves joints within null_space_margin
  // of a limit away from it, without moving A (to first order). The joint step before the
  // projection is null_space_gain * ControllerModel::max_null_step() times how deep the joint
  // is in the margin (0 at its edge, 1 at the limit); after it, at most max_null_step() in all.
  // Unitless, >= 0; 0 turns the null-space motion off (it is not a scaled field).
  double null_space_gain = 4.0;
  // Where the null-space motion acts (rad; m for prismatic). Default 3 joint_limit_margin: it
  // moves a joint back before the joint-limit torsion spring is reached.
  double null_space_margin = 0.0;
  // A motion fails with kSingularity when the smallest singular value of the scaled Jacobian
  // drops below this (unitless).
  double singular_value_min = 1e-3;
  // Check the robot's links (and A against them) for collisions every step.
  bool check_link_collisions = true;

  // ---- Motions ----
  // The unintended ECs come from a contact query at influence_distance + skin, refreshed every
  // this many steps (skin = steps * s, so nothing can come within the influence distance
  // unseen between refreshes); in between their distances are tracked (docs/control.md).
  int unintended_refresh_steps = 8;
  // Local minimum: A is stalled when, over this many steps, no point of A moved more than
  // stall_fraction * stall_window_steps * s.
  int stall_window_steps = 100;
  double stall_fraction = 0.05;
  // Escapes from a local minimum (paper, section VI): goal attractor off for
  // escape_release_steps, then a random force of magnitude escape_force for a random number of
  // steps (enough to travel between escape_min_distance and escape_max_distance at the largest
  // step), then the attractor on again. 0 attempts disables escapes.
  int max_escape_attempts = 20;
  int escape_release_steps = 20;
  double escape_force = 0.0;         // N. Default 2 f.
  double escape_min_distance = 0.0;  // m. Default 0.1 L.
  double escape_max_distance = 0.0;  // m. Default 1.0 L.
  // Step budgets: of any compliant motion, and of the instantaneous relaxation.
  int max_steps = 200000;
  int max_relaxation_steps = 5000;
  // The paper's instantaneous relaxation keeps and breaks ECs and nothing else: by default it
  // has no unintended springs, so an obstacle in its way makes an unwanted contact (failure)
  // instead of deflecting it.
  bool relaxation_avoids_unintended = false;
  // When the instantaneous relaxation without them stops in an unwanted contact, phase 2 is
  // tried once more from the same state with the unintended springs, as the graph's generation
  // relaxes (docs/control.md). false: the paper's relaxation alone decides.
  bool relaxation_second_try = true;

  // ---- Adaptive steps (docs/control.md, "Adaptive steps") ----
  // Far from any unwanted contact, steps longer than s: the neighbour list's refresh measures
  // how far the nearest element pair outside the allowed PCs' closures is, and the steps until
  // the next refresh are as long as keeps every such pair out of the influence distance, up to
  // max_long_step. Near one (within influence_distance + unintended_refresh_steps * s), in an
  // instantaneous relaxation, during an escape and (held A) near a singularity, steps stay
  // at most s. Off by default: the paper's fixed step.
  bool adaptive_steps = false;
  // The longest step of a point of A (m). Default 0.01 L.
  double max_long_step = 0.0;
};

// What the scaled defaults are computed from.
struct ParamScales {
  double default_tolerance = 0.0;   // m: contact::DefaultTolerance(A, B)
  double size_a = 0.0;              // m: A's bounding-box diagonal
  double default_arm_length = 0.0;  // m: 0 for a free A
};

// Replaces every 0 "scaled" field by its default and checks every field. Throws
// Error(kInvalidArgument) naming the field, e.g. "ControllerParams.influence_distance: expected
// a value > contact_tolerance (1e-05), got 5e-06".
ControllerParams ResolveParams(const ControllerParams& params, const ParamScales& scales);

// Every field by name (for reports and docs).
nlohmann::json ParamsToJson(const ControllerParams& params);

}  // namespace cfverify::control
