#include "cfverify/control/params.h"

#include <algorithm>
#include <cmath>
#include <string_view>

#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"

namespace cfverify::control {

namespace {

[[noreturn]] void Reject(std::string_view field, std::string_view expected, double got) {
  throw Error(ErrorCode::kInvalidArgument,
              StrCat("ControllerParams.", field, ": expected ", expected, ", got ", got));
}

// A 0 field takes `scaled`; anything else must be finite and > 0.
void Scaled(double& value, std::string_view field, double scaled) {
  if (value == 0.0) value = scaled;
  if (!std::isfinite(value) || value <= 0.0) Reject(field, "a finite value > 0", value);
}

void Positive(double value, std::string_view field) {
  if (!std::isfinite(value) || value <= 0.0) Reject(field, "a finite value > 0", value);
}

void AtLeast(int value, std::string_view field, int least) {
  if (value < least) Reject(field, StrCat("an integer >= ", least), value);
}

}  // namespace

ControllerParams ResolveParams(const ControllerParams& in, const ParamScales& scales) {
  ControllerParams p = in;
  Positive(scales.default_tolerance, "contact_tolerance (default from the parts)");
  Positive(scales.size_a, "radius_of_gyration (size of A)");

  Scaled(p.contact_tolerance, "contact_tolerance", scales.default_tolerance);
  const double tol = p.contact_tolerance;
  Scaled(p.influence_distance, "influence_distance", 10.0 * tol);
  if (p.influence_distance <= tol) {
    Reject("influence_distance", StrCat("a value > contact_tolerance (", tol, ")"),
           p.influence_distance);
  }
  Scaled(p.relaxation_rest_length, "relaxation_rest_length", 5.0 * tol);
  Scaled(p.break_distance, "break_distance", 2.5 * tol);
  if (p.break_distance <= tol || p.break_distance >= p.relaxation_rest_length) {
    Reject("break_distance",
           StrCat("a value between contact_tolerance (", tol, ") and relaxation_rest_length (",
                  p.relaxation_rest_length, ")"),
           p.break_distance);
  }
  Scaled(p.goal_tolerance, "goal_tolerance", 0.5 * tol);
  Scaled(p.radius_of_gyration, "radius_of_gyration", 0.5 * scales.size_a);

  if (!(p.max_step_fraction > 0.0 && p.max_step_fraction < 1.0)) {
    Reject("max_step_fraction", "a value in (0, 1)", p.max_step_fraction);
  }
  Positive(p.time_step, "time_step");
  Positive(p.goal_force, "goal_force");
  const double f = p.goal_force, h = p.time_step, rg = p.radius_of_gyration;
  const double s = p.max_step_fraction * tol;
  Scaled(p.linear_damping, "linear_damping", f * h / s);
  Scaled(p.angular_damping, "angular_damping", p.linear_damping * rg * rg);
  Scaled(p.mass, "mass", 5.0 * h * p.linear_damping);

  Scaled(p.constraining_stiffness, "constraining_stiffness", 100.0 * f / tol);
  Scaled(p.relaxation_stiffness, "relaxation_stiffness", 0.2 * f / tol);
  Scaled(p.unintended_stiffness, "unintended_stiffness", 2.0 * f / p.influence_distance);
  Scaled(p.goal_stiffness, "goal_stiffness", 0.1 * f / tol);

  // Robot quantities: a free A has no arm; 1 m keeps the formulas defined.
  const double arm = scales.default_arm_length > 0.0 ? scales.default_arm_length : 1.0;
  Scaled(p.arm_length, "arm_length", arm);
  Positive(p.joint_limit_margin, "joint_limit_margin");
  Scaled(p.joint_limit_stiffness, "joint_limit_stiffness",
         2.0 * f * p.arm_length / p.joint_limit_margin);
  Scaled(p.joint_goal_stiffness, "joint_goal_stiffness",
         0.4 * f * p.arm_length * p.arm_length / tol);
  Positive(p.dls_threshold, "dls_threshold");
  if (!std::isfinite(p.dls_max_damping) || p.dls_max_damping < 0.0) {
    Reject("dls_max_damping", "a finite value >= 0", p.dls_max_damping);
  }
  if (!std::isfinite(p.null_space_gain) || p.null_space_gain < 0.0) {
    Reject("null_space_gain", "a finite value >= 0", p.null_space_gain);
  }
  Scaled(p.null_space_margin, "null_space_margin", 3.0 * p.joint_limit_margin);
  if (!std::isfinite(p.singular_value_min) || p.singular_value_min < 0.0) {
    Reject("singular_value_min", "a finite value >= 0", p.singular_value_min);
  }

  AtLeast(p.unintended_refresh_steps, "unintended_refresh_steps", 1);
  AtLeast(p.stall_window_steps, "stall_window_steps", 2);
  if (!(p.stall_fraction > 0.0 && p.stall_fraction < 1.0)) {
    Reject("stall_fraction", "a value in (0, 1)", p.stall_fraction);
  }
  AtLeast(p.max_escape_attempts, "max_escape_attempts", 0);
  AtLeast(p.escape_release_steps, "escape_release_steps", 0);
  Scaled(p.escape_force, "escape_force", 2.0 * f);
  Scaled(p.escape_min_distance, "escape_min_distance", 0.1 * scales.size_a);
  Scaled(p.escape_max_distance, "escape_max_distance", 1.0 * scales.size_a);
  if (p.escape_max_distance < p.escape_min_distance) {
    Reject("escape_max_distance",
           StrCat("a value >= escape_min_distance (", p.escape_min_distance, ")"),
           p.escape_max_distance);
  }
  AtLeast(p.max_steps, "max_steps", 1);
  AtLeast(p.max_relaxation_steps, "max_relaxation_steps", 1);
  Scaled(p.max_long_step, "max_long_step", std::max(s, 0.01 * scales.size_a));
  if (p.max_long_step < s) {
    Reject("max_long_step", StrCat("a value >= max_step_fraction * contact_tolerance (", s, ")"),
           p.max_long_step);
  }
  return p;
}

nlohmann::json ParamsToJson(const ControllerParams& p) {
  return {
      {"contact_tolerance", p.contact_tolerance},
      {"influence_distance", p.influence_distance},
      {"relaxation_rest_length", p.relaxation_rest_length},
      {"break_distance", p.break_distance},
      {"goal_tolerance", p.goal_tolerance},
      {"radius_of_gyration", p.radius_of_gyration},
      {"max_step_fraction", p.max_step_fraction},
      {"time_step", p.time_step},
      {"goal_force", p.goal_force},
      {"linear_damping", p.linear_damping},
      {"angular_damping", p.angular_damping},
      {"mass", p.mass},
      {"constraining_stiffness", p.constraining_stiffness},
      {"relaxation_stiffness", p.relaxation_stiffness},
      {"unintended_stiffness", p.unintended_stiffness},
      {"goal_stiffness", p.goal_stiffness},
      {"arm_length", p.arm_length},
      {"joint_limit_margin", p.joint_limit_margin},
      {"joint_limit_stiffness", p.joint_limit_stiffness},
      {"joint_goal_stiffness", p.joint_goal_stiffness},
      {"dls_threshold", p.dls_threshold},
      {"dls_max_damping", p.dls_max_damping},
      {"null_space_gain", p.null_space_gain},
      {"null_space_margin", p.null_space_margin},
      {"singular_value_min", p.singular_value_min},
      {"check_link_collisions", p.check_link_collisions},
      {"unintended_refresh_steps", p.unintended_refresh_steps},
      {"stall_window_steps", p.stall_window_steps},
      {"stall_fraction", p.stall_fraction},
      {"max_escape_attempts", p.max_escape_attempts},
      {"escape_release_steps", p.escape_release_steps},
      {"escape_force", p.escape_force},
      {"escape_min_distance", p.escape_min_distance},
      {"escape_max_distance", p.escape_max_distance},
      {"max_steps", p.max_steps},
      {"max_relaxation_steps", p.max_relaxation_steps},
      {"relaxation_avoids_unintended", p.relaxation_avoids_unintended},
      {"relaxation_second_try", p.relaxation_second_try},
      {"adaptive_steps", p.adaptive_steps},
      {"max_long_step", p.max_long_step},
  };
}

}  // namespace cfverify::control
