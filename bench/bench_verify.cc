// Speed of the verification (docs/verification.md, "Speed"): on each bundled scenario
// (data/scenarios/*.yaml, their graphs generated from the scenario's seeds once, before timing),
// the whole verification on 2 threads (node checks, arc checks, the chained reachability
// search), with the median wall time of one node check and of one arc check, the median steps
// of a witness and the join motions reported as counters, and the node checks alone.
#include <algorithm>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "cfverify/common/data_dir.h"
#include "cfverify/graph/contact_state_graph.h"
#include "cfverify/scenario/scenario.h"
#include "cfverify/verify/scenario_problem.h"
#include "cfverify/verify/verify.h"

namespace {

using namespace cfverify;

using Loaded = verify::LoadedScenario;

const Loaded& Scenario(const std::string& name) {
  static std::vector<std::pair<std::string, std::unique_ptr<Loaded>>> cache;
  for (const auto& [n, l] : cache) {
    if (n == name) return *l;
  }
  std::ostringstream log;
  cache.emplace_back(name, std::make_unique<Loaded>(verify::LoadScenarioForVerification(
                               RepositoryDataDir() / "scenarios" / (name + ".yaml"), log)));
  return *cache.back().second;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

verify::VerifyOptions Options(const Loaded& l, int threads) {
  verify::VerifyOptions o = verify::VerifyOptionsOf(l.scenario.verify);
  o.threads = threads;
  return o;
}

void BM_Verify(benchmark::State& state, const std::string& name) {
  const Loaded& l = Scenario(name);
  const verify::Problem problem = l.problem();
  std::vector<double> node_times, arc_times, witness_steps;
  int arcs_checked = 0, feasible = 0, reachable = 0, joins = 0;
  for (auto _ : state) {
    const verify::VerifyResult r = verify::Verify(problem, Options(l, 2));
    for (const auto& n : r.nodes) node_times.push_back(n.seconds);
    for (const auto& a : r.arcs) {
      if (a.seconds > 0) {
        arc_times.push_back(a.seconds);
        ++arcs_checked;
      }
      if (a.status == verify::ArcStatus::kFeasible) {
        witness_steps.push_back(a.steps);
        ++feasible;
      }
    }
    reachable += static_cast<int>(r.reachable_nodes.size());
    joins += static_cast<int>(r.joins.size());
    benchmark::DoNotOptimize(r.reachable_nodes.data());
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["nodes"] = static_cast<double>(l.graph.nodes.size());
  state.counters["arcs"] = static_cast<double>(l.graph.arcs.size());
  state.counters["arcs_checked"] = arcs_checked / n;
  state.counters["feasible_arcs"] = feasible / n;
  state.counters["reachable_nodes"] = reachable / n;
  state.counters["joins"] = joins / n;
  state.counters["node_check_median_ms"] = Median(node_times) * 1e3;
  state.counters["arc_check_median_ms"] = Median(arc_times) * 1e3;
  state.counters["witness_steps_median"] = Median(witness_steps);
}

void BM_CheckNodes(benchmark::State& state, const std::string& name) {
  const Loaded& l = Scenario(name);
  const verify::Problem problem = l.problem();
  for (auto _ : state) {
    std::optional<int> start;
    benchmark::DoNotOptimize(verify::CheckNodes(problem, Options(l, 1), &start).data());
  }
  state.counters["per_node_us"] = benchmark::Counter(
      static_cast<double>(l.graph.nodes.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

BENCHMARK_CAPTURE(BM_Verify, peg_in_hole, std::string("peg_in_hole"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_Verify, cube_in_corner, std::string("cube_in_corner"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_CheckNodes, peg_in_hole, std::string("peg_in_hole"))
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_CheckNodes, cube_in_corner, std::string("cube_in_corner"))
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
