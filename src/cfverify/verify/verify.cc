#include "cfverify/verify/verify.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <random>
#include <set>

#include <Eigen/Geometry>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/common/parallel.h"
#include "cfverify/common/random.h"
#include "cfverify/contact/closing.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/robot/collision.h"
#include "cfverify/robot/ik.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/verify/verify_internal.h"

namespace cfverify::verify {

using contact::ContactFormation;
using control::ControllerModel;
using control::ControllerWorkspace;
using Eigen::Vector3d;
using Eigen::VectorXd;

std::string_view ModeName(Mode mode) { return mode == Mode::kParallel ? "parallel" : "traversal"; }

Mode ParseMode(std::string_view name) {
  if (name == "traversal") return Mode::kTraversal;
  if (name == "parallel") return Mode::kParallel;
  throw Error(ErrorCode::kInvalidArgument,
              StrCat("mode: expected traversal or parallel, got '", name, "'"));
}

std::string_view ArcCheckName(ArcCheck check) {
  return check == ArcCheck::kStrict ? "strict" : "relaxation";
}

ArcCheck ParseArcCheck(std::string_view name) {
  if (name == "relaxation") return ArcCheck::kRelaxation;
  if (name == "strict") return ArcCheck::kStrict;
  throw Error(ErrorCode::kInvalidArgument,
              StrCat("arc_check: expected relaxation or strict, got '", name, "'"));
}

std::string_view ConfigOriginName(ConfigOrigin origin) {
  switch (origin) {
    case ConfigOrigin::kOwn:
      return "own";
    case ConfigOrigin::kSample:
      return "sample";
    case ConfigOrigin::kLifted:
      return "lifted";
    case ConfigOrigin::kArc:
      return "arc";
  }
  return "?";
}

int NumConfigurations(const NodeResult& node) {
  return node.feasible ? 1 + static_cast<int>(node.further.size()) : 0;
}

const Pose& ConfigurationPose(const NodeResult& node, int k) {
  return k == 0 ? node.X_BA : node.further.at(k - 1).X_BA;
}

const Eigen::VectorXd& ConfigurationQ(const NodeResult& node, int k) {
  return k == 0 ? node.q : node.further.at(k - 1).q;
}

std::string_view NodeReasonName(NodeReason reason) {
  switch (reason) {
    case NodeReason::kNone:
      return "";
    case NodeReason::kNotCfCompliant:
      return "not_cf_compliant";
    case NodeReason::kUnreachable:
      return "unreachable";
    case NodeReason::kJointLimits:
      return "joint_limits";
    case NodeReason::kSingular:
      return "singular";
    case NodeReason::kLinkCollision:
      return "link_collision";
  }
  return "?";
}

std::string_view ArcStatusName(ArcStatus status) {
  switch (status) {
    case ArcStatus::kUnchecked:
      return "unchecked";
    case ArcStatus::kFeasible:
      return "feasible";
    case ArcStatus::kInfeasible:
      return "infeasible";
  }
  return "?";
}

std::string_view ArcReasonName(const ArcResult& arc) {
  switch (arc.reason) {
    case ArcReason::kNone:
      return "";
    case ArcReason::kInfeasibleNode:
      return "infeasible_node";
    case ArcReason::kInvalidRequest:
      return "invalid_request";
    case ArcReason::kMotionFailed:
      return control::MotionStatusName(arc.motion);
  }
  return "?";
}

bool ParseArcReason(std::string_view name, ArcResult& arc) {
  arc.motion = control::MotionStatus::kSuccess;
  for (const ArcReason r :
       {ArcReason::kNone, ArcReason::kInfeasibleNode, ArcReason::kInvalidRequest}) {
    arc.reason = r;
    if (ArcReasonName(arc) == name) return true;
  }
  arc.reason = ArcReason::kMotionFailed;
  for (int s = 1; s <= static_cast<int>(control::MotionStatus::kInvalidStart); ++s) {
    arc.motion = static_cast<control::MotionStatus>(s);
    if (ArcReasonName(arc) == name) return true;
  }
  arc.reason = ArcReason::kNone;
  arc.motion = control::MotionStatus::kSuccess;
  return false;
}

namespace internal {

ArcIndex IndexArcs(const graph::ContactStateGraph& g) {
  ArcIndex x;
  x.from.resize(g.arcs.size());
  x.to.resize(g.arcs.size());
  x.incident.resize(g.nodes.size());
  for (size_t k = 0; k < g.arcs.size(); ++k) {
    x.from[k] = g.IndexOfId(g.arcs[k].from);
    x.to[k] = g.IndexOfId(g.arcs[k].to);
    if (x.from[k] < 0 || x.to[k] < 0) {
      throw Error(ErrorCode::kInvalidGraph, StrCat("verify: arc ", g.arcs[k].from, " -> ",
                                                   g.arcs[k].to, " names a node not in the graph"));
    }
    x.incident[x.from[k]].push_back(static_cast<int>(k));
    x.incident[x.to[k]].push_back(static_cast<int>(k));
  }
  return x;
}

double ConfigDistance(const ControllerModel& m, const Pose& X_BA_1, const Pose& X_BA_2) {
  const Eigen::Translation3d X_AC(m.p_AC());
  return control::DisplacementBound(m, X_BA_1 * X_AC, X_BA_2 * X_AC);
}

double Diagonal(const ControllerModel& m) { return (m.anchors_A()[7] - m.anchors_A()[0]).norm(); }

LiftSpec ComputeLiftSpec(const ControllerModel& held, const VerifyRequest& request) {
  LiftSpec spec;
  spec.b_top = -std::numeric_limits<double>::infinity();
  for (const Vector3d& v : held.b().poly().mesh().vertices_P) {
    spec.b_top = std::max(spec.b_top, (held.X_WB() * v).z());
  }
  spec.clearance = request.free_clearance > 0 ? request.free_clearance : 0.25 * Diagonal(held);
  return spec;
}

// X_BA moved along the base frame's z axis until A's lowest point is the clearance above B's
// highest one (unchanged when it already is).
Pose Lifted(const ControllerModel& held, const LiftSpec& spec, const Pose& X_BA) {
  const Pose X_WA = held.X_WB() * X_BA;
  double a_low = std::numeric_limits<double>::infinity();
  for (const Vector3d& v : held.a().poly().mesh().vertices_P) {
    a_low = std::min(a_low, (X_WA * v).z());
  }
  const double shift = spec.b_top + spec.clearance - a_low;
  if (shift <= 0) return X_BA;
  return held.X_WB().inverse() * Eigen::Translation3d(0, 0, shift) * X_WA;
}

}  // namespace internal

using internal::ArcIndex;
using internal::ComputeLiftSpec;
using internal::ConfigDistance;
using internal::Diagonal;
using internal::Lifted;
using internal::LiftSpec;

namespace {

constexpr std::uint64_t kNodeSalt = 0x6e6f64652d636865ULL;  // node checks' own seed stream
// A contact is closed when its gap is below this fraction of the contact tolerance.
constexpr double kClosedGap = 1e-3;

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Per-thread scratch space: the robot and collision workspaces of the node check and the
// controller workspaces of the motions (built on first use).
struct ThreadWorkspace {
  explicit ThreadWorkspace(const Problem& p)
      : robot_ws(p.held->held()->robot()), collision_ws(p.held->held()->scene()) {}
  robot::RobotWorkspace robot_ws;
  robot::CollisionWorkspace collision_ws;
  std::unique_ptr<ControllerWorkspace> held_ws, free_ws;
  robot::Jacobian6Xd J, Js;

  ControllerWorkspace& Held(const Problem& p) {
    if (!held_ws) held_ws = std::make_unique<ControllerWorkspace>(*p.held);
    return *held_ws;
  }
  ControllerWorkspace& Free(const Problem& p) {
    if (!free_ws) free_ws = std::make_unique<ControllerWorkspace>(*p.free);
    return *free_ws;
  }
};

// An upper bound of the robot's reach: a ball about the first joint's origin (fixed in the base)
// whose radius is the sum of the distances between consecutive joint origins, to the tip and to
// A's reference point.
struct Envelope {
  Vector3d centre = Vector3d::Zero();
  double radius = 0.0;
  bool Contains(const Vector3d& p) const { return (p - centre).norm() <= radius; }
};

Envelope ComputeEnvelope(const control::HeldPart& arm) {
  const robot::RobotModel& robot = arm.robot();
  robot::RobotWorkspace ws(robot);
  const std::vector<Pose> poses = ComputeLinkPoses(robot, ws, VectorXd::Zero(robot.num_joints()));
  Envelope env;
  std::vector<Vector3d> points;
  for (const robot::JointInfo& j : robot.joints()) {
    const int link = robot.FindLink(j.child_link);
    if (link >= 0) points.push_back(poses[link].translation());
  }
  points.push_back(poses[robot.tip_link_index()].translation());
  env.centre = points.front();
  for (size_t i = 1; i < points.size(); ++i) env.radius += (points[i] - points[i - 1]).norm();
  env.radius += arm.X_tip_C().translation().norm();
  return env;
}

// The smallest singular value of the scaled Jacobian of A's reference frame (docs/control.md).
double SigmaMin(const ControllerModel& held, ThreadWorkspace& tws, const VectorXd& q) {
  const control::HeldPart& arm = *held.held();
  robot::ComputeJacobian(arm.robot(), tws.robot_ws, q, arm.X_tip_C(), &tws.J);
  control::Matrix6d JsJst;
  return control::ScaledJacobianSigmaMin(tws.J, held.params().arm_length, &tws.Js, &JsJst);
}

std::string DescribeCollision(const robot::CollisionScene& scene, const robot::BodyPair& pair) {
  auto name = [&](int body, std::string_view n) -> std::string {
    switch (scene.body_kind(body)) {
      case robot::BodyKind::kLink:
        return std::string(n);
      case robot::BodyKind::kHeld:
        return "part A";
      case robot::BodyKind::kEnvironment:
        return n == "B" ? std::string("part B") : StrCat("obstacle '", n, "'");
    }
    return std::string(n);
  };
  return StrCat(name(pair.first, pair.first_name), " hits ", name(pair.second, pair.second_name));
}

// What one configuration of A (X_BA) allows: the usable joint vectors, or why there are none.
struct ConfigOutcome {
  NodeReason reason = NodeReason::kNone;
  std::string message;
  std::vector<VectorXd> candidates;
  int ik_solutions = 0;
  contact::ContactResult contacts;  // the contact query at the configuration
};

ConfigOutcome CheckConfiguration(const Problem& p, ThreadWorkspace& tws, const ContactFormation& cf,
                                 const Pose& X_BA, std::uint64_t ik_seed) {
  const ControllerModel& held = *p.held;
  const control::HeldPart& arm = *held.held();
  ConfigOutcome out;
  const Pose X_WA = held.X_WB() * X_BA;
  out.contacts = contact::DetectContacts(held.a(), held.b(), X_WA, held.X_WB(),
                                         {held.params().contact_tolerance, false});
  const contact::ContactResult& contacts = out.contacts;
  if (contacts.penetrating || !(contacts.cf == cf)) {
    out.reason = NodeReason::kNotCfCompliant;
    out.message = StrCat("the configuration gives ", contacts.cf.ToString(),
                         contacts.penetrating ? " (penetrating)" : "", ", not ", cf.ToString());
    return out;
  }
  std::mt19937_64 ik_rng(ik_seed);  // used by the numerical IK only
  const robot::IkResult ik =
      robot::SolveIkForFrame(arm.robot(), tws.robot_ws, X_WA, arm.X_tip_A(), ik_rng);
  out.ik_solutions = static_cast<int>(ik.solutions.size());
  if (ik.solutions.empty()) {
    out.reason = ik.status == robot::IkStatus::kSingular        ? NodeReason::kSingular
                 : ik.status == robot::IkStatus::kOutsideLimits ? NodeReason::kJointLimits
                                                                : NodeReason::kUnreachable;
    out.message =
        StrCat("no inverse kinematics solution within the limits (", robot::IkStatusName(ik.status),
               ") for A at ", FormatPose(X_WA), " in the robot's base frame");
    return out;
  }
  int singular = 0;
  std::vector<std::pair<std::string, int>> hits;  // in order of first occurrence
  const double sigma_min = held.params().singular_value_min;
  for (const VectorXd& q : ik.solutions) {
    if (SigmaMin(held, tws, q) < sigma_min) {
      ++singular;
      continue;
    }
    if (held.params().check_link_collisions) {
      if (auto hit = robot::FindFirstCollision(arm.scene(), tws.collision_ws, q)) {
        const std::string what = DescribeCollision(arm.scene(), *hit);
        auto it =
            std::find_if(hits.begin(), hits.end(), [&](const auto& h) { return h.first == what; });
        if (it == hits.end()) {
          hits.emplace_back(what, 1);
        } else {
          ++it->second;
        }
        continue;
      }
    }
    out.candidates.push_back(q);
  }
  if (!out.candidates.empty()) return out;
  const int n = static_cast<int>(ik.solutions.size());
  if (!hits.empty()) {
    out.reason = NodeReason::kLinkCollision;
    std::string list;
    for (const auto& [what, count] : hits) {
      list += StrCat(list.empty() ? "" : "; ", what, " (", count, " of ", n, " IK solutions)");
    }
    out.message = StrCat("every IK solution collides: ", list,
                         singular ? StrCat("; ", singular, " near-singular") : "");
  } else {
    out.reason = NodeReason::kSingular;
    out.message = StrCat("every IK solution (", n,
                         ") is near-singular: the scaled Jacobian's smallest singular value is "
                         "below ",
                         sigma_min);
  }
  return out;
}

// A random pose near X_BA: A turned about its reference point, then moved.
Pose PerturbedPose(const ControllerModel& m, const Pose& X_BA, double translation, double rotation,
                   std::mt19937_64& rng) {
  const Vector3d t = RandomUnitVector(rng) * (translation * std::cbrt(Uniform01(rng)));
  const Vector3d axis = RandomUnitVector(rng);
  const double angle = rotation * Uniform01(rng);
  Pose R = Pose::Identity();
  R.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  return Eigen::Translation3d(t) * X_BA * Eigen::Translation3d(m.p_AC()) * R *
         Eigen::Translation3d(-m.p_AC());
}

// The free state's lifted configurations: A clear of B in the orientation (and above the
// position) of the node's own configuration, then of each neighbour's, while fewer than
// `wanted` configurations are kept.
void AddLiftedConfigurations(const Problem& p, ThreadWorkspace& tws, const graph::GraphNode& node,
                             const std::vector<const graph::GraphNode*>& neighbours,
                             const VerifyRequest& request, std::uint64_t node_seed, NodeResult& r) {
  const LiftSpec spec = ComputeLiftSpec(*p.held, request);
  std::vector<std::pair<int, Pose>> sources{{node.id, node.X_BA}};
  for (const graph::GraphNode* n : neighbours) sources.emplace_back(n->id, n->X_BA);
  int tried = 0;
  for (const auto& [source, X_BA_source] : sources) {
    if (static_cast<int>(r.further.size()) + (r.feasible ? 1 : 0) >= request.configurations) {
      break;
    }
    const Pose X_BA = Lifted(*p.held, spec, X_BA_source);
    ++tried;
    ConfigOutcome c = CheckConfiguration(p, tws, r.cf, X_BA, node_seed ^ (0x6c696674ULL + tried));
    if (c.candidates.empty()) continue;
    StateConfiguration sc;
    sc.origin = ConfigOrigin::kLifted;
    sc.source = source;
    sc.X_BA = X_BA;
    sc.candidates = std::move(c.candidates);
    r.further.push_back(std::move(sc));
  }
}

// Sampling motions from the node's configuration: the first usable sample becomes the node's
// configuration when its own has none; further ones are kept (relaxation arc check) until the
// node holds request.configurations.
void SampleConfigurations(const Problem& p, ThreadWorkspace& tws, const graph::GraphNode& node,
                          const VerifyRequest& request, const Envelope& envelope,
                          std::uint64_t node_seed, NodeResult& r) {
  const bool spread = request.arc_check == ArcCheck::kRelaxation;
  auto enough = [&] {
    return r.feasible && (!spread || NumConfigurations(r) >= request.configurations);
  };
  if (request.samples <= 0 || p.free == nullptr || enough()) return;
  const ControllerModel& free = *p.free;
  std::mt19937_64 rng(node_seed);
  const double translation =
      request.sample_translation > 0 ? request.sample_translation : 0.5 * Diagonal(free);
  std::map<std::string, int> histogram;
  for (int k = 1; k <= request.samples && !enough(); ++k) {
    const Pose X_BA_goal =
        PerturbedPose(free, node.X_BA, translation, request.sample_rotation, rng);
    const Pose X_base_A_goal = p.held->X_WB() * X_BA_goal;
    if (!envelope.Contains(X_base_A_goal * free.p_AC())) {
      ++histogram["outside the work envelope"];
      continue;
    }
    control::MotionTask task;
    task.constraining = r.cf;
    task.goal_points = control::PoseGoalPoints(free, free.X_WB() * X_BA_goal);
    task.end = control::RelaxationConfigurationReached{{}, r.cf};
    task.max_steps = r.feasible ? request.spread_max_steps : request.sample_max_steps;
    task.escapes = false;
    control::MotionState state;
    state.X_WA = free.X_WB() * node.X_BA;
    ++r.samples_tried;
    control::MotionResult motion;
    try {
      motion = control::RunMotion(free, tws.Free(p), task, state, rng);
    } catch (const Error& e) {
      ++histogram[StrCat("motion rejected: ", e.what())];
      continue;
    }
    // The sample is where the motion ended. While the node has no usable configuration, a
    // motion that failed on the way (an unwanted contact, most often, or its budget) gives a
    // configuration it passed instead: it lies in the CF as well, and CheckConfiguration checks
    // it as any other. First the one backed off from what stopped it (arcs start there), then
    // the last good one. A further configuration must come from a motion that ended: one that
    // failed lies near what stopped it, a poor start for the arcs.
    std::string stopped;
    Pose X_BA_sample = free.X_WB().inverse() * motion.X_WA_passed;
    ConfigOutcome s;
    if (!motion.ok()) {
      if (motion.steps == 0 || r.feasible) {
        ++histogram[StrCat("motion ", control::MotionStatusName(motion.status))];
        continue;
      }
      const std::string status(control::MotionStatusName(motion.status));
      const Pose X_BA_back = free.X_WB().inverse() * motion.X_WA_backed_off;
      if (X_BA_back.matrix() != X_BA_sample.matrix()) {
        s = CheckConfiguration(p, tws, r.cf, X_BA_back, node_seed + k);
        if (!s.candidates.empty()) {
          X_BA_sample = X_BA_back;
          stopped = StrCat("its motion's configuration backed off from where it stopped, ", status);
        }
      }
      if (stopped.empty()) stopped = StrCat("its motion's last good configuration, ", status);
    }
    if (s.candidates.empty()) s = CheckConfiguration(p, tws, r.cf, X_BA_sample, node_seed + k);
    if (s.candidates.empty()) {
      const std::string reason(NodeReasonName(s.reason));
      ++histogram[stopped.empty() ? reason : StrCat(reason, " (", stopped, ")")];
    } else if (!r.feasible) {
      r.feasible = true;
      r.reason = NodeReason::kNone;
      r.message = StrCat(r.message, "; sample ", k, " is feasible",
                         stopped.empty() ? "" : StrCat(" (", stopped, ")"));
      r.sample = k;
      r.X_BA = X_BA_sample;
      r.ik_solutions = s.ik_solutions;
      r.candidates = std::move(s.candidates);
    } else {
      StateConfiguration sc;
      sc.origin = ConfigOrigin::kSample;
      sc.sample = k;
      sc.X_BA = X_BA_sample;
      sc.candidates = std::move(s.candidates);
      r.further.push_back(std::move(sc));
    }
  }
  if (!r.feasible) {
    std::string list;
    for (const auto& [what, count] : histogram) {
      list += StrCat(list.empty() ? "" : ", ", count, " ", what);
    }
    r.message = StrCat(r.message, "; ", request.samples, " sampled configurations: ", list);
  }
}

// Whether the node's CF holds at its own configuration with the contacts closed: when that
// configuration is compliant (`at`, CheckConfiguration's query there), its ECs' gaps are closed
// (contact::CloseContacts) and the CF found there is noted when it is another.
void CheckClosing(const Problem& p, const graph::GraphNode& node, const contact::ContactResult& at,
                  NodeResult& r) {
  const ControllerModel& held = *p.held;
  const double tol = held.params().contact_tolerance;
  const contact::ContactOptions options{tol, false};
  const Pose X_WA = held.X_WB() * node.X_BA;
  if (at.penetrating || at.ecs.empty() || !(at.cf == r.cf)) return;
  const contact::ClosedContacts closed =
      contact::CloseContacts(held.a(), held.b(), X_WA, held.X_WB(), at, options, kClosedGap * tol);
  if (closed.same_cf) return;
  r.tolerance_only = true;
  r.closed_cf = closed.result.cf;
  r.closed_penetrating = closed.result.penetrating;
}

NodeResult CheckNode(const Problem& p, ThreadWorkspace& tws, const graph::GraphNode& node,
                     const std::vector<const graph::GraphNode*>& neighbours,
                     const VerifyOptions& options, const Envelope& envelope) {
  const auto t0 = std::chrono::steady_clock::now();
  NodeResult r;
  r.id = node.id;
  r.cf = node.cf;
  r.cf.Canonicalize();
  r.X_BA = node.X_BA;
  const std::uint64_t node_seed =
      MixSeed(options.seed ^ kNodeSalt, static_cast<std::uint64_t>(node.id));
  ConfigOutcome own = CheckConfiguration(p, tws, r.cf, node.X_BA, node_seed);
  if (!r.cf.empty()) CheckClosing(p, node, own.contacts, r);
  r.ik_solutions = own.ik_solutions;
  if (!own.candidates.empty()) {
    r.feasible = true;
    r.candidates = std::move(own.candidates);
  } else {
    r.reason = own.reason;
    r.message = StrCat("its configuration: ", own.message);
  }
  if (own.reason != NodeReason::kNotCfCompliant) {
    if (options.arc_check == ArcCheck::kRelaxation && r.cf.empty()) {
      AddLiftedConfigurations(p, tws, node, neighbours, options, node_seed, r);
      if (!r.feasible && !r.further.empty()) {
        // A lifted configuration stands in for an unusable own one.
        StateConfiguration first = std::move(r.further.front());
        r.further.erase(r.further.begin());
        r.feasible = true;
        r.reason = NodeReason::kNone;
        r.message = StrCat(r.message, "; a lifted configuration is feasible");
        r.X_BA = first.X_BA;
        r.candidates = std::move(first.candidates);
        r.lifted_source = first.source;
      }
    }
    SampleConfigurations(p, tws, node, options, envelope, node_seed, r);
  }
  r.seconds = Seconds(t0);
  return r;
}

int Threads(const VerifyOptions& options) { return ResolveThreads(options.threads); }

// Runs body(i, workspace) for i in [0, n) on `threads` workers, each with its own workspace.
template <typename Body>
void ParallelFor(const Problem& p, int threads, size_t n, Body body) {
  std::vector<std::unique_ptr<ThreadWorkspace>> workspaces(ResolveThreads(threads));
  cfverify::ParallelFor(threads, n, [&](size_t i, int worker) {
    auto& ws = workspaces[worker];
    if (!ws) ws = std::make_unique<ThreadWorkspace>(p);
    body(i, *ws);
  });
}

void CheckProblem(const Problem& p) {
  if (p.held == nullptr || !p.held->held() || p.graph == nullptr) {
    throw Error(ErrorCode::kInvalidArgument,
                "verify: expected a held-A controller model and a graph");
  }
  if (p.free != nullptr && p.free->held()) {
    throw Error(ErrorCode::kInvalidArgument, "verify: the sampling model must be a free-A model");
  }
}

VectorXd MiddleOfRanges(const robot::RobotModel& robot) {
  VectorXd mid(robot.num_joints());
  for (int i = 0; i < robot.num_joints(); ++i) {
    const double lo = robot.lower_limits()[i], hi = robot.upper_limits()[i];
    mid[i] = std::isfinite(lo) && std::isfinite(hi) ? 0.5 * (lo + hi) : 0.0;
  }
  return mid;
}

// Progress reports from several threads, one at a time.
class Progress {
 public:
  Progress(const VerifyOptions& o, int nodes_total, int arcs_total)
      : fn_(o.progress), nodes_total_(nodes_total), arcs_total_(arcs_total) {}
  void Node() { Report(1, 0); }
  void Arc() { Report(0, 1); }
  void AddArcs(int n) {
    std::lock_guard lock(mutex_);
    arcs_total_ = n;
  }

 private:
  void Report(int nodes, int arcs) {
    if (!fn_) return;
    std::lock_guard lock(mutex_);
    nodes_done_ += nodes;
    arcs_done_ += arcs;
    fn_(nodes_done_, nodes_total_, arcs_done_, arcs_total_);
  }
  std::function<void(int, int, int, int)> fn_;
  std::mutex mutex_;
  int nodes_done_ = 0, nodes_total_ = 0, arcs_done_ = 0, arcs_total_ = 0;
};

// The checkpoint callbacks of VerifyOptions, one call at a time.
class Hooks {
 public:
  explicit Hooks(const VerifyOptions& o) : options_(o) {}
  void NodeDone(const NodeResult& r) {
    if (!options_.on_node_done) return;
    std::lock_guard lock(mutex_);
    options_.on_node_done(r);
  }
  void ArcDone(const ArcResult& r) {
    if (!options_.on_arc_done) return;
    std::lock_guard lock(mutex_);
    options_.on_arc_done(r);
  }

 private:
  const VerifyOptions& options_;
  std::mutex mutex_;
};

// The restored result of a node, if one was given and it is this node's.
const NodeResult* RestoredNode(const VerifyOptions& o, const graph::GraphNode& node,
                               const ContactFormation& canonical_cf) {
  if (o.restored_nodes == nullptr) return nullptr;
  const auto it = o.restored_nodes->find(node.id);
  if (it == o.restored_nodes->end() || it->second.id != node.id ||
      !(it->second.cf == canonical_cf)) {
    return nullptr;
  }
  return &it->second;
}

const ArcResult* RestoredArc(const VerifyOptions& o, int from, int to) {
  if (o.restored_arcs == nullptr) return nullptr;
  const auto it = o.restored_arcs->find({from, to});
  if (it == o.restored_arcs->end() || it->second.from != from || it->second.to != to ||
      it->second.status == ArcStatus::kUnchecked) {
    return nullptr;
  }
  return &it->second;
}

std::vector<NodeResult> CheckNodesImpl(const Problem& p, const VerifyOptions& options,
                                       std::optional<int>* start, Progress* progress,
                                       int* restored = nullptr) {
  CheckProblem(p);
  const graph::ContactStateGraph& g = *p.graph;
  const robot::RobotModel& robot = p.held->held()->robot();
  if (options.start && g.IndexOfId(*options.start) < 0) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat("verify: the start node ", *options.start, " is not in the graph"));
  }
  if (options.q_reference) robot.CheckJointVector(*options.q_reference, "verify: q_reference");
  const Envelope envelope = ComputeEnvelope(*p.held->held());
  std::vector<NodeResult> nodes(g.nodes.size());
  // Restored results first (the branch is chosen below, from the candidates, for all alike),
  // then the checks of the others.
  std::vector<size_t> todo;
  int num_restored = 0;
  for (size_t i = 0; i < g.nodes.size(); ++i) {
    ContactFormation cf = g.nodes[i].cf;
    cf.Canonicalize();
    if (const NodeResult* r = RestoredNode(options, g.nodes[i], cf)) {
      nodes[i] = *r;
      nodes[i].q = VectorXd();
      ++num_restored;
      if (progress) progress->Node();
    } else {
      todo.push_back(i);
    }
  }
  if (restored) *restored = num_restored;
  // Each node's neighbours in the graph (by id), for the free state's lifted configurations.
  std::vector<std::vector<const graph::GraphNode*>> neighbours(g.nodes.size());
  for (const graph::GraphArc& a : g.arcs) {
    const int f = g.IndexOfId(a.from), t = g.IndexOfId(a.to);
    if (f < 0 || t < 0) continue;  // Verify reports it
    neighbours[f].push_back(&g.nodes[t]);
    neighbours[t].push_back(&g.nodes[f]);
  }
  for (auto& list : neighbours) {
    std::sort(list.begin(), list.end(), [](auto* a, auto* b) { return a->id < b->id; });
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  Hooks hooks(options);
  ParallelFor(p, Threads(options), todo.size(), [&](size_t k, ThreadWorkspace& ws) {
    const size_t i = todo[k];
    nodes[i] = CheckNode(p, ws, g.nodes[i], neighbours[i], options, envelope);
    hooks.NodeDone(nodes[i]);
    if (progress) progress->Node();
  });

  // The start node: given, else the free state if feasible, else the lowest-id feasible node.
  std::optional<int> start_index;
  if (options.start) {
    const int i = g.IndexOfId(*options.start);
    if (nodes[i].feasible) start_index = i;
  } else {
    for (size_t i = 0; i < nodes.size(); ++i) {
      if (nodes[i].feasible && nodes[i].cf.empty() &&
          (!start_index || nodes[i].id < nodes[*start_index].id)) {
        start_index = static_cast<int>(i);
      }
    }
    if (!start_index) {
      for (size_t i = 0; i < nodes.size(); ++i) {
        if (nodes[i].feasible && (!start_index || nodes[i].id < nodes[*start_index].id)) {
          start_index = static_cast<int>(i);
        }
      }
    }
  }
  // The branches: nearest the reference (given, else the start node's branch, itself nearest
  // the middle of the joint ranges).
  VectorXd reference = options.q_reference ? *options.q_reference : MiddleOfRanges(robot);
  if (start_index) {
    NodeResult& s = nodes[*start_index];
    s.q = s.candidates[robot::NearestSolution(s.candidates, reference)];
    if (!options.q_reference) reference = s.q;
  }
  for (size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].feasible && (!start_index || static_cast<int>(i) != *start_index)) {
      nodes[i].q = nodes[i].candidates[robot::NearestSolution(nodes[i].candidates, reference)];
    }
    for (StateConfiguration& c : nodes[i].further) {
      c.q = c.candidates[robot::NearestSolution(c.candidates, reference)];
    }
  }
  if (start) {
    *start = options.start
                 ? options.start
                 : (start_index ? std::optional<int>(nodes[*start_index].id) : std::nullopt);
  }
  return nodes;
}

}  // namespace

std::vector<NodeResult> CheckNodes(const Problem& problem, const VerifyOptions& options,
                                   std::optional<int>* start) {
  return CheckNodesImpl(problem, options, start, nullptr);
}

namespace {

// One held relaxation; fills the motion fields of r (not from, to, the configurations).
void RunArcMotion(const Problem& p, ControllerWorkspace& ws, const control::RelaxationRequest& req,
                  std::uint64_t motion_seed, ArcResult& r) {
  std::mt19937_64 rng(motion_seed);
  try {
    control::RelaxationResult rr = control::RunRelaxation(*p.held, ws, req, rng);
    r.failed_phase = rr.failed_phase;
    r.phase_steps = rr.steps;
    r.steps = rr.steps[0] + rr.steps[1] + rr.steps[2];
    r.escapes = rr.escapes;
    r.phase2_unintended_springs = rr.ok() && rr.phase2_unintended_springs;
    r.message = rr.message;
    r.trajectory = std::move(rr.trajectory);
    r.reason = rr.ok() ? ArcReason::kNone : ArcReason::kMotionFailed;
    r.motion = rr.status;
    r.status = rr.ok() ? ArcStatus::kFeasible : ArcStatus::kInfeasible;
  } catch (const Error& e) {
    r.status = ArcStatus::kInfeasible;
    r.reason = ArcReason::kInvalidRequest;
    r.motion = control::MotionStatus::kSuccess;
    r.message = e.what();
  }
}

}  // namespace

ArcResult CheckArc(const Problem& p, ControllerWorkspace& ws, const NodeResult& from,
                   const NodeResult& to, const VerifyRequest& request) {
  const auto t0 = std::chrono::steady_clock::now();
  ArcResult r;
  r.from = from.id;
  r.to = to.id;
  if (!from.feasible || !to.feasible) {
    const NodeResult& bad = from.feasible ? to : from;
    r.status = ArcStatus::kInfeasible;
    r.reason = ArcReason::kInfeasibleNode;
    r.message = StrCat("node ", bad.id, " is infeasible (", NodeReasonName(bad.reason), ")");
    return r;
  }
  const std::uint64_t arc_seed =
      MixSeed(request.seed, static_cast<std::uint64_t>(from.id), static_cast<std::uint64_t>(to.id));
  control::RelaxationRequest req;
  req.from = from.cf;
  req.to = to.cf;
  if (request.arc_check == ArcCheck::kStrict) {
    req.q_start = from.q;
    req.q_goal = to.q;
    r.attempts = 1;
    RunArcMotion(p, ws, req, arc_seed, r);
    r.seconds = Seconds(t0);
    return r;
  }

  // The (start, target) pairs, nearest first. Without ECs to make (CF_j free of contact) the
  // target does not change the motion: one per start.
  struct Pair {
    double distance;
    int a, b;
  };
  std::vector<Pair> pairs;
  const int num_targets = to.cf.empty() ? 1 : NumConfigurations(to);
  for (int a = 0; a < NumConfigurations(from); ++a) {
    for (int b = 0; b < num_targets; ++b) {
      pairs.push_back(
          {ConfigDistance(*p.held, ConfigurationPose(from, a), ConfigurationPose(to, b)), a, b});
    }
  }
  std::stable_sort(pairs.begin(), pairs.end(),
                   [](const Pair& x, const Pair& y) { return x.distance < y.distance; });
  if (static_cast<int>(pairs.size()) > std::max(1, request.arc_attempts)) {
    pairs.resize(std::max(1, request.arc_attempts));
  }
  req.end = control::RelaxationEnd::kInCfj;
  req.max_steps = request.arc_max_steps;
  ArcResult first_failure;
  std::map<std::string, int> failures;
  for (size_t t = 0; t < pairs.size(); ++t) {
    ArcResult attempt = r;
    attempt.start_configuration = pairs[t].a;
    attempt.target_configuration = pairs[t].b;
    attempt.attempts = static_cast<int>(t) + 1;
    req.q_start = ConfigurationQ(from, pairs[t].a);
    req.q_goal = ConfigurationQ(to, pairs[t].b);
    RunArcMotion(p, ws, req, t == 0 ? arc_seed : MixSeed(arc_seed, t), attempt);
    if (attempt.status == ArcStatus::kFeasible) {
      attempt.seconds = Seconds(t0);
      return attempt;
    }
    ++failures[std::string(ArcReasonName(attempt))];
    if (t == 0) first_failure = std::move(attempt);
  }
  r = std::move(first_failure);
  r.attempts = static_cast<int>(pairs.size());
  if (pairs.size() > 1) {
    std::string list;
    for (const auto& [what, count] : failures) {
      list += StrCat(list.empty() ? "" : ", ", count, " ", what);
    }
    r.message = StrCat(r.message, " (", pairs.size(), " attempts: ", list, ")");
  }
  r.seconds = Seconds(t0);
  return r;
}

namespace {

// Feasibility-Check (paper, section VII): from each reached state, every arc to a feasible
// neighbour not yet labelled is checked (from its more constrained end, whichever end the
// traversal stands on); a feasible one labels the arc and the neighbour is reached. The arcs of
// one wave are checked in parallel by `check_batch`; each check depends only on its two nodes,
// so the labels are those of the recursive formulation.
template <typename CheckBatch>
void Traverse(const ArcIndex& x, int start_index, std::vector<ArcResult>& arcs, Progress& progress,
              CheckBatch&& check_batch) {
  std::vector<char> reached(x.incident.size(), 0);
  reached[start_index] = 1;
  std::vector<int> frontier{start_index};
  int total = 0;
  while (!frontier.empty()) {
    std::set<int> wave;
    for (int n : frontier) {
      for (int k : x.incident[n]) {
        if (arcs[k].status == ArcStatus::kUnchecked) wave.insert(k);
      }
    }
    const std::vector<int> batch(wave.begin(), wave.end());
    total += static_cast<int>(batch.size());
    progress.AddArcs(total);
    check_batch(batch);
    std::vector<int> next;
    for (int k : batch) {
      if (arcs[k].status != ArcStatus::kFeasible) continue;
      for (int n : {x.from[k], x.to[k]}) {
        if (!reached[n]) {
          reached[n] = 1;
          next.push_back(n);
        }
      }
    }
    std::sort(next.begin(), next.end());
    frontier = std::move(next);
  }
}

}  // namespace

VerifyResult Verify(const Problem& p, const VerifyOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  CheckProblem(p);
  const graph::ContactStateGraph& g = *p.graph;
  VerifyResult result;
  result.mode = options.mode;
  result.arc_check = options.arc_check;
  result.X_WB = p.held->X_WB();
  result.seed = options.seed;
  result.samples = options.samples;
  for (const robot::JointInfo& j : p.held->held()->robot().joints())
    result.joint_names.push_back(j.name);

  // Nodes.
  Progress progress(options, static_cast<int>(g.nodes.size()), 0);
  result.nodes = CheckNodesImpl(p, options, &result.start, &progress, &result.nodes_restored);
  result.node_seconds = Seconds(t0);
  const auto t_arcs = std::chrono::steady_clock::now();

  // Arcs: an arc with an infeasible end is infeasible without a motion.
  const ArcIndex x = internal::IndexArcs(g);
  result.arcs.resize(g.arcs.size());
  for (size_t k = 0; k < g.arcs.size(); ++k) {
    ArcResult& a = result.arcs[k];
    a.from = g.arcs[k].from;
    a.to = g.arcs[k].to;
    const NodeResult &f = result.nodes[x.from[k]], &t = result.nodes[x.to[k]];
    if (!f.feasible || !t.feasible) {
      const NodeResult& bad = f.feasible ? t : f;
      a.status = ArcStatus::kInfeasible;
      a.reason = ArcReason::kInfeasibleNode;
      a.message = StrCat("node ", bad.id, " is infeasible (", NodeReasonName(bad.reason), ")");
    }
  }
  Hooks hooks(options);
  auto check_batch = [&](const std::vector<int>& batch) {
    // Restored results are taken as they are; each check depends only on its two nodes, so a
    // restored result is the one the check would give.
    std::vector<int> todo;
    for (const int k : batch) {
      if (const ArcResult* r = RestoredArc(options, g.arcs[k].from, g.arcs[k].to)) {
        result.arcs[k] = *r;
        ++result.arcs_restored;
        progress.Arc();
      } else {
        todo.push_back(k);
      }
    }
    ParallelFor(p, Threads(options), todo.size(), [&](size_t i, ThreadWorkspace& ws) {
      const int k = todo[i];
      result.arcs[k] =
          CheckArc(p, ws.Held(p), result.nodes[x.from[k]], result.nodes[x.to[k]], options);
      // Only witnesses are kept.
      if (result.arcs[k].status != ArcStatus::kFeasible) {
        result.arcs[k].trajectory = std::vector<control::TrajectoryPoint>();
      }
      hooks.ArcDone(result.arcs[k]);
      progress.Arc();
    });
  };
  const int start_index = result.start ? g.IndexOfId(*result.start) : -1;
  const bool start_ok = start_index >= 0 && result.nodes[start_index].feasible;
  if (options.mode == Mode::kParallel) {
    std::vector<int> batch;
    for (size_t k = 0; k < result.arcs.size(); ++k) {
      if (result.arcs[k].status == ArcStatus::kUnchecked) batch.push_back(static_cast<int>(k));
    }
    progress.AddArcs(static_cast<int>(batch.size()));
    check_batch(batch);
  } else if (start_ok) {
    Traverse(x, start_index, result.arcs, progress, check_batch);
  }

  // Where each witness ends among its to-state's configurations: after the node check's ones,
  // one per feasible arc in graph order (relaxation); the to-state's chosen one (strict).
  std::vector<int> next_config(result.nodes.size());
  for (size_t i = 0; i < result.nodes.size(); ++i) {
    next_config[i] = NumConfigurations(result.nodes[i]);
  }
  for (size_t k = 0; k < result.arcs.size(); ++k) {
    ArcResult& a = result.arcs[k];
    if (a.status != ArcStatus::kFeasible) continue;
    a.end_configuration = options.arc_check == ArcCheck::kRelaxation ? next_config[x.to[k]]++ : 0;
  }
  if (start_ok) internal::FindReachable(p, options, x, start_index, result);
  result.arc_seconds = Seconds(t_arcs);
  result.seconds = Seconds(t0);
  return result;
}

std::string_view ViaName(ReachedConfig::Via via) {
  switch (via) {
    case ReachedConfig::Via::kStart:
      return "start";
    case ReachedConfig::Via::kJoin:
      return "join";
    case ReachedConfig::Via::kArcForward:
      return "arc";
    case ReachedConfig::Via::kArcReversed:
      return "arc_reversed";
  }
  return "?";
}

std::vector<std::vector<ListedConfiguration>> ListConfigurations(const VerifyResult& result) {
  std::set<ConfigRef> reached;
  for (const ReachedConfig& c : result.reached) reached.insert(c.config);
  std::map<int, int> index_of_id;
  for (size_t i = 0; i < result.nodes.size(); ++i) {
    index_of_id[result.nodes[i].id] = static_cast<int>(i);
  }
  std::vector<std::vector<ListedConfiguration>> out(result.nodes.size());
  for (size_t i = 0; i < result.nodes.size(); ++i) {
    const NodeResult& n = result.nodes[i];
    for (int k = 0; k < NumConfigurations(n); ++k) {
      ListedConfiguration c;
      if (k == 0) {
        c.origin = n.lifted_source >= 0 ? ConfigOrigin::kLifted
                   : n.sample > 0       ? ConfigOrigin::kSample
                                        : ConfigOrigin::kOwn;
        c.sample = n.sample;
        c.source = n.lifted_source;
      } else {
        const StateConfiguration& f = n.further[k - 1];
        c.origin = f.origin;
        c.sample = f.sample;
        c.source = f.source;
      }
      c.X_BA = ConfigurationPose(n, k);
      c.q = ConfigurationQ(n, k);
      c.reached = reached.count({static_cast<int>(i), k}) > 0;
      out[i].push_back(std::move(c));
    }
  }
  // Witness ends: Verify numbers them in graph order, after the node check's configurations.
  for (size_t k = 0; k < result.arcs.size(); ++k) {
    const ArcResult& a = result.arcs[k];
    const int i = index_of_id.at(a.to);
    if (a.status != ArcStatus::kFeasible || a.trajectory.empty() ||
        a.end_configuration < NumConfigurations(result.nodes[i])) {
      continue;
    }
    ListedConfiguration c;
    c.origin = ConfigOrigin::kArc;
    c.arc = static_cast<int>(k);
    c.X_BA = result.X_WB.inverse() * a.trajectory.back().X_WA;
    c.q = a.trajectory.back().q;
    c.reached = reached.count({i, a.end_configuration}) > 0;
    if (static_cast<int>(out[i].size()) != a.end_configuration) {
      throw Error(ErrorCode::kInternal,
                  StrCat("verify: arc ", a.from, " -> ", a.to, " ends at configuration ",
                         a.end_configuration, " of node ", a.to, ", which lists ", out[i].size()));
    }
    out[i].push_back(std::move(c));
  }
  return out;
}

std::vector<ChainSegment> ChainTo(const VerifyResult& result, int node_index) {
  int at = -1;
  for (size_t i = 0; i < result.reached.size(); ++i) {
    if (result.reached[i].config.node == node_index) {
      at = static_cast<int>(i);
      break;
    }
  }
  std::vector<ChainSegment> chain;
  for (; at >= 0 && result.reached[at].via != ReachedConfig::Via::kStart;
       at = result.reached[at].parent) {
    const ReachedConfig& r = result.reached[at];
    chain.push_back(
        {r.via == ReachedConfig::Via::kJoin ? ChainSegment::Kind::kJoin : ChainSegment::Kind::kArc,
         r.index, r.via == ReachedConfig::Via::kArcReversed});
  }
  std::reverse(chain.begin(), chain.end());
  return chain;
}

const std::vector<control::TrajectoryPoint>& SegmentTrajectory(const VerifyResult& result,
                                                               const ChainSegment& segment) {
  return segment.kind == ChainSegment::Kind::kJoin ? result.joins.at(segment.index).trajectory
                                                   : result.arcs.at(segment.index).trajectory;
}

std::vector<control::TrajectoryPoint> ChainTrajectory(const VerifyResult& result,
                                                      const std::vector<ChainSegment>& chain) {
  std::vector<control::TrajectoryPoint> out;
  for (const ChainSegment& s : chain) {
    const std::vector<control::TrajectoryPoint>& t = SegmentTrajectory(result, s);
    std::vector<control::TrajectoryPoint> segment(t.begin(), t.end());
    if (s.reversed) std::reverse(segment.begin(), segment.end());
    size_t first = 0;
    if (!out.empty() && !segment.empty() && out.back().q == segment.front().q) first = 1;
    out.insert(out.end(), segment.begin() + static_cast<std::ptrdiff_t>(first), segment.end());
  }
  return out;
}

}  // namespace cfverify::verify
