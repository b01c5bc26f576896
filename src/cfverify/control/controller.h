#pragma once

// The virtual compliant controller (paper, sections IV and VI; docs/design.md section 3;
// docs/control.md). It moves part A relative to the fixed part B step by step under virtual
// springs at the elementary contacts (ECs) between them, for a free A (graph generation) and
// for A held by a robot (verification). Both share the spring model and the wrench sum; the
// held A adds the robot mapping (damped least squares on the Jacobian of A's frame, joint
// integration, forward kinematics).
//
// Immutable model, per-thread workspace: ControllerModel is built once and shared; every
// thread runs its motions in its own ControllerWorkspace. Step() allocates no memory once
// BeginMotion() has sized the workspace (cfverify_control_noalloc_test proves it; FCL's
// narrow phase, reached only when a link's bounding box overlaps an obstacle's, is FCL's).
//
// Frames: W is the world frame (the robot's base frame for a held A). X_WB places B, X_WA is A.
// A's reference point C is the centre of A's bounding box (in A's frame: p_AC); twists are
// [v_C; w] and wrenches [f; torque about C], both expressed in W.

#include <array>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "cfverify/common/pose.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/contact/contact_types.h"
#include "cfverify/control/params.h"
#include "cfverify/control/springs.h"
#include "cfverify/robot/collision.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/robot/robot_model.h"

namespace cfverify::control {

// How a motion ended: success or one reason from this fixed list. Names are stable.
enum class MotionStatus : std::uint8_t {
  kSuccess,          // the task's end condition holds
  kPenetration,      // A and B overlap by more than the contact tolerance
  kLinkCollision,    // a robot link collides with the environment, another link or A
  kJointLimit,       // a joint went beyond its limit, or the motion stalled against a
                     // joint-limit spring
  kSingularity,      // the scaled Jacobian's smallest singular value fell below the minimum
  kUnwantedContact,  // a principal contact outside the task's allowed CFs appeared
  kLostContact,      // a principal contact the task must keep has no EC left
  kLocalMinimum,     // A stopped short of its goal and no escape (if allowed) got it out
  kStepBudget,       // the step budget ran out while A was still moving
  kGoalUnreachable,  // the held A's goal pose has no inverse kinematics solution in the limits
  kInvalidStart,     // the start configuration is not compliant with the start CF
};
std::string_view MotionStatusName(MotionStatus status);  // "success", "joint_limit", ...

// The largest joint step of a free path and of the null-space motion of a held A (rad; m for a
// prismatic joint): links move at most this times their distance from each joint axis.
inline constexpr double kMaxJointStep = 0.9e-3;

// The held A: a robot whose tip holds A rigidly (X_base_A = X_base_tip X_tip_A). W is the
// robot's base frame. The collision scene must hold B (at X_WB) and whatever else surrounds the
// robot, and A as its held object with the same grasp: MakeHeldScene builds one.
struct HeldSetup {
  robot::CollisionScene scene;  // its robot() is the robot
  Pose X_tip_A = Pose::Identity();
};

// A collision scene with B (named "B") at X_WB, the held A (named "A"; checked against the
// links and `others`, not against B, which is the contact layer's business) and `others`.
robot::CollisionScene MakeHeldScene(const robot::RobotModel& robot,
                                    const contact::ContactGeometry& a,
                                    const contact::ContactGeometry& b, const Pose& X_tip_A,
                                    const Pose& X_WB,
                                    std::vector<robot::EnvironmentObject> others = {});

// The robot side of a held A: the robot, its collision scene (B, the obstacles, A), the grasp and
// A's reference frame C on the tip. Shared by every ControllerModel made from the same setup.
class HeldPart {
 public:
  HeldPart(HeldSetup setup, const Eigen::Vector3d& p_AC);

  const robot::RobotModel& robot() const { return setup_.scene.robot(); }
  const robot::CollisionScene& scene() const { return setup_.scene; }
  const Pose& X_tip_A() const { return setup_.X_tip_A; }
  const Pose& X_tip_C() const { return X_tip_C_; }  // A's axes, origin at C
  // A's pose for joint vector q.
  Pose PoseOfA(robot::RobotWorkspace& ws, const Eigen::VectorXd& q) const;
  // The longest lever of a joint axis about C at q = 0 (clamped into the limits), m.
  double LongestLever() const;

 private:
  HeldSetup setup_;
  Pose X_tip_C_ = Pose::Identity();
};

// Everything a motion needs that never changes: the parts, B's pose, the resolved parameters,
// and for a held A its robot side (held()). Cheap to copy and to share; thread-safe (const).
class ControllerModel {
 public:
  // Free A. Throws Error(kInvalidArgument) on invalid parameters (ResolveParams).
  ControllerModel(std::shared_ptr<const contact::ContactGeometry> a,
                  std::shared_ptr<const contact::ContactGeometry> b, const Pose& X_WB,
                  const ControllerParams& params = {});
  // A held by a robot.
  ControllerModel(std::shared_ptr<const contact::ContactGeometry> a,
                  std::shared_ptr<const contact::ContactGeometry> b, const Pose& X_WB,
                  HeldSetup held, const ControllerParams& params = {});

  // The same parts, placement and held setup (shared, not copied) with other parameters,
  // resolved as the constructors resolve them. Throws Error(kInvalidArgument) on invalid ones.
  ControllerModel WithParams(const ControllerParams& params) const;

  // The robot side of a held A; null for a free A.
  const HeldPart* held() const { return held_.get(); }
  const ControllerParams& params() const { return params_; }  // resolved: no 0 left
  const contact::ContactGeometry& a() const { return *a_; }
  const contact::ContactGeometry& b() const { return *b_; }
  const Pose& X_WB() const { return X_WB_; }

  const Eigen::Vector3d& p_AC() const { return p_AC_; }  // reference point, A's frame
  double max_radius() const { return max_radius_; }      // farthest vertex of A from C, m
  // The corners of A's bounding box (A's frame): the points of a pose goal.
  const std::array<Eigen::Vector3d, 8>& anchors_A() const { return anchors_A_; }
  double max_step() const { return max_step_; }  // largest step of a point of A, m
  // Adaptive steps: the largest turn of a long step, as the displacement of A's farthest point
  // (max(max_step, sqrt(0.2 tol max_radius)), m): the springs' linearisation stays exact to a
  // tenth of the tolerance.
  double max_long_turn() const { return max_long_turn_; }
  // Held A with more than 6 joints: the largest null-space joint step (the 2-norm of the step's
  // joint motion in the Jacobian's null space, rad), min(kMaxJointStep,
  // sqrt(0.2 max_step / (n (arm_length + max_radius)))), so that the null-space motion's
  // second-order displacement of A (FK's curvature: at most (arm_length + max_radius) n
  // |dq|^2 / 2) stays below a tenth of max_step. 0 for 6 joints or fewer and for a free A.
  double max_null_step() const { return max_null_step_; }
  const std::array<RoleSpec, kNumSpringRoles>& roles() const { return roles_; }

 private:
  void InitGeometry();
  void Init(const ControllerParams& params);

  std::shared_ptr<const contact::ContactGeometry> a_, b_;
  Pose X_WB_;
  std::shared_ptr<const HeldPart> held_;
  ControllerParams params_;
  Eigen::Vector3d p_AC_ = Eigen::Vector3d::Zero();
  double max_radius_ = 0.0;
  std::array<Eigen::Vector3d, 8> anchors_A_;
  double max_step_ = 0.0;
  double max_long_turn_ = 0.0;
  double max_null_step_ = 0.0;
  std::array<RoleSpec, kNumSpringRoles> roles_;
};

// ---- The task of one motion ----

// A point of A pulled toward a target on B (a goal EC, or a corner of A at its goal pose).
struct GoalPoint {
  Eigen::Vector3d p_A = Eigen::Vector3d::Zero();  // on A, in A's frame
  Eigen::Vector3d p_B = Eigen::Vector3d::Zero();  // the target, in B's frame
};

// An EC followed as A moves (relaxation ECs, and unintended ECs between refreshes): its point
// on A stays fixed in A's frame, its point on B in B's frame, and its normal in the frame of
// the element that defines it (B's face for vertex-face, A's face for face-vertex, B for
// edge-edge). Its distance is x = (p_A - p_B) . nhat in W.
struct TrackedEc {
  contact::EcType type = contact::EcType::kVertexFace;
  contact::ElementRef a, b;
  Eigen::Vector3d p_A = Eigen::Vector3d::Zero();    // A's frame
  Eigen::Vector3d p_B = Eigen::Vector3d::Zero();    // B's frame
  Eigen::Vector3d nhat = Eigen::Vector3d::UnitZ();  // normal_in_a ? A's frame : B's frame
  bool normal_in_a = false;

  // From an EC reported in W with A at X_WA and B at X_WB.
  static TrackedEc From(const contact::ElementaryContact& ec, const Pose& X_WA, const Pose& X_WB);
  // Points and normal in W, and the distance.
  void Evaluate(const Pose& X_WA, const Pose& X_WB, Eigen::Vector3d* p_A_W, Eigen::Vector3d* p_B_W,
                Eigen::Vector3d* nhat_W, double* distance) const;
};

// An EC by its identity (type and elements), for "the ECs the relaxation configuration needs".
struct EcKey {
  contact::EcType type = contact::EcType::kVertexFace;
  contact::ElementRef a, b;
  friend bool operator==(const EcKey&, const EcKey&) = default;
};

// When a motion succeeds (MotionTask::end): one of three end conditions, each with what it
// needs and nothing else.
// Every goal point within goal_tolerance, and the CF is `cf` when one is given.
struct GoalReached {
  std::optional<contact::ContactFormation> cf;
};
// A relaxation configuration: every required EC present, the CF is `cf` when one is given, and
// the goal points within goal_tolerance or A at rest (the CF may not let them meet).
struct RelaxationConfigurationReached {
  std::vector<EcKey> required_ecs;
  std::optional<contact::ContactFormation> cf;
};
// The CF is `cf` and every relaxation EC is beyond break_distance.
struct CfReached {
  contact::ContactFormation cf;
};
using MotionEnd = std::variant<GoalReached, RelaxationConfigurationReached, CfReached>;

// Whether a contact query holds a relaxation configuration's ECs: every required EC present,
// and the CF `end.cf` when one is given (the goal points aside).
bool HoldsRequiredEcs(const contact::ContactResult& contacts,
                      const RelaxationConfigurationReached& end);

// What one motion does (built by the relaxation code or by hand). Roles of the ECs found each
// step: an EC whose elements lie in the closure of a constraining PC (its elements or their
// boundary elements) is constraining; the tracked relaxation ECs are relaxation ECs; an EC in
// the closure of no constraining or allowed PC is unintended (a spring within the influence
// distance; a failure within the contact tolerance).
struct MotionTask {
  int phase = 0;  // recorded in the trajectory (1, 2, 3 for the relaxation's phases)
  contact::ContactFormation constraining;  // PCs to keep; losing one fails the motion
  contact::ContactFormation allowed;       // further PCs that may be in contact
  std::vector<TrackedEc> relaxation;       // ECs to break (push-only springs)
  std::vector<GoalPoint> goal_points;      // goal attractor (and the GoalReached test)
  bool goal_point_springs = true;          // false: goal points only test the end
  Eigen::VectorXd q_goal;                  // held A: goal torsion springs (empty: none)
  bool avoid_unintended = true;            // unintended springs
  MotionEnd end = GoalReached{};
  int max_steps = 0;    // 0: params().max_steps
  bool escapes = true;  // escape local minima (paper, section VI)
};

// The evolving state of A.
struct MotionState {
  Pose X_WA = Pose::Identity();
  Vector6d twist = Vector6d::Zero();  // [v_C; w] in W
  Eigen::VectorXd q;                  // held A: the joint vector (X_WA = PoseOfA(q))
};

// Per-step command from the motion loop (escapes).
struct StepCommand {
  bool attractor_on = true;                                  // goal springs (points and joints)
  Eigen::Vector3d random_force_W = Eigen::Vector3d::Zero();  // at C, N
};

enum class StepStatus : std::uint8_t { kContinue, kDone, kFailed };

// What a step found at the state it started from, and how far it moved A.
struct StepOutcome {
  StepStatus status = StepStatus::kContinue;
  MotionStatus reason = MotionStatus::kSuccess;  // kFailed: why
  double displacement = 0.0;         // largest displacement of a point of A in this step, m
  bool long_step = false;            // moved with a step limit above max_step (adaptive steps)
  bool limit_spring_active = false;  // a joint-limit torsion spring acted
  int joint = -1;                    // kJointLimit: the joint beyond its limit
  robot::BodyPair collision;         // kLinkCollision
  contact::PrincipalContact pc;      // kUnwantedContact, kLostContact
  double depth = 0.0;                // kPenetration, m
  double sigma_min = 0.0;            // held A: smallest singular value of the scaled Jacobian
};

// Scratch space of one thread: the contact, kinematics and collision workspaces, the springs,
// the matrices of the step. Build one per thread from the model it will be used with. Members
// are working storage (read them after a step for inspection; do not write them).
class ControllerWorkspace {
 public:
  explicit ControllerWorkspace(const ControllerModel& model);

  // ---- Results of the last step, for inspection ----
  contact::ContactResult contacts;     // the query at the contact tolerance (CF, ECs, penetration)
  std::vector<Spring> springs;         // every spring (goal springs before saturation)
  Vector6d wrench = Vector6d::Zero();  // on A about C, in W: springs, joints, random force
  Matrix6d stiffness = Matrix6d::Zero();  // d(-wrench)/d(displacement), used implicitly

  // ---- Working storage ----
  const ControllerModel* model = nullptr;
  contact::ContactWorkspace contact_ws;
  contact::ContactResult near;  // the influence-distance query of the last refresh
  std::vector<TrackedEc> unintended;
  int steps_since_refresh = 0;
  // Adaptive steps: the longest step of a point of A until the next refresh, how far A may
  // travel from the last refresh, how far it has, and the step the next refresh probes for.
  double step_limit = 0.0;
  double travel_budget = 0.0;
  double travelled = 0.0;
  double probe_step = 0.0;
  // Steps left that must be of the fixed length: after a long step that ended in a failure,
  // RunMotion undoes it and takes this many fixed steps from where it started.
  int short_steps_left = 0;
  // Held A.
  std::unique_ptr<robot::RobotWorkspace> robot_ws;
  std::unique_ptr<robot::CollisionWorkspace> collision_ws;
  robot::Jacobian6Xd J, Js;  // of A's reference frame at q_J; scaled copy
  Eigen::VectorXd q_J;       // where J was computed
  bool J_valid = false;
  Pose X_WC_J = Pose::Identity();
  Eigen::VectorXd tau, k_tau, qdot;
  // Where each joint-limit spring starts to push (rad or m from the lower and the upper
  // limit): joint_limit_margin, or nearer when the motion starts or is asked to end nearer.
  Eigen::VectorXd limit_rest_lo, limit_rest_hi;
  Eigen::VectorXd dq_null;  // the last step's null-space joint motion (before the step limit)
  Eigen::LDLT<Matrix6d> dls;
  Eigen::LDLT<Matrix6d> dynamics;
};

// Prepares ws for a new motion from `state` (checks the task and the state, sizes the
// buffers, forces a refresh of the unintended ECs). Allocates. Throws Error(kInvalidArgument)
// for a task or state that does not fit the model (q of the wrong size, q_goal on a free A...).
void BeginMotion(const ControllerModel& model, ControllerWorkspace& ws, const MotionTask& task,
                 MotionState& state);

// One step: checks the state (joint limits, singularity, link collisions, penetration,
// unwanted and lost contacts), tests the task's end condition, and if the motion goes on,
// finds the springs, sums their wrench (plus the joint torsion springs and the command's
// random force), integrates sum w = M tdot + D t implicitly, limits the step, and moves A
// (free: on SE(3); held: joints by damped least squares, then forward kinematics).
// No allocation. Cost: one contact query (plus one every unintended_refresh_steps), and for a
// held A one FK + Jacobian, one 6 x 6 eigen solve and one collision query.
StepOutcome Step(const ControllerModel& model, ControllerWorkspace& ws, const MotionTask& task,
                 const StepCommand& command, MotionState& state);

// The springs, wrench and stiffness Step would apply at `state` (into ws.contacts, ws.springs,
// ws.wrench, ws.stiffness), without its checks and without moving A. For tests and inspection.
void EvaluateSprings(const ControllerModel& model, ControllerWorkspace& ws, const MotionTask& task,
                     const StepCommand& command, const MotionState& state);

// The null-space joint step of a held A at q (rad per step; docs/control.md, "Null space"):
// dq = N dq0, N = I - J+ J with J+ = Js^T Minv S the step's own (damped) pseudo-inverse, and
// dq0_i = null_space_gain * max_null_step * (c_lo_i - c_hi_i), c = (margin - d) / margin for a
// joint closer than null_space_margin to a limit (d: its distance to it), else 0: the descent
// direction of sum_i c_i^2 / 2. Scaled to |dq| <= max_null_step. Without damping J dq = 0 to
// rounding; with damping lambda, S J dq = lambda^2 Minv Js dq0 (at most lambda |dq0| / 2).
// Writes *dq (resized to the joints); returns false, dq zero, for a chain of 6 joints or fewer,
// null_space_gain = 0 or no joint within the margin. Cost: RobotTerms (FK, Jacobian, 6 x 6
// solve) plus O(6 n); no allocation once dq is sized.
bool NullSpaceStep(const ControllerModel& model, ControllerWorkspace& ws, const Eigen::VectorXd& q,
                   Eigen::VectorXd* dq);

// ---- Whole motions ----

// One recorded state of a motion.
struct TrajectoryPoint {
  int phase = 0;
  Pose X_WA = Pose::Identity();
  Eigen::VectorXd q;  // held A (empty for a free A)
  contact::ContactFormation cf;
};

struct MotionResult {
  MotionStatus status = MotionStatus::kSuccess;
  std::string message;  // why, with the element, joint or link pair and values
  int steps = 0;        // steps taken (states evaluated - 1)
  int escapes = 0;      // escape attempts started
  contact::ContactFormation final_cf;
  // The last state whose checks passed: where the motion ends when it succeeds, uses its step
  // budget or comes to rest; the state before the failing one when a check fails (the start
  // when steps == 0: no state passed then).
  Pose X_WA_passed = Pose::Identity();
  // When a check fails: a passed state back from X_WA_passed, away from what stopped the
  // motion (the latest of the last kBackoffStates passed states whose points of A lie at
  // least kBackoffTolerances contact tolerances from X_WA_passed, else the earliest of them).
  // Otherwise X_WA_passed.
  Pose X_WA_backed_off = Pose::Identity();
  static constexpr int kBackoffStates = 64;
  static constexpr double kBackoffTolerances = 4.0;
  bool ok() const { return status == MotionStatus::kSuccess; }
};

// Runs `task` from `state` until it succeeds or fails: BeginMotion, then Step until done,
// watching for local minima (every stall_window_steps) and escaping them as the paper does when
// task.escapes and attempts remain: attractor off for escape_release_steps, then a random force
// (direction uniform among those orthogonal to the constraining ECs' normals) for a random
// number of steps, attractor on again. All randomness comes from `rng`: the same generator
// state gives the same motion, bit for bit. Appends every evaluated state to *trajectory
// (if given). `state` ends at the last state evaluated.
MotionResult RunMotion(const ControllerModel& model, ControllerWorkspace& ws,
                       const MotionTask& task, MotionState& state, std::mt19937_64& rng,
                       std::vector<TrajectoryPoint>* trajectory = nullptr);

// The smallest singular value of the scaled Jacobian Js = diag(I3 / arm_length, I3) J of A's
// reference frame (docs/control.md): the square root of the smallest eigenvalue of Js Js^T.
// Writes Js (no allocation once it has J's size) and Js Js^T. The controller's step and the
// node check both call it, so that they agree on what is singular.
double ScaledJacobianSigmaMin(const robot::Jacobian6Xd& J, double arm_length,
                              robot::Jacobian6Xd* Js, Matrix6d* JsJst);

// ---- Helpers for building tasks ----

// The goal ECs of a goal configuration: DetectContacts at X_WA_goal (contact tolerance), each
// EC a goal point pairing its point on A with its point on B. Also returns the CF found there.
std::vector<GoalPoint> GoalEcPoints(const ControllerModel& model, const Pose& X_WA_goal,
                                    contact::ContactFormation* cf_at_goal = nullptr);

// A bound of the largest displacement of a point of A between two poses of its reference frame
// C (in one frame): C's displacement plus the rotation angle times A's radius.
double DisplacementBound(const ControllerModel& model, const Pose& X_C_1, const Pose& X_C_2);

// The corners of A's bounding box at X_WA_goal: a goal that fixes A's whole pose.
std::vector<GoalPoint> PoseGoalPoints(const ControllerModel& model, const Pose& X_WA_goal);

}  // namespace cfverify::control
