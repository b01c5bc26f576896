// Speed at scale (docs/benchmarks.md, "At scale"): the AGH octagonal peg around its block,
// held by the Kuka 361 (data/scenarios/scale/agh_8gon_auto1650.yaml), its graph generated from
// 1,650 automatic seeds on 2 threads, then verified whole on 2 threads in both modes. Reported
// per run: the graph's size, the time per arc (the whole verification over the graph's arcs),
// the median node and arc check, and the controller steps per checked arc. Each benchmark runs
// once (a run takes minutes): build/bench/bench_scale
#include <algorithm>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "cfverify/common/data_dir.h"
#include "cfverify/graph/generation.h"
#include "cfverify/scenario/scenario.h"
#include "cfverify/verify/scenario_problem.h"
#include "cfverify/verify/verify.h"

namespace {

using namespace cfverify;

constexpr int kThreads = 2;

std::filesystem::path ScenarioPath() {
  return RepositoryDataDir() / "scenarios" / "scale" / "agh_8gon_auto1650.yaml";
}

// The scenario and its models, read once; its graph, generated once: by BM_Scale_Generate when
// it runs (the graph it timed), else on the first verification benchmark's demand.
struct Scale {
  scenario::Scenario scenario;
  scenario::ScenarioModels models;
  std::optional<graph::ContactStateGraph> graph;
};

Scale& Loaded() {
  static Scale scale = [] {
    Scale s;
    s.scenario = scenario::LoadScenario(ScenarioPath());
    s.models = scenario::BuildScenarioModels(s.scenario);
    return s;
  }();
  return scale;
}

graph::GenerationOptions GenerationOptions(const Scale& s) {
  graph::GenerationOptions o = verify::GenerationOptionsOf(s.scenario);
  o.threads = kThreads;
  return o;
}

const graph::ContactStateGraph& Graph() {
  Scale& s = Loaded();
  if (!s.graph) s.graph = graph::GenerateGraph(*s.models.free, GenerationOptions(s));
  return *s.graph;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

void BM_Scale_Generate(benchmark::State& state) {
  Scale& l = Loaded();
  const graph::GenerationOptions o = GenerationOptions(l);
  graph::ContactStateGraph g;
  graph::GenerationStats s;
  for (auto _ : state) {
    g = graph::GenerateGraph(*l.models.free, o, &s);
    benchmark::DoNotOptimize(g.nodes.data());
  }
  if (!l.graph) l.graph = g;  // the verification benchmarks verify this graph
  state.counters["nodes"] = static_cast<double>(g.nodes.size());
  state.counters["arcs"] = static_cast<double>(g.arcs.size());
  state.counters["seeds_settled"] = s.seeds_settled;
  state.counters["settle_steps_per_seed"] =
      static_cast<double>(s.settle_steps) / std::max(1, s.seeds_settled);
  state.counters["settle_s"] = s.settle_seconds;
  state.counters["relaxation_steps"] = s.relaxation_steps;
}

void BM_Scale_Verify(benchmark::State& state, verify::Mode mode) {
  const Scale& l = Loaded();
  const graph::ContactStateGraph& g = Graph();
  const verify::Problem problem{l.models.held.get(), l.models.free.get(), &g};
  verify::VerifyOptions o = verify::VerifyOptionsOf(l.scenario.verify);
  o.mode = mode;
  o.threads = kThreads;
  std::vector<double> node_times, arc_times;
  long long arc_steps = 0;
  int arcs_checked = 0, feasible_arcs = 0, feasible_nodes = 0, reachable = 0;
  double seconds = 0.0;
  for (auto _ : state) {
    const verify::VerifyResult r = verify::Verify(problem, o);
    seconds += r.seconds;
    for (const auto& n : r.nodes) {
      node_times.push_back(n.seconds);
      feasible_nodes += n.feasible ? 1 : 0;
    }
    for (const auto& a : r.arcs) {
      if (a.seconds <= 0) continue;  // not checked (an infeasible end state)
      arc_times.push_back(a.seconds);
      arc_steps += a.steps;
      ++arcs_checked;
      feasible_arcs += a.status == verify::ArcStatus::kFeasible ? 1 : 0;
    }
    reachable += static_cast<int>(r.reachable_nodes.size());
    benchmark::DoNotOptimize(r.reachable_nodes.data());
  }
  const double n = static_cast<double>(state.iterations());
  const double arcs = static_cast<double>(g.arcs.size());
  state.counters["nodes"] = static_cast<double>(g.nodes.size());
  state.counters["arcs"] = arcs;
  state.counters["ms_per_arc"] = 1e3 * seconds / n / std::max(1.0, arcs);
  state.counters["arcs_checked"] = arcs_checked / n;
  state.counters["steps_per_checked_arc"] =
      static_cast<double>(arc_steps) / std::max(1, arcs_checked);
  state.counters["feasible_nodes"] = feasible_nodes / n;
  state.counters["feasible_arcs"] = feasible_arcs / n;
  state.counters["reachable_nodes"] = reachable / n;
  state.counters["node_check_median_ms"] = Median(node_times) * 1e3;
  state.counters["arc_check_median_ms"] = Median(arc_times) * 1e3;
}

BENCHMARK(BM_Scale_Generate)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);
BENCHMARK_CAPTURE(BM_Scale_Verify, traversal, verify::Mode::kTraversal)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_Scale_Verify, parallel, verify::Mode::kParallel)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
