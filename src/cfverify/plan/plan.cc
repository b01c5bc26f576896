// The plan (docs/plan.md): the cheapest chain of verified motions to the goal, the approach from
// home, the segments and their timing.
#include "cfverify/plan/plan.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <queue>

#include <Eigen/SVD>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/plan/time_parameterization.h"
#include "cfverify/robot/kinematics.h"

namespace cfverify::plan {

namespace {

using control::TrajectoryPoint;
using Eigen::VectorXd;
using verify::ArcResult;
using verify::ArcStatus;
using verify::ChainSegment;
using verify::ConfigRef;
using verify::VerifyResult;

constexpr double kInf = std::numeric_limits<double>::infinity();

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

double Travel(const std::vector<TrajectoryPoint>& t) {
  double travel = 0.0;
  for (size_t k = 1; k < t.size(); ++k) travel += (t[k].q - t[k - 1].q).norm();
  return travel;
}

std::map<int, int> IndexOfId(const VerifyResult& r) {
  std::map<int, int> index;
  for (size_t i = 0; i < r.nodes.size(); ++i) index[r.nodes[i].id] = static_cast<int>(i);
  return index;
}

// The node index of the state a chain segment ends in, run as the chain runs it.
int EndNode(const VerifyResult& r, const std::map<int, int>& index, const ChainSegment& s) {
  if (s.kind == ChainSegment::Kind::kJoin) return r.joins[s.index].node;
  const ArcResult& a = r.arcs[s.index];
  return index.at(s.reversed ? a.from : a.to);
}

std::string NodeText(const VerifyResult& r, int index) {
  return StrCat(r.nodes[index].id, " ", r.nodes[index].cf.ToString());
}

// ---- The search ----

// The motions between configurations: joins and feasible arcs, both ways.
struct MotionGraph {
  std::map<ConfigRef, int> vertex;
  std::vector<ConfigRef> config;
  struct Edge {
    int to = -1;
    ChainMotion motion;
  };
  std::vector<std::vector<Edge>> edges;

  int Vertex(const ConfigRef& c) {
    const auto [it, added] = vertex.emplace(c, static_cast<int>(config.size()));
    if (added) {
      config.push_back(c);
      edges.emplace_back();
    }
    return it->second;
  }
  void Add(const ConfigRef& a, const ConfigRef& b, ChainSegment s, double travel, int steps) {
    const int u = Vertex(a), v = Vertex(b);
    const double cost = travel + kStepCost * steps;
    edges[u].push_back({v, {s, travel, steps, cost}});
    s.reversed = !s.reversed;
    edges[v].push_back({u, {s, travel, steps, cost}});
  }
};

MotionGraph BuildMotionGraph(const VerifyResult& r) {
  MotionGraph g;
  const std::map<int, int> index = IndexOfId(r);
  for (size_t j = 0; j < r.joins.size(); ++j) {
    const verify::JoinMotion& m = r.joins[j];
    g.Add({m.node, m.from}, {m.node, m.to}, {ChainSegment::Kind::kJoin, static_cast<int>(j), false},
          Travel(m.trajectory), m.steps);
  }
  for (size_t k = 0; k < r.arcs.size(); ++k) {
    const ArcResult& a = r.arcs[k];
    if (a.status != ArcStatus::kFeasible || a.end_configuration < 0 || a.trajectory.empty()) {
      continue;
    }
    g.Add({index.at(a.from), a.start_configuration}, {index.at(a.to), a.end_configuration},
          {ChainSegment::Kind::kArc, static_cast<int>(k), false}, Travel(a.trajectory), a.steps);
  }
  return g;
}

// Undirected arc distance of every node (index) from `goal` (-1: not connected).
std::vector<int> GraphDistances(const VerifyResult& r, const std::map<int, int>& index, int goal) {
  std::vector<std::vector<int>> adjacent(r.nodes.size());
  for (const ArcResult& a : r.arcs) {
    adjacent[index.at(a.from)].push_back(index.at(a.to));
    adjacent[index.at(a.to)].push_back(index.at(a.from));
  }
  std::vector<int> dist(r.nodes.size(), -1);
  dist[goal] = 0;
  std::deque<int> queue{goal};
  while (!queue.empty()) {
    const int u = queue.front();
    queue.pop_front();
    for (const int v : adjacent[u]) {
      if (dist[v] < 0) {
        dist[v] = dist[u] + 1;
        queue.push_back(v);
      }
    }
  }
  return dist;
}

std::string ArcText(const ArcResult& a) {
  std::string text = StrCat(a.from, "->", a.to, " ", verify::ArcStatusName(a.status));
  if (a.status == ArcStatus::kInfeasible) {
    std::string message = a.message;
    if (message.size() > 160) message = message.substr(0, 157) + "...";
    text += StrCat(" (", verify::ArcReasonName(a), message.empty() ? "" : ": ", message, ")");
  }
  return text;
}

// Why no chain reaches the goal: the reachable states nearest it, and the arcs between them
// and the goal on shortest graph paths.
std::string NoChainMessage(const VerifyResult& r, int goal, const std::string& where) {
  const std::map<int, int> index = IndexOfId(r);
  const std::vector<int> dist = GraphDistances(r, index, goal);
  int nearest = -1;
  std::vector<int> near;
  for (const int id : r.reachable_nodes) {
    const int i = index.at(id);
    if (dist[i] < 0) continue;
    if (nearest < 0 || dist[i] < nearest) {
      nearest = dist[i];
      near.clear();
    }
    if (dist[i] == nearest) near.push_back(i);
  }
  std::string message = StrCat(where, ": goal state ", NodeText(r, goal),
                               " is not reached: no chain of verified motions leads to it from "
                               "the start state");
  if (r.start) message += StrCat(" ", *r.start);
  if (near.empty()) return message + "; no reachable state is connected to it in the graph";
  message += StrCat("; the reachable states nearest to it (", nearest, " arc",
                    nearest == 1 ? "" : "s", " away): ");
  for (size_t k = 0; k < near.size() && k < 5; ++k) {
    message += StrCat(k ? ", " : "", NodeText(r, near[k]));
  }
  if (near.size() > 5) message += StrCat(" and ", near.size() - 5, " more");
  // Arcs on shortest paths between those states and the goal.
  std::vector<const ArcResult*> toward;
  for (const ArcResult& a : r.arcs) {
    const int u = dist[index.at(a.from)], v = dist[index.at(a.to)];
    if (u >= 0 && v >= 0 && std::abs(u - v) == 1 && std::max(u, v) <= nearest) {
      toward.push_back(&a);
    }
  }
  // Nearest the goal first.
  std::stable_sort(toward.begin(), toward.end(), [&](const ArcResult* x, const ArcResult* y) {
    return std::min(dist[index.at(x->from)], dist[index.at(x->to)]) <
           std::min(dist[index.at(y->from)], dist[index.at(y->to)]);
  });
  message += "; arcs toward it: ";
  for (size_t k = 0; k < toward.size() && k < 8; ++k) {
    message += StrCat(k ? "; " : "", ArcText(*toward[k]));
  }
  if (toward.size() > 8) message += StrCat("; and ", toward.size() - 8, " more");
  return message;
}

// ---- Segments ----

// A point of the plan's path and what the controller does on the step that reaches it.
struct PathPoint {
  VectorXd q;
  bool has_pose = false;
  Pose X_WA = Pose::Identity();
  SegmentKind kind = SegmentKind::kFree;
  contact::ContactFormation cf;
};

bool SameLabel(const PathPoint& a, const PathPoint& b) { return a.kind == b.kind && a.cf == b.cf; }

// Contacts at q in the tool frame, and the ECs of the contact query.
std::vector<ToolContact> ContactsAt(const control::ControllerModel& held,
                                    robot::RobotWorkspace& rws, const VectorXd& q,
                                    const Pose& X_WA) {
  const contact::ContactResult c = contact::DetectContacts(
      held.a(), held.b(), X_WA, held.X_WB(), {held.params().contact_tolerance, false});
  const Pose X_WT = robot::ForwardKinematics(held.held()->robot(), rws, q);
  const Pose X_TW = X_WT.inverse();
  std::vector<ToolContact> out;
  for (const contact::ElementaryContact& ec : c.ecs) {
    ToolContact t;
    t.type = ec.type;
    t.a = ec.a;
    t.b = ec.b;
    t.p_T = X_TW * ec.point_W();
    t.n_T = X_TW.linear() * ec.nhat_BA_W;
    out.push_back(t);
  }
  return out;
}

// The wrenches the contacts can exert on A (at T's origin, in T) span the constrained
// directions; the twists they leave free are their null space.
void Directions(const std::vector<ToolContact>& contacts,
                std::vector<Eigen::Matrix<double, 6, 1>>* constrained,
                std::vector<Eigen::Matrix<double, 6, 1>>* free) {
  constrained->clear();
  free->clear();
  Eigen::MatrixXd M(static_cast<Eigen::Index>(contacts.size()), 6);
  for (size_t k = 0; k < contacts.size(); ++k) {
    M.row(static_cast<Eigen::Index>(k)) << contacts[k].n_T.transpose(),
        contacts[k].p_T.cross(contacts[k].n_T).transpose();
  }
  int rank = 0;
  Eigen::MatrixXd V = Eigen::MatrixXd::Identity(6, 6);
  if (!contacts.empty()) {
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeFullV);
    V = svd.matrixV();
    const Eigen::VectorXd& sigma = svd.singularValues();
    for (Eigen::Index i = 0; i < sigma.size(); ++i) {
      if (sigma[i] > 1e-6 * sigma[0]) ++rank;
    }
  }
  for (int i = 0; i < 6; ++i) {
    (i < rank ? constrained : free)->push_back(V.col(i));
  }
}

}  // namespace

std::string_view SegmentKindName(SegmentKind kind) {
  return kind == SegmentKind::kFree ? "free" : "compliant";
}

PlanRequest MakePlanRequest(const scenario::PlanSpec& spec, const robot::RobotModel& robot,
                            const graph::ContactStateGraph& graph) {
  const auto fail = [](const std::string& m) { throw Error(ErrorCode::kInvalidScenario, m); };
  const int n = robot.num_joints();
  const std::string section = spec.where.empty() ? std::string("plan") : spec.where + ": plan";
  // One value for every joint, or one per joint.
  const auto per_joint = [&](const std::vector<double>& values, const char* key) {
    if (values.size() != 1 && values.size() != static_cast<size_t>(n)) {
      fail(StrCat(section, ".", key, ": expected 1 or ", n, " numbers (one per joint), got ",
                  values.size()));
    }
    VectorXd out(n);
    for (int j = 0; j < n; ++j) out[j] = values[values.size() == 1 ? 0 : j];
    return out;
  };
  PlanRequest request;
  if (!spec.home) fail(StrCat(section, ": missing required key 'home' (or give --home)"));
  request.q_home = *spec.home;
  request.home_where =
      StrCat("plan.home (", spec.home_where.empty() ? "--home" : spec.home_where, ")");
  if (request.q_home.size() != n) {
    fail(
        StrCat(request.home_where, ": expected ", n, " joint values, got ", request.q_home.size()));
  }
  request.goal_where =
      StrCat("plan.goal (", spec.goal_where.empty() ? "--goal" : spec.goal_where, ")");
  if (spec.goal_id) {
    if (graph.IndexOfId(*spec.goal_id) < 0) {
      fail(StrCat(request.goal_where, ": the graph has no state ", *spec.goal_id));
    }
    request.goal = *spec.goal_id;
  } else if (spec.goal_cf) {
    const int i = graph.IndexOfCf(*spec.goal_cf);
    if (i < 0) {
      fail(StrCat(request.goal_where, ": no state of the graph has the CF ",
                  spec.goal_cf->ToString()));
    }
    request.goal = graph.nodes[i].id;
  } else {
    fail(StrCat(section, ": missing required key 'goal' (a state id or a CF; or give --goal)"));
  }
  if (spec.max_acceleration.empty()) {
    fail(StrCat(section,
                ": missing required key 'max_acceleration' (rad/s^2: a URDF has no "
                "acceleration limits)"));
  }
  request.max_acceleration = per_joint(spec.max_acceleration, "max_acceleration");
  request.max_velocity = VectorXd(n);
  const VectorXd fallback =
      spec.max_velocity.empty() ? VectorXd::Zero(n) : per_joint(spec.max_velocity, "max_velocity");
  for (int j = 0; j < n; ++j) {
    const double urdf = robot.joints()[j].max_velocity;
    request.max_velocity[j] = urdf > 0 ? urdf : fallback[j];
    if (!(request.max_velocity[j] > 0)) {
      fail(StrCat(section, ": joint '", robot.joints()[j].name,
                  "' has no velocity limit in the URDF: give plan.max_velocity"));
    }
  }
  request.velocity_scaling = spec.velocity_scaling;
  request.acceleration_scaling = spec.acceleration_scaling;
  request.compliant_speed = spec.compliant_speed;
  request.clearance = spec.clearance;
  request.seed = spec.seed;
  request.max_iterations = spec.max_iterations;
  request.resolution = spec.resolution;
  return request;
}

std::optional<PlanChain> FindCheapestChain(const VerifyResult& result, int goal_index) {
  if (result.reached.empty()) return std::nullopt;
  MotionGraph g = BuildMotionGraph(result);
  const int source = g.Vertex(result.reached.front().config);
  const size_t n = g.config.size();
  std::vector<double> cost(n, kInf);
  std::vector<int> parent(n, -1);
  std::vector<ChainMotion> via(n);
  // Dijkstra; ties broken by vertex number (configuration order), so the chain is unique.
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  cost[source] = 0.0;
  queue.push({0.0, source});
  while (!queue.empty()) {
    const auto [c, u] = queue.top();
    queue.pop();
    if (c > cost[u]) continue;
    for (const MotionGraph::Edge& e : g.edges[u]) {
      const double next = c + e.motion.cost;
      if (next < cost[e.to]) {
        cost[e.to] = next;
        parent[e.to] = u;
        via[e.to] = e.motion;
        queue.push({next, e.to});
      }
    }
  }
  // The goal's configuration 0 if reached, else its cheapest one.
  int target = -1;
  const auto own = g.vertex.find({goal_index, 0});
  if (own != g.vertex.end() && cost[own->second] < kInf) {
    target = own->second;
  } else {
    for (size_t v = 0; v < n; ++v) {
      if (g.config[v].node == goal_index && cost[v] < kInf &&
          (target < 0 || cost[v] < cost[target])) {
        target = static_cast<int>(v);
      }
    }
  }
  if (target < 0) return std::nullopt;
  PlanChain chain;
  chain.goal_config = g.config[target];
  chain.cost = cost[target];
  for (int v = target; v != source; v = parent[v]) chain.motions.push_back(via[v]);
  std::reverse(chain.motions.begin(), chain.motions.end());
  return chain;
}

robot::CollisionScene MakePlanningScene(const control::ControllerModel& held,
                                        const std::vector<robot::EnvironmentObject>& obstacles) {
  if (!held.held()) {
    throw Error(ErrorCode::kInvalidArgument, "MakePlanningScene: the model holds no A");
  }
  robot::CollisionSceneSpec spec;
  spec.environment.push_back({"B", robot::ObjectShape::Mesh(held.b().poly().mesh()), held.X_WB()});
  robot::HeldObject a;
  a.name = "A";
  a.shape = robot::ObjectShape::Mesh(held.a().poly().mesh());
  a.X_tip_A = held.held()->X_tip_A();
  a.check_against.push_back("B");
  for (const robot::EnvironmentObject& o : obstacles) {
    spec.environment.push_back(o);
    a.check_against.push_back(o.name);
  }
  spec.held = std::move(a);
  return robot::CollisionScene(held.held()->robot(), spec);
}

Plan MakePlan(const verify::Problem& problem, const VerifyResult& result,
              const robot::CollisionScene& scene, const PlanRequest& request) {
  const control::ControllerModel& held = *problem.held;
  const robot::RobotModel& robot = held.held()->robot();
  const int n = robot.num_joints();
  const auto bad = [](const std::string& m) { throw Error(ErrorCode::kInvalidArgument, m); };
  if (request.q_home.size() != n) {
    bad(StrCat(request.home_where, ": ", request.q_home.size(), " joint values for a robot of ", n,
               " joints"));
  }
  if (request.max_velocity.size() != n || request.max_acceleration.size() != n ||
      !(request.max_velocity.array() > 0).all() || !(request.max_acceleration.array() > 0).all() ||
      !request.max_velocity.allFinite() || !request.max_acceleration.allFinite()) {
    bad(StrCat("plan: the velocity and acceleration limits must be ", n, " numbers > 0"));
  }
  if (!(request.velocity_scaling > 0 && request.velocity_scaling <= 1) ||
      !(request.acceleration_scaling > 0 && request.acceleration_scaling <= 1)) {
    bad("plan: velocity_scaling and acceleration_scaling must lie in (0, 1]");
  }
  if (!(request.compliant_speed > 0) || !(request.clearance > 0)) {
    bad("plan: compliant_speed and clearance must be > 0");
  }
  const std::map<int, int> index = IndexOfId(result);
  const auto goal_it = index.find(request.goal);
  if (goal_it == index.end()) {
    bad(StrCat(request.goal_where, ": the graph has no state ", request.goal));
  }
  Plan plan;
  plan.joint_names = result.joint_names;
  plan.goal = goal_it->second;
  plan.max_velocity = request.max_velocity * request.velocity_scaling;
  plan.max_acceleration = request.max_acceleration * request.acceleration_scaling;
  plan.compliant_speed = request.compliant_speed;
  plan.clearance = request.clearance;

  // ---- The chain ----
  auto t0 = std::chrono::steady_clock::now();
  const verify::NodeResult& goal = result.nodes[plan.goal];
  if (!goal.feasible) {
    throw Error(
        ErrorCode::kNoPlan,
        StrCat(request.goal_where, ": goal state ", NodeText(result, plan.goal), " is infeasible (",
               verify::NodeReasonName(goal.reason), "): ", goal.message));
  }
  if (!result.start || result.reached.empty()) {
    throw Error(ErrorCode::kNoPlan, "the verification has no start state: no state is feasible");
  }
  plan.start = result.reached.front().config.node;
  if (!result.nodes[plan.start].cf.empty()) {
    throw Error(ErrorCode::kNoPlan,
                StrCat("the verification's start state ", NodeText(result, plan.start),
                       " is not the free state: a plan starts in free space (give the graph a "
                       "state with no contact, or leave verify.start at its default)"));
  }
  std::optional<PlanChain> chain = FindCheapestChain(result, plan.goal);
  if (!chain)
    throw Error(ErrorCode::kNoPlan, NoChainMessage(result, plan.goal, request.goal_where));
  plan.chain = std::move(*chain);
  plan.goal_config = plan.chain.goal_config;
  plan.states.push_back(plan.start);
  for (const ChainMotion& m : plan.chain.motions) {
    const int node = EndNode(result, index, m.segment);
    if (plan.states.back() != node) plan.states.push_back(node);
  }
  plan.search_seconds = Seconds(t0);

  // ---- The approach: home to the start configuration ----
  t0 = std::chrono::steady_clock::now();
  const std::vector<std::vector<verify::ListedConfiguration>> configs =
      verify::ListConfigurations(result);
  const ConfigRef start_config = result.reached.front().config;
  const VectorXd& q_start = configs[start_config.node][start_config.config].q;
  robot::CollisionWorkspace cws(scene);
  if (const std::string problem_text =
          ApproachStateProblem(scene, cws, request.q_home, request.clearance);
      !problem_text.empty()) {
    throw Error(ErrorCode::kNoPlan,
                StrCat(request.home_where, ": the home posture is not clear: ", problem_text));
  }
  ApproachRequest ar;
  ar.q_start = request.q_home;
  ar.q_goal = q_start;
  ar.clearance = request.clearance;
  ar.resolution = request.resolution;
  ar.seed = request.seed;
  ar.max_iterations = request.max_iterations;
  plan.approach = PlanApproach(scene, ar);
  if (!plan.approach.ok) {
    throw Error(ErrorCode::kNoPlan,
                StrCat("no approach from the home posture to the start configuration of state ",
                       NodeText(result, plan.start), ": ", plan.approach.message));
  }
  plan.approach_seconds = Seconds(t0);

  // ---- The path, labelled point by point ----
  t0 = std::chrono::steady_clock::now();
  // Runs of points with one label within one motion become segments; segment k's waypoints are
  // the last point of the segment before and its own points.
  struct Run {
    std::vector<PathPoint> points;  // the first is the previous run's last
    std::string source;
    int arc = -1, join = -1, node = -1;
    SegmentKind kind = SegmentKind::kFree;
    contact::ContactFormation cf;                      // the CF of its points
    std::vector<contact::ContactFormation> transient;  // CFs of one-step runs merged into it
  };
  std::vector<Run> runs;
  {
    Run approach;
    approach.source = "approach";
    approach.node = plan.start;
    for (const VectorXd& q : plan.approach.path) {
      PathPoint p;
      p.q = q;
      approach.points.push_back(std::move(p));
    }
    runs.push_back(std::move(approach));
  }
  const unsigned near_kinds = robot::kEnvironmentPairs | robot::kHeldPairs;
  for (const ChainMotion& m : plan.chain.motions) {
    const ChainSegment& s = m.segment;
    std::vector<TrajectoryPoint> t = verify::SegmentTrajectory(result, s);
    if (s.reversed) std::reverse(t.begin(), t.end());
    Run proto;
    proto.node = EndNode(result, index, s);
    if (s.kind == ChainSegment::Kind::kJoin) {
      proto.source = "join";
      proto.join = s.index;
    } else {
      proto.source = s.reversed ? "arc_reversed" : "arc";
      proto.arc = s.index;
    }
    PathPoint last = runs.back().points.back();
    // Chain motions join exactly: a gap is a broken invariant of the verification.
    if (t.empty() || (t.front().q - last.q).norm() > 1e-9) {
      throw Error(ErrorCode::kInternal, StrCat("plan: the chain's ", proto.source,
                                               " motion does not start where the "
                                               "motion before it ends"));
    }
    std::vector<Run> motion_runs;
    for (size_t k = 1; k < t.size(); ++k) {
      PathPoint p{t[k].q, true, t[k].X_WA, SegmentKind::kCompliant, t[k].cf};
      if (p.cf.empty() && !robot::FindFirstWithin(scene, cws, p.q, request.clearance, near_kinds)) {
        p.kind = SegmentKind::kFree;
      }
      if (k == 1 || !SameLabel(p, motion_runs.back().points.back())) {
        Run run = proto;
        run.kind = p.kind;
        run.cf = p.cf;
        run.points.push_back(last);
        motion_runs.push_back(std::move(run));
      }
      motion_runs.back().points.push_back(p);
      last = p;
    }
    // A label held for one step only (an edge touched on the way to a face, say) is no segment
    // of its own: the step joins the next run of the motion (the last run's, the run before),
    // which then counts as compliant if either was, and lists the label as transient.
    for (size_t i = 0; i < motion_runs.size() && motion_runs.size() > 1;) {
      Run& run = motion_runs[i];
      if (run.points.size() != 2) {
        ++i;
        continue;
      }
      const bool last_run = i + 1 == motion_runs.size();
      Run& into = last_run ? motion_runs[i - 1] : motion_runs[i + 1];
      if (last_run) {
        into.points.push_back(run.points[1]);
      } else {
        into.points.front() = run.points[1];
        into.points.insert(into.points.begin(), run.points[0]);
      }
      if (run.kind == SegmentKind::kCompliant) into.kind = SegmentKind::kCompliant;
      run.transient.push_back(run.cf);
      for (const contact::ContactFormation& cf : run.transient) {
        if (cf != into.cf &&
            std::find(into.transient.begin(), into.transient.end(), cf) == into.transient.end()) {
          into.transient.push_back(cf);
        }
      }
      motion_runs.erase(motion_runs.begin() + static_cast<std::ptrdiff_t>(i));
    }
    for (Run& run : motion_runs) runs.push_back(std::move(run));
  }

  // ---- Timing, segment by segment, rest to rest ----
  robot::RobotWorkspace rws(robot);
  PathLimits limits{plan.max_velocity, plan.max_acceleration};
  double t_offset = 0.0;
  for (size_t k = 0; k < runs.size(); ++k) {
    const Run& run = runs[k];
    const SegmentKind kind = run.kind;
    std::vector<VectorXd> waypoints;
    for (const PathPoint& p : run.points) waypoints.push_back(p.q);
    // Compliant: no point of A faster than compliant_speed (C's speed plus the angular speed
    // times A's radius, per unit of joint-space path length, between consecutive points).
    std::vector<double> caps;
    if (kind == SegmentKind::kCompliant) {
      caps.assign(waypoints.size(), kInf);
      Pose X_WC_prev = Pose::Identity();
      for (size_t i = 0; i < run.points.size(); ++i) {
        const PathPoint& p = run.points[i];
        const Pose X_WA = p.has_pose ? p.X_WA : held.held()->PoseOfA(rws, p.q);
        const Pose X_WC = X_WA * Eigen::Translation3d(held.p_AC());
        if (i > 0) {
          const double length = (waypoints[i] - waypoints[i - 1]).norm();
          const double moved = control::DisplacementBound(held, X_WC_prev, X_WC);
          if (length > kMinWaypointGap && moved > 0) {
            const double cap = request.compliant_speed * length / moved;
            caps[i - 1] = std::min(caps[i - 1], cap);
            caps[i] = std::min(caps[i], cap);
          }
        }
        X_WC_prev = X_WC;
      }
    }
    const std::vector<TimedPoint> timed = TimeParameterize(waypoints, limits, caps);
    PlanSegment seg;
    seg.kind = kind;
    seg.source = run.source;
    seg.arc = run.arc;
    seg.join = run.join;
    seg.node = run.node;
    seg.cf = run.cf;
    seg.transient = run.transient;
    seg.first_row = plan.rows.empty() ? 0 : static_cast<int>(plan.rows.size()) - 1;
    seg.t_start = t_offset;
    // The previous segment's last row is this one's first: the robot runs this one from it.
    if (!plan.rows.empty()) plan.rows.back().segment = static_cast<int>(plan.segments.size());
    for (size_t i = 0; i < timed.size(); ++i) {
      if (i == 0 && !plan.rows.empty()) continue;
      plan.rows.push_back({t_offset + timed[i].t, timed[i].q, timed[i].qd, timed[i].qdd,
                           static_cast<int>(plan.segments.size())});
    }
    t_offset += timed.back().t;
    seg.t_end = t_offset;
    seg.last_row = static_cast<int>(plan.rows.size()) - 1;
    for (size_t i = 1; i < waypoints.size(); ++i)
      seg.travel += (waypoints[i] - waypoints[i - 1]).norm();
    if (kind == SegmentKind::kFree) {
      seg.why = k == 0 ? StrCat("approach planned by RRTConnect: every checked pair at least ",
                                request.clearance, " m apart")
                       : StrCat("every checked pair at least ", request.clearance, " m apart");
    } else if (seg.cf.empty()) {
      seg.why = StrCat("A within ", request.clearance,
                       " m of B, no contact: approach at the compliant speed");
    } else {
      const bool makes = run.points.front().cf != seg.cf;
      seg.why = StrCat(makes ? "makes " : "keeps ", seg.cf.ToString());
    }
    if (kind == SegmentKind::kCompliant && !seg.transient.empty()) {
      seg.why += " (passing";
      for (const contact::ContactFormation& cf : seg.transient) seg.why += " " + cf.ToString();
      seg.why += " for one step)";
    }
    if (kind == SegmentKind::kCompliant) {
      const auto pose = [&](const PathPoint& p) {
        return p.has_pose ? p.X_WA : held.held()->PoseOfA(rws, p.q);
      };
      seg.contacts_start = ContactsAt(held, rws, run.points.front().q, pose(run.points.front()));
      seg.contacts_end = ContactsAt(held, rws, run.points.back().q, pose(run.points.back()));
      Directions(seg.contacts_end, &seg.constrained, &seg.free);
    }
    plan.segments.push_back(std::move(seg));
  }
  // The last row closes the last segment.
  plan.duration = t_offset;
  plan.timing_seconds = Seconds(t0);
  return plan;
}

}  // namespace cfverify::plan
