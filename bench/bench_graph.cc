// Benchmarks of the contact state graph generation (docs/generation.md, "Speed"): whole graphs
// of the cube on a face, the cube in a corner and the AGH square peg in its hole, on 2 threads,
// with the time per confirmed arc. Run with
//   bench_graph --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>

#include "cfverify/control/test_cases.h"
#include "cfverify/control/test_util.h"
#include "cfverify/graph/generation.h"

namespace {

using namespace cfverify;
namespace ct = control::testing;
using Eigen::Vector3d;

void Report(benchmark::State& state, const graph::ContactStateGraph& g,
            const graph::GenerationStats& s) {
  state.counters["nodes"] = static_cast<double>(g.nodes.size());
  state.counters["arcs"] = static_cast<double>(g.arcs.size());
  state.counters["hypotheses"] = s.hypotheses;
  state.counters["steps"] = s.relaxation_steps;
  // Wall time per confirmed arc (the whole generation, seeds included, over the arcs).
  state.counters["us_per_arc"] = 1e6 * s.seconds / std::max(1, s.confirmed_arcs);
  state.counters["relax_us_per_hypothesis"] =
      1e6 * s.relaxation_seconds / std::max(1, s.hypotheses);
}

void Run(benchmark::State& state, const control::ControllerModel& m,
         const graph::GenerationOptions& o) {
  graph::ContactStateGraph g;
  graph::GenerationStats s;
  for (auto _ : state) {
    g = graph::GenerateGraph(m, o, &s);
    benchmark::DoNotOptimize(g.nodes.data());
  }
  Report(state, g, s);
}

void BM_Generate_CubeOnFace(benchmark::State& state) {
  const ct::Scene scene = ct::Table();
  const control::ControllerModel m = ct::Free(scene);
  graph::GenerationOptions o;
  const double pi = std::numbers::pi;
  auto rot = [](const Vector3d& axis, double angle) -> Eigen::Matrix3d {
    return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  };
  const std::vector<Eigen::Matrix3d> faces_down = {
      Eigen::Matrix3d::Identity(),    rot(Vector3d::UnitX(), pi),
      rot(Vector3d::UnitX(), pi / 2), rot(Vector3d::UnitX(), -pi / 2),
      rot(Vector3d::UnitY(), pi / 2), rot(Vector3d::UnitY(), -pi / 2)};
  for (const Eigen::Matrix3d& R : faces_down) {
    o.seeds_X_BA.push_back(ct::At({0, 0, 0.11}, R));
  }
  o.threads = 2;
  Run(state, m, o);
}
BENCHMARK(BM_Generate_CubeOnFace)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Generate_CubeCorner(benchmark::State& state) {
  const ct::Scene scene = ct::Corner(Vector3d::Zero());
  const control::ControllerModel m = ct::Free(scene);
  graph::GenerationOptions o;
  o.seeds_X_BA = {ct::At({0.05, 0.05, 0.05})};
  o.threads = 2;
  Run(state, m, o);
}
BENCHMARK(BM_Generate_CubeCorner)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Generate_PegInHole(benchmark::State& state) {
  const ct::PegInHole pih;
  const control::ControllerModel m(pih.peg, pih.block, Pose::Identity());
  graph::GenerationOptions o;
  o.seeds_X_BA = {ct::At({pih.clearance, 0, 0}), ct::At({pih.clearance, pih.clearance, 0})};
  o.threads = 2;
  Run(state, m, o);
}
BENCHMARK(BM_Generate_PegInHole)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
