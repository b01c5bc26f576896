#include "cfverify/control/relaxation.h"

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/contact/contact_json.h"
#include "cfverify/contact/neighbours.h"
#include "cfverify/robot/ik.h"

namespace cfverify::control {

using contact::ContactFormation;
using contact::ContactOptions;
using contact::ElementaryContact;
using contact::PrincipalContact;
using Eigen::VectorXd;

void CheckLessConstrainedNeighbour(const ControllerModel& m, const ContactFormation& from,
                                   const ContactFormation& to) {
  const std::string why = contact::WhyNotLessConstrainedNeighbour(m.a(), m.b(), from, to);
  if (!why.empty()) {
    throw Error(ErrorCode::kInvalidArgument, StrCat("relaxation: expected CF_j ", to.ToString(),
                                                    " to be a less constrained neighbour of CF_i ",
                                                    from.ToString(), ", but ", why));
  }
}

namespace {

RelaxationResult& Fail(RelaxationResult& r, int phase, MotionStatus status, std::string message) {
  r.status = status;
  r.failed_phase = phase;
  r.message = std::move(message);
  return r;
}

// Why the start (state, with ws.contacts its contact query) cannot begin the relaxation: beyond
// the joint limits, in collision, or not CF_i-compliant; nothing when it can.
std::optional<std::string> WhyInvalidStart(const ControllerModel& m, ControllerWorkspace& ws,
                                           const MotionState& state, const ContactFormation& from) {
  if (m.held()) {
    if (!m.held()->robot().IsWithinLimits(state.q)) {
      return "the start joint vector is beyond the joint limits";
    }
    if (m.params().check_link_collisions) {
      if (auto hit = robot::FindFirstCollision(m.held()->scene(), *ws.collision_ws, state.q)) {
        return StrCat("the start collides: '", hit->first_name, "' with '", hit->second_name, "'");
      }
    }
  }
  if (ws.contacts.penetrating || !(ws.contacts.cf == from)) {
    return StrCat("the start is not CF_i-compliant: expected ", from.ToString(), ", found ",
                  ws.contacts.cf.ToString(), ws.contacts.penetrating ? " (penetrating)" : "");
  }
  return std::nullopt;
}

// Phase 1: a CF_i-compliant motion to a relaxation configuration holding CF_j's ECs (the goal
// configuration's ECs, `goal_ecs` and their keys).
MotionTask Phase1Task(const RelaxationRequest& req, const std::vector<GoalPoint>& goal_ecs,
                      const std::vector<EcKey>& goal_keys) {
  MotionTask t1;
  t1.phase = 1;
  t1.constraining = req.from;
  t1.goal_points = goal_ecs;
  t1.end = RelaxationConfigurationReached{goal_keys, req.from};
  t1.max_steps = req.max_steps;
  return t1;
}

// Phase 2: the instantaneous relaxation from X_WA. Every EC there outside the closure of CF_j's
// PCs is broken; the others are kept by CF_j's constraining springs.
MotionTask Phase2Task(const ControllerModel& m, const RelaxationRequest& req, const Pose& X_WA) {
  const ControllerParams& P = m.params();
  MotionTask t2;
  t2.phase = 2;
  t2.constraining = req.to;
  t2.allowed = req.from;
  t2.avoid_unintended = P.relaxation_avoids_unintended;
  t2.end = CfReached{req.to};
  t2.max_steps = P.max_relaxation_steps;
  t2.escapes = false;
  const contact::ContactResult here = contact::DetectContacts(
      m.a(), m.b(), X_WA, m.X_WB(), ContactOptions{P.contact_tolerance, false});
  for (const ElementaryContact& ec : here.ecs) {
    if (!contact::PairInClosure(m.a(), m.b(), ec.a, ec.b, req.to)) {
      t2.relaxation.push_back(TrackedEc::From(ec, X_WA, m.X_WB()));
    }
  }
  return t2;
}

// Phase 3: a CF_j-compliant motion to C_j (X_goal; q_goal for a held A).
MotionTask Phase3Task(const ControllerModel& m, const RelaxationRequest& req, const Pose& X_goal,
                      const VectorXd& q_goal, const std::vector<GoalPoint>& goal_ecs) {
  MotionTask t3;
  t3.phase = 3;
  t3.constraining = req.to;
  t3.end = GoalReached{req.to};
  t3.max_steps = req.max_steps;
  if (m.held()) {
    t3.goal_points = PoseGoalPoints(m, X_goal);
    t3.goal_point_springs = false;  // the joint attractors pull; the points test the end
    t3.q_goal = q_goal;
  } else {
    t3.goal_points = goal_ecs;
    for (const GoalPoint& g : PoseGoalPoints(m, X_goal)) t3.goal_points.push_back(g);
  }
  return t3;
}

}  // namespace

RelaxationResult RunRelaxation(const ControllerModel& m, ControllerWorkspace& ws,
                               const RelaxationRequest& req, std::mt19937_64& rng) {
  CheckLessConstrainedNeighbour(m, req.from, req.to);
  const ControllerParams& P = m.params();
  RelaxationResult res;
  MotionState state;
  std::optional<Pose> X_goal = req.X_WA_goal;

  // The start C_i.
  if (m.held()) {
    m.held()->robot().CheckJointVector(req.q_start, "RelaxationRequest.q_start");
    state.q = req.q_start;
    state.X_WA = m.held()->PoseOfA(*ws.robot_ws, state.q);
  } else {
    state.X_WA = req.X_WA_start;
  }
  res.X_WA_final = state.X_WA;
  res.q_final = state.q;
  auto finish = [&](RelaxationResult& r) -> RelaxationResult& {
    r.X_WA_final = state.X_WA;
    r.q_final = state.q;
    r.final_cf = ws.contacts.cf;
    return r;
  };
  ws.contacts = contact::DetectContacts(m.a(), m.b(), state.X_WA, m.X_WB(),
                                        ContactOptions{P.contact_tolerance, false});
  if (std::optional<std::string> why = WhyInvalidStart(m, ws, state, req.from)) {
    return finish(Fail(res, 0, MotionStatus::kInvalidStart, std::move(*why)));
  }

  // The goal C_j.
  VectorXd q_goal;
  if (m.held()) {
    if (req.q_goal.size() != 0) {
      m.held()->robot().CheckJointVector(req.q_goal, "RelaxationRequest.q_goal");
      q_goal = req.q_goal;
      X_goal = m.held()->PoseOfA(*ws.robot_ws, q_goal);
    } else if (X_goal) {
      std::mt19937_64 ik_rng(0);  // the closed form ignores it; keeps `rng` for the motion
      const robot::IkResult ik = robot::SolveIkForFrame(m.held()->robot(), *ws.robot_ws, *X_goal,
                                                        m.held()->X_tip_A(), ik_rng);
      if (ik.solutions.empty()) {
        return finish(Fail(res, 0, MotionStatus::kGoalUnreachable,
                           StrCat("no inverse kinematics solution for the goal pose ",
                                  FormatPose(*X_goal), ": ", robot::IkStatusName(ik.status))));
      }
      q_goal = ik.solutions[robot::NearestSolution(ik.solutions, state.q)];
    }
    res.q_goal = q_goal;
  }
  contact::ContactResult at_goal;
  std::vector<GoalPoint> goal_ecs;
  std::vector<EcKey> goal_keys;
  if (X_goal) {
    at_goal = contact::DetectContacts(m.a(), m.b(), *X_goal, m.X_WB(),
                                      ContactOptions{P.contact_tolerance, false});
    if (at_goal.penetrating || !(at_goal.cf == req.to)) {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat("relaxation: expected a CF_j-compliant goal configuration ",
                         req.to.ToString(), ", found ", at_goal.cf.ToString(),
                         at_goal.penetrating ? " (penetrating)" : "", " at ", FormatPose(*X_goal)));
    }
    const Pose X_AW = X_goal->inverse(), X_BW = m.X_WB().inverse();
    for (const ElementaryContact& ec : at_goal.ecs) {
      goal_ecs.push_back({X_AW * ec.p_A_W, X_BW * ec.p_B_W});
      goal_keys.push_back({ec.type, ec.a, ec.b});
    }
  }

  auto run = [&](const MotionTask& task, int phase) -> bool {
    state.twist.setZero();
    const MotionResult r = RunMotion(m, ws, task, state, rng, &res.trajectory);
    res.steps[phase - 1] = r.steps;
    res.escapes += r.escapes;
    if (!r.ok()) {
      Fail(res, phase, r.status, StrCat("phase ", phase, ": ", r.message));
      return false;
    }
    return true;
  };

  // Phase 2 from where A is. The paper's instantaneous relaxation has no unintended springs
  // (relaxation_avoids_unintended), so an element a few tolerances away that its turn brings
  // down makes an unwanted contact; the graph's generation relaxes with them. When that is what
  // stops it, phase 2 is tried again from the same state with them (docs/control.md), and when
  // that fails as well, the first failure stands, the second's message with it.
  auto run_phase2 = [&]() -> bool {
    const MotionState from = state;
    const RelaxationResult before = res;
    MotionTask t2 = Phase2Task(m, req, state.X_WA);
    if (run(t2, 2)) {
      res.phase2_unintended_springs = t2.avoid_unintended;
      return true;
    }
    if (res.status != MotionStatus::kUnwantedContact || t2.avoid_unintended ||
        !m.params().relaxation_second_try) {
      return false;
    }
    RelaxationResult plain = res;
    const MotionState plain_end = state;
    const contact::ContactResult plain_contacts = ws.contacts;  // finish() reads its CF
    state = from;
    res = before;
    t2.avoid_unintended = true;
    if (run(t2, 2)) {
      res.phase2_unintended_springs = true;
      return true;
    }
    plain.message = StrCat(plain.message, "; with unintended springs, ", res.message);
    res = std::move(plain);
    state = plain_end;
    ws.contacts = plain_contacts;
    return false;
  };

  // The three phases (paper, section V); phases 1 and 3 need the goal configuration. Phase 1
  // only seeks a configuration of CF_i from which the instantaneous relaxation reaches CF_j;
  // when it fails, phase 2 is tried from the start, which is one of CF_i too (docs/control.md),
  // and phase 1's failure stands if that fails as well.
  const MotionState start = state;
  const RelaxationResult before_phases = res;  // no step, no trajectory yet
  if (X_goal && !run(Phase1Task(req, goal_ecs, goal_keys), 1)) {
    RelaxationResult phase1_failure = finish(res);
    state = start;  // its CF is CF_i (WhyInvalidStart); phase 2 queries its contacts again
    res = before_phases;
    res.trajectory.push_back({1, state.X_WA, state.q, req.from});
    if (!run_phase2()) {
      // Phase 1's failure is the answer; what stopped phase 2 from the start goes with it.
      phase1_failure.message =
          StrCat(phase1_failure.message, "; from the start instead, ", res.message);
      return phase1_failure;
    }
  } else if (!run_phase2()) {
    return finish(res);
  }
  if (X_goal && req.end == RelaxationEnd::kAtGoal) {
    run(Phase3Task(m, req, *X_goal, q_goal, goal_ecs), 3);  // a failure is recorded in res
  }
  return finish(res);
}

nlohmann::json TrajectoryToJson(const std::vector<TrajectoryPoint>& trajectory) {
  nlohmann::json points = nlohmann::json::array();
  for (const TrajectoryPoint& p : trajectory) {
    nlohmann::json j = {{"phase", p.phase}, {"pose", PoseToJson(p.X_WA)}, {"cf", p.cf.ToString()}};
    if (p.q.size() != 0) j["q"] = std::vector<double>(p.q.data(), p.q.data() + p.q.size());
    points.push_back(std::move(j));
  }
  return points;
}

nlohmann::json RelaxationResultToJson(const RelaxationResult& r, bool with_trajectory) {
  nlohmann::json j = {
      {"status", MotionStatusName(r.status)},
      {"ok", r.ok()},
      {"failed_phase", r.failed_phase},
      {"message", r.message},
      {"steps", r.steps},
      {"escapes", r.escapes},
      {"phase2_unintended_springs", r.phase2_unintended_springs},
  };
  nlohmann::json fin = {{"pose", PoseToJson(r.X_WA_final)},
                        {"cf", contact::ContactFormationToJson(r.final_cf)}};
  if (r.q_final.size() != 0) {
    fin["q"] = std::vector<double>(r.q_final.data(), r.q_final.data() + r.q_final.size());
  }
  j["final"] = std::move(fin);
  if (with_trajectory) j["trajectory"] = TrajectoryToJson(r.trajectory);
  return j;
}

}  // namespace cfverify::control
