// Benchmarks of the robot layer, each beside the plain KDL / FCL call it builds on, measured in
// the same run (docs/robot.md quotes the medians):
//   closed-form IK, all branches (target <= 5 us)      vs KDL ChainIkSolverPos_LMA::CartToJnt
//   FK + Jacobian (target <= 2 us)                     vs KDL JntToCart and JntToJac
//   whole-robot collision vs a 50-face B (<= 20 us)    vs plain fcl::collide per link
// Run: bench_robot --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "cfverify/common/data_dir.h"
#include "cfverify/geometry/triangle_mesh.h"
#include "cfverify/robot/collision.h"
#include "cfverify/robot/ik.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/robot/robot_model.h"
#include "cfverify/robot/robot_model_internal.h"

namespace cfverify::robot {
namespace {

const RobotModel& Kr16() {
  static const RobotModel model =
      RobotModel::FromUrdfFile(RepositoryDataDir() / "robots/kuka_kr16_2/kr16_2.urdf");
  return model;
}

const RobotModel& Kuka361() {
  static const RobotModel model =
      RobotModel::FromUrdfFile(RepositoryDataDir() / "robots/kuka361/kuka361.urdf");
  return model;
}

const RobotModel& Ur5e() {
  static const RobotModel model =
      RobotModel::FromUrdfFile(RepositoryDataDir() / "robots/ur5e/ur5e.urdf");
  return model;
}

const RobotModel& Panda() {
  static const RobotModel model =
      RobotModel::FromUrdfFile(RepositoryDataDir() / "robots/franka_panda/panda.urdf");
  return model;
}

// 0 KR16-2, 1 Kuka 361, 2 UR5e, 3 Franka Panda.
const RobotModel& Robot(int index) {
  switch (index) {
    case 0:
      return Kr16();
    case 1:
      return Kuka361();
    case 2:
      return Ur5e();
    default:
      return Panda();
  }
}

Eigen::VectorXd RandomQ(const RobotModel& model, std::mt19937_64& rng) {
  Eigen::VectorXd q(model.num_joints());
  for (int i = 0; i < q.size(); ++i) {
    q[i] = std::uniform_real_distribution<double>(model.lower_limits()[i],
                                                  model.upper_limits()[i])(rng);
  }
  return q;
}

std::vector<Eigen::VectorXd> RandomQs(const RobotModel& model, int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < n; ++i) qs.push_back(RandomQ(model, rng));
  return qs;
}

std::vector<Pose> ReachablePoses(const RobotModel& model, const std::vector<Eigen::VectorXd>& qs) {
  RobotWorkspace ws(model);
  std::vector<Pose> poses;
  for (const auto& q : qs) poses.push_back(ForwardKinematics(model, ws, q));
  return poses;
}

// --- IK ----------------------------------------------------------------------------------------

void BM_ClosedFormIkAllBranches(benchmark::State& state) {
  const RobotModel& model = Robot(static_cast<int>(state.range(0)));
  const auto poses = ReachablePoses(model, RandomQs(model, 256, 1));
  RobotWorkspace ws(model);
  std::mt19937_64 rng(2);
  IkOptions options;
  options.method = IkMethod::kClosedForm;
  options.include_turn_copies = state.range(1) != 0;
  size_t i = 0, solutions = 0;
  for (auto _ : state) {
    const IkResult r = SolveIk(model, ws, poses[i++ % poses.size()], rng, options);
    solutions += r.solutions.size();
    benchmark::DoNotOptimize(r.solutions.data());
  }
  state.counters["solutions_per_pose"] =
      benchmark::Counter(static_cast<double>(solutions) / state.iterations());
}
// Args: robot (0 KR16, 1 Kuka 361, 2 UR5e), 2 pi copies (1 yes).
BENCHMARK(BM_ClosedFormIkAllBranches)
    ->ArgNames({"robot", "copies"})
    ->Args({0, 1})
    ->Args({0, 0})
    ->Args({1, 1})
    ->Args({1, 0})
    ->Args({2, 1})
    ->Args({2, 0})
    ->Unit(benchmark::kMicrosecond);

// The sampled set of a 7-joint chain (Panda): every curve found, points <= 0.08 rad apart.
void BM_SampledRedundancyIk(benchmark::State& state) {
  const RobotModel& model = Panda();
  const auto poses = ReachablePoses(model, RandomQs(model, 64, 1));
  RobotWorkspace ws(model);
  std::mt19937_64 rng(2);
  size_t i = 0, solutions = 0;
  for (auto _ : state) {
    const IkResult r = SolveIk(model, ws, poses[i++ % poses.size()], rng);
    solutions += r.solutions.size();
    benchmark::DoNotOptimize(r.solutions.data());
  }
  state.counters["solutions_per_pose"] =
      benchmark::Counter(static_cast<double>(solutions) / state.iterations());
}
BENCHMARK(BM_SampledRedundancyIk)->Unit(benchmark::kMillisecond);

// Plain KDL: one LMA solve (unit weights, eps 1e-12) from a random seed; one solution at best,
// with KDL's rotation error rounded below ~5e-7 rad.
void BM_KdlLmaCartToJnt(benchmark::State& state) {
  const RobotModel& model = Robot(static_cast<int>(state.range(0)));
  const auto poses = ReachablePoses(model, RandomQs(model, 256, 1));
  const auto seeds = RandomQs(model, 256, 3);
  const KDL::Chain chain = model.data().chain;
  KDL::ChainIkSolverPos_LMA lma(chain, Eigen::Matrix<double, 6, 1>::Ones(), 1e-12, 500, 1e-15);
  KDL::JntArray seed(chain.getNrOfJoints()), out(chain.getNrOfJoints());
  std::vector<KDL::Frame> goals;
  for (const Pose& X : poses) goals.push_back(internal::ToKdl(X));
  size_t i = 0, converged = 0;
  for (auto _ : state) {
    seed.data = seeds[i % seeds.size()];
    converged += lma.CartToJnt(seed, goals[i % goals.size()], out) >= 0 ? 1 : 0;
    ++i;
    benchmark::DoNotOptimize(out.data.data());
  }
  state.counters["converged"] =
      benchmark::Counter(static_cast<double>(converged) / state.iterations());
}
BENCHMARK(BM_KdlLmaCartToJnt)
    ->ArgName("robot")
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Arg(3)
    ->Unit(benchmark::kMicrosecond);

// Our numerical fallback with a single restart: LMA plus Newton refinement, verification,
// limit mapping (for the overhead over the plain call).
void BM_NumericalIkOneRestart(benchmark::State& state) {
  const RobotModel& model = Robot(static_cast<int>(state.range(0)));
  const auto poses = ReachablePoses(model, RandomQs(model, 256, 1));
  RobotWorkspace ws(model);
  std::mt19937_64 rng(4);
  IkOptions options;
  options.method = IkMethod::kNumerical;
  options.restarts = 1;
  size_t i = 0;
  for (auto _ : state) {
    const IkResult r = SolveIk(model, ws, poses[i++ % poses.size()], rng, options);
    benchmark::DoNotOptimize(r.solutions.data());
  }
}
BENCHMARK(BM_NumericalIkOneRestart)
    ->ArgName("robot")
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMicrosecond);

// --- FK + Jacobian -------------------------------------------------------------------------------

void BM_FkAndJacobian(benchmark::State& state) {
  const RobotModel& model = Robot(static_cast<int>(state.range(0)));
  const auto qs = RandomQs(model, 256, 5);
  RobotWorkspace ws(model);
  Jacobian6Xd J(6, model.num_joints());
  Pose X_tip_A = Pose::Identity();
  X_tip_A.translation() = Eigen::Vector3d(0.01, 0.02, 0.1);
  size_t i = 0;
  for (auto _ : state) {
    const Pose X = ForwardKinematicsAndJacobian(model, ws, qs[i++ % qs.size()], X_tip_A, &J);
    benchmark::DoNotOptimize(X.data());
    benchmark::DoNotOptimize(J.data());
  }
}
BENCHMARK(BM_FkAndJacobian)->ArgName("robot")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// cfverify's own FK (every link pose; what collision checking and the IK verification use).
void BM_ComputeLinkPoses(benchmark::State& state) {
  const RobotModel& model = Robot(static_cast<int>(state.range(0)));
  const auto qs = RandomQs(model, 256, 5);
  RobotWorkspace ws(model);
  size_t i = 0;
  for (auto _ : state) {
    const std::vector<Pose>& X = ComputeLinkPoses(model, ws, qs[i++ % qs.size()]);
    benchmark::DoNotOptimize(X.data());
  }
}
BENCHMARK(BM_ComputeLinkPoses)->ArgName("robot")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_KdlJntToCart(benchmark::State& state) {
  const RobotModel& model = Robot(static_cast<int>(state.range(0)));
  const auto qs = RandomQs(model, 256, 5);
  const KDL::Chain chain = model.data().chain;
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::JntArray q(chain.getNrOfJoints());
  KDL::Frame X;
  size_t i = 0;
  for (auto _ : state) {
    q.data = qs[i++ % qs.size()];
    fk.JntToCart(q, X);
    benchmark::DoNotOptimize(X.p.data);
  }
}
BENCHMARK(BM_KdlJntToCart)->ArgName("robot")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_KdlJntToJac(benchmark::State& state) {
  const RobotModel& model = Robot(static_cast<int>(state.range(0)));
  const auto qs = RandomQs(model, 256, 5);
  const KDL::Chain chain = model.data().chain;
  KDL::ChainJntToJacSolver solver(chain);
  KDL::JntArray q(chain.getNrOfJoints());
  KDL::Jacobian J(chain.getNrOfJoints());
  size_t i = 0;
  for (auto _ : state) {
    q.data = qs[i++ % qs.size()];
    solver.JntToJac(q, J);
    benchmark::DoNotOptimize(J.data.data());
  }
}
BENCHMARK(BM_KdlJntToJac)->ArgName("robot")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// --- Collision ---------------------------------------------------------------------------------

// B: a 48-sided prism (50 faces: 48 sides and 2 caps; 188 triangles), radius 0.2 m, height
// 0.3 m, standing 1.2 m in front of the robot, its top at z = 0.3.
geometry::TriangleMesh FiftyFacePrism() {
  geometry::TriangleMesh mesh;
  const int n = 48;
  for (int ring = 0; ring < 2; ++ring) {
    for (int k = 0; k < n; ++k) {
      const double a = 2 * std::numbers::pi * k / n;
      mesh.vertices_P.emplace_back(0.2 * std::cos(a), 0.2 * std::sin(a), ring ? 0.15 : -0.15);
    }
  }
  for (int k = 0; k < n; ++k) {
    const int k1 = (k + 1) % n;
    mesh.triangles.push_back({k, k1, n + k1});
    mesh.triangles.push_back({k, n + k1, n + k});
  }
  for (int k = 1; k + 1 < n; ++k) {
    mesh.triangles.push_back({0, k + 1, k});          // bottom, facing down
    mesh.triangles.push_back({n, n + k, n + k + 1});  // top, facing up
  }
  mesh.source = "50-face prism";
  return mesh;
}

Pose BPose() {
  Pose X = Pose::Identity();
  X.translation() = Eigen::Vector3d(1.2, 0.0, 0.15);
  return X;
}

// Joint vectors that put KR16's flange 0.5..5 cm outside B's surface (its top or its side),
// the tool axis pointing at B within 30 deg: the arm is near B, where AABBs overlap and the
// narrow phase has work to do (a contact-state verification's situation).
std::vector<Eigen::VectorXd> NearBConfigurations() {
  const RobotModel& model = Kr16();
  RobotWorkspace ws(model);
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<> unit(0.0, 1.0);
  std::vector<Eigen::VectorXd> qs;
  const Eigen::Vector3d centre = BPose().translation();
  while (qs.size() < 256) {
    Eigen::Vector3d point, normal;
    if (unit(rng) < 0.4) {  // top
      point =
          centre + Eigen::Vector3d(0.18 * (2 * unit(rng) - 1), 0.18 * (2 * unit(rng) - 1), 0.15);
      normal = Eigen::Vector3d::UnitZ();
    } else {  // side
      const double a = 2 * std::numbers::pi * unit(rng);
      normal = Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
      point = centre + 0.2 * normal + Eigen::Vector3d(0, 0, 0.14 * (2 * unit(rng) - 1));
    }
    // Approach: -normal tilted by up to 30 deg about a random horizontal-ish axis.
    const Eigen::Vector3d tilt_axis = normal.unitOrthogonal();
    const Eigen::Vector3d approach =
        Eigen::AngleAxisd((2 * unit(rng) - 1) * std::numbers::pi / 6, tilt_axis) * -normal;
    Pose X = Pose::Identity();
    X.linear().col(2) = approach;
    X.linear().col(0) = approach.unitOrthogonal();
    X.linear().col(1) = approach.cross(X.linear().col(0));
    X.translation() = point - approach * (0.005 + 0.045 * unit(rng));
    const IkResult r = SolveIk(model, ws, X, rng);
    if (!r.solutions.empty()) {
      qs.push_back(r.solutions[NearestSolution(r.solutions, Eigen::VectorXd::Zero(6))]);
    }
  }
  return qs;
}

CollisionScene SceneWithB(bool self_collision) {
  CollisionSceneSpec spec;
  spec.environment.push_back({"B", ObjectShape::Mesh(FiftyFacePrism()), BPose()});
  spec.self_collision = self_collision;
  return CollisionScene(Kr16(), spec);
}

// Args: configurations (0 random in limits, 1 near B), self-collision (1 yes).
void BM_WholeRobotCollisionVsB(benchmark::State& state) {
  const CollisionScene scene = SceneWithB(state.range(1) != 0);
  CollisionWorkspace ws(scene);
  const auto qs = state.range(0) ? NearBConfigurations() : RandomQs(Kr16(), 256, 7);
  size_t i = 0, hits = 0;
  for (auto _ : state) {
    hits += FindFirstCollision(scene, ws, qs[i++ % qs.size()]).has_value() ? 1 : 0;
  }
  state.counters["in_collision"] =
      benchmark::Counter(static_cast<double>(hits) / state.iterations());
  state.counters["pairs"] = static_cast<double>(scene.checked_pairs().size());
}
BENCHMARK(BM_WholeRobotCollisionVsB)
    ->ArgNames({"near_b", "self"})
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Unit(benchmark::kMicrosecond);

// Plain FCL: fcl::collide of each of KR16's 7 link meshes against B, transforms precomputed,
// no AABB pruning: the narrow-phase work the whole-robot check builds on.
void BM_FclCollideEveryLinkVsB(benchmark::State& state) {
  const RobotModel& model = Kr16();
  const auto& shapes = model.data().shapes;
  const auto qs = state.range(0) ? NearBConfigurations() : RandomQs(model, 256, 7);
  auto b_mesh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  {
    const geometry::TriangleMesh prism = FiftyFacePrism();
    std::vector<fcl::Vector3d> vertices(prism.vertices_P.begin(), prism.vertices_P.end());
    std::vector<fcl::Triangle> triangles;
    for (const auto& t : prism.triangles) triangles.emplace_back(t[0], t[1], t[2]);
    b_mesh->beginModel();
    b_mesh->addSubModel(vertices, triangles);
    b_mesh->endModel();
  }
  const Pose X_B = BPose();
  // Shape transforms for every configuration.
  RobotWorkspace ws(model);
  std::vector<std::vector<Pose>> X_shapes;
  for (const auto& q : qs) {
    const std::vector<Pose>& X_links = ComputeLinkPoses(model, ws, q);
    std::vector<Pose> X;
    for (const auto& s : shapes) X.push_back(X_links[s.link] * s.X_link_shape);
    X_shapes.push_back(X);
  }
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  size_t i = 0, hits = 0;
  for (auto _ : state) {
    const std::vector<Pose>& X = X_shapes[i++ % X_shapes.size()];
    for (size_t s = 0; s < shapes.size(); ++s) {
      result.clear();
      hits += fcl::collide(shapes[s].geometry.get(), X[s], b_mesh.get(), X_B, request, result);
    }
  }
  benchmark::DoNotOptimize(hits);
}
BENCHMARK(BM_FclCollideEveryLinkVsB)
    ->ArgName("near_b")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMicrosecond);

// Plain FCL, one call: KR16's link_6 (flange, 308 triangles) against B when near it.
void BM_FclCollideFlangeVsB(benchmark::State& state) {
  const RobotModel& model = Kr16();
  const auto& shapes = model.data().shapes;
  const auto qs = NearBConfigurations();
  auto b_mesh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  {
    const geometry::TriangleMesh prism = FiftyFacePrism();
    std::vector<fcl::Vector3d> vertices(prism.vertices_P.begin(), prism.vertices_P.end());
    std::vector<fcl::Triangle> triangles;
    for (const auto& t : prism.triangles) triangles.emplace_back(t[0], t[1], t[2]);
    b_mesh->beginModel();
    b_mesh->addSubModel(vertices, triangles);
    b_mesh->endModel();
  }
  const int flange = static_cast<int>(shapes.size()) - 1;
  RobotWorkspace ws(model);
  std::vector<Pose> X_flange;
  for (const auto& q : qs) {
    X_flange.push_back(ComputeLinkPoses(model, ws, q)[shapes[flange].link] *
                       shapes[flange].X_link_shape);
  }
  const Pose X_B = BPose();
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  size_t i = 0;
  for (auto _ : state) {
    result.clear();
    benchmark::DoNotOptimize(fcl::collide(shapes[flange].geometry.get(),
                                          X_flange[i++ % X_flange.size()], b_mesh.get(), X_B,
                                          request, result));
  }
}
BENCHMARK(BM_FclCollideFlangeVsB)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace cfverify::robot

BENCHMARK_MAIN();
