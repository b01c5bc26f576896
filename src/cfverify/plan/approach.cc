// The approach planner (approach.h) on OMPL 1.5: RRTConnect in the joint space, seeded
// shortcuts, OMPL's B-spline smoothing, then the path densified at the resolution.
//
// Determinism. OMPL seeds every ompl::RNG from one process-wide seed taken from the clock, so
// no OMPL generator may decide anything here. In OMPL 1.5.2 (its source, and the calls made by
// the installed libompl's RRTConnect::solve, growTree and setup and by smoothBSpline):
// - RRTConnect draws its random states from the state space's sampler only (its own rng_ is
//   never used): the space gets a SeededSampler, fed by a std::mt19937_64 seeded from the seed;
// - the default nearest-neighbour structure (GNAT) picks pivots with an unseeded RNG: the trees
//   are NearestNeighborsLinear (exact; a tie goes to the earliest state);
// - PathSimplifier::reduceVertices and shortcutPath draw from an unseeded rng_: never called,
//   Shortcut below draws from a seeded generator instead; smoothBSpline draws nothing;
// - the planner stops after a number of iterations, never after some time.
// OMPL still constructs RNGs (in RRTConnect, the samplers, PathSimplifier, the default
// projection) and so advances its global seed sequence, but nothing drawn from them is used.
//
// Validity. SegmentValidator checks a motion at the states SegmentPoint gives (at most the
// resolution apart, the same bits whichever way the motion is checked), and a path is densified
// with exactly those states: the planner's path, densified, is valid by construction. The
// shortened path is not (subdividing, and smoothBSpline, leave segments whose own states were
// never checked): its densified states are checked one by one, and if one fails the planner's
// path is returned instead.

#include "cfverify/plan/approach.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <queue>
#include <random>
#include <sstream>
#include <utility>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/Planner.h>
#include <ompl/base/PlannerStatus.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/common/random.h"

namespace cfverify::plan {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

using robot::CollisionScene;
using robot::CollisionWorkspace;
using robot::RobotModel;
using RealState = ob::RealVectorStateSpace::StateType;

// The streams of random draws, derived from request.seed.
constexpr std::uint64_t kSamplerStream = 1;
constexpr std::uint64_t kShortcutStream = 2;
// Shortcutting goes in rounds, each on the path subdivided into segments of at most
// kShortcutStep rad, so that shortcuts may start and end inside long segments.
constexpr int kShortcutRounds = 4;
constexpr double kShortcutStep = 0.25;
// Passes of smoothBSpline (each subdivides the path, then moves every other state).
constexpr unsigned kSmoothingSteps = 3;
// Continuous joints are planned within [-kContinuousRange, kContinuousRange].
constexpr double kContinuousRange = 2.0 * std::numbers::pi;

// --- Validity of a state ---------------------------------------------------------------------

// Why a joint vector is not a valid approach state, without building a message (the planner's
// hot path).
struct StateProblem {
  enum Kind { kNone, kJointLimit, kSelfCollision, kTooClose } kind = kNone;
  int joint = -1;         // kJointLimit
  robot::BodyPair pair;   // kSelfCollision, kTooClose
  double distance = 0.0;  // kTooClose: 0 when colliding
};

// Joint limits, then self-collision, then the clearance from the environment and the held part.
StateProblem FindStateProblem(const CollisionScene& scene, CollisionWorkspace& ws,
                              const Eigen::VectorXd& q, double clearance) {
  const RobotModel& robot = scene.robot();
  for (int i = 0; i < robot.num_joints(); ++i) {
    if (q[i] < robot.lower_limits()[i] || q[i] > robot.upper_limits()[i]) {
      return {StateProblem::kJointLimit, i, {}, 0.0};
    }
  }
  if (auto pair = robot::FindFirstCollision(scene, ws, q, robot::kSelfPairs)) {
    return {StateProblem::kSelfCollision, -1, *pair, 0.0};
  }
  if (auto near = robot::FindFirstWithin(scene, ws, q, clearance,
                                         robot::kEnvironmentPairs | robot::kHeldPairs)) {
    return {StateProblem::kTooClose, -1, near->pair, near->distance};
  }
  return {};
}

// Six significant digits: enough to read, short enough for a message.
std::string Num(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

std::string Describe(const StateProblem& p, const RobotModel& robot, const Eigen::VectorXd& q,
                     double clearance) {
  switch (p.kind) {
    case StateProblem::kNone:
      return {};
    case StateProblem::kJointLimit:
      return StrCat("joint ", robot.joints()[p.joint].name, " = ", Num(q[p.joint]),
                    " is beyond its limits [", Num(robot.lower_limits()[p.joint]), ", ",
                    Num(robot.upper_limits()[p.joint]), "]");
    case StateProblem::kSelfCollision:
      return StrCat(p.pair.first_name, " collides with ", p.pair.second_name);
    case StateProblem::kTooClose:
      if (p.distance == 0.0) {
        return StrCat(p.pair.first_name, " collides with ", p.pair.second_name,
                      " (the clearance is ", Num(clearance), " m)");
      }
      return StrCat(p.pair.first_name, " and ", p.pair.second_name, " are ", Num(p.distance),
                    " m apart (less than the clearance ", Num(clearance), " m)");
  }
  return {};
}

// The validity checks of one planning: its scene, its own workspace, the clearance, and the
// count of states checked.
class ApproachChecker {
 public:
  ApproachChecker(const CollisionScene& scene, double clearance)
      : scene_(scene), ws_(scene), clearance_(clearance), q_(scene.robot().num_joints()) {}

  bool IsValid(const double* values) {
    std::copy(values, values + q_.size(), q_.data());
    return IsValid(q_);
  }
  bool IsValid(const Eigen::VectorXd& q) {
    ++states_checked_;
    return FindStateProblem(scene_, ws_, q, clearance_).kind == StateProblem::kNone;
  }
  std::string Problem(const Eigen::VectorXd& q) {
    ++states_checked_;
    return Describe(FindStateProblem(scene_, ws_, q, clearance_), scene_.robot(), q, clearance_);
  }
  int states_checked() const { return states_checked_; }

 private:
  const CollisionScene& scene_;
  CollisionWorkspace ws_;
  const double clearance_;
  Eigen::VectorXd q_;
  int states_checked_ = 0;
};

// OMPL's view of ApproachChecker.
class ApproachValidity : public ob::StateValidityChecker {
 public:
  ApproachValidity(ob::SpaceInformation* si, ApproachChecker* checker)
      : ob::StateValidityChecker(si), checker_(checker) {}
  bool isValid(const ob::State* state) const override {
    return checker_->IsValid(state->as<RealState>()->values);
  }

 private:
  ApproachChecker* checker_;
};

// --- Motions -----------------------------------------------------------------------------------

// State k of n along the straight motion between a and b (k / n of the way, 0 < k < n), counted
// from the end that is lexicographically smaller: the same bits whichever way the motion goes.
void SegmentPoint(const double* a, const double* b, int dim, unsigned k, unsigned n, double* out) {
  if (std::lexicographical_compare(b, b + dim, a, a + dim)) {
    std::swap(a, b);
    k = n - k;
  }
  const double t = static_cast<double>(k) / static_cast<double>(n);
  for (int i = 0; i < dim; ++i) out[i] = a[i] + (b[i] - a[i]) * t;
}

const double* Values(const ob::State* s) { return s->as<RealState>()->values; }

// Checks a motion at its end state and at the SegmentPoints between, validSegmentCount(s1, s2)
// segments (OMPL derives it from the state validity checking resolution). The start state is
// valid by OMPL's contract. Middle first, as OMPL's DiscreteMotionValidator does: a blocked
// motion is found sooner.
class SegmentValidator : public ob::MotionValidator {
 public:
  explicit SegmentValidator(ob::SpaceInformation* si)
      : ob::MotionValidator(si), dim_(static_cast<int>(si->getStateDimension())) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool valid = Check(s1, s2);
    ++(valid ? valid_ : invalid_);
    return valid;
  }

  // In order from s1; on failure, the last valid state and its fraction of the way.
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    const unsigned n = std::max(1u, si_->getStateSpace()->validSegmentCount(s1, s2));
    ob::State* test = si_->allocState();
    bool valid = true;
    for (unsigned k = 1; k <= n && valid; ++k) {
      Point(s1, s2, k, n, test);
      if (si_->isValid(test)) continue;
      valid = false;
      if (last_valid.first != nullptr) Point(s1, s2, k - 1, n, last_valid.first);
      last_valid.second = static_cast<double>(k - 1) / static_cast<double>(n);
    }
    si_->freeState(test);
    ++(valid ? valid_ : invalid_);
    return valid;
  }

 private:
  // State k of n from s1 to s2, the ends included.
  void Point(const ob::State* s1, const ob::State* s2, unsigned k, unsigned n,
             ob::State* out) const {
    if (k == 0 || k == n) {
      si_->copyState(out, k == 0 ? s1 : s2);
    } else {
      SegmentPoint(Values(s1), Values(s2), dim_, k, n, out->as<RealState>()->values);
    }
  }

  bool Check(const ob::State* s1, const ob::State* s2) const {
    if (!si_->isValid(s2)) return false;
    const unsigned n = si_->getStateSpace()->validSegmentCount(s1, s2);
    if (n < 2) return true;
    ob::State* test = si_->allocState();
    std::queue<std::pair<unsigned, unsigned>> ranges;  // of k still to check, bisected
    ranges.emplace(1, n - 1);
    bool valid = true;
    while (valid && !ranges.empty()) {
      const auto [first, last] = ranges.front();
      ranges.pop();
      const unsigned mid = first + (last - first) / 2;
      Point(s1, s2, mid, n, test);
      valid = si_->isValid(test);
      if (first < mid) ranges.emplace(first, mid - 1);
      if (mid < last) ranges.emplace(mid + 1, last);
    }
    si_->freeState(test);
    return valid;
  }

  const int dim_;
};

// --- Sampling ---------------------------------------------------------------------------------

// Uniform states within the bounds, from our own generator (never OMPL's clock-seeded RNGs).
class SeededSampler : public ob::StateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint64_t seed)
      : ob::StateSampler(space), generator_(seed) {}

  void sampleUniform(ob::State* state) override {
    const ob::RealVectorBounds& b = Bounds();
    double* v = state->as<RealState>()->values;
    for (size_t i = 0; i < b.low.size(); ++i) {
      v[i] = b.low[i] + (b.high[i] - b.low[i]) * Uniform01(generator_);
    }
  }

  // Uniform in the box of half-width `distance` about `near`, clipped to the bounds.
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    const ob::RealVectorBounds& b = Bounds();
    double* v = state->as<RealState>()->values;
    const double* c = Values(near);
    for (size_t i = 0; i < b.low.size(); ++i) {
      const double lo = std::max(b.low[i], c[i] - distance);
      const double hi = std::min(b.high[i], c[i] + distance);
      v[i] = lo + (hi - lo) * Uniform01(generator_);
    }
  }

  // Normal about `mean` (Box-Muller), clipped to the bounds.
  void sampleGaussian(ob::State* state, const ob::State* mean, double std_dev) override {
    const ob::RealVectorBounds& b = Bounds();
    double* v = state->as<RealState>()->values;
    const double* c = Values(mean);
    for (size_t i = 0; i < b.low.size(); ++i) {
      const double u1 = 1.0 - Uniform01(generator_);  // in (0, 1]
      const double u2 = Uniform01(generator_);
      const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
      v[i] = std::clamp(c[i] + std_dev * z, b.low[i], b.high[i]);
    }
  }

 private:
  const ob::RealVectorBounds& Bounds() const {
    return space_->as<ob::RealVectorStateSpace>()->getBounds();
  }

  std::mt19937_64 generator_;
};

// --- OMPL's console ---------------------------------------------------------------------------

// OMPL logs through one process-wide output handler. QuietOnPlanningThreads is put in front of
// the handler in place at the first PlanApproach, once, and never removed: it forwards every
// message except those logged on a thread that is inside PlanApproach. Planning is silent, the
// OMPL output of other threads is untouched, and nothing global is saved and restored around a
// call (which would race between threads planning at once). A handler installed later by the
// application replaces it, and then planning logs through that one.
thread_local int planning_depth = 0;

class QuietOnPlanningThreads final : public ompl::msg::OutputHandler {
 public:
  explicit QuietOnPlanningThreads(ompl::msg::OutputHandler* next) : next_(next) {}
  // Called with OMPL's console lock held: must not call back into ompl::msg.
  void log(const std::string& text, ompl::msg::LogLevel level, const char* filename,
           int line) override {
    if (planning_depth == 0 && next_ != nullptr) next_->log(text, level, filename, line);
  }

 private:
  ompl::msg::OutputHandler* const next_;
};

// Marks this thread as planning for its lifetime.
class SilenceOmplOnThisThread {
 public:
  SilenceOmplOnThisThread() {
    // Thread-safe one-time installation; never deleted, since OMPL keeps pointing to it.
    [[maybe_unused]] static QuietOnPlanningThreads* const installed = [] {
      auto* handler = new QuietOnPlanningThreads(ompl::msg::getOutputHandler());
      ompl::msg::useOutputHandler(handler);
      return handler;
    }();
    ++planning_depth;
  }
  ~SilenceOmplOnThisThread() { --planning_depth; }
  SilenceOmplOnThisThread(const SilenceOmplOnThisThread&) = delete;
  SilenceOmplOnThisThread& operator=(const SilenceOmplOnThisThread&) = delete;
};

// --- The planning steps -------------------------------------------------------------------------

void CheckRequest(const RobotModel& robot, const ApproachRequest& request) {
  robot.CheckJointVector(request.q_start, "PlanApproach: q_start");
  robot.CheckJointVector(request.q_goal, "PlanApproach: q_goal");
  auto positive = [](double v, const char* what) {
    if (!std::isfinite(v) || v <= 0.0) {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat("PlanApproach: ", what, " must be a finite number > 0, got ", v));
    }
  };
  positive(request.clearance, "the clearance");
  positive(request.resolution, "the resolution");
  auto non_negative = [](int v, const char* what) {
    if (v < 0) {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat("PlanApproach: ", what, " must be >= 0, got ", v));
    }
  };
  non_negative(request.max_iterations, "max_iterations");
  non_negative(request.shortcut_attempts, "shortcut_attempts");
}

// The joint limits; continuous joints within +-kContinuousRange.
ob::RealVectorBounds PlanningBounds(const RobotModel& robot) {
  ob::RealVectorBounds bounds(robot.num_joints());
  for (int i = 0; i < robot.num_joints(); ++i) {
    const bool continuous = robot.joints()[i].type == robot::JointType::kContinuous;
    bounds.low[i] = continuous ? -kContinuousRange : robot.lower_limits()[i];
    bounds.high[i] = continuous ? kContinuousRange : robot.upper_limits()[i];
  }
  return bounds;
}

// Why q (start or goal) is not a valid state to plan from: outside the planning range of a
// continuous joint, or ApproachStateProblem.
std::string EndProblem(const RobotModel& robot, ApproachChecker& checker,
                       const Eigen::VectorXd& q) {
  for (int i = 0; i < robot.num_joints(); ++i) {
    if (robot.joints()[i].type == robot::JointType::kContinuous &&
        std::abs(q[i]) > kContinuousRange) {
      return StrCat("joint ", robot.joints()[i].name, " = ", Num(q[i]),
                    " is outside [-2 pi, 2 pi], the range continuous joints are planned in");
    }
  }
  return checker.Problem(q);
}

// `attempts` random pairs of states i < j - 1 from our generator: when the straight motion
// between the two is valid, the states between them go.
void Shortcut(og::PathGeometric& path, const ob::SpaceInformation& si, int attempts,
              std::mt19937_64& generator) {
  std::vector<ob::State*>& states = path.getStates();
  auto index = [&](size_t count) {
    return std::min(count - 1, static_cast<size_t>(Uniform01(generator) * count));
  };
  for (int attempt = 0; attempt < attempts && states.size() > 2; ++attempt) {
    size_t i = index(states.size()), j = index(states.size());
    if (i > j) std::swap(i, j);
    if (j - i < 2 || !si.checkMotion(states[i], states[j])) continue;
    for (size_t k = i + 1; k < j; ++k) si.freeState(states[k]);
    states.erase(states.begin() + static_cast<std::ptrdiff_t>(i) + 1,
                 states.begin() + static_cast<std::ptrdiff_t>(j));
  }
}

// Splits every segment longer than `step` into equal pieces, so that shortcuts may start and
// end inside the planner's long segments.
void Subdivide(og::PathGeometric& path, const ob::SpaceInformation& si, double step) {
  std::vector<ob::State*>& states = path.getStates();
  const int dim = static_cast<int>(si.getStateDimension());
  std::vector<ob::State*> out = {states.front()};
  for (size_t s = 1; s < states.size(); ++s) {
    const double length = si.distance(states[s - 1], states[s]);
    const auto pieces = static_cast<unsigned>(std::ceil(length / step));
    for (unsigned k = 1; k < pieces; ++k) {
      ob::State* state = si.allocState();
      SegmentPoint(Values(states[s - 1]), Values(states[s]), dim, k, pieces,
                   state->as<RealState>()->values);
      out.push_back(state);
    }
    out.push_back(states[s]);
  }
  states = std::move(out);
}

// The path's states with the SegmentPoints of every segment between them (so consecutive states
// are at most the resolution apart), repeated states dropped.
std::vector<Eigen::VectorXd> Densify(const og::PathGeometric& path,
                                     const ob::SpaceInformation& si) {
  const int dim = static_cast<int>(si.getStateDimension());
  auto to_vector = [dim](const ob::State* s) {
    return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(Values(s), dim));
  };
  std::vector<Eigen::VectorXd> out = {to_vector(path.getState(0))};
  for (unsigned s = 1; s < path.getStateCount(); ++s) {
    const ob::State* a = path.getState(s - 1);
    const ob::State* b = path.getState(s);
    const unsigned n = si.getStateSpace()->validSegmentCount(a, b);
    if (n == 0) continue;  // the same state again
    for (unsigned k = 1; k < n; ++k) {
      Eigen::VectorXd q(dim);
      SegmentPoint(Values(a), Values(b), dim, k, n, q.data());
      out.push_back(std::move(q));
    }
    out.push_back(to_vector(b));
  }
  return out;
}

}  // namespace

std::string ApproachStateProblem(const CollisionScene& scene, CollisionWorkspace& ws,
                                 const Eigen::VectorXd& q, double clearance) {
  scene.robot().CheckJointVector(q, "ApproachStateProblem: q");
  if (!(clearance >= 0.0)) {
    throw Error(
        ErrorCode::kInvalidArgument,
        StrCat("ApproachStateProblem: the clearance must be a number >= 0, got ", clearance));
  }
  return Describe(FindStateProblem(scene, ws, q, clearance), scene.robot(), q, clearance);
}

ApproachResult PlanApproach(const CollisionScene& scene, const ApproachRequest& request) {
  const RobotModel& robot = scene.robot();
  CheckRequest(robot, request);
  const int dim = robot.num_joints();

  const SilenceOmplOnThisThread quiet;

  // 1. The joint space, motions checked every `resolution` (a fraction of the space's extent
  // for OMPL, shaved so that rounding keeps the segments within the resolution).
  auto space = std::make_shared<ob::RealVectorStateSpace>(dim);
  space->setBounds(PlanningBounds(robot));
  double fraction = request.resolution * (1.0 - 1e-9) / space->getMaximumExtent();
  if (fraction < 1e-12) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat("PlanApproach: the resolution ", request.resolution,
                       " is too small for the joint space's extent ", space->getMaximumExtent()));
  }
  fraction = std::min(fraction, 0.5);  // OMPL wants < 1; smaller only checks more often

  ApproachResult result;
  ApproachChecker checker(scene, request.clearance);
  auto fail = [&](std::string message) {
    result.message = std::move(message);
    result.states_checked = checker.states_checked();
    return result;
  };

  // 2. The ends.
  if (std::string problem = EndProblem(robot, checker, request.q_start); !problem.empty()) {
    return fail(StrCat("home: ", problem));
  }
  if (std::string problem = EndProblem(robot, checker, request.q_goal); !problem.empty()) {
    return fail(StrCat("goal: ", problem));
  }
  if (request.q_start == request.q_goal) {
    result.ok = true;
    result.path = {request.q_start};
    result.states_checked = checker.states_checked();
    return result;
  }

  const std::uint64_t sampler_seed = MixSeed(request.seed, kSamplerStream);
  space->setStateSamplerAllocator([sampler_seed](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<SeededSampler>(s, sampler_seed);
  });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<ApproachValidity>(si.get(), &checker));
  si->setMotionValidator(std::make_shared<SegmentValidator>(si.get()));
  si->setStateValidityCheckingResolution(fraction);
  si->setup();

  // 3. RRTConnect with exact, deterministic nearest neighbours, for at most max_iterations.
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  {
    ob::ScopedState<ob::RealVectorStateSpace> start(space), goal(space);
    for (int i = 0; i < dim; ++i) {
      start[i] = request.q_start[i];
      goal[i] = request.q_goal[i];
    }
    pdef->setStartAndGoalStates(start, goal);
  }
  og::RRTConnect planner(si);
  planner.setProblemDefinition(pdef);
  planner.setNearestNeighbors<ompl::NearestNeighborsLinear>();  // also sets the planner up
  int iterations = 0;
  const ob::PlannerTerminationCondition budget([&iterations, &request] {
    if (iterations >= request.max_iterations) return true;
    ++iterations;
    return false;
  });
  const ob::PlannerStatus status = planner.solve(budget);
  result.iterations = iterations;
  if (status != ob::PlannerStatus::EXACT_SOLUTION) {
    const bool ran_out =
        status == ob::PlannerStatus::TIMEOUT || status == ob::PlannerStatus::APPROXIMATE_SOLUTION;
    return fail(ran_out
                    ? StrCat("no path found within ", request.max_iterations,
                             " planner iterations (", checker.states_checked(), " states checked)")
                    : StrCat("the planner failed: ", status.asString()));
  }

  // 4. A copy of the planner's path, subdivided and shortcut in rounds, then smoothed. It is
  // kept if every state of it, densified, is valid; otherwise the planner's own path is (valid
  // by construction).
  const og::PathGeometric& planned = *pdef->getSolutionPath()->as<og::PathGeometric>();
  og::PathGeometric path(planned);
  std::mt19937_64 shortcut_generator(MixSeed(request.seed, kShortcutStream));
  for (int round = 0; round < kShortcutRounds; ++round) {
    const std::int64_t total = request.shortcut_attempts;  // split evenly over the rounds
    const int attempts =
        static_cast<int>(total * (round + 1) / kShortcutRounds - total * round / kShortcutRounds);
    Subdivide(path, *si, kShortcutStep);
    Shortcut(path, *si, attempts, shortcut_generator);
  }
  og::PathSimplifier(si).smoothBSpline(path, kSmoothingSteps);
  result.path = Densify(path, *si);
  const bool all_valid =
      std::all_of(result.path.begin() + 1, result.path.end() - 1,
                  [&checker](const Eigen::VectorXd& q) { return checker.IsValid(q); });
  if (!all_valid) result.path = Densify(planned, *si);
  result.path.front() = request.q_start;  // copies of these already: exactly the request's ends
  result.path.back() = request.q_goal;
  result.ok = true;
  result.states_checked = checker.states_checked();
  return result;
}

}  // namespace cfverify::plan
