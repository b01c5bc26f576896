// The chained reachability search (docs/verification.md, "Reachability"): a state is reached
// when a chain of witnesses leads to one of its configurations from the start configuration,
// each witness starting where the chain stands, or where a join motion inside the state takes it.
#include <algorithm>
#include <deque>
#include <map>
#include <random>
#include <set>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/common/random.h"
#include "cfverify/control/free_path.h"
#include "cfverify/control/self_motion.h"
#include "cfverify/verify/verify_internal.h"

namespace cfverify::verify::internal {

namespace {

using control::TrajectoryPoint;
using Eigen::VectorXd;
using Via = ReachedConfig::Via;

constexpr std::uint64_t kJoinSalt = 0x6a6f696e2d6d6f76ULL;  // join motions' own seed stream
constexpr int kJoinMaxSteps = 50000;                        // step budget of one join motion
constexpr int kJoinPhase = 0;                               // the phase join rows record

class Search {
 public:
  Search(const Problem& p, const VerifyRequest& request, const ArcIndex& x, VerifyResult& result)
      : p_(p),
        request_(request),
        x_(x),
        result_(result),
        ws_(*p.held),
        lift_(ComputeLiftSpec(*p.held, request)) {
    for (size_t k = 0; k < result.arcs.size(); ++k) {
      const ArcResult& a = result.arcs[k];
      if (a.status == ArcStatus::kFeasible &&
          a.end_configuration >= NumConfigurations(result.nodes[x.to[k]])) {
        end_arc_[{x.to[k], a.end_configuration}] = static_cast<int>(k);
      }
    }
  }

  void Run(int start_index) {
    const NodeResult& start = result_.nodes[start_index];
    // The start configuration: the free state's first lifted one (clear of B), else the chosen.
    int c0 = 0;
    for (size_t i = 0; i < start.further.size(); ++i) {
      if (start.further[i].origin == ConfigOrigin::kLifted) {
        c0 = static_cast<int>(i) + 1;
        break;
      }
    }
    Reach({start_index, c0}, Via::kStart, -1, -1);
    std::vector<char> node_reached(result_.nodes.size(), 0);
    node_reached[start_index] = 1;
    std::deque<int> queue{start_index};
    while (!queue.empty()) {
      const int s = queue.front();
      queue.pop_front();
      for (const int k : x_.incident[s]) {
        const ArcResult& arc = result_.arcs[k];
        if (arc.status != ArcStatus::kFeasible) continue;
        const bool forward = x_.from[k] == s;
        const int t = forward ? x_.to[k] : x_.from[k];
        if (node_reached[t]) continue;
        // Forward: the witness starts at its start configuration in s and ends at its end in
        // t. Reversed: it runs from its end in s back to its start in t.
        const ConfigRef need{s, forward ? arc.start_configuration : arc.end_configuration};
        const int at = EnsureReached(need);
        if (at < 0) continue;
        Reach({t, forward ? arc.end_configuration : arc.start_configuration},
              forward ? Via::kArcForward : Via::kArcReversed, k, at);
        node_reached[t] = 1;
        queue.push_back(t);
      }
    }
    // A feasible arc of a reached state is reachable when a chain leads to its witness's start:
    // join the start configurations the search did not pass through (graph order). An arc whose
    // start no join reaches stays unreachable, although both its states are reached.
    std::vector<char> start_reached(result_.arcs.size(), 0);
    for (size_t k = 0; k < result_.arcs.size(); ++k) {
      const ArcResult& arc = result_.arcs[k];
      if (arc.status == ArcStatus::kFeasible && node_reached[x_.from[k]]) {
        start_reached[k] = EnsureReached({x_.from[k], arc.start_configuration}) >= 0;
      }
    }
    for (size_t i = 0; i < node_reached.size(); ++i) {
      if (node_reached[i]) result_.reachable_nodes.push_back(result_.nodes[i].id);
    }
    for (size_t k = 0; k < result_.arcs.size(); ++k) {
      if (start_reached[k] && node_reached[x_.to[k]]) {
        result_.reachable_arcs.emplace_back(result_.arcs[k].from, result_.arcs[k].to);
      }
    }
    std::sort(result_.reachable_nodes.begin(), result_.reachable_nodes.end());
    std::sort(result_.reachable_arcs.begin(), result_.reachable_arcs.end());
  }

 private:
  int Reach(const ConfigRef& c, Via via, int index, int parent) {
    const int i = static_cast<int>(result_.reached.size());
    result_.reached.push_back({c, via, index, parent});
    reached_[c] = i;
    return i;
  }

  // The pose (B's frame) and joint vector of a configuration: the node check's, or an arc's
  // witness end.
  Pose PoseOf(const ConfigRef& c) const {
    const NodeResult& n = result_.nodes[c.node];
    if (c.config < NumConfigurations(n)) return ConfigurationPose(n, c.config);
    return p_.held->X_WB().inverse() * WitnessEnd(c).X_WA;
  }
  const VectorXd& QOf(const ConfigRef& c) const {
    const NodeResult& n = result_.nodes[c.node];
    if (c.config < NumConfigurations(n)) return ConfigurationQ(n, c.config);
    return WitnessEnd(c).q;
  }
  const TrajectoryPoint& WitnessEnd(const ConfigRef& c) const {
    return result_.arcs[end_arc_.at({c.node, c.config})].trajectory.back();
  }

  // The reached index of `need`, joining it to the nearest reached configurations of its state
  // (two at most) when it is not reached yet; -1 when no join succeeds.
  int EnsureReached(const ConfigRef& need) {
    if (auto it = reached_.find(need); it != reached_.end()) return it->second;
    // Nearest first: directly inside a contact state; along the lifted path (up, across,
    // down) in the free state.
    const control::ControllerModel& held = *p_.held;
    const bool free = result_.nodes[need.node].cf.empty();
    std::vector<std::pair<double, int>> sources;
    const Pose X_BA_need = PoseOf(need);
    const Pose X_BA_need_up = Lifted(held, lift_, X_BA_need);
    for (const auto& [c, i] : reached_) {
      if (c.node != need.node) continue;
      const Pose X_BA = PoseOf(c);
      double d = ConfigDistance(held, X_BA, X_BA_need);
      if (free && d >= lift_.clearance) {
        const Pose X_BA_up = Lifted(held, lift_, X_BA);
        d = ConfigDistance(held, X_BA_need, X_BA_need_up) +
            ConfigDistance(held, X_BA_need_up, X_BA_up) + ConfigDistance(held, X_BA_up, X_BA);
      }
      sources.emplace_back(d, i);
    }
    std::sort(sources.begin(), sources.end());
    for (size_t k = 0; k < sources.size() && k < 2; ++k) {
      const int from = sources[k].second;
      const ConfigRef src = result_.reached[from].config;
      if (!tried_.insert({src, need}).second) continue;
      if (std::optional<JoinMotion> join = Join(src, need)) {
        result_.joins.push_back(std::move(*join));
        return Reach(need, Via::kJoin, static_cast<int>(result_.joins.size()) - 1, from);
      }
    }
    return -1;
  }

  // A motion inside the state from `dst` to `src`, run backwards: it starts away from the
  // contacts `dst` may lie next to (an arc's end sits just past the break distance) and ends
  // within the goal tolerance of `src`, whose exact joint vector then opens the chain.
  std::optional<JoinMotion> Join(const ConfigRef& src, const ConfigRef& dst) {
    const control::ControllerModel& held = *p_.held;
    const contact::ContactFormation& cf = result_.nodes[dst.node].cf;
    const Pose X_WA_src = held.X_WB() * PoseOf(src);
    std::vector<TrajectoryPoint> trajectory;
    int steps = 0;
    if (cf.empty()) {
      // Free state: straight to src when it is nearer than the lift clearance, else (or when
      // that fails) up, across above B, down: straight segments.
      control::FreePathResult path;
      path.status = control::MotionStatus::kInvalidStart;
      if (ConfigDistance(held, PoseOf(src), PoseOf(dst)) < lift_.clearance) {
        path = control::RunFreePath(held, ws_, QOf(dst), {X_WA_src}, kJoinPhase, kJoinMaxSteps);
      }
      if (!path.ok()) {
        const std::vector<Pose> waypoints{held.X_WB() * Lifted(held, lift_, PoseOf(dst)),
                                          held.X_WB() * Lifted(held, lift_, PoseOf(src)), X_WA_src};
        path = control::RunFreePath(held, ws_, QOf(dst), waypoints, kJoinPhase, kJoinMaxSteps);
      }
      if (!path.ok()) return std::nullopt;
      trajectory = std::move(path.trajectory);
      steps = path.steps;
    } else {
      control::MotionTask task;
      task.phase = kJoinPhase;
      task.constraining = cf;
      task.goal_points = control::PoseGoalPoints(held, X_WA_src);
      task.avoid_unintended = false;
      task.end = control::GoalReached{cf};
      task.max_steps = kJoinMaxSteps;
      control::MotionState state;
      state.q = QOf(dst);
      state.X_WA = held.held()->PoseOfA(*ws_.robot_ws, state.q);
      std::mt19937_64 rng(MixSeed(
          request_.seed ^ kJoinSalt, static_cast<std::uint64_t>(result_.nodes[dst.node].id),
          MixSeed(static_cast<std::uint64_t>(src.config), static_cast<std::uint64_t>(dst.config))));
      control::MotionResult motion;
      try {
        motion = control::RunMotion(held, ws_, task, state, rng, &trajectory);
      } catch (const Error&) {
        return std::nullopt;
      }
      if (!motion.ok()) return std::nullopt;
      steps = motion.steps;
    }
    // The motion ends within the goal tolerance of src, at src's joint vector but for one joint
    // step, or (a redundant arm) elsewhere on the self-motion of nearly src's pose: a
    // self-motion then moves the joints there, A kept in the state. It fails when the arm ended
    // in another branch.
    const VectorXd& q_src = QOf(src);
    int self_motion_steps = 0;
    if ((trajectory.back().q - q_src).lpNorm<Eigen::Infinity>() > control::kMaxJointStep) {
      control::SelfMotionResult self = control::RunSelfMotion(held, ws_, trajectory.back().q, q_src,
                                                              cf, kJoinPhase, kJoinMaxSteps);
      if (!self.ok()) return std::nullopt;
      trajectory.insert(trajectory.end(), self.trajectory.begin() + 1, self.trajectory.end());
      steps += self.steps;
      self_motion_steps = self.steps;
    }
    std::reverse(trajectory.begin(), trajectory.end());
    if (trajectory.front().q != q_src) {
      trajectory.insert(trajectory.begin(), TrajectoryPoint{kJoinPhase, X_WA_src, q_src, cf});
      ++steps;
    }
    JoinMotion join;
    join.node = dst.node;
    join.from = src.config;
    join.to = dst.config;
    join.steps = steps;
    join.self_motion_steps = self_motion_steps;
    join.trajectory = std::move(trajectory);
    return join;
  }

  const Problem& p_;
  const VerifyRequest& request_;
  const ArcIndex& x_;
  VerifyResult& result_;
  control::ControllerWorkspace ws_;
  LiftSpec lift_;
  std::map<ConfigRef, int> end_arc_;                 // arc-end configuration -> arc index
  std::map<ConfigRef, int> reached_;                 // configuration -> index into result.reached
  std::set<std::pair<ConfigRef, ConfigRef>> tried_;  // joins run (src, dst)
};

}  // namespace

void FindReachable(const Problem& p, const VerifyRequest& request, const ArcIndex& x,
                   int start_index, VerifyResult& result) {
  Search(p, request, x, result).Run(start_index);
}

}  // namespace cfverify::verify::internal
