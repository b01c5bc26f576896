// Contact-query speed (docs/benchmarks.md): the project's contact detection against FCL's
// mesh distance query on the same pairs and poses, and its growth with the parts' size.
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <fcl/fcl.h>

#include "contact_scenes.h"

namespace {

using cfverify::Pose;
using cfverify::bench::At;
using cfverify::bench::CubeVsHoleBlock;
using cfverify::bench::MakeScene;
using cfverify::bench::PegInHole;
using cfverify::bench::Scene;
using cfverify::geometry::MakeIcosphereMesh;
using cfverify::geometry::TriangleMesh;
using Eigen::AngleAxisd;
using Eigen::Vector3d;

void RunContacts(benchmark::State& state, Scene& s) {
  cfverify::contact::ContactWorkspace ws;
  cfverify::contact::ContactResult result;
  cfverify::contact::ContactOptions options;
  size_t i = 0;
  for (auto _ : state) {
    cfverify::contact::DetectContacts(*s.a, *s.b, s.poses[i], Pose::Identity(), options, ws,
                                      result);
    benchmark::DoNotOptimize(result.cf.pcs.data());
    i = (i + 1) % s.poses.size();
  }
  state.counters["faces_a"] = s.a->poly().faces().size();
  state.counters["faces_b"] = s.b->poly().faces().size();
}

std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> FclModel(const TriangleMesh& mesh) {
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Triangle> triangles;
  for (const auto& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  model->beginModel();
  model->addSubModel(mesh.vertices_P, triangles);
  model->endModel();
  return model;
}

void RunFclDistance(benchmark::State& state, Scene& s) {
  fcl::CollisionObjectd a(FclModel(s.mesh_a)), b(FclModel(s.mesh_b));
  fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  size_t i = 0;
  for (auto _ : state) {
    a.setTransform(s.poses[i]);
    a.computeAABB();
    result.clear();
    fcl::distance(&a, &b, request, result);
    benchmark::DoNotOptimize(result.min_distance);
    i = (i + 1) % s.poses.size();
  }
}

void BM_Contacts_CubeVsHoleBlock(benchmark::State& state) { RunContacts(state, CubeVsHoleBlock()); }
void BM_FclDistance_CubeVsHoleBlock(benchmark::State& state) {
  RunFclDistance(state, CubeVsHoleBlock());
}
void BM_Contacts_AghPegInHole(benchmark::State& state) { RunContacts(state, PegInHole()); }
void BM_FclDistance_AghPegInHole(benchmark::State& state) { RunFclDistance(state, PegInHole()); }
BENCHMARK(BM_Contacts_CubeVsHoleBlock);
// One pose at a time, to see which contact states cost most.
void RunOnePose(benchmark::State& state, Scene& s) {
  cfverify::contact::ContactWorkspace ws;
  cfverify::contact::ContactResult result;
  const Pose X = s.poses[state.range(0)];
  for (auto _ : state) {
    cfverify::contact::DetectContacts(*s.a, *s.b, X, Pose::Identity(), {}, ws, result);
    benchmark::DoNotOptimize(result.cf.pcs.data());
  }
  state.counters["candidates"] = ws.candidates.size();
  state.counters["touching"] = ws.touching.size();
  state.counters["pcs"] = result.cf.pcs.size();
}
void BM_Contacts_PegInHolePose(benchmark::State& state) { RunOnePose(state, PegInHole()); }
void BM_Contacts_CubeVsHoleBlockPose(benchmark::State& state) {
  RunOnePose(state, CubeVsHoleBlock());
}
BENCHMARK(BM_Contacts_CubeVsHoleBlockPose)->DenseRange(0, 4);
BENCHMARK(BM_Contacts_PegInHolePose)->DenseRange(0, 4);
BENCHMARK(BM_FclDistance_CubeVsHoleBlock);
BENCHMARK(BM_Contacts_AghPegInHole);
BENCHMARK(BM_FclDistance_AghPegInHole);

// Two spheres of 20 * 4^levels triangles each, one resting on the other (a vertex of A near a
// face of B) and just apart. Without a broad phase the cost would grow with the product of the
// element counts (x16 per level); with it, about linearly.
void BM_Contacts_Icospheres(benchmark::State& state) {
  const int levels = static_cast<int>(state.range(0));
  static std::map<int, Scene> scenes;
  if (!scenes.count(levels)) {
    const TriangleMesh sphere = MakeIcosphereMesh(0.05, levels);
    scenes[levels] = MakeScene(
        sphere, sphere,
        {At({0, 0, 0.1}), At({0.0, 0.0, 0.1005}),
         At({0.001, 0.002, 0.0999}, AngleAxisd(0.3, Vector3d(1, 2, 3).normalized()).matrix())});
  }
  RunContacts(state, scenes[levels]);
  state.counters["triangles"] = 20 << (2 * levels);
}
BENCHMARK(BM_Contacts_Icospheres)->DenseRange(2, 5);

void BM_FclDistance_Icospheres(benchmark::State& state) {
  const int levels = static_cast<int>(state.range(0));
  const TriangleMesh sphere = MakeIcosphereMesh(0.05, levels);
  Scene s = MakeScene(sphere, sphere, {At({0, 0, 0.1}), At({0.0, 0.0, 0.1005})});
  RunFclDistance(state, s);
  state.counters["triangles"] = 20 << (2 * levels);
}
BENCHMARK(BM_FclDistance_Icospheres)->DenseRange(2, 5);

}  // namespace

BENCHMARK_MAIN();
