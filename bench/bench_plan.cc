// Speed of the plan (docs/plan.md): on the bundled peg (data/scenarios/peg_in_hole.yaml, its
// graph generated and verified once, before timing, on 2 threads), MakePlan whole (the search,
// the approach with OMPL, the segments and their time parameterization), and each stage's
// wall time as counters; the time parameterization alone on the plan's longest segment.
#include <memory>
#include <sstream>
#include <vector>

#include <benchmark/benchmark.h>

#include "cfverify/common/data_dir.h"
#include "cfverify/plan/plan.h"
#include "cfverify/plan/time_parameterization.h"
#include "cfverify/verify/scenario_problem.h"

namespace {

using namespace cfverify;

struct Peg {
  verify::LoadedScenario l;
  verify::VerifyResult result;
  std::unique_ptr<robot::CollisionScene> scene;
  plan::PlanRequest request;
};

const Peg& Bundled() {
  static const std::unique_ptr<Peg> peg = [] {
    std::ostringstream log;
    auto p = std::make_unique<Peg>(Peg{verify::LoadScenarioForVerification(
                                           RepositoryDataDir() / "scenarios/peg_in_hole.yaml", log),
                                       {},
                                       nullptr,
                                       {}});
    verify::VerifyOptions options = verify::VerifyOptionsOf(p->l.scenario.verify);
    options.threads = 2;
    p->result = verify::Verify(p->l.problem(), options);
    p->scene = std::make_unique<robot::CollisionScene>(
        plan::MakePlanningScene(*p->l.models.held, p->l.models.obstacles));
    p->request =
        plan::MakePlanRequest(*p->l.scenario.plan, p->l.models.held->held()->robot(), p->l.graph);
    return p;
  }();
  return *peg;
}

void BM_PlanPeg(benchmark::State& state) {
  const Peg& p = Bundled();
  double search = 0, approach = 0, timing = 0;
  size_t rows = 0, segments = 0;
  for (auto _ : state) {
    const plan::Plan plan = plan::MakePlan(p.l.problem(), p.result, *p.scene, p.request);
    search += plan.search_seconds;
    approach += plan.approach_seconds;
    timing += plan.timing_seconds;
    rows = plan.rows.size();
    segments = plan.segments.size();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["search_ms"] = 1e3 * search / n;
  state.counters["approach_ms"] = 1e3 * approach / n;
  state.counters["timing_ms"] = 1e3 * timing / n;
  state.counters["rows"] = static_cast<double>(rows);
  state.counters["segments"] = static_cast<double>(segments);
}
BENCHMARK(BM_PlanPeg)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// The plan's longest segment, timed again.
void BM_TimeParameterizeLongestSegment(benchmark::State& state) {
  const Peg& p = Bundled();
  const plan::Plan plan = plan::MakePlan(p.l.problem(), p.result, *p.scene, p.request);
  const plan::PlanSegment* longest = &plan.segments.front();
  for (const plan::PlanSegment& s : plan.segments) {
    if (s.last_row - s.first_row > longest->last_row - longest->first_row) longest = &s;
  }
  std::vector<Eigen::VectorXd> waypoints;
  for (int r = longest->first_row; r <= longest->last_row; ++r) waypoints.push_back(plan.rows[r].q);
  const plan::PathLimits limits{plan.max_velocity, plan.max_acceleration};
  for (auto _ : state) benchmark::DoNotOptimize(plan::TimeParameterize(waypoints, limits));
  state.counters["waypoints"] = static_cast<double>(waypoints.size());
}
BENCHMARK(BM_TimeParameterizeLongestSegment)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
