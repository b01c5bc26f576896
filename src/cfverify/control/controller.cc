// The virtual compliant controller (docs/control.md). Each step:
//   1. checks the state: joint limits, singularity and link collisions (held A), then one
//      contact query at the contact tolerance: penetration, unwanted and lost contacts;
//   2. tests the task's end condition;
//   3. builds the springs: constraining ECs from that query, tracked relaxation ECs, unintended
//      ECs from a neighbour list refreshed every few steps (a query at the influence distance
//      plus a skin), goal points; and for a held A torsion springs at joints near their limits
//      and toward goal joint values, mapped to a wrench on A through the damped pseudo-inverse;
//   4. integrates sum w = M tdot + D t with the linearly implicit Euler scheme
//          (M + h D + h^2 K) t+ = M t + h w,
//      K the springs' stiffness matrix (backward Euler on the linearised springs: stable for
//      any stiffness and step);
//   5. limits the step so that no point of A moves more than max_step, and moves A: on SE(3)
//      (free), or through joint velocities qdot = J+ t and forward kinematics (held).
#include "cfverify/control/controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Eigenvalues>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/common/random.h"

namespace cfverify::control {

using contact::ContactFormation;
using contact::ContactOptions;
using contact::ElementaryContact;
using contact::ElementRef;
using contact::PrincipalContact;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

// The contact check of a step. A moves at most a few max_step (micrometres) a step, so the
// query reuses its candidate pairs (docs/contacts.md, "Candidate reuse") within a skin of two
// tolerances (at least eight steps of max_step on one broad phase), with the answers of a
// fresh query.
ContactOptions StepCheckOptions(const ControllerParams& P) {
  ContactOptions options{P.contact_tolerance, false};
  options.reuse_skin = 2.0 * P.contact_tolerance;
  return options;
}

}  // namespace

std::string_view MotionStatusName(MotionStatus status) {
  switch (status) {
    case MotionStatus::kSuccess:
      return "success";
    case MotionStatus::kPenetration:
      return "penetration";
    case MotionStatus::kLinkCollision:
      return "link_collision";
    case MotionStatus::kJointLimit:
      return "joint_limit";
    case MotionStatus::kSingularity:
      return "singularity";
    case MotionStatus::kUnwantedContact:
      return "unwanted_contact";
    case MotionStatus::kLostContact:
      return "lost_contact";
    case MotionStatus::kLocalMinimum:
      return "local_minimum";
    case MotionStatus::kStepBudget:
      return "step_budget";
    case MotionStatus::kGoalUnreachable:
      return "goal_unreachable";
    case MotionStatus::kInvalidStart:
      return "invalid_start";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// Model

robot::CollisionScene MakeHeldScene(const robot::RobotModel& robot,
                                    const contact::ContactGeometry& a,
                                    const contact::ContactGeometry& b, const Pose& X_tip_A,
                                    const Pose& X_WB,
                                    std::vector<robot::EnvironmentObject> others) {
  robot::CollisionSceneSpec spec;
  spec.environment.push_back({"B", robot::ObjectShape::Mesh(b.poly().mesh()), X_WB});
  robot::HeldObject held;
  for (auto& o : others) {
    held.check_against.push_back(o.name);  // A must not hit the surroundings either
    spec.environment.push_back(std::move(o));
  }
  held.name = "A";
  held.shape = robot::ObjectShape::Mesh(a.poly().mesh());
  held.X_tip_A = X_tip_A;
  spec.held = std::move(held);
  return robot::CollisionScene(robot, spec);
}

HeldPart::HeldPart(HeldSetup setup, const Eigen::Vector3d& p_AC)
    : setup_(std::move(setup)), X_tip_C_(setup_.X_tip_A * Eigen::Translation3d(p_AC)) {}

Pose HeldPart::PoseOfA(robot::RobotWorkspace& ws, const VectorXd& q) const {
  return robot::ForwardKinematics(robot(), ws, q, X_tip_A());
}

double HeldPart::LongestLever() const {
  const robot::RobotModel& r = robot();
  robot::RobotWorkspace ws(r);
  VectorXd q = VectorXd::Zero(r.num_joints());
  for (int i = 0; i < r.num_joints(); ++i) {
    q[i] = std::clamp(0.0, r.lower_limits()[i], r.upper_limits()[i]);
  }
  robot::Jacobian6Xd J(6, r.num_joints());
  robot::ComputeJacobian(r, ws, q, X_tip_C_, &J);
  double lever = 0.0;
  for (int i = 0; i < r.num_joints(); ++i) lever = std::max(lever, J.col(i).head<3>().norm());
  return lever;
}

ControllerModel::ControllerModel(std::shared_ptr<const contact::ContactGeometry> a,
                                 std::shared_ptr<const contact::ContactGeometry> b,
                                 const Pose& X_WB, const ControllerParams& params)
    : a_(std::move(a)), b_(std::move(b)), X_WB_(X_WB) {
  InitGeometry();
  Init(params);
}

ControllerModel::ControllerModel(std::shared_ptr<const contact::ContactGeometry> a,
                                 std::shared_ptr<const contact::ContactGeometry> b,
                                 const Pose& X_WB, HeldSetup held, const ControllerParams& params)
    : a_(std::move(a)), b_(std::move(b)), X_WB_(X_WB) {
  InitGeometry();
  held_ = std::make_shared<const HeldPart>(std::move(held), p_AC_);
  Init(params);
}

ControllerModel ControllerModel::WithParams(const ControllerParams& params) const {
  ControllerModel copy = *this;
  copy.Init(params);
  return copy;
}

// A's reference point, radius and pose-goal anchors.
void ControllerModel::InitGeometry() {
  if (!a_ || !b_) throw Error(ErrorCode::kInvalidArgument, "ControllerModel: A and B are needed");
  max_radius_ = 0.0;
  const auto& box = a_->poly().bounds_P();
  p_AC_ = box.center();
  for (int i = 0; i < 8; ++i) {
    anchors_A_[i] = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i));
  }
  for (const auto& v : a_->poly().vertices()) {
    max_radius_ = std::max(max_radius_, (v.p_P - p_AC_).norm());
  }
}

// The parameters, resolved against the parts' scales (and the arm's lever for a held A).
void ControllerModel::Init(const ControllerParams& params) {
  ParamScales scales;
  scales.default_tolerance = contact::DefaultTolerance(*a_, *b_);
  scales.size_a = a_->poly().size();
  if (held_) scales.default_arm_length = held_->LongestLever();
  params_ = ResolveParams(params, scales);
  max_step_ = params_.max_step_fraction * params_.contact_tolerance;
  max_long_turn_ = std::max(max_step_, std::sqrt(0.2 * params_.contact_tolerance * max_radius_));
  max_null_step_ = 0.0;
  if (held_ && held_->robot().num_joints() > 6) {
    const double n = held_->robot().num_joints();
    max_null_step_ = std::min(
        kMaxJointStep, std::sqrt(0.2 * max_step_ / (n * (params_.arm_length + max_radius_))));
  }
  roles_ = MakeRoleTable(params_);
}

// ---------------------------------------------------------------------------------------------
// Tracked ECs

TrackedEc TrackedEc::From(const ElementaryContact& ec, const Pose& X_WA, const Pose& X_WB) {
  TrackedEc t;
  t.type = ec.type;
  t.a = ec.a;
  t.b = ec.b;
  t.p_A = X_WA.inverse() * ec.p_A_W;
  t.p_B = X_WB.inverse() * ec.p_B_W;
  // A face-vertex normal is A's face normal: it turns with A. The others belong to B (a face,
  // or the edges' common normal, taken as fixed in B).
  t.normal_in_a = ec.type == contact::EcType::kFaceVertex && !ec.degenerate;
  t.nhat = (t.normal_in_a ? X_WA.linear() : X_WB.linear()).transpose() * ec.nhat_BA_W;
  return t;
}

void TrackedEc::Evaluate(const Pose& X_WA, const Pose& X_WB, Vector3d* p_A_W, Vector3d* p_B_W,
                         Vector3d* nhat_W, double* distance) const {
  *nhat_W = (normal_in_a ? X_WA.linear() : X_WB.linear()) * nhat;
  *p_A_W = X_WA * p_A;
  *p_B_W = X_WB * p_B;
  *distance = (*p_A_W - *p_B_W).dot(*nhat_W);
  // B's vertex on A's face: the force acts where the vertex meets A's (moving) face plane.
  if (type == contact::EcType::kFaceVertex) *p_A_W = *p_B_W + *distance * *nhat_W;
}

// ---------------------------------------------------------------------------------------------
// Workspace

ControllerWorkspace::ControllerWorkspace(const ControllerModel& m) : model(&m) {
  // Sized from the parts' element counts (n), the queries of a motion stay within these
  // buffers (cfverify_control_noalloc_test).
  const size_t n = m.a().num_elements() + m.b().num_elements();
  contact_ws.Reserve(m.a(), m.b());
  springs.reserve(256 + 2 * n);
  unintended.reserve(256 + 2 * n);
  contacts.ecs.reserve(64 + 2 * n);
  contacts.cf.pcs.reserve(64 + n);
  near.ecs.reserve(64 + 2 * n);
  near.cf.pcs.reserve(64 + n);
  if (m.held()) {
    const int joints = m.held()->robot().num_joints();
    robot_ws = std::make_unique<robot::RobotWorkspace>(m.held()->robot());
    collision_ws = std::make_unique<robot::CollisionWorkspace>(m.held()->scene());
    J.resize(6, joints);
    Js.resize(6, joints);
    q_J.resize(joints);
    tau.resize(joints);
    k_tau.resize(joints);
    qdot.resize(joints);
    limit_rest_lo.setConstant(joints, m.params().joint_limit_margin);
    limit_rest_hi.setConstant(joints, m.params().joint_limit_margin);
    dq_null.setZero(joints);
  }
}

namespace {

bool Allowed(const ControllerModel& m, const MotionTask& task, ElementRef a, ElementRef b) {
  return contact::PairInClosure(m.a(), m.b(), a, b, task.constraining) ||
         contact::PairInClosure(m.a(), m.b(), a, b, task.allowed);
}

double MaxGoalDistance(const ControllerModel& m, const MotionTask& task, const Pose& X_WA) {
  double d = 0.0;
  for (const GoalPoint& g : task.goal_points) {
    d = std::max(d, (X_WA * g.p_A - m.X_WB() * g.p_B).norm());
  }
  return d;
}

// The instantaneous relaxation's distance to its end: how far its least separated relaxation
// EC still is from break_distance (0 when every one is broken), and that EC.
struct RelaxationGap {
  double gap = 0.0;
  const TrackedEc* least = nullptr;
  double distance = 0.0;  // the least separated EC's distance
};
RelaxationGap RelaxationGapAt(const ControllerModel& m, const MotionTask& task, const Pose& X_WA) {
  RelaxationGap g;
  Vector3d pa, pb, n;
  double x;
  for (const TrackedEc& t : task.relaxation) {
    t.Evaluate(X_WA, m.X_WB(), &pa, &pb, &n, &x);
    if (g.least == nullptr || x < g.distance) g.least = &t, g.distance = x;
  }
  if (g.least != nullptr) g.gap = std::max(0.0, m.params().break_distance - g.distance);
  return g;
}

}  // namespace

bool HoldsRequiredEcs(const contact::ContactResult& contacts,
                      const RelaxationConfigurationReached& end) {
  if (end.cf && !(contacts.cf == *end.cf)) return false;
  for (const EcKey& key : end.required_ecs) {
    bool found = false;
    for (const ElementaryContact& ec : contacts.ecs) {
      if (ec.type == key.type && ec.a == key.a && ec.b == key.b) {
        found = true;
        break;
      }
    }
    if (!found) return false;
  }
  return true;
}

namespace {

bool EndReached(const ControllerModel& m, const ControllerWorkspace& ws, const MotionTask& task,
                const Pose& X_WA) {
  const auto& P = m.params();
  if (const auto* goal = std::get_if<GoalReached>(&task.end)) {
    if (goal->cf && !(ws.contacts.cf == *goal->cf)) return false;
    return MaxGoalDistance(m, task, X_WA) <= P.goal_tolerance;
  }
  if (const auto* relaxation = std::get_if<RelaxationConfigurationReached>(&task.end)) {
    // Here, or where the attractor comes to rest (RunMotion's stall test).
    return HoldsRequiredEcs(ws.contacts, *relaxation) &&
           MaxGoalDistance(m, task, X_WA) <= P.goal_tolerance;
  }
  const CfReached& reached = std::get<CfReached>(task.end);
  if (!(ws.contacts.cf == reached.cf)) return false;
  Vector3d pa, pb, n;
  double x;
  for (const TrackedEc& t : task.relaxation) {
    t.Evaluate(X_WA, m.X_WB(), &pa, &pb, &n, &x);
    if (x < P.break_distance) return false;
  }
  return true;
}

// J (and X_WC) at q, computed once per joint vector.
void EnsureJacobian(const ControllerModel& m, ControllerWorkspace& ws, const VectorXd& q) {
  if (ws.J_valid && ws.q_J == q) return;
  ws.X_WC_J = robot::ForwardKinematicsAndJacobian(m.held()->robot(), *ws.robot_ws, q,
                                                  m.held()->X_tip_C(), &ws.J);
  ws.q_J = q;
  ws.J_valid = true;
}

// The neighbour list: one query lists the ECs outside the closure of the allowed PCs within
// its reach, influence_distance + N * max_step (N = unintended_refresh_steps), so that none of
// the others can come within the influence distance in the next N steps of at most max_step.
// With adaptive steps (probe_long) the reach is at least influence_distance + 2 * probe, and
// the refresh also sets the step limit: with d the distance of the nearest listed EC (the reach
// when there is none), A may travel d - influence_distance before the next refresh, so that no
// EC outside the allowed closures, listed or not, comes within the influence distance; each
// step is at most half of that and at most the probe. Below max_step the fixed step takes over
// (the listed ECs are then tracked as always). The next probe doubles the step limit, or falls
// back to max_step when an EC was within the fixed step's reach.
void RefreshUnintended(const ControllerModel& m, ControllerWorkspace& ws, const MotionTask& task,
                       const Pose& X_WA, bool probe_long) {
  const auto& P = m.params();
  const double s0 = m.max_step();
  const double short_reach = P.influence_distance + P.unintended_refresh_steps * s0;
  const double probe = std::max(s0, ws.probe_step);
  const double reach =
      probe_long ? std::max(short_reach, P.influence_distance + 2.0 * probe) : short_reach;
  // The refreshes come every unintended_refresh_steps steps of at most the probe: a skin of
  // the reach lets a few of them share one broad phase.
  ContactOptions options{reach, false};
  options.reuse_skin = reach;
  contact::DetectContacts(m.a(), m.b(), X_WA, m.X_WB(), options, ws.contact_ws, ws.near);
  ws.unintended.clear();
  double nearest = reach;
  for (const ElementaryContact& ec : ws.near.ecs) {
    if (Allowed(m, task, ec.a, ec.b)) continue;
    ws.unintended.push_back(TrackedEc::From(ec, X_WA, m.X_WB()));
    nearest = std::min(nearest, ec.distance);
  }
  ws.steps_since_refresh = 0;
  ws.travelled = 0.0;
  ws.step_limit = s0;
  if (!probe_long) return;
  ws.travel_budget = nearest - P.influence_distance;
  const double step = std::min(probe, 0.5 * ws.travel_budget);
  if (step > s0) ws.step_limit = step;
  ws.probe_step = nearest < short_reach ? s0 : std::min(P.max_long_step, 2.0 * ws.step_limit);
}

// Whether this step may be longer than max_step: adaptive steps on, no relaxation ECs to break
// (the instantaneous relaxation ends at break_distance), no escape under way, and for now a
// free A only (a held A's links would need their own clearance).
bool LongStepAllowed(const ControllerModel& m, const ControllerWorkspace& ws,
                     const MotionTask& task, const StepCommand& command) {
  return m.params().adaptive_steps && !m.held() && ws.short_steps_left == 0 &&
         task.relaxation.empty() && command.attractor_on && command.random_force_W.isZero();
}

StepOutcome Fail(StepOutcome out, MotionStatus reason) {
  out.status = StepStatus::kFailed;
  out.reason = reason;
  return out;
}

}  // namespace

double ScaledJacobianSigmaMin(const robot::Jacobian6Xd& J, double arm_length,
                              robot::Jacobian6Xd* Js, Matrix6d* JsJst) {
  *Js = J;
  Js->topRows<3>() *= 1.0 / arm_length;
  *JsJst = Js->lazyProduct(Js->transpose());
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(*JsJst, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, eigen.eigenvalues()[0]));
}

void BeginMotion(const ControllerModel& m, ControllerWorkspace& ws, const MotionTask& task,
                 MotionState& state) {
  if (ws.model != &m) {
    throw Error(ErrorCode::kInvalidArgument,
                "ControllerWorkspace: built for another ControllerModel");
  }
  if (m.held()) {
    m.held()->robot().CheckJointVector(state.q, "MotionState.q");
    if (task.q_goal.size() != 0)
      m.held()->robot().CheckJointVector(task.q_goal, "MotionTask.q_goal");
    state.X_WA = m.held()->PoseOfA(*ws.robot_ws, state.q);
  } else if (task.q_goal.size() != 0 || state.q.size() != 0) {
    throw Error(ErrorCode::kInvalidArgument,
                "MotionTask.q_goal / MotionState.q: expected none for a free A");
  }
  if (std::holds_alternative<GoalReached>(task.end) && task.goal_points.empty()) {
    throw Error(ErrorCode::kInvalidArgument,
                "MotionTask: expected goal points for the end condition GoalReached");
  }
  if (!state.twist.allFinite()) {
    throw Error(ErrorCode::kInvalidArgument, "MotionState.twist: expected finite values");
  }
  ws.J_valid = false;
  // Warm-up queries size the contact buffers; the first step refreshes the neighbour list.
  const auto& P = m.params();
  contact::DetectContacts(m.a(), m.b(), state.X_WA, m.X_WB(), StepCheckOptions(P), ws.contact_ws,
                          ws.contacts);
  ws.probe_step = m.max_step();
  ws.short_steps_left = 0;
  RefreshUnintended(m, ws, task, state.X_WA, /*probe_long=*/false);
  ws.steps_since_refresh = P.unintended_refresh_steps;
  if (ws.springs.capacity() <
      64 + 2 * ws.near.ecs.size() + task.goal_points.size() + task.relaxation.size()) {
    ws.springs.reserve(64 + 4 * ws.near.ecs.size() + task.goal_points.size() +
                       task.relaxation.size());
  }
  if (m.held()) {
    // A joint-limit spring guards the limit beyond where the motion starts and where it is
    // asked to go: it never pushes a joint away from either (a state near a limit is left
    // by whatever motion its task needs), and it resists any approach nearer than both.
    const auto& robot = m.held()->robot();
    for (int i = 0; i < robot.num_joints(); ++i) {
      double lo = std::min(P.joint_limit_margin, state.q[i] - robot.lower_limits()[i]);
      double hi = std::min(P.joint_limit_margin, robot.upper_limits()[i] - state.q[i]);
      if (task.q_goal.size() != 0) {
        lo = std::min(lo, task.q_goal[i] - robot.lower_limits()[i]);
        hi = std::min(hi, robot.upper_limits()[i] - task.q_goal[i]);
      }
      ws.limit_rest_lo[i] = lo;
      ws.limit_rest_hi[i] = hi;
    }
    EnsureJacobian(m, ws, state.q);
    if (P.check_link_collisions)
      robot::FindFirstCollision(m.held()->scene(), *ws.collision_ws, state.q);
  }
}

namespace {

// Kinematic terms of a held A at q: J (cached), the scaled Jacobian Js = S J with
// S = diag(I3 / arm_length, I3), its smallest singular value, and the damped inverse
// Minv = (Js Js^T + lambda^2 I)^-1 of damped least squares.
void RobotTerms(const ControllerModel& m, ControllerWorkspace& ws, const VectorXd& q,
                double* sigma_min, Matrix6d* Minv) {
  const ControllerParams& P = m.params();
  EnsureJacobian(m, ws, q);
  Matrix6d JJt;
  *sigma_min = ScaledJacobianSigmaMin(ws.J, P.arm_length, &ws.Js, &JJt);
  // lambda grows from 0 at dls_threshold to dls_max_damping at a singular value of 0.
  double lambda2 = 0.0;
  if (*sigma_min < P.dls_threshold) {
    const double r = *sigma_min / P.dls_threshold;
    lambda2 = (1.0 - r * r) * P.dls_max_damping * P.dls_max_damping;
  }
  JJt.diagonal().array() += lambda2;
  ws.dls.compute(JJt);
  *Minv = ws.dls.solve(Matrix6d::Identity());
}

// The null-space joint step (NullSpaceStep, controller.h) with the damped inverse Minv of
// RobotTerms at q. Projecting with the pseudo-inverse the primary task uses keeps the two
// consistent: undamped, J+ J is the orthogonal projector onto J's row space and J dq = 0;
// damped, N = I - Js^T Minv Js is still symmetric with eigenvalues lambda^2 / (sigma^2 +
// lambda^2) in (0, 1], so dq is still a descent direction of the cost, and the leak into A's
// twist, S J dq = lambda^2 Minv Js dq0, is part of the realised twist the step limit bounds.
bool NullSpaceMotion(const ControllerModel& m, ControllerWorkspace& ws, const VectorXd& q,
                     const Matrix6d& Minv, VectorXd* dq) {
  const ControllerParams& P = m.params();
  const int n = m.held()->robot().num_joints();
  dq->setZero(n);
  if (n <= 6 || P.null_space_gain == 0.0) return false;
  const auto& lo = m.held()->robot().lower_limits();
  const auto& hi = m.held()->robot().upper_limits();
  const double margin = P.null_space_margin;
  const double step0 = P.null_space_gain * m.max_null_step();
  bool active = false;
  for (int i = 0; i < n; ++i) {
    const double d_lo = q[i] - lo[i], d_hi = hi[i] - q[i];
    double c = 0.0;
    if (d_lo < margin) c += (margin - d_lo) / margin;
    if (d_hi < margin) c -= (margin - d_hi) / margin;
    if (c != 0.0) {
      (*dq)[i] = step0 * c;
      active = true;
    }
  }
  if (!active) return false;
  // N dq0 = dq0 - Js^T Minv Js dq0 (J+ J = Js^T Minv S J = Js^T Minv Js).
  const Vector6d y = Minv * (ws.Js * *dq);
  dq->noalias() -= ws.Js.transpose() * y;
  const double norm = dq->norm();
  if (norm > m.max_null_step()) *dq *= m.max_null_step() / norm;
  return true;
}

// The torsion springs at the joints of a held A: away from near limits (into w, K) and, when
// the attractor is on, toward the task's goal joint values (into w_goal, K_goal). A joint torque
// vector tau acts on A as the wrench J+^T tau = S Minv Js tau, and joint stiffnesses K_q as
// J+^T K_q J+ = S Minv (Js K_q Js^T) Minv S. Returns whether a joint-limit spring acted.
bool AddJointSprings(const ControllerModel& m, ControllerWorkspace& ws, const MotionTask& task,
                     const MotionState& state, const Matrix6d& Minv, bool attract, Vector6d* w,
                     Matrix6d* K, Vector6d* w_goal, Matrix6d* K_goal) {
  const ControllerParams& P = m.params();
  bool limit_active = false;
  const int n = m.held()->robot().num_joints();
  const double inv_arm = 1.0 / P.arm_length;
  const VectorXd& q = state.q;
  const auto& lo = m.held()->robot().lower_limits();
  const auto& hi = m.held()->robot().upper_limits();
  ws.tau.setZero();
  ws.k_tau.setZero();
  // Each limit spring rests at limit_rest (the margin, or nearer: BeginMotion), stiffer in
  // proportion, so that its torque at the limit is always joint_limit_stiffness * margin.
  // (The margin's own stiffness is taken as it is: k * m / m need not round to k.)
  auto stiffness = [&P](double rest) {
    return rest < P.joint_limit_margin ? P.joint_limit_stiffness * P.joint_limit_margin / rest
                                       : P.joint_limit_stiffness;
  };
  for (int i = 0; i < n; ++i) {
    const double d_lo = q[i] - lo[i], d_hi = hi[i] - q[i];
    const double rest_lo = ws.limit_rest_lo[i], rest_hi = ws.limit_rest_hi[i];
    if (rest_lo > 0.0 && d_lo < rest_lo) {
      const double k = stiffness(rest_lo);
      ws.tau[i] += k * (rest_lo - d_lo);
      ws.k_tau[i] += k;
      limit_active = true;
    }
    if (rest_hi > 0.0 && d_hi < rest_hi) {
      const double k = stiffness(rest_hi);
      ws.tau[i] -= k * (rest_hi - d_hi);
      ws.k_tau[i] += k;
      limit_active = true;
    }
  }
  auto add_joint_springs = [&](Vector6d* wr, Matrix6d* Kr) {
    const Vector6d js_tau = ws.Js * ws.tau;
    Vector6d wq = Minv * js_tau;
    wq.head<3>() *= inv_arm;
    *wr += wq;
    Matrix6d B = Matrix6d::Zero();
    for (int i = 0; i < n; ++i) {
      if (ws.k_tau[i] != 0.0) {
        B.noalias() += ws.k_tau[i] * ws.Js.col(i) * ws.Js.col(i).transpose();
      }
    }
    Matrix6d Kq = Minv * B * Minv;
    Kq.topRows<3>() *= inv_arm;
    Kq.leftCols<3>() *= inv_arm;
    *Kr += Kq;
  };
  if (limit_active) add_joint_springs(w, K);
  if (attract && task.q_goal.size() == n) {
    ws.tau = P.joint_goal_stiffness * (task.q_goal - q);
    ws.k_tau.setConstant(P.joint_goal_stiffness);
    add_joint_springs(w_goal, K_goal);
  }
  return limit_active;
}

// Builds the springs of the state (ws.contacts must hold its contact query) and sums their
// wrench and stiffness into ws.wrench and ws.stiffness, with the joint torsion springs (held A)
// and the command's random force. Returns whether a joint-limit spring acted.
bool BuildWrench(const ControllerModel& m, ControllerWorkspace& ws, const MotionTask& task,
                 const StepCommand& command, const MotionState& state, const Matrix6d& Minv) {
  const ControllerParams& P = m.params();
  const Pose& X_WB = m.X_WB();
  const contact::ContactResult& cr = ws.contacts;
  const Vector3d p_WC = state.X_WA * m.p_AC();
  const auto& roles = m.roles();
  auto role = [&](SpringRole r) -> const RoleSpec& { return roles[static_cast<int>(r)]; };
  ws.springs.clear();
  for (const ElementaryContact& ec : cr.ecs) {
    if (contact::EcHolds(m.a(), m.b(), cr.cf, ec, task.constraining)) {
      ws.springs.push_back(MakeSpring(role(SpringRole::kConstraining), SpringRole::kConstraining,
                                      ec.p_A_W, ec.p_B_W, ec.nhat_BA_W));
    }
  }
  Vector3d pa, pb, nn;
  double x;
  for (const TrackedEc& t : task.relaxation) {
    t.Evaluate(state.X_WA, X_WB, &pa, &pb, &nn, &x);
    ws.springs.push_back(
        MakeSpring(role(SpringRole::kRelaxation), SpringRole::kRelaxation, pa, pb, nn));
  }
  // The neighbour list serves the unintended springs and the adaptive step limit.
  const bool long_step = LongStepAllowed(m, ws, task, command);
  if (task.avoid_unintended || long_step) {
    // Due every N steps, and after long steps as soon as the next one could use up the travel
    // budget of the last refresh.
    const bool due =
        ws.steps_since_refresh >= P.unintended_refresh_steps ||
        (ws.step_limit > m.max_step() && ws.travelled + ws.step_limit > ws.travel_budget);
    if (due) RefreshUnintended(m, ws, task, state.X_WA, long_step);
    ++ws.steps_since_refresh;
  }
  if (task.avoid_unintended) {
    for (const TrackedEc& t : ws.unintended) {
      t.Evaluate(state.X_WA, X_WB, &pa, &pb, &nn, &x);
      if (x < P.influence_distance) {
        ws.springs.push_back(
            MakeSpring(role(SpringRole::kUnintended), SpringRole::kUnintended, pa, pb, nn));
      }
    }
  }
  Vector6d w = Vector6d::Zero();
  Matrix6d K = Matrix6d::Zero();
  for (const Spring& s : ws.springs) AccumulateSpring(s, p_WC, &w, &K);

  // The goal attractor (goal points and goal joint springs), saturated as a whole at
  // goal_force (and goal_force * radius_of_gyration for its torque).
  Vector6d w_goal = Vector6d::Zero();
  Matrix6d K_goal = Matrix6d::Zero();
  const bool attract = command.attractor_on;
  if (attract && task.goal_point_springs) {
    for (const GoalPoint& g : task.goal_points) {
      ws.springs.push_back(MakeSpring(role(SpringRole::kGoal), SpringRole::kGoal,
                                      state.X_WA * g.p_A, X_WB * g.p_B, Vector3d::UnitZ()));
      AccumulateSpring(ws.springs.back(), p_WC, &w_goal, &K_goal);
    }
  }
  const bool limit_active =
      m.held() && AddJointSprings(m, ws, task, state, Minv, attract, &w, &K, &w_goal, &K_goal);
  const double f_goal = w_goal.head<3>().norm(), t_goal = w_goal.tail<3>().norm();
  double scale = 1.0;
  if (f_goal > P.goal_force) scale = P.goal_force / f_goal;
  if (t_goal * scale > P.goal_force * P.radius_of_gyration) {
    scale = P.goal_force * P.radius_of_gyration / t_goal;
  }
  w += scale * w_goal;
  K += scale * K_goal;
  w.head<3>() += command.random_force_W;
  ws.wrench = w;
  ws.stiffness = K;
  return limit_active;
}

}  // namespace

void EvaluateSprings(const ControllerModel& m, ControllerWorkspace& ws, const MotionTask& task,
                     const StepCommand& command, const MotionState& state) {
  double sigma_min = 0.0;
  Matrix6d Minv = Matrix6d::Zero();
  if (m.held()) RobotTerms(m, ws, state.q, &sigma_min, &Minv);
  contact::DetectContacts(m.a(), m.b(), state.X_WA, m.X_WB(), StepCheckOptions(m.params()),
                          ws.contact_ws, ws.contacts);
  BuildWrench(m, ws, task, command, state, Minv);
}

namespace {

// Step 1: the checks of the state, robot first (the contact query is the most expensive
// part): joint limits, singularity, link collisions, then penetration, unwanted and lost
// contacts. Fills out's details, ws.contacts and (held A) Minv; returns the failure, if any.
std::optional<MotionStatus> CheckState(const ControllerModel& m, ControllerWorkspace& ws,
                                       const MotionTask& task, const MotionState& state,
                                       StepOutcome& out, Matrix6d* Minv) {
  const ControllerParams& P = m.params();
  if (m.held()) {
    const VectorXd& q = state.q;
    const auto& lo = m.held()->robot().lower_limits();
    const auto& hi = m.held()->robot().upper_limits();
    for (int i = 0; i < m.held()->robot().num_joints(); ++i) {
      if (q[i] < lo[i] || q[i] > hi[i]) {
        out.joint = i;
        return MotionStatus::kJointLimit;
      }
    }
    RobotTerms(m, ws, q, &out.sigma_min, Minv);
    if (out.sigma_min < P.singular_value_min) return MotionStatus::kSingularity;
    if (P.check_link_collisions) {
      if (auto hit = robot::FindFirstCollision(m.held()->scene(), *ws.collision_ws, q)) {
        out.collision = *hit;
        return MotionStatus::kLinkCollision;
      }
    }
  }
  contact::DetectContacts(m.a(), m.b(), state.X_WA, m.X_WB(), StepCheckOptions(P), ws.contact_ws,
                          ws.contacts);
  const contact::ContactResult& cr = ws.contacts;
  if (cr.penetrating) {
    out.depth = cr.depth;
    return MotionStatus::kPenetration;
  }
  for (const PrincipalContact& pc : cr.cf.pcs) {
    if (!Allowed(m, task, pc.a, pc.b)) {
      out.pc = pc;
      return MotionStatus::kUnwantedContact;
    }
  }
  for (const PrincipalContact& pc : task.constraining.pcs) {
    bool kept = false;
    for (const ElementaryContact& ec : cr.ecs) {
      if (contact::PairInClosure(m.a(), m.b(), ec.a, ec.b, pc)) {
        kept = true;
        break;
      }
    }
    if (!kept) {
      out.pc = pc;
      return MotionStatus::kLostContact;
    }
  }

  return std::nullopt;
}

// Step 5: moves A by the twist t_next over the time step h, by at most `limit` for any of its
// points: |v_C| + |w| max_radius bounds the speed of every point of A. A long step (limit >
// max_step) also keeps its turn small enough that the springs' linearisation stays exact to a
// tenth of the tolerance: a point at radius r strays r (1 - cos a) <= r a^2 / 2 from the
// tangent the springs see, so r_max a <= sqrt(0.2 tol r_max). A held A moves through its joints.
void MoveA(const ControllerModel& m, ControllerWorkspace& ws, const Matrix6d& Minv, Vector6d t_next,
           double h, double limit, MotionState& state, StepOutcome& out) {
  const ControllerParams& P = m.params();
  auto largest_step = [&](const Vector6d& t) {
    return h * (t.head<3>().norm() + t.tail<3>().norm() * m.max_radius());
  };
  auto scale_for = [&](const Vector6d& t) {
    const double d = largest_step(t);
    double s = d > limit ? limit / d : 1.0;
    if (limit > m.max_step()) {
      const double turn = s * h * t.tail<3>().norm() * m.max_radius();
      if (turn > m.max_long_turn()) s *= m.max_long_turn() / turn;
    }
    return s;
  };
  if (m.held()) {
    // qdot = J+ t = Js^T Minv S t; the realised twist is J qdot.
    Vector6d st = t_next;
    st.head<3>() *= 1.0 / P.arm_length;
    const Vector6d y = Minv * st;
    ws.qdot.noalias() = ws.Js.transpose() * y;
    // A redundant arm adds a null-space motion away from its joint limits: (I - J+ J) qdot_0.
    // It is scaled with the rest of the step: the step limit bounds the realised twist,
    // including what damping lets leak from the null-space motion into A's motion.
    if (NullSpaceMotion(m, ws, state.q, Minv, &ws.dq_null)) ws.qdot += (1.0 / h) * ws.dq_null;
    const Vector6d t_real = ws.J * ws.qdot;
    const double s = scale_for(t_real);
    out.displacement = s * largest_step(t_real);
    state.q += (s * h) * ws.qdot;
    state.twist = s * t_real;
    EnsureJacobian(m, ws, state.q);
    state.X_WA = ws.X_WC_J * Eigen::Translation3d(-m.p_AC());
  } else {
    const double s = scale_for(t_next);
    out.displacement = s * largest_step(t_next);
    t_next *= s;
    state.twist = t_next;
    // SO(3) x R^3 with C as the reference point: C moves by h v, A turns by exp(h w) about C.
    const Vector3d p_WC = state.X_WA * m.p_AC();
    const Vector3d dtheta = h * t_next.tail<3>();
    const double angle = dtheta.norm();
    Eigen::Quaterniond R(state.X_WA.linear());
    if (angle > 0.0) R = Eigen::Quaterniond(Eigen::AngleAxisd(angle, dtheta / angle)) * R;
    R.normalize();
    state.X_WA.linear() = R.toRotationMatrix();
    state.X_WA.translation() = p_WC + h * t_next.head<3>() - state.X_WA.linear() * m.p_AC();
  }
}

}  // namespace

StepOutcome Step(const ControllerModel& m, ControllerWorkspace& ws, const MotionTask& task,
                 const StepCommand& command, MotionState& state) {
  const ControllerParams& P = m.params();
  StepOutcome out;
  Matrix6d Minv = Matrix6d::Zero();

  // 1. Checks of the state.
  if (const std::optional<MotionStatus> failure = CheckState(m, ws, task, state, out, &Minv)) {
    return Fail(out, *failure);
  }

  // 2. The end condition.
  if (EndReached(m, ws, task, state.X_WA)) {
    out.status = StepStatus::kDone;
    return out;
  }

  // 3. Springs, wrench and stiffness.
  out.limit_spring_active = BuildWrench(m, ws, task, command, state, Minv);

  // 4. Linearly implicit Euler: (M + h D + h^2 K) t+ = M t + h w. A long step (adaptive
  // steps) scales the time step with the step limit, so that the saturated goal force moves A
  // by that limit, as it moves A by max_step at the time step.
  const double limit =
      LongStepAllowed(m, ws, task, command) ? std::max(ws.step_limit, m.max_step()) : m.max_step();
  const double h = P.time_step * (limit / m.max_step());
  const double inertia = P.mass * P.radius_of_gyration * P.radius_of_gyration;
  Vector6d mdiag, ddiag;
  mdiag << P.mass, P.mass, P.mass, inertia, inertia, inertia;
  ddiag << P.linear_damping, P.linear_damping, P.linear_damping, P.angular_damping,
      P.angular_damping, P.angular_damping;
  Matrix6d A = h * h * ws.stiffness;
  A.diagonal() += mdiag + h * ddiag;
  ws.dynamics.compute(A);
  Vector6d t_next = ws.dynamics.solve(mdiag.cwiseProduct(state.twist) + h * ws.wrench);

  // 5. Move A.
  out.long_step = limit > m.max_step();
  MoveA(m, ws, Minv, t_next, h, limit, state, out);
  ws.travelled += out.displacement;
  if (ws.short_steps_left > 0) --ws.short_steps_left;
  return out;
}

bool NullSpaceStep(const ControllerModel& m, ControllerWorkspace& ws, const VectorXd& q,
                   VectorXd* dq) {
  if (!m.held()) throw Error(ErrorCode::kInvalidArgument, "NullSpaceStep: A is not held");
  m.held()->robot().CheckJointVector(q, "NullSpaceStep: q");
  double sigma_min = 0.0;
  Matrix6d Minv;
  RobotTerms(m, ws, q, &sigma_min, &Minv);
  return NullSpaceMotion(m, ws, q, Minv, dq);
}

// ---------------------------------------------------------------------------------------------
// Whole motions

namespace {

// A random direction orthogonal to the constraining springs' normals (so that the random force
// moves A along its CF instead of pressing into it); unconstrained when they span everything.
Vector3d RandomEscapeDirection(const ControllerWorkspace& ws, std::mt19937_64& rng) {
  Vector3d basis[3];
  int nb = 0;
  for (const Spring& s : ws.springs) {
    if (s.role != SpringRole::kConstraining || nb == 3) continue;
    Vector3d v = s.nhat_BA_W;
    for (int i = 0; i < nb; ++i) v -= v.dot(basis[i]) * basis[i];
    if (v.norm() > 1e-6) basis[nb++] = v.normalized();
  }
  Vector3d u = RandomUnitVector(rng);
  if (nb == 3) return u;
  for (int attempt = 0; attempt < 16; ++attempt) {
    Vector3d v = u;
    for (int i = 0; i < nb; ++i) v -= v.dot(basis[i]) * basis[i];
    if (v.norm() > 0.1) return v.normalized();
    u = RandomUnitVector(rng);
  }
  return u;
}

double MaxAnchorDisplacement(const ControllerModel& m, const Pose& X0, const Pose& X1) {
  double d = 0.0;
  for (const Vector3d& p : m.anchors_A()) d = std::max(d, (X1 * p - X0 * p).norm());
  return d;
}

std::string PcString(const PrincipalContact& pc) {
  ContactFormation cf;
  cf.pcs.push_back(pc);
  return cf.ToString();
}

std::string FailureMessage(const ControllerModel& m, const MotionTask& task,
                           const MotionState& state, const StepOutcome& o) {
  const auto& P = m.params();
  switch (o.reason) {
    case MotionStatus::kPenetration:
      return StrCat("A penetrates B by ", o.depth, " m (contact tolerance ", P.contact_tolerance,
                    " m)");
    case MotionStatus::kLinkCollision:
      return StrCat("link collision: '", o.collision.first_name, "' with '",
                    o.collision.second_name, "'");
    case MotionStatus::kJointLimit: {
      const auto& r = m.held()->robot();
      return StrCat("joint ", o.joint + 1, " (", r.joints()[o.joint].name, ") at ",
                    state.q[o.joint], " is beyond its limits [", r.lower_limits()[o.joint], ", ",
                    r.upper_limits()[o.joint], "]");
    }
    case MotionStatus::kSingularity:
      return StrCat("singular arm: smallest singular value of the scaled Jacobian ", o.sigma_min,
                    " < ", P.singular_value_min);
    case MotionStatus::kUnwantedContact: {
      ContactFormation allowed = task.constraining;
      for (const auto& pc : task.allowed.pcs) allowed.pcs.push_back(pc);
      allowed.Canonicalize();  // a PC both constraining and allowed once
      return StrCat("unwanted contact ", PcString(o.pc), " (allowed: the closure of ",
                    allowed.ToString(), ")");
    }
    case MotionStatus::kLostContact:
      return StrCat("lost the contact ", PcString(o.pc), " that the motion must keep");
    default:
      return std::string(MotionStatusName(o.reason));
  }
}

// Why a held A that came to rest against a joint-limit spring failed: the joint nearest its
// limit, where it is and how far from the limit.
std::string StalledAtJointLimit(const ControllerModel& m, const MotionState& state, int escapes) {
  int joint = 0;
  double nearest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < m.held()->robot().num_joints(); ++i) {
    const double d = std::min(state.q[i] - m.held()->robot().lower_limits()[i],
                              m.held()->robot().upper_limits()[i] - state.q[i]);
    if (d < nearest) nearest = d, joint = i;
  }
  return StrCat("stalled against the limit of joint ", joint + 1, " (",
                m.held()->robot().joints()[joint].name, ") at ", state.q[joint], ", ", nearest,
                " from its limit, after ", escapes, " escape attempts");
}

}  // namespace

MotionResult RunMotion(const ControllerModel& m, ControllerWorkspace& ws, const MotionTask& task,
                       MotionState& state, std::mt19937_64& rng,
                       std::vector<TrajectoryPoint>* trajectory) {
  const ControllerParams& P = m.params();
  BeginMotion(m, ws, task, state);
  const int max_steps = task.max_steps > 0 ? task.max_steps : P.max_steps;
  MotionResult result;
  enum class Escape { kNone, kRelease, kPush } escape = Escape::kNone;
  int escape_left = 0;
  StepCommand command;
  // Escape, second part: a random force in a random direction for a random distance.
  auto start_push = [&] {
    escape = Escape::kPush;
    command.random_force_W = P.escape_force * RandomEscapeDirection(ws, rng);
    const double distance =
        P.escape_min_distance + Uniform01(rng) * (P.escape_max_distance - P.escape_min_distance);
    escape_left = std::max(1, static_cast<int>(std::ceil(distance / m.max_step())));
  };
  Pose window_start = state.X_WA;
  int window_steps = 0;
  const double stall_distance = P.stall_fraction * P.stall_window_steps * m.max_step();

  auto finish = [&](MotionStatus status, std::string message) {
    result.status = status;
    result.message = std::move(message);
    result.final_cf = ws.contacts.cf;
    result.X_WA_passed = state.X_WA;
    result.X_WA_backed_off = state.X_WA;
    return result;
  };
  // The last passed states (a ring, newest at passed_next - 1), for X_WA_backed_off.
  std::array<Pose, MotionResult::kBackoffStates> passed;
  int passed_count = 0, passed_next = 0;
  auto backed_off = [&](const Pose& X_WA_last) {
    const double distance = MotionResult::kBackoffTolerances * P.contact_tolerance;
    Pose X = X_WA_last;
    for (int k = 1; k <= passed_count; ++k) {
      X = passed[(passed_next - k + MotionResult::kBackoffStates) % MotionResult::kBackoffStates];
      if (MaxAnchorDisplacement(m, X, X_WA_last) >= distance) break;
    }
    return X;
  };
  // The ends found after a step (step budget, rest): Step checked the state it started from,
  // not the one it moved A to, so the motion ends where it was last checked, where ws.contacts
  // and final_cf were measured.
  MotionState start_of_step = state;
  auto finish_at_last_check = [&](MotionStatus status, std::string message) {
    state = start_of_step;
    return finish(status, std::move(message));
  };

  // The state before the last step, how far that step moved A and whether it was long: a long
  // step (adaptive steps) whose end fails a check is undone, and the motion goes on from where
  // it started with fixed steps over at least the same distance, so that every failure is one
  // the fixed step meets too. Whether a step was long is what Step chose, not its displacement,
  // which may exceed max_step by a rounding error: a fixed step is never undone (undoing one
  // would repeat it, failing in the same place, until the motion counted as at rest).
  MotionState before = state;
  double last_step = 0.0;
  bool last_long = false;
  for (;;) {
    command.attractor_on = escape == Escape::kNone;
    if (escape != Escape::kPush) command.random_force_W.setZero();
    TrajectoryPoint point;
    if (trajectory) {
      point.phase = task.phase;
      point.X_WA = state.X_WA;
      point.q = state.q;
    }
    start_of_step = state;
    const StepOutcome o = Step(m, ws, task, command, state);
    if (o.status == StepStatus::kFailed && last_long) {
      state = before;
      ws.short_steps_left =
          P.unintended_refresh_steps + static_cast<int>(std::ceil(last_step / m.max_step()));
      ws.steps_since_refresh = P.unintended_refresh_steps;  // refresh where A is again
      last_step = 0.0;
      last_long = false;
      --result.steps;  // the undone step; the trajectory loses its start, recorded again
      if (trajectory && !trajectory->empty()) trajectory->pop_back();
      continue;
    }
    if (trajectory) {
      point.cf = ws.contacts.cf;
      trajectory->push_back(std::move(point));
    }
    if (o.status == StepStatus::kDone) return finish(MotionStatus::kSuccess, "");
    if (o.status == StepStatus::kFailed) {
      MotionResult failed = finish(o.reason, FailureMessage(m, task, state, o));
      failed.X_WA_passed = before.X_WA;  // checked by the step before this one
      failed.X_WA_backed_off = backed_off(before.X_WA);
      return failed;
    }
    passed[passed_next] = start_of_step.X_WA;
    passed_next = (passed_next + 1) % MotionResult::kBackoffStates;
    passed_count = std::min(passed_count + 1, MotionResult::kBackoffStates);
    before = start_of_step;
    last_step = o.displacement;
    last_long = o.long_step;
    ++result.steps;
    if (result.steps >= max_steps) {
      return finish_at_last_check(MotionStatus::kStepBudget,
                                  StrCat("step budget of ", max_steps, " steps used; the goal is ",
                                         MaxGoalDistance(m, task, start_of_step.X_WA), " m away"));
    }

    if (escape != Escape::kNone) {
      if (--escape_left > 0) continue;
      if (escape == Escape::kRelease) {
        start_push();  // then a random force for a random interval
        continue;
      }
      escape = Escape::kNone;  // attractor on again
      window_start = state.X_WA;
      window_steps = 0;
      continue;
    }

    if (++window_steps < P.stall_window_steps) continue;
    const double moved = MaxAnchorDisplacement(m, window_start, state.X_WA);
    const Pose window_from = window_start;
    window_start = state.X_WA;
    window_steps = 0;
    if (moved >= stall_distance) continue;
    // The instantaneous relaxation turns A about the ECs it keeps, so a relaxation EC near
    // them separates at a fraction of A's speed: it is moving on, not at rest, while its
    // separation, at this window's pace, reaches break_distance within the step budget.
    const bool relaxing = std::holds_alternative<CfReached>(task.end) && !task.relaxation.empty();
    if (relaxing) {
      const double gap_before = RelaxationGapAt(m, task, window_from).gap;
      const double gap = RelaxationGapAt(m, task, state.X_WA).gap;
      if (gap > 0.0 && gap_before > gap &&
          gap / (gap_before - gap) * P.stall_window_steps <= max_steps - result.steps) {
        continue;
      }
    }
    // At rest. A relaxation configuration may be a resting place short of the goal points
    // (the CF does not let them meet): it only needs CF_j's ECs.
    const auto* relaxation = std::get_if<RelaxationConfigurationReached>(&task.end);
    if (relaxation && escape == Escape::kNone && HoldsRequiredEcs(ws.contacts, *relaxation)) {
      return finish_at_last_check(MotionStatus::kSuccess, "");
    }
    // A local minimum: A stopped short of its goal.
    if (task.escapes && result.escapes < P.max_escape_attempts) {
      ++result.escapes;
      escape = Escape::kRelease;
      escape_left = P.escape_release_steps;
      if (escape_left == 0) start_push();
      continue;
    }
    if (o.limit_spring_active) {
      return finish_at_last_check(MotionStatus::kJointLimit,
                                  StalledAtJointLimit(m, start_of_step, result.escapes));
    }
    const std::string pace = StrCat("(moved ", moved, " m in ", P.stall_window_steps,
                                    " steps) after ", result.escapes, " escape attempts");
    if (const RelaxationGap at = RelaxationGapAt(m, task, start_of_step.X_WA);
        relaxing && at.gap > 0.0) {
      return finish_at_last_check(
          MotionStatus::kLocalMinimum,
          StrCat("A stopped with the relaxation EC ", contact::EcTypeName(at.least->type), "(",
                 at.least->a.Name(), ",", at.least->b.Name(), ") at ", at.distance,
                 " m, short of the break distance ", P.break_distance, " m ", pace));
    }
    if (std::holds_alternative<CfReached>(task.end)) {
      return finish_at_last_check(MotionStatus::kLocalMinimum,
                                  StrCat("A stopped in ", ws.contacts.cf.ToString(), " instead of ",
                                         std::get<CfReached>(task.end).cf.ToString(), " ", pace));
    }
    return finish_at_last_check(MotionStatus::kLocalMinimum,
                                StrCat("A stopped ", MaxGoalDistance(m, task, start_of_step.X_WA),
                                       " m short of its goal ", pace));
  }
}

// ---------------------------------------------------------------------------------------------
// Task helpers

std::vector<GoalPoint> GoalEcPoints(const ControllerModel& m, const Pose& X_WA_goal,
                                    ContactFormation* cf_at_goal) {
  contact::ContactResult r = contact::DetectContacts(
      m.a(), m.b(), X_WA_goal, m.X_WB(), ContactOptions{m.params().contact_tolerance, false});
  std::vector<GoalPoint> points;
  const Pose X_AW = X_WA_goal.inverse(), X_BW = m.X_WB().inverse();
  for (const ElementaryContact& ec : r.ecs) points.push_back({X_AW * ec.p_A_W, X_BW * ec.p_B_W});
  if (cf_at_goal) *cf_at_goal = r.cf;
  return points;
}

double DisplacementBound(const ControllerModel& m, const Pose& X_C_1, const Pose& X_C_2) {
  const double angle = Eigen::AngleAxisd(X_C_1.linear().transpose() * X_C_2.linear()).angle();
  return (X_C_1.translation() - X_C_2.translation()).norm() + angle * m.max_radius();
}

std::vector<GoalPoint> PoseGoalPoints(const ControllerModel& m, const Pose& X_WA_goal) {
  std::vector<GoalPoint> points;
  const Pose X_BA = m.X_WB().inverse() * X_WA_goal;
  for (const Vector3d& p : m.anchors_A()) points.push_back({p, X_BA * p});
  return points;
}

}  // namespace cfverify::control
