// Speed of the virtual compliant controller (docs/control.md, "Speed"): one step of the held A
// (the Kuka 361 inserting the AGH square peg along a wall of its hole; the 7-joint Panda sliding
// a cube with its null-space motion acting) and of the free A, the
// parts of the held step measured on the same states (contact query, neighbour-list refresh,
// FK + Jacobian, eigenvalues + damped least squares, link collision query), and whole
// compliant relaxation motions of the test cases (time, steps).
#include <chrono>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Eigenvalues>

#include "cfverify/control/controller.h"
#include "cfverify/control/relaxation.h"
#include "cfverify/control/test_cases.h"
#include "cfverify/control/test_util.h"

namespace {

using namespace cfverify;
using namespace cfverify::control;
namespace T = cfverify::control::testing;

// The held insertion, its model and a recording of the states of its first steps.
struct HeldPeg {
  T::PegInHole peg;
  ControllerModel model = peg.Model();
  MotionTask task = peg.Task(model);
  MotionState start;
  std::vector<MotionState> states;

  HeldPeg() {
    start.q = peg.StartQ();
    start.X_WA = model.held()->PoseOfA(*ControllerWorkspace(model).robot_ws, start.q);
    ControllerWorkspace ws(model);
    MotionState s = start;
    BeginMotion(model, ws, task, s);
    for (int i = 0; i < 2000; ++i) {
      states.push_back(s);
      if (Step(model, ws, task, StepCommand{}, s).status != StepStatus::kContinue) break;
    }
  }
};

HeldPeg& Held() {
  static HeldPeg h;
  return h;
}

// Steps of a motion, restarted from the start whenever it ends.
void RunSteps(benchmark::State& bench, const ControllerModel& m, const MotionTask& task,
              const MotionState& start) {
  ControllerWorkspace ws(m);
  MotionState s = start;
  BeginMotion(m, ws, task, s);
  int restarts = 0;
  for (auto _ : bench) {
    const StepOutcome o = Step(m, ws, task, StepCommand{}, s);
    if (o.status != StepStatus::kContinue) {
      if (o.status == StepStatus::kFailed) bench.SkipWithError("the motion failed");
      s = start;
      ++restarts;
    }
  }
  bench.counters["restarts"] = restarts;
}

void BM_HeldStep_PegInHole(benchmark::State& bench) {
  HeldPeg& h = Held();
  RunSteps(bench, h.model, h.task, h.start);
}
BENCHMARK(BM_HeldStep_PegInHole);

void BM_FreeStep_PegInHole(benchmark::State& bench) {
  const T::PegInHole peg;
  const ControllerModel m = peg.FreeModel();
  MotionState start;
  start.X_WA = peg.start;
  RunSteps(bench, m, peg.Task(m), start);
}
BENCHMARK(BM_FreeStep_PegInHole);

// The Franka Panda (7 joints) sliding a 5 cm cube 2 mm on a block, panda_joint2 starting 0.05
// rad from its limit, so that the null-space motion acts at every step; the argument is
// null_space_gain (0: off, the plain damped least squares of a 6-joint arm).
void BM_HeldStep_PandaCube(benchmark::State& bench) {
  int joint = -1;
  const T::PandaOnTable s = T::PandaNearALimit(0.05, &joint);
  ControllerParams p;
  p.null_space_gain = static_cast<double>(bench.range(0));
  const ControllerModel m = s.Model(p);
  MotionState start;
  start.q = s.q_start;
  start.X_WA = s.X_WA_start;
  RunSteps(bench, m, s.Slide(m, 0.002), start);
}
BENCHMARK(BM_HeldStep_PandaCube)->Arg(4)->Arg(0);

// The null-space step alone (NullSpaceStep: FK + Jacobian, eigenvalues, damped inverse, the
// projection), at the Panda's start above.
void BM_HeldStepPart_NullSpace(benchmark::State& bench) {
  int joint = -1;
  const T::PandaOnTable s = T::PandaNearALimit(0.05, &joint);
  const ControllerModel m = s.Model();
  ControllerWorkspace ws(m);
  Eigen::VectorXd dq(7), q = s.q_start;
  for (auto _ : bench) {
    q[6] += 1e-12;  // a new configuration each time: no cached Jacobian
    benchmark::DoNotOptimize(NullSpaceStep(m, ws, q, &dq));
  }
}
BENCHMARK(BM_HeldStepPart_NullSpace);

// The parts of the held step, on the recorded states.
void BM_HeldStepPart_Contacts(benchmark::State& bench) {
  HeldPeg& h = Held();
  const ControllerModel& m = h.model;
  contact::ContactWorkspace ws;
  contact::ContactResult r;
  size_t i = 0;
  for (auto _ : bench) {
    const Pose& X = h.states[i++ % h.states.size()].X_WA;
    contact::DetectContacts(m.a(), m.b(), X, m.X_WB(), {m.params().contact_tolerance, false}, ws,
                            r);
    benchmark::DoNotOptimize(r.ecs.data());
  }
}
BENCHMARK(BM_HeldStepPart_Contacts);

void BM_HeldStepPart_NeighbourRefresh(benchmark::State& bench) {
  HeldPeg& h = Held();
  const ControllerModel& m = h.model;
  const auto& P = m.params();
  contact::ContactWorkspace ws;
  contact::ContactResult r;
  size_t i = 0;
  for (auto _ : bench) {
    const Pose& X = h.states[i++ % h.states.size()].X_WA;
    contact::DetectContacts(
        m.a(), m.b(), X, m.X_WB(),
        {P.influence_distance + P.unintended_refresh_steps * m.max_step(), false}, ws, r);
    benchmark::DoNotOptimize(r.ecs.data());
  }
  bench.counters["every_n_steps"] = P.unintended_refresh_steps;
}
BENCHMARK(BM_HeldStepPart_NeighbourRefresh);

void BM_HeldStepPart_Kinematics(benchmark::State& bench) {
  HeldPeg& h = Held();
  robot::RobotWorkspace ws(h.model.held()->robot());
  robot::Jacobian6Xd J(6, 6);
  size_t i = 0;
  for (auto _ : bench) {
    const Pose X = robot::ForwardKinematicsAndJacobian(h.model.held()->robot(), ws,
                                                       h.states[i++ % h.states.size()].q,
                                                       h.model.held()->X_tip_C(), &J);
    benchmark::DoNotOptimize(X.data());
    benchmark::DoNotOptimize(J.data());
  }
}
BENCHMARK(BM_HeldStepPart_Kinematics);

// The 6 x 6 linear algebra of the held step: eigenvalues of Js Js^T, the damped inverse, the
// implicit integration solve.
void BM_HeldStepPart_LinearAlgebra(benchmark::State& bench) {
  HeldPeg& h = Held();
  robot::RobotWorkspace ws(h.model.held()->robot());
  robot::Jacobian6Xd J(6, 6);
  robot::ForwardKinematicsAndJacobian(h.model.held()->robot(), ws, h.start.q,
                                      h.model.held()->X_tip_C(), &J);
  J.topRows<3>() /= h.model.params().arm_length;
  Eigen::SelfAdjointEigenSolver<Matrix6d> eigen;
  Eigen::LDLT<Matrix6d> ldlt, dyn;
  Matrix6d A = Matrix6d::Identity() * 3.0;
  Vector6d b = Vector6d::Ones();
  for (auto _ : bench) {
    Matrix6d JJt = J.lazyProduct(J.transpose());
    eigen.compute(JJt, Eigen::EigenvaluesOnly);
    ldlt.compute(JJt);
    Matrix6d Minv = ldlt.solve(Matrix6d::Identity());
    dyn.compute(A + Minv);
    b = dyn.solve(b);
    benchmark::DoNotOptimize(b.data());
  }
}
BENCHMARK(BM_HeldStepPart_LinearAlgebra);

void BM_HeldStepPart_Collision(benchmark::State& bench) {
  HeldPeg& h = Held();
  robot::CollisionWorkspace ws(h.model.held()->scene());
  size_t i = 0;
  int hits = 0;
  for (auto _ : bench) {
    hits +=
        robot::FindFirstCollision(h.model.held()->scene(), ws, h.states[i++ % h.states.size()].q)
            .has_value();
  }
  if (hits) bench.SkipWithError("the recorded states collide");
}
BENCHMARK(BM_HeldStepPart_Collision);

// ---- Whole relaxations ----

enum Which { kFreeFfEf, kFreeEfVf, kFreeCorner, kFreeFfFe, kHeldFfEf, kHeldEfVf, kHeldCorner };

void BM_Relaxation(benchmark::State& bench) {
  const Which which = static_cast<Which>(bench.range(0));
  const bool held = which >= kHeldFfEf;
  const T::Scene scene = which == kFreeCorner   ? T::Corner(Eigen::Vector3d::Zero())
                         : which == kHeldCorner ? T::Corner({0.05, 0.8, 0.4})
                         : held                 ? T::HeldTable()
                                                : T::Table();
  const ControllerModel m = held ? T::Held(scene) : T::Free(scene);
  const Pose flat = held ? T::HeldCubeFlat() : T::At({0, 0, 0.1});
  const Eigen::Matrix3d down = T::DownAt(Eigen::Vector3d::Zero()).linear();
  T::Case c;
  switch (which) {
    case kFreeFfEf:
    case kHeldFfEf:
      c = T::FaceFaceToEdgeFace(m, flat);
      break;
    case kFreeEfVf:
    case kHeldEfVf:
      c = T::EdgeFaceToVertexFace(m, flat);
      break;
    case kFreeCorner:
      c = T::CornerThreeToTwo(m);
      break;
    case kHeldCorner:
      c = T::CornerThreeToTwo(m, down);
      break;
    case kFreeFfFe:
      c = T::FaceFaceToFaceEdge(m);
      break;
  }
  RelaxationRequest req;
  req.from = c.from;
  req.to = c.to;
  req.X_WA_start = c.start;
  req.X_WA_goal = c.goal;
  if (held)
    req.q_start = T::SolveHeld(m.held()->robot(), c.start, m.held()->X_tip_A(), T::KukaReference());
  ControllerWorkspace ws(m);
  int steps = 0;
  double seconds = 0.0;
  for (auto _ : bench) {
    std::mt19937_64 rng(1);
    const auto t0 = std::chrono::steady_clock::now();
    const RelaxationResult r = RunRelaxation(m, ws, req, rng);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!r.ok()) bench.SkipWithError(r.message.c_str());
    steps = r.steps[0] + r.steps[1] + r.steps[2];
    bench.counters["phase1"] = r.steps[0];
    bench.counters["phase2"] = r.steps[1];
    bench.counters["phase3"] = r.steps[2];
  }
  bench.counters["steps"] = steps;
  if (steps > 0 && bench.iterations() > 0) {
    bench.counters["us_per_step"] =
        1e6 * seconds / (static_cast<double>(steps) * static_cast<double>(bench.iterations()));
  }
}
BENCHMARK(BM_Relaxation)
    ->ArgName("case")
    ->DenseRange(kFreeFfEf, kHeldCorner)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
