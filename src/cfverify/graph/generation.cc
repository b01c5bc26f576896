#include "cfverify/graph/generation.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <set>
#include <string>
#include <string_view>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/common/parallel.h"
#include "cfverify/common/random.h"
#include "cfverify/control/relaxation.h"
#include "cfverify/graph/neighbour_rules.h"

namespace cfverify::graph {

using contact::ContactFormation;
using contact::ContactOptions;
using contact::ContactResult;
using control::ControllerModel;
using control::ControllerParams;
using control::ControllerWorkspace;
using control::MotionStatus;
using Eigen::Vector3d;
using Clock = std::chrono::steady_clock;

namespace {

// ---- Models and workspaces ----

// The model the generator moves A with: the caller's parameters, except that the instantaneous
// relaxation steers clear of elements that are not part of the motion (unintended springs), so
// that a representative configuration a few tolerances from another contact does not end the
// next relaxation in an unwanted contact (docs/generation.md).
std::unique_ptr<ControllerModel> GenerationModel(const ControllerModel& m) {
  ControllerParams p = m.params();
  p.relaxation_avoids_unintended = true;
  return std::make_unique<ControllerModel>(m.WithParams(p));
}

// The model seeds are settled with: the same, but with steps up to half the tolerance instead of
// the default quarter (A still cannot cross a contact unseen within one step) and the damping
// and mass re-derived for them, so that A moves twice as far per step while it is
// pressed into B. Only the seed's end state matters, not the path. Adaptive steps, when the
// caller's parameters have them, apply as in any free motion: A slides along B in long steps
// while nothing else is near.
std::unique_ptr<ControllerModel> SettleModel(const ControllerModel& m) {
  ControllerParams p = m.params();
  p.max_step_fraction = std::max(p.max_step_fraction, 0.5);
  p.linear_damping = p.angular_damping = p.mass = 0.0;  // 0: scaled to the new largest step
  return std::make_unique<ControllerModel>(m.WithParams(p));
}

// One controller workspace per worker of ParallelFor, made when the worker first needs it.
struct Workspaces {
  Workspaces(const ControllerModel& m, int workers) : model(&m), by_worker(workers) {}
  ControllerWorkspace& of(int worker) {
    auto& ws = by_worker[worker];
    if (!ws) ws = std::make_unique<ControllerWorkspace>(*model);
    return *ws;
  }
  const ControllerModel* model;
  std::vector<std::unique_ptr<ControllerWorkspace>> by_worker;
};

ContactResult Detect(const ControllerModel& m, const Pose& X_BA, bool distance = false) {
  return contact::DetectContacts(m.a(), m.b(), X_BA, Pose::Identity(),
                                 ContactOptions{m.params().contact_tolerance, distance});
}

// ---- Seeds: A pressed into B until it rests ----

struct SettleResult {
  bool settled = false;
  ContactFormation cf;
  Pose X_BA = Pose::Identity();
  int steps = 0;
  std::string why;  // when not settled
};

// Moves A from X_BA along the unit direction d until it touches B: pure translations, each
// shorter than the distance between the parts (a translation moves every point of A by the
// same length, so none of them can make A penetrate). False when A passes B by.
bool Approach(const ControllerModel& m, Pose& X_BA, const Vector3d& d) {
  const double tol = m.params().contact_tolerance;
  const double travel_limit = 4.0 * (m.a().poly().size() + m.b().poly().size());
  double travelled = 0.0;
  for (int i = 0; i < 10000; ++i) {
    const ContactResult r = Detect(m, X_BA, /*distance=*/true);
    if (r.penetrating) return false;
    if (r.in_contact()) return true;
    const double step = r.distance - 0.5 * tol;
    X_BA.pretranslate(step * d);
    travelled += step;
    if (travelled > travel_limit) return false;
  }
  return false;
}

// -(the mean contact normal): the direction that presses A into the contacts it has.
Vector3d IntoContacts(const ContactResult& r) {
  Vector3d n = Vector3d::Zero();
  for (const auto& ec : r.ecs) n += ec.nhat_BA_W;
  if (n.norm() < 1e-9) n = r.ecs.front().nhat_BA_W;
  return -n.normalized();
}

// A is brought into contact along d (Approach), then the free-A controller presses it into B:
// a goal point far beyond the contacts, against their mean normal, pulls A's reference point
// with the largest goal force, and the ECs of the contacts A makes are springs. Every time A
// touches something new the motion stops (an unwanted contact) and goes on with the new CF's
// ECs constraining, until A comes to rest (a local minimum, escapes off). The CF it rests in is
// the seed CF.
SettleResult Settle(const ControllerModel& m, ControllerWorkspace& ws, Pose X_BA, const Vector3d& d,
                    std::mt19937_64& rng) {
  SettleResult out;
  if (!Approach(m, X_BA, d)) {
    out.why = "A does not meet B in that direction";
    return out;
  }
  const double far = 10.0 * (m.a().poly().size() + m.b().poly().size());
  control::MotionState state;
  state.X_WA = X_BA;
  const ContactResult first = Detect(m, X_BA);
  const Vector3d target = X_BA * m.p_AC() + far * IntoContacts(first);
  ContactFormation cf = first.cf;
  constexpr int kSettleSteps = 100000;
  // A rests in its CF when it no longer turns: either it stopped (a local minimum), or over a
  // window of steps its CF stayed the same and it only slid (a frictionless A pressed along a
  // face or a groove may slide on, but its CF is then as constrained as it gets). A resting near
  // the boundary between two CFs (a vertex at a convex edge of B's face, credited to the face
  // or to the edge) may switch between them every few steps: it is at rest too when it moves
  // no more across such restarts than a stall window allows.
  const ControllerParams& P = m.params();
  const int window = 4 * P.stall_window_steps;
  const double stall_distance = P.stall_fraction * P.stall_window_steps * m.max_step();
  Pose checkpoint = state.X_WA;
  int checkpoint_steps = 0;
  auto moved_since = [&](const Pose& X0) {
    double d = 0.0;
    for (const Vector3d& p : m.anchors_A()) d = std::max(d, (X0 * p - state.X_WA * p).norm());
    return d;
  };
  auto turned_since = [&](const Pose& X0) {
    const Eigen::AngleAxisd turn(Eigen::Matrix3d(X0.linear().transpose() * state.X_WA.linear()));
    return std::abs(turn.angle()) * m.max_radius();
  };
  auto rest = [&](const ContactFormation& at) {
    out.settled = true;
    out.cf = at;
    out.X_BA = state.X_WA;
    return out;
  };
  constexpr int kChatterRestarts = 20;
  ContactFormation cf_before_last;
  int chatter = 0;
  for (int restart = 0; restart < kSettleSteps && out.steps < kSettleSteps; ++restart) {
    control::MotionTask task;
    task.max_steps = std::min(window, kSettleSteps - out.steps);
    task.phase = 0;
    task.constraining = cf;
    task.goal_points = {{m.p_AC(), target}};
    task.avoid_unintended = false;
    task.escapes = false;
    task.end = control::GoalReached{};
    state.twist.setZero();
    const Pose start = state.X_WA;
    const control::MotionResult r = control::RunMotion(m, ws, task, state, rng);
    out.steps += r.steps;
    // Chatter: a contact made and lost again and again (a vertex at the rim of a face it
    // slides along) alternates between two CFs; after kChatterRestarts such restarts A rests
    // in the one with the contact, where the last restart that made it stopped.
    const bool flip = r.final_cf == cf_before_last && !(r.final_cf == cf);
    chatter = flip ? chatter + 1 : 0;
    cf_before_last = cf;
    cf = r.final_cf;
    if (chatter >= kChatterRestarts && r.status == MotionStatus::kUnwantedContact) return rest(cf);
    switch (r.status) {
      case MotionStatus::kLocalMinimum:
        if (cf.empty()) {
          out.why = "A came to rest without contact";
          return out;
        }
        return rest(cf);
      case MotionStatus::kStepBudget:
        if (!cf.empty() && cf == task.constraining && r.steps >= window &&
            turned_since(start) < P.stall_fraction * window * m.max_step()) {
          return rest(cf);
        }
        break;
      case MotionStatus::kUnwantedContact:
      case MotionStatus::kLostContact:
        break;
      default:
        out.why = StrCat(control::MotionStatusName(r.status), ": ", r.message);
        return out;
    }
    // Go on with the contacts A has now.
    if (out.steps - checkpoint_steps >= P.stall_window_steps) {
      if (!cf.empty() && moved_since(checkpoint) < stall_distance) return rest(cf);
      checkpoint = state.X_WA;
      checkpoint_steps = out.steps;
    }
  }
  out.why = StrCat("A did not come to rest within ", kSettleSteps, " steps");
  return out;
}

// A uniformly random rotation (Shoemake) from the generator's raw outputs.
Eigen::Quaterniond RandomRotation(std::mt19937_64& rng) {
  const double u1 = Uniform01(rng), u2 = Uniform01(rng), u3 = Uniform01(rng);
  const double two_pi = 2.0 * std::numbers::pi;
  const double s1 = std::sqrt(1.0 - u1), s2 = std::sqrt(u1);
  return Eigen::Quaterniond(s2 * std::cos(two_pi * u3), s1 * std::sin(two_pi * u2),
                            s1 * std::cos(two_pi * u2), s2 * std::sin(two_pi * u3))
      .normalized();
}

struct SeedJob {
  Pose X_BA = Pose::Identity();
  Vector3d d = Vector3d::UnitZ();
  bool valid = true;
  std::uint64_t rng_seed = 0;
};

// The direction to bring a given seed in: toward B's nearest point when apart, against the
// mean contact normal when in contact.
Vector3d PressDirection(const ControllerModel& m, const Pose& X_BA, std::size_t index) {
  const ContactResult r = Detect(m, X_BA, /*distance=*/true);
  if (r.penetrating) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat("GenerationOptions.seeds_X_BA[", index, "]: A penetrates B there (depth ",
                       r.depth, " m): ", FormatPose(X_BA)));
  }
  if (!r.in_contact()) return (r.closest_p_B_W - r.closest_p_A_W).normalized();
  return IntoContacts(r);
}

// ---- Relaxations ----

struct Job {
  int from = -1;  // node id
  ContactFormation to;
};

struct JobResult {
  bool ok = false;
  Pose X_BA = Pose::Identity();
  int steps = 0;
  double seconds = 0.0;
};

std::string NodeKey(const ContactFormation& cf) { return cf.ToString(); }

// Throws Error(kInvalidArgument) for a model or options GenerateGraph cannot run with.
void CheckGenerationInputs(const ControllerModel& model, const GenerationOptions& options) {
  if (model.held()) {
    throw Error(ErrorCode::kInvalidArgument, "GenerateGraph: expected a free-A model");
  }
  if (!model.X_WB().isApprox(Pose::Identity(), 1e-12)) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat("GenerateGraph: expected X_WB = identity (poses are X_BA), got ",
                       FormatPose(model.X_WB())));
  }
  if (options.auto_seeds < 0) {
    throw Error(
        ErrorCode::kInvalidArgument,
        StrCat("GenerationOptions.auto_seeds: expected a value >= 0, got ", options.auto_seeds));
  }
  if (options.threads < 0) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat("GenerationOptions.threads: expected a value >= 0, got ", options.threads));
  }
  if (options.max_nodes < 1) {
    throw Error(
        ErrorCode::kInvalidArgument,
        StrCat("GenerationOptions.max_nodes: expected a value >= 1, got ", options.max_nodes));
  }
  if (options.seeds_X_BA.empty() && options.auto_seeds == 0) {
    throw Error(ErrorCode::kInvalidArgument,
                "GenerationOptions: expected seed configurations or auto_seeds > 0");
  }
}

// The seed configurations to settle: the given ones, pressed along PressDirection, then
// auto_seeds random orientations of A on a sphere around B, pressed toward B's centre.
std::vector<SeedJob> SeedJobs(const ControllerModel& m, const GenerationOptions& options) {
  std::vector<SeedJob> seed_jobs;
  for (size_t i = 0; i < options.seeds_X_BA.size(); ++i) {
    SeedJob j;
    j.X_BA = options.seeds_X_BA[i];
    j.d = PressDirection(m, j.X_BA, i);
    j.rng_seed = StreamSeed(options.seed, "seed", std::to_string(i));
    seed_jobs.push_back(j);
  }
  const Eigen::AlignedBox3d& box_b = m.b().poly().bounds_P();
  const double radius = 0.5 * box_b.diagonal().norm() + 0.5 * m.a().poly().size() +
                        2.0 * m.params().influence_distance;
  for (int k = 0; k < options.auto_seeds; ++k) {
    std::mt19937_64 rng(StreamSeed(options.seed, "auto", std::to_string(k)));
    SeedJob j;
    const Eigen::Quaterniond q = RandomRotation(rng);
    const Vector3d u = RandomUnitVector(rng);
    const Vector3d p_BC = box_b.center() + radius * u;
    j.X_BA = Pose::Identity();
    j.X_BA.linear() = q.toRotationMatrix();
    j.X_BA.translation() = p_BC - j.X_BA.linear() * m.p_AC();
    j.d = -u;
    j.rng_seed = StreamSeed(options.seed, "auto-settle", std::to_string(k));
    // A sampled pose overlapping B (possible for a non-convex B) is skipped.
    j.valid = !Detect(m, j.X_BA).penetrating;
    seed_jobs.push_back(j);
  }
  return seed_jobs;
}

// The free relaxation that confirms (or not) the hypothesis node -> to.
JobResult RelaxJob(const ControllerModel& m, ControllerWorkspace& ws, const GraphNode& node,
                   const ContactFormation& to, std::uint64_t seed) {
  const auto t = Clock::now();
  control::RelaxationRequest req;
  req.from = node.cf;
  req.to = to;
  req.X_WA_start = node.X_BA;
  std::mt19937_64 rng(StreamSeed(seed, "relax", node.cf.ToString(), to.ToString()));
  const control::RelaxationResult r = control::RunRelaxation(m, ws, req, rng);
  JobResult out;
  out.ok = r.ok() && r.final_cf == to;
  out.X_BA = r.X_WA_final;
  out.steps = r.steps[0] + r.steps[1] + r.steps[2];
  out.seconds = std::chrono::duration<double>(Clock::now() - t).count();
  return out;
}

// Settles every valid seed (in parallel on `workers` threads), with the settling model.
std::vector<SettleResult> SettleSeeds(const ControllerModel& m, int workers,
                                      const std::vector<SeedJob>& seed_jobs) {
  const std::unique_ptr<ControllerModel> settle_model = SettleModel(m);
  Workspaces settle_workspaces(*settle_model, workers);
  std::vector<SettleResult> settled(seed_jobs.size());
  ParallelFor(workers, seed_jobs.size(), [&](size_t i, int worker) {
    if (!seed_jobs[i].valid) return;
    std::mt19937_64 rng(seed_jobs[i].rng_seed);
    settled[i] =
        Settle(*settle_model, settle_workspaces.of(worker), seed_jobs[i].X_BA, seed_jobs[i].d, rng);
  });
  return settled;
}

// The relaxations to try from the frontier's nodes: every less constrained neighbour each one's
// configuration hypothesizes, in the order of the frontier (by node id), then of the hypotheses.
std::vector<Job> HypothesisJobs(const ControllerModel& m, const ContactStateGraph& graph,
                                const std::vector<int>& frontier) {
  std::vector<Job> jobs;
  for (int id : frontier) {
    const GraphNode& node = graph.nodes[id];
    if (node.cf.empty()) continue;
    const ContactResult at = Detect(m, node.X_BA);
    for (NeighbourHypothesis& h :
         HypothesizeNeighbours(m.a(), m.b(), at, node.X_BA, m.p_AC(), m.max_radius())) {
      jobs.push_back({id, std::move(h.to)});
    }
  }
  return jobs;
}

}  // namespace

ContactStateGraph GenerateGraph(const ControllerModel& model, const GenerationOptions& options,
                                GenerationStats* stats) {
  const auto t0 = Clock::now();
  CheckGenerationInputs(model, options);
  GenerationStats st;
  const std::unique_ptr<ControllerModel> gen = GenerationModel(model);
  const ControllerModel& m = *gen;
  const int workers = ResolveThreads(options.threads);
  Workspaces workspaces(m, workers);

  // ---- Seeds ----
  const std::vector<SeedJob> seed_jobs = SeedJobs(m, options);
  const auto t_settle = Clock::now();
  const std::vector<SettleResult> settled = SettleSeeds(m, workers, seed_jobs);
  st.settle_seconds = std::chrono::duration<double>(Clock::now() - t_settle).count();
  for (const SettleResult& s : settled) st.settle_steps += s.steps;

  ContactStateGraph graph;
  std::map<std::string, int> id_of;  // CF key -> node id
  auto add_node = [&](const ContactFormation& cf, const Pose& X_BA) {
    if (static_cast<int>(graph.nodes.size()) >= options.max_nodes) {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat("GenerationOptions.max_nodes: the graph has more than ", options.max_nodes,
                         " nodes (raise the limit)"));
    }
    GraphNode node;
    node.id = static_cast<int>(graph.nodes.size());
    node.cf = cf;
    node.X_BA = X_BA;
    graph.nodes.push_back(node);
    id_of.emplace(NodeKey(cf), node.id);
    return node.id;
  };
  std::vector<int> frontier;
  for (const SettleResult& s : settled) {
    if (!s.settled) continue;
    ++st.seeds_settled;
    if (id_of.count(NodeKey(s.cf))) continue;
    frontier.push_back(add_node(s.cf, s.X_BA));
  }
  if (graph.nodes.empty()) {
    std::string why;
    for (size_t i = 0; i < settled.size() && why.empty(); ++i) why = settled[i].why;
    throw Error(ErrorCode::kInvalidArgument,
                StrCat("GenerateGraph: no seed settled in contact with B (", seed_jobs.size(),
                       " tried; first reason: ", why.empty() ? "invalid sample" : why, ")"));
  }

  // ---- Relaxations, level by level ----
  std::set<std::pair<int, int>> arcs;
  std::atomic<int> done{0};
  int total = 0;
  std::mutex progress_mutex;
  std::atomic<long long> steps{0};
  double relaxation_seconds = 0.0;
  while (!frontier.empty()) {
    const std::vector<Job> jobs = HypothesisJobs(m, graph, frontier);
    total += static_cast<int>(jobs.size());
    st.hypotheses += static_cast<int>(jobs.size());
    std::vector<JobResult> results(jobs.size());
    ParallelFor(workers, jobs.size(), [&](size_t i, int worker) {
      results[i] =
          RelaxJob(m, workspaces.of(worker), graph.nodes[jobs[i].from], jobs[i].to, options.seed);
      if (options.progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        options.progress(++done, total);
      }
    });
    // Merge in the canonical order: by parent id, then by CF_j (the order jobs were listed in).
    std::vector<int> next;
    for (size_t i = 0; i < jobs.size(); ++i) {
      steps += results[i].steps;
      relaxation_seconds += results[i].seconds;
      if (!results[i].ok) continue;
      auto it = id_of.find(NodeKey(jobs[i].to));
      int to = -1;
      if (it == id_of.end()) {
        to = add_node(jobs[i].to, results[i].X_BA);
        next.push_back(to);
      } else {
        to = it->second;
      }
      arcs.insert({jobs[i].from, to});
    }
    frontier = std::move(next);
  }
  for (const auto& [from, to] : arcs) graph.arcs.push_back({from, to});
  graph.Canonicalize();

  st.confirmed_arcs = static_cast<int>(graph.arcs.size());
  st.relaxation_steps = static_cast<int>(std::min<long long>(steps, 2147483647LL));
  st.relaxation_seconds = relaxation_seconds;
  st.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  if (stats) *stats = st;
  return graph;
}

}  // namespace cfverify::graph
