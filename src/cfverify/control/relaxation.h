#pragma once

// Compliant relaxation motions CF_i -> CF_j (paper, section V; docs/control.md,
// "Relaxation"): three motions of the virtual compliant controller, for a free or a held A:
//   1. a CF_i-compliant motion from C_i to a relaxation configuration C_i^r that holds every EC
//      CF_j needs (the ECs of CF_j at C_j, pulled together by goal springs);
//   2. the instantaneous relaxation: keep the ECs of C_i^r that CF_j needs (constraining),
//      push apart the others (relaxation) until the CF is CF_j and each is beyond the break
//      distance;
//   3. a CF_j-compliant motion to C_j: joint attractors toward C_j's joint values for the held
//      A; for the free A goal springs at C_j's ECs plus the corners of A at C_j (the ECs alone
//      leave free the degrees of freedom CF_j allows).
// Without a goal configuration phases 1 and 3 are skipped: the start must already hold the ECs
// CF_j needs, and the motion ends at the first CF_j-compliant configuration found.

#include <array>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "cfverify/common/pose.h"
#include "cfverify/contact/contact_types.h"
#include "cfverify/control/controller.h"

namespace cfverify::control {

// Where the relaxation ends (docs/control.md, "Relaxation").
enum class RelaxationEnd : std::uint8_t {
  kAtGoal,  // the paper's three phases: phase 3 takes A to C_j (the goal configuration)
  kInCfj,   // phases 1 and 2 only: ends at the first CF_j-compliant configuration whose
            // relaxation ECs are past the break distance (C_j only guides phase 1)
};

struct RelaxationRequest {
  contact::ContactFormation from;      // CF_i
  contact::ContactFormation to;        // CF_j, a less constrained neighbour of CF_i
  Pose X_WA_start = Pose::Identity();  // free A: C_i
  Eigen::VectorXd q_start;             // held A: C_i (joint vector)
  // C_j. Free A: the pose. Held A: solved by inverse kinematics (the solution nearest q_start)
  // unless q_goal is given.
  std::optional<Pose> X_WA_goal;
  Eigen::VectorXd q_goal;  // held A: C_j as a joint vector (takes precedence)
  RelaxationEnd end = RelaxationEnd::kAtGoal;
  int max_steps = 0;  // step budget of phases 1 and 3 each (0: params().max_steps)
};

struct RelaxationResult {
  MotionStatus status = MotionStatus::kSuccess;
  int failed_phase = 0;  // 1, 2 or 3; 0 when it failed before moving (start, goal)
  std::string message;
  // Every evaluated state, phase by phase: the phase, the pose of A, the joint vector (held A)
  // and the CF detected there. A phase's first state is its predecessor's last one.
  std::vector<TrajectoryPoint> trajectory;
  std::array<int, 3> steps{};  // steps of each phase
  int escapes = 0;             // escape attempts, all phases
  // Phase 2 succeeded with unintended springs: its second try, after the paper's instantaneous
  // relaxation (without them) stopped in an unwanted contact, or every try when the parameters
  // ask for them (relaxation_avoids_unintended).
  bool phase2_unintended_springs = false;
  Pose X_WA_final = Pose::Identity();
  Eigen::VectorXd q_final;  // held A
  Eigen::VectorXd q_goal;   // held A: the goal joint vector used in phase 3
  contact::ContactFormation final_cf;
  bool ok() const { return status == MotionStatus::kSuccess; }
};

// Throws Error(kInvalidArgument) unless every PC of `to` is a PC of `from` or one of them with
// an element replaced by one of its boundary elements (docs/design.md, section 2), and to != from.
void CheckLessConstrainedNeighbour(const ControllerModel& model,
                                   const contact::ContactFormation& from,
                                   const contact::ContactFormation& to);

// Runs the three phases. Fails (never throws) with kInvalidStart when the start is not
// CF_i-compliant (CF, penetration; held A: limits, link collisions), kGoalUnreachable when the
// held A's goal pose has no IK solution within the limits, or the first failure of a phase.
// Throws Error(kInvalidArgument) for a request that does not fit the model (no q_start for a
// held A, a goal configuration that is not CF_j-compliant, CF_j not a neighbour of CF_i).
// Randomness (escapes) comes from `rng` only.
RelaxationResult RunRelaxation(const ControllerModel& model, ControllerWorkspace& ws,
                               const RelaxationRequest& request, std::mt19937_64& rng);

// {"phase", "pose", "q" (held A), "cf"} per point.
nlohmann::json TrajectoryToJson(const std::vector<TrajectoryPoint>& trajectory);
// {"status", "ok", "failed_phase", "message", "steps", "escapes", "phase2_unintended_springs",
//  "final": {pose, q, cf}, "trajectory" (when asked)}.
nlohmann::json RelaxationResultToJson(const RelaxationResult& result, bool with_trajectory);

}  // namespace cfverify::control
