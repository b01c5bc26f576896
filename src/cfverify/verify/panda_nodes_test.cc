// The node check on the Panda (7 joints: the sampled IK set, robot/ik.h), on the graph the
// Panda peg scenario generates, with verdicts known by construction: the block where the arm
// reaches it (every state feasible), 3 m in front of the base (beyond the work envelope:
// every state unreachable), and with a small post across the peg's side where it stands on the
// block's top (exactly the states where A overlaps the post blocked). Every usable joint vector is
// replayed independently (replay_testing.h) and posed again by forward kinematics.
#include <algorithm>
#include <array>
#include <cstdio>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cfverify/common/data_dir.h"
#include "cfverify/geometry/triangle_mesh.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/verify/replay_testing.h"
#include "cfverify/verify/scenario_problem.h"
#include "cfverify/verify/verify.h"

namespace cfverify::verify {
namespace {

using ::testing::HasSubstr;

// The Panda peg scenario and its generated graph, loaded once.
const LoadedScenario& Panda() {
  static const LoadedScenario l = [] {
    std::ostringstream log;
    return LoadScenarioForVerification(RepositoryDataDir() / "scenarios" / "panda_peg_in_hole.yaml",
                                       log);
  }();
  return l;
}

// The scenario's models with B (and the table under it) moved by X_shift in the base frame and
// `extra` obstacles added, and the node check's result on the generated graph (own
// configurations only: no sampling, so each verdict is the node's own configuration's, plus the
// free state's lifted ones).
struct NodeRun {
  scenario::ScenarioModels models;
  std::vector<NodeResult> nodes;
};

NodeRun CheckPandaNodes(const Pose& X_shift, std::vector<scenario::ObstacleSpec> extra,
                        int samples = 0) {
  scenario::Scenario s = Panda().scenario;
  s.X_base_B = X_shift * s.X_base_B;
  for (scenario::ObstacleSpec& o : s.obstacles) {
    if (o.moves_with_b) o.X_base_O = X_shift * o.X_base_O;
  }
  for (scenario::ObstacleSpec& o : extra) s.obstacles.push_back(std::move(o));
  NodeRun run;
  run.models = scenario::BuildScenarioModels(s);
  VerifyOptions o = VerifyOptionsOf(s.verify);
  o.samples = samples;
  o.threads = 2;
  std::optional<int> start;
  run.nodes = CheckNodes({run.models.held.get(), run.models.free.get(), &Panda().graph}, o, &start);
  return run;
}

// A joint vector of a node: within the limits, free of link collisions, A (posed by forward
// kinematics) at the configuration X_BA, in the node's CF and not penetrating.
::testing::AssertionResult Usable(const control::ControllerModel& m, const Eigen::VectorXd& q,
                                  const Pose& X_BA, const contact::ContactFormation& cf) {
  robot::RobotWorkspace rws(m.held()->robot());
  const Pose X_WA = m.held()->PoseOfA(rws, q);
  const double gap = (X_WA.matrix() - (m.X_WB() * X_BA).matrix()).norm();
  if (gap > 1e-8) return ::testing::AssertionFailure() << "A is " << gap << " off its pose";
  return testing::Replays(m, {{q, cf.ToString()}},
                          [&](const contact::ContactFormation& c) { return c == cf; });
}

TEST(PandaNodes, WhereTheArmReachesEveryStateIsFeasibleWithASetOfJointVectors) {
  const NodeRun run = CheckPandaNodes(Pose::Identity(), {});
  const control::ControllerModel& m = *run.models.held;
  ASSERT_EQ(m.held()->robot().num_joints(), 7);
  ASSERT_GE(run.nodes.size(), 20u);
  int fewest = 1 << 30;
  for (const NodeResult& n : run.nodes) {
    SCOPED_TRACE(::testing::Message() << "node " << n.id << " " << n.cf.ToString());
    ASSERT_TRUE(n.feasible) << n.message;
    EXPECT_EQ(n.sample, 0);
    // A finite, spread set of a pose's self-motion: many solutions, not one per branch.
    EXPECT_GT(n.ik_solutions, 16);
    fewest = std::min(fewest, static_cast<int>(n.candidates.size()));
    ASSERT_GT(n.candidates.size(), 1u);
    EXPECT_TRUE(std::find(n.candidates.begin(), n.candidates.end(), n.q) != n.candidates.end());
    for (const Eigen::VectorXd& q : n.candidates) EXPECT_TRUE(Usable(m, q, n.X_BA, n.cf));
    for (const StateConfiguration& c : n.further) {
      EXPECT_EQ(c.origin, ConfigOrigin::kLifted);
      EXPECT_TRUE(Usable(m, c.q, c.X_BA, n.cf));
    }
  }
  std::printf("[ open ] %zu states feasible, at least %d usable joint vectors each\n",
              run.nodes.size(), fewest);
}

TEST(PandaNodes, ThreeMetresAwayEveryStateIsOutOfReach) {
  const NodeRun run = CheckPandaNodes(Pose(Eigen::Translation3d(2.5, 0, 0)), {}, /*samples=*/2);
  for (const NodeResult& n : run.nodes) {
    SCOPED_TRACE(::testing::Message() << "node " << n.id);
    EXPECT_FALSE(n.feasible);
    EXPECT_EQ(n.reason, NodeReason::kUnreachable) << n.message;
    EXPECT_EQ(n.ik_solutions, 0);
    EXPECT_TRUE(n.candidates.empty());
    EXPECT_THAT(n.message, HasSubstr("2 outside the work envelope"));
  }
}

// A 6 mm post 6 mm above the block's top, across the side of the peg where it stands on the
// top (A at x = 25 mm, z = 75 mm in B's frame) and 22 mm clear of the peg in the hole: the
// states it blocks name it, A at their configuration really overlaps it (FCL on A's mesh,
// independently of the collision scene), and every other state is feasible.
TEST(PandaNodes, APostBlocksExactlyTheStatesWhereAOverlapsIt) {
  const LoadedScenario& l = Panda();
  const Pose X_BP(Eigen::Translation3d(0.025 + 0.01414, 0, 0.031));
  scenario::ObstacleSpec post;
  post.name = "post";
  post.shape.box = Eigen::Vector3d::Constant(0.006);
  post.X_base_O = l.scenario.X_base_B * X_BP;
  const NodeRun run = CheckPandaNodes(Pose::Identity(), {post});
  const control::ControllerModel& m = *run.models.held;

  const geometry::TriangleMesh& mesh = l.models.a->poly().mesh();
  auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  bvh->beginModel();
  for (const std::array<int, 3>& t : mesh.triangles) {
    bvh->addTriangle(mesh.vertices_P[t[0]], mesh.vertices_P[t[1]], mesh.vertices_P[t[2]]);
  }
  bvh->endModel();
  auto overlaps_post = [&](const Pose& X_BA) {
    fcl::CollisionObjectd a(bvh, Eigen::Isometry3d(X_BA.matrix()));
    fcl::CollisionObjectd p(std::make_shared<fcl::Boxd>(0.006, 0.006, 0.006),
                            Eigen::Isometry3d(X_BP.matrix()));
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    return fcl::collide(&a, &p, request, result) > 0;
  };
  int blocked = 0, feasible = 0;
  for (const NodeResult& n : run.nodes) {
    SCOPED_TRACE(::testing::Message() << "node " << n.id << " " << n.cf.ToString());
    if (n.feasible) {
      ++feasible;
      EXPECT_FALSE(overlaps_post(n.X_BA));
      EXPECT_LT(n.X_BA.translation().x(), 0.02) << "the peg in the hole, or the free state";
      EXPECT_TRUE(Usable(m, n.q, n.X_BA, n.cf));
      continue;
    }
    ++blocked;
    EXPECT_EQ(n.reason, NodeReason::kLinkCollision);
    EXPECT_THAT(n.message, HasSubstr("part A hits obstacle 'post'"));
    EXPECT_TRUE(overlaps_post(n.X_BA));
    EXPECT_GT(n.X_BA.translation().x(), 0.02) << "the peg on the block's top";
  }
  std::printf("[ post ] %d states blocked, %d feasible\n", blocked, feasible);
  EXPECT_GT(blocked, 0);
  EXPECT_GT(feasible, 0);
}

}  // namespace
}  // namespace cfverify::verify
