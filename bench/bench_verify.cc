// Speed of the verification (docs/verification.md, "Speed"): on each bundled scenario
// (data/scenarios/*.yaml), the whole verification on 2 threads, with the median wall time of
// one node check and of one arc check (relaxation motion) reported as counters, and the node
// checks alone.
#include <algorithm>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "cfverify/common/data_dir.h"
#include "cfverify/graph/contact_state_graph.h"
#include "cfverify/scenario/scenario.h"
#include "cfverify/verify/verify.h"

namespace {

using namespace cfverify;

struct Loaded {
  scenario::Scenario scenario;
  scenario::ScenarioModels models;
  graph::ContactStateGraph graph;
};

const Loaded& Scenario(const std::string& name) {
  static std::vector<std::pair<std::string, Loaded>> cache;
  for (const auto& [n, l] : cache) {
    if (n == name) return l;
  }
  Loaded l;
  l.scenario = scenario::LoadScenario(RepositoryDataDir() / "scenarios" / (name + ".yaml"));
  l.models = scenario::BuildScenarioModels(l.scenario);
  l.graph = graph::LoadGraphFile(*l.scenario.graph.file);
  cache.emplace_back(name, std::move(l));
  return cache.back().second;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

verify::VerifyOptions Options(const Loaded& l, int threads) {
  verify::VerifyOptions o;
  o.mode = verify::ParseMode(l.scenario.verify.mode);
  o.samples = l.scenario.verify.samples;
  o.seed = l.scenario.verify.seed;
  o.threads = threads;
  return o;
}

void BM_Verify(benchmark::State& state, const std::string& name) {
  const Loaded& l = Scenario(name);
  const verify::Problem problem{l.models.held.get(), l.models.free.get(), &l.graph};
  std::vector<double> node_times, arc_times;
  int arcs_checked = 0;
  for (auto _ : state) {
    const verify::VerifyResult r = verify::Verify(problem, Options(l, 2));
    for (const auto& n : r.nodes) node_times.push_back(n.seconds);
    for (const auto& a : r.arcs) {
      if (a.seconds > 0) {
        arc_times.push_back(a.seconds);
        ++arcs_checked;
      }
    }
    benchmark::DoNotOptimize(r.reachable_nodes.data());
  }
  state.counters["nodes"] = static_cast<double>(l.graph.nodes.size());
  state.counters["arcs_checked"] = static_cast<double>(arcs_checked) / state.iterations();
  state.counters["node_check_median_ms"] = Median(node_times) * 1e3;
  state.counters["arc_check_median_ms"] = Median(arc_times) * 1e3;
}

void BM_CheckNodes(benchmark::State& state, const std::string& name) {
  const Loaded& l = Scenario(name);
  const verify::Problem problem{l.models.held.get(), l.models.free.get(), &l.graph};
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
