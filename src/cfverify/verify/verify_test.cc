#include "cfverify/verify/verify.h"

#include <unistd.h>
#include <cmath>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/contact/closing_testing.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/control/relaxation.h"
#include "cfverify/control/test_cases.h"
#include "cfverify/control/test_util.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/verify/replay_testing.h"
#include "cfverify/verify/test_graphs.h"

namespace cfverify::verify {
namespace {

using contact::ContactFormation;
using contact::PcType;
using control::ControllerModel;
using Eigen::Vector3d;
using Eigen::VectorXd;
using ::testing::HasSubstr;
using namespace control::testing;  // scenes, parts and poses of the control layer's tests
using namespace verify::testing;   // the hand-made table graph

VerifyResult RunVerify(const ControllerModel& held, const ControllerModel* free, Mode mode,
                       int threads, int samples = 0, ArcCheck arc_check = ArcCheck::kRelaxation) {
  VerifyOptions o;
  o.mode = mode;
  o.arc_check = arc_check;
  o.threads = threads;
  o.samples = samples;
  o.seed = 7;
  const VerifyResult r = Verify({&held, free, &Table().graph}, o);
  std::printf("[ verify ] %s", Summary(r).c_str());
  for (const NodeResult& n : r.nodes) {
    std::printf("[ node %d ] %s %s %s\n", n.id, n.feasible ? "feasible" : "infeasible",
                std::string(NodeReasonName(n.reason)).c_str(), n.message.c_str());
  }
  for (const ArcResult& a : r.arcs) {
    std::printf("[ arc %d->%d ] %s %s steps %d %s\n", a.from, a.to,
                std::string(ArcStatusName(a.status)).c_str(), std::string(ArcReasonName(a)).c_str(),
                a.steps, a.message.c_str());
  }
  return r;
}

// The runs several tests look at, computed once.
const VerifyResult& OpenRun(ArcCheck arc_check = ArcCheck::kRelaxation) {
  static const ControllerModel m = Held(Table().scene);
  static const VerifyResult relaxation =
      RunVerify(m, nullptr, Mode::kTraversal, 2, 0, ArcCheck::kRelaxation);
  static const VerifyResult strict =
      RunVerify(m, nullptr, Mode::kTraversal, 2, 0, ArcCheck::kStrict);
  return arc_check == ArcCheck::kStrict ? strict : relaxation;
}
const ControllerModel& FencedModel() {
  static const ControllerModel m = HeldWith(Table().scene, {Fence()});
  return m;
}
const VerifyResult& FencedRun(Mode mode, int threads) {
  static std::map<std::pair<Mode, int>, VerifyResult> runs;
  auto it = runs.find({mode, threads});
  if (it == runs.end())
    it = runs.emplace(std::pair{mode, threads}, RunVerify(FencedModel(), nullptr, mode, threads))
             .first;
  return it->second;
}

const NodeResult& NodeOf(const VerifyResult& r, int id) {
  for (const NodeResult& n : r.nodes) {
    if (n.id == id) return n;
  }
  throw Error(ErrorCode::kInternal, "test: no such node");
}
const ArcResult& ArcOf(const VerifyResult& r, int from, int to) {
  for (const ArcResult& a : r.arcs) {
    if (a.from == from && a.to == to) return a;
  }
  throw Error(ErrorCode::kInternal, "test: no such arc");
}

TEST(TableCase, ConfigurationsAreCompliantWithTheirCfs) {
  const TableCase& t = Table();
  for (const graph::GraphNode& n : t.graph.nodes) {
    const contact::ContactResult c = contact::DetectContacts(
        t.reference.a(), t.reference.b(), t.reference.X_WB() * n.X_BA, t.reference.X_WB(),
        {t.reference.params().contact_tolerance, false});
    EXPECT_FALSE(c.penetrating) << n.id;
    EXPECT_EQ(c.cf, n.cf) << "node " << n.id << ": " << c.cf.ToString();
  }
}

TEST(Verify, BeyondTheRobotsReachEveryNodeIsUnreachable) {
  Scene far = Table().scene;
  far.X_WB = At({5.0, 0.85, 0.5});  // the arm reaches about 2.3 m from its base
  const ControllerModel held = Held(far);
  const ControllerModel free = Free(far);
  const VerifyResult r = RunVerify(held, &free, Mode::kTraversal, 2, /*samples=*/5);
  ASSERT_EQ(r.nodes.size(), 5u);
  for (const NodeResult& n : r.nodes) {
    EXPECT_FALSE(n.feasible) << n.id;
    EXPECT_EQ(n.reason, NodeReason::kUnreachable) << n.id << ": " << n.message;
    EXPECT_EQ(n.q.size(), 0);
    EXPECT_THAT(n.message, HasSubstr("unreachable"));
    EXPECT_THAT(n.message, HasSubstr("5 outside the work envelope"));
  }
  EXPECT_FALSE(r.start.has_value());
  EXPECT_TRUE(r.reachable_nodes.empty());
  for (const ArcResult& a : r.arcs) {
    EXPECT_EQ(a.status, ArcStatus::kInfeasible);
    EXPECT_EQ(a.reason, ArcReason::kInfeasibleNode);
  }
}

TEST(Verify, InAnOpenReachableSpotEverythingIsFeasible) {
  const VerifyResult& r = OpenRun();
  for (const NodeResult& n : r.nodes) {
    EXPECT_TRUE(n.feasible) << n.id << ": " << n.message;
    EXPECT_EQ(n.sample, 0);
    EXPECT_EQ(n.q.size(), 6);
  }
  for (const ArcResult& a : r.arcs) {
    EXPECT_EQ(a.status, ArcStatus::kFeasible) << a.from << "->" << a.to << ": " << a.message;
    EXPECT_GT(a.trajectory.size(), 1u);
  }
  // The default start is the free state; everything is reachable from it.
  ASSERT_TRUE(r.start.has_value());
  EXPECT_EQ(*r.start, 4);
  EXPECT_EQ(r.reachable_nodes, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(r.reachable_arcs.size(), 5u);
}

// Neighbouring nodes use the same arm branch: every chosen joint vector is near the start's.
TEST(Verify, TheChosenBranchesAgree) {
  const VerifyResult& r = OpenRun();
  const VectorXd& q_start = NodeOf(r, 4).q;
  for (const NodeResult& n : r.nodes) {
    EXPECT_LT((n.q - q_start).cwiseAbs().maxCoeff(), 0.3) << n.id;
    // Nearest the start's among the node's usable solutions.
    EXPECT_EQ(n.q, n.candidates[robot::NearestSolution(n.candidates, q_start)]);
  }
  // The start's own branch is the one nearest the middle of the ranges (all 0 for the Kuka 361).
  const NodeResult& s = NodeOf(r, 4);
  EXPECT_EQ(s.q, s.candidates[robot::NearestSolution(s.candidates, VectorXd::Zero(6))]);
}

TEST(Verify, AnObstacleMakesExactlyTheNodesItBlocksAndTheirArcsInfeasible) {
  const VerifyResult& r = FencedRun(Mode::kTraversal, 2);
  for (const NodeResult& n : r.nodes) {
    if (n.id == 2) {
      EXPECT_FALSE(n.feasible);
      EXPECT_EQ(n.reason, NodeReason::kLinkCollision);
      EXPECT_THAT(n.message, HasSubstr("part A hits obstacle 'fence'"));
    } else {
      EXPECT_TRUE(n.feasible) << n.id << ": " << n.message;
    }
  }
  for (const ArcResult& a : r.arcs) {
    if (a.from == 2 || a.to == 2) {
      EXPECT_EQ(a.status, ArcStatus::kInfeasible) << a.from << "->" << a.to;
      EXPECT_EQ(a.reason, ArcReason::kInfeasibleNode);
      EXPECT_THAT(a.message, HasSubstr("node 2 is infeasible (link_collision)"));
    } else {
      EXPECT_EQ(a.status, ArcStatus::kFeasible) << a.from << "->" << a.to << ": " << a.message;
    }
  }
  EXPECT_EQ(r.start, std::optional<int>(4));
  EXPECT_EQ(r.reachable_nodes, (std::vector<int>{0, 1, 3, 4}));
  EXPECT_EQ(r.reachable_arcs, (std::vector<std::pair<int, int>>{{0, 1}, {1, 3}, {3, 4}}));
  const nlohmann::json doc = ResultToJson(r);
  EXPECT_EQ(doc["nodes"][2]["reason"], "link_collision");
  EXPECT_TRUE(doc["nodes"][2]["q"].is_null());
  EXPECT_EQ(doc["arcs"][1]["status"], "infeasible");
  EXPECT_EQ(doc["arcs"][0]["trajectory"], "arcs/arc_0_1.csv");
  EXPECT_EQ(doc["counts"]["feasible_arcs"], 3);
}

// The fenced table's nodes (only node 2's own configuration is blocked), checked with
// `samples` sampling motions of at most `max_steps` steps each.
std::vector<NodeResult> FencedNodes(int samples, int max_steps) {
  const ControllerModel free = Free(Table().scene);
  VerifyOptions o;
  o.samples = samples;
  o.sample_max_steps = max_steps;
  o.seed = 3;
  std::optional<int> start;
  return CheckNodes({&FencedModel(), &free, &Table().graph}, o, &start);
}

// A sampled configuration of node 2, checked afresh: away from the node's own, compliant with
// its CF, its joint vector collision-free and holding A there.
void ExpectUsableSample(const NodeResult& n) {
  ASSERT_TRUE(n.feasible) << n.message;
  EXPECT_GT(n.sample, 0);
  EXPECT_GE(n.samples_tried, 1);
  EXPECT_GT(
      (n.X_BA.translation() - Table().graph.nodes[2].X_BA.translation()).norm() +
          Eigen::AngleAxisd(n.X_BA.linear().transpose() * Table().graph.nodes[2].X_BA.linear())
              .angle(),
      1e-4);
  const ControllerModel& m = FencedModel();
  const contact::ContactResult c = contact::DetectContacts(
      m.a(), m.b(), m.X_WB() * n.X_BA, m.X_WB(), {m.params().contact_tolerance, false});
  EXPECT_FALSE(c.penetrating);
  EXPECT_EQ(c.cf, n.cf);
  robot::CollisionWorkspace cws(m.held()->scene());
  EXPECT_FALSE(robot::FindFirstCollision(m.held()->scene(), cws, n.q).has_value());
  robot::RobotWorkspace rws(m.held()->robot());
  EXPECT_LT((m.held()->PoseOfA(rws, n.q).matrix() - (m.X_WB() * n.X_BA).matrix()).norm(), 1e-8);
}

// The node whose own configuration the fence blocks becomes feasible at a sampled
// CF-compliant configuration away from it.
TEST(Verify, SamplingFindsAnotherCompliantConfiguration) {
  const std::vector<NodeResult> nodes = FencedNodes(20, VerifyRequest{}.sample_max_steps);
  std::printf("[ node 2 ] %s\n", nodes[2].message.c_str());
  ExpectUsableSample(nodes[2]);
  // The other nodes did not need samples.
  for (const NodeResult& o2 : nodes) {
    if (o2.id != 2) {
      EXPECT_EQ(o2.sample, 0) << o2.id;
    }
  }
}

// A sampling motion cut short by its budget (8,000 steps: none reaches its target) leaves its
// last good configuration, clear of the fence: one sample makes node 2 feasible, where a failed
// motion used to be a failed sample.
TEST(Verify, ASamplingMotionThatFailsOnTheWayLeavesItsLastGoodConfiguration) {
  const std::vector<NodeResult> nodes = FencedNodes(1, 8000);
  const NodeResult& n = nodes[2];
  std::printf("[ node 2 ] %s\n", n.message.c_str());
  ExpectUsableSample(n);
  EXPECT_EQ(n.sample, 1);
  EXPECT_THAT(
      n.message,
      HasSubstr("sample 1 is feasible (its motion's last good configuration, step_budget)"));
}

// Strict (the paper's arc check): every witness replays and runs from the from-node's joint
// vector to within the goal tolerance of the to-node's, through CF_i and CF_j only.
TEST(Verify, EveryStrictWitnessRunsBetweenTheChosenConfigurations) {
  const VerifyResult& r = OpenRun(ArcCheck::kStrict);
  const ControllerModel m = Held(Table().scene);
  robot::RobotWorkspace rws(m.held()->robot());
  for (const ArcResult& a : r.arcs) {
    ASSERT_EQ(a.status, ArcStatus::kFeasible);
    SCOPED_TRACE(::testing::Message() << "arc " << a.from << "->" << a.to);
    const NodeResult &from = NodeOf(r, a.from), &to = NodeOf(r, a.to);
    ASSERT_EQ(a.trajectory.front().q, from.q);
    EXPECT_TRUE(testing::Replays(
        m, testing::RowsOf(a.trajectory),
        [&](const ContactFormation& cf) { return cf == from.cf || cf == to.cf; }, 1e-4));
    EXPECT_EQ(a.trajectory.back().cf, to.cf);
    const Pose X_end = m.held()->PoseOfA(rws, a.trajectory.back().q),
               X_to = m.held()->PoseOfA(rws, to.q);
    double d = 0.0;
    for (const Vector3d& p : m.anchors_A()) d = std::max(d, (X_end * p - X_to * p).norm());
    EXPECT_LE(d, m.params().goal_tolerance * (1 + 1e-9));
    EXPECT_EQ(static_cast<int>(a.trajectory.size()), a.steps + 1 + 2)
        << "one state per step, plus each phase's last state, which starts the next phase";
    EXPECT_EQ(a.end_configuration, 0);
  }
  EXPECT_TRUE(r.joins.empty()) << "strict witnesses start and end at the chosen configurations";
}

// Relaxation (the default): every witness replays from one of the from-node's configurations
// (the one it names) to a CF_j-compliant configuration, through CF_i's closure and CF_j; the
// relaxation ends as soon as CF_j holds (phases 1 and 2).
TEST(Verify, EveryWitnessTrajectoryReplays) {
  const VerifyResult& r = OpenRun();
  const ControllerModel m = Held(Table().scene);
  for (const ArcResult& a : r.arcs) {
    ASSERT_EQ(a.status, ArcStatus::kFeasible);
    SCOPED_TRACE(::testing::Message() << "arc " << a.from << "->" << a.to);
    const NodeResult &from = NodeOf(r, a.from), &to = NodeOf(r, a.to);
    ASSERT_LT(a.start_configuration, NumConfigurations(from));
    ASSERT_EQ(a.trajectory.front().q, ConfigurationQ(from, a.start_configuration));
    EXPECT_TRUE(testing::Replays(m, testing::RowsOf(a.trajectory),
                                 testing::RelaxationCfs(m, from.cf, to.cf), 1e-4));
    EXPECT_EQ(a.trajectory.back().cf, to.cf);
    EXPECT_EQ(a.phase_steps[2], 0);
    EXPECT_EQ(static_cast<int>(a.trajectory.size()), a.steps + 1 + 1)
        << "one state per step, plus phase 1's last state, which starts phase 2";
    EXPECT_GE(a.end_configuration, NumConfigurations(to));
  }
}

// Every reachable state's chain concatenates into one continuous motion from the start
// configuration; the strict check needs no joins.
TEST(Verify, EveryChainIsOneContinuousMotion) {
  for (const ArcCheck check : {ArcCheck::kRelaxation, ArcCheck::kStrict}) {
    const VerifyResult& r = OpenRun(check);
    const ControllerModel m = Held(Table().scene);
    ASSERT_FALSE(r.reached.empty());
    const ReachedConfig& start = r.reached.front();
    EXPECT_EQ(start.via, ReachedConfig::Via::kStart);
    for (const int id : r.reachable_nodes) {
      const int i = Table().graph.IndexOfId(id);
      SCOPED_TRACE(::testing::Message() << ArcCheckName(check) << " node " << id);
      const std::vector<ChainSegment> chain = ChainTo(r, i);
      if (id == *r.start) {
        EXPECT_TRUE(chain.empty());
        continue;
      }
      ASSERT_FALSE(chain.empty());
      const std::vector<control::TrajectoryPoint> motion = ChainTrajectory(r, chain);
      const VectorXd& q_start = ConfigurationQ(NodeOf(r, *r.start), start.config.config);
      if (check == ArcCheck::kRelaxation) {
        EXPECT_EQ(motion.front().q, q_start);
      } else {
        // A strict witness ends within the goal tolerance of its to-node's configuration: run
        // backwards, it starts there.
        EXPECT_LT((motion.front().q - q_start).cwiseAbs().maxCoeff(), 1e-4);
      }
      EXPECT_EQ(motion.back().cf, r.nodes[i].cf);
      EXPECT_TRUE(testing::Replays(m, testing::RowsOf(motion),
                                   [](const ContactFormation&) { return true; }));
    }
  }
}

// Closed, the table graph's contacts keep their CFs: flat, tipped on an edge, on a vertex.
TEST(Verify, NoStateOfTheTableGraphHoldsOnlyWithinTheTolerance) {
  const VerifyResult& r = OpenRun();
  for (const NodeResult& n : r.nodes) {
    EXPECT_FALSE(n.tolerance_only) << n.id << ": closed, " << n.closed_cf.ToString();
  }
  EXPECT_THAT(Summary(r), ::testing::Not(HasSubstr("only with the contacts open")));
}

// The cube's edge across the table's top +x edge, 0.9 tolerances apart, 0.8 tolerances from
// the table's corner vertex (a crossing that becomes that vertex's contact once closed) and 5
// tolerances from it (a crossing still).
TEST(Verify, ACrossingNearTheTablesCornerHoldsOnlyWithinTheTolerance) {
  const TableCase& t = Table();
  const ControllerModel& m = t.reference;
  const double tol = m.params().contact_tolerance;
  const Vector3d table_half(0.3, 0.3, 0.1);  // HeldTable()
  graph::ContactStateGraph g;
  for (const double s : {0.8 * tol, 5 * tol}) {
    const Pose X_BA = contact::testing::CubeEdgeAcrossBoxEdge(table_half, 0.05, s, 0.9 * tol);
    const contact::ContactResult c =
        contact::DetectContacts(m.a(), m.b(), m.X_WB() * X_BA, m.X_WB(), {tol, false});
    ASSERT_EQ(c.cf.pcs.size(), 1u) << c.cf.ToString();
    ASSERT_EQ(c.cf.pcs[0].type, PcType::kEdgeEdgeCross) << c.cf.ToString();
    g.nodes.push_back({static_cast<int>(g.nodes.size()), c.cf, X_BA});
  }
  VerifyOptions o;
  o.threads = 1;
  const VerifyResult r = Verify({&m, nullptr, &g}, o);
  ASSERT_EQ(r.nodes.size(), 2u);
  const NodeResult& near = NodeOf(r, 0);
  EXPECT_TRUE(near.tolerance_only);
  EXPECT_FALSE(near.closed_penetrating);
  ASSERT_EQ(near.closed_cf.pcs.size(), 1u) << near.closed_cf.ToString();
  EXPECT_EQ(near.closed_cf.pcs[0].type, PcType::kEdgeVertex);
  EXPECT_EQ(near.closed_cf.pcs[0].a, near.cf.pcs[0].a);
  EXPECT_FALSE(NodeOf(r, 1).tolerance_only) << NodeOf(r, 1).closed_cf.ToString();
  EXPECT_THAT(Summary(r), HasSubstr("1 state holds only with the contacts open"));
  const nlohmann::json j = ResultToJson(r);
  EXPECT_TRUE(j["nodes"][0]["tolerance_only"].get<bool>());
  EXPECT_EQ(j["nodes"][0]["closed"]["cf"][0]["type"], "edge-vertex");
  EXPECT_TRUE(j["nodes"][1]["closed"].is_null());
  EXPECT_EQ(j["counts"]["tolerance_only_nodes"], 1);
}

TEST(Verify, TheThreadCountNeverChangesTheResult) {
  const std::string one = ResultToJson(FencedRun(Mode::kTraversal, 1)).dump(2);
  const std::string two = ResultToJson(FencedRun(Mode::kTraversal, 2)).dump(2);
  EXPECT_EQ(one, two);
  EXPECT_EQ(one.find("seconds"), std::string::npos);
}

TEST(Verify, TraversalAndParallelModesAgreeOnSharedLabels) {
  const VerifyResult& t = FencedRun(Mode::kTraversal, 2);
  const VerifyResult& p = FencedRun(Mode::kParallel, 2);
  EXPECT_EQ(t.reachable_nodes, p.reachable_nodes);
  EXPECT_EQ(t.reachable_arcs, p.reachable_arcs);
  int shared = 0;
  for (size_t k = 0; k < t.arcs.size(); ++k) {
    if (t.arcs[k].status == ArcStatus::kUnchecked || p.arcs[k].status == ArcStatus::kUnchecked) {
      continue;
    }
    ++shared;
    EXPECT_EQ(t.arcs[k].status, p.arcs[k].status) << k;
    EXPECT_EQ(t.arcs[k].reason, p.arcs[k].reason) << k;
    EXPECT_EQ(t.arcs[k].motion, p.arcs[k].motion) << k;
    EXPECT_EQ(t.arcs[k].steps, p.arcs[k].steps) << k;
    EXPECT_EQ(t.arcs[k].trajectory.size(), p.arcs[k].trajectory.size()) << k;
  }
  EXPECT_EQ(shared, 5);
  for (size_t i = 0; i < t.nodes.size(); ++i) EXPECT_EQ(t.nodes[i].q, p.nodes[i].q) << i;
}

// The traversal checks only the arcs of the states it reaches: started at a node the fence
// blocks, it reaches nothing and leaves every arc between feasible nodes unchecked.
TEST(Verify, TheTraversalChecksOnlyWhatItReaches) {
  VerifyOptions o;
  o.start = 2;
  o.samples = 0;
  const VerifyResult r = Verify({&FencedModel(), nullptr, &Table().graph}, o);
  EXPECT_EQ(r.start, std::optional<int>(2));
  EXPECT_TRUE(r.reachable_nodes.empty());
  int unchecked = 0;
  for (const ArcResult& a : r.arcs) unchecked += a.status == ArcStatus::kUnchecked;
  EXPECT_EQ(unchecked, 3);  // 0->1, 1->3, 3->4; the two arcs of node 2 are infeasible
  VerifyOptions bad;
  bad.start = 9;
  EXPECT_THAT(
      [&] {
        Verify({&FencedModel(), nullptr, &Table().graph}, bad);
      },
      ::testing::ThrowsMessage<Error>(HasSubstr("the start node 9 is not in the graph")));
}

// A second component, not connected to the rest: edge-face about the +y bottom edge (the -y
// side lifts) and vertex-face at that edge's +x end, arc 5 -> 6. The traversal from the free
// state never reaches it; the parallel run checks its arc too.
TEST(Verify, TheParallelModeAlsoChecksWhatTheTraversalCannotReach) {
  const TableCase& t = Table();
  const ControllerModel& m = t.reference;
  graph::ContactStateGraph g = t.graph;
  const Pose flat = HeldCubeFlat();
  const Vector3d c = flat.translation();
  const Vector3d v_W = c + Vector3d(0.05, 0.05, -0.05);
  const Pose p5 = RotatedAbout(flat, c + Vector3d(0, 0.05, -0.05), -kX, 5 * kDeg);
  const Pose p6 = RotatedAbout(p5, v_W, kY, 5 * kDeg);
  const auto top = FaceWithNormal(m.b(), m.X_WB(), kZ);
  g.nodes.push_back({5, Cf({{PcType::kEdgeFace, EdgeBetween(m.a(), flat, -kZ, kY), top}}),
                     m.X_WB().inverse() * p5});
  g.nodes.push_back({6, Cf({{PcType::kVertexFace, NearestVertex(m.a(), flat, v_W), top}}),
                     m.X_WB().inverse() * p6});
  g.arcs.push_back({5, 6});
  for (int id : {5, 6}) {
    const contact::ContactResult r = contact::DetectContacts(
        m.a(), m.b(), m.X_WB() * g.nodes[id].X_BA, m.X_WB(), {m.params().contact_tolerance, false});
    ASSERT_EQ(r.cf, g.nodes[id].cf) << id << ": " << r.cf.ToString();
  }
  VerifyOptions o;
  o.samples = 0;
  o.threads = 2;
  const VerifyResult tr = Verify({&m, nullptr, &g}, o);
  o.mode = Mode::kParallel;
  const VerifyResult pa = Verify({&m, nullptr, &g}, o);
  ASSERT_EQ(tr.arcs.size(), 6u);
  EXPECT_EQ(tr.arcs[5].status, ArcStatus::kUnchecked);
  EXPECT_EQ(pa.arcs[5].status, ArcStatus::kFeasible) << pa.arcs[5].message;
  for (size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(tr.arcs[k].status, ArcStatus::kFeasible) << k;
    EXPECT_EQ(tr.arcs[k].status, pa.arcs[k].status) << k;
    EXPECT_EQ(tr.arcs[k].steps, pa.arcs[k].steps) << k;
    EXPECT_EQ(tr.arcs[k].trajectory.size(), pa.arcs[k].trajectory.size()) << k;
  }
  EXPECT_EQ(tr.reachable_nodes, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(tr.reachable_nodes, pa.reachable_nodes);
  EXPECT_EQ(tr.reachable_arcs, pa.reachable_arcs);
  // The chosen joint vectors do not depend on the mode either.
  for (size_t i = 0; i < tr.nodes.size(); ++i) EXPECT_EQ(tr.nodes[i].q, pa.nodes[i].q) << i;
}

TEST(Output, TrajectoryCsvHasTheJointNamesAndOneRowPerStep) {
  const VerifyResult& r = OpenRun();
  const ArcResult& a = ArcOf(r, 0, 1);
  const std::string csv = TrajectoryCsv(a.trajectory, r.joint_names);
  std::istringstream in(csv);
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(header, "step,phase,joint_1,joint_2,joint_3,joint_4,joint_5,joint_6,cf");
  EXPECT_THAT(first, ::testing::StartsWith("0,"));
  EXPECT_THAT(first, HasSubstr(",\"{face-face("));
  size_t rows = 0;
  for (char ch : csv) rows += ch == '\n';
  EXPECT_EQ(rows, a.trajectory.size() + 1);
  EXPECT_EQ(ArcCsvName(3, 7), "arcs/arc_3_7.csv");
}

std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Output, TheResultDirectoryIsCompleteAndReplacesAnOldOne) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("cfverify_verify_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "arcs");
  {
    std::ofstream stale(dir / "arcs" / "arc_9_9.csv");
    stale << "stale\n";
  }
  const VerifyResult& r = FencedRun(Mode::kTraversal, 2);
  WriteResultDirectory(dir, Table().graph, r);
  EXPECT_EQ(Slurp(dir / "result.json"), ResultToJson(r).dump(2) + "\n");
  EXPECT_FALSE(fs::exists(dir / "arcs" / "arc_9_9.csv"));
  EXPECT_TRUE(fs::exists(dir / "graph.dot"));
  EXPECT_THAT(Slurp(dir / "graph.dot"), HasSubstr("n0 -> n2 [color=\"gray40\", style=\"dashed\"]"));
  std::set<std::string> csvs;
  for (const auto& e : fs::directory_iterator(dir / "arcs"))
    csvs.insert(e.path().filename().string());
  EXPECT_EQ(csvs, (std::set<std::string>{"arc_0_1.csv", "arc_1_3.csv", "arc_3_4.csv"}));
  EXPECT_EQ(Slurp(dir / "arcs" / "arc_1_3.csv"),
            TrajectoryCsv(ArcOf(r, 1, 3).trajectory, r.joint_names));
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_THAT(e.path().filename().string(), ::testing::Not(::testing::StartsWith(".tmp-")));
  }
  // A folder that cannot be made: an error, and nothing written.
  std::ofstream(dir / "file") << "x";
  EXPECT_THROW(WriteResultDirectory(dir / "file" / "out", Table().graph, r), Error);
  fs::remove_all(dir);
}

// ---- Names of arc reasons and staging folders ----

TEST(ArcReasonName, EveryReasonHasItsOwnNameAndParsesBack) {
  std::set<std::string> names;
  std::vector<ArcResult> all;
  for (const ArcReason r :
       {ArcReason::kNone, ArcReason::kInfeasibleNode, ArcReason::kInvalidRequest}) {
    ArcResult a;
    a.reason = r;
    all.push_back(a);
  }
  for (int s = 1; s <= static_cast<int>(control::MotionStatus::kInvalidStart); ++s) {
    ArcResult a;
    a.reason = ArcReason::kMotionFailed;
    a.motion = static_cast<control::MotionStatus>(s);
    all.push_back(a);
  }
  for (const ArcResult& a : all) {
    const std::string name(ArcReasonName(a));
    EXPECT_TRUE(names.insert(name).second) << "two reasons named '" << name << "'";
    ArcResult back;
    ASSERT_TRUE(ParseArcReason(name, back)) << name;
    EXPECT_EQ(back.reason, a.reason) << name;
    EXPECT_EQ(back.motion, a.motion) << name;
  }
  EXPECT_EQ(names.count(""), 1u);
  EXPECT_EQ(names.count("link_collision"), 1u);
  ArcResult bad;
  EXPECT_FALSE(ParseArcReason("success", bad));  // a motion that succeeded is no reason
  EXPECT_FALSE(ParseArcReason("collision", bad));
  EXPECT_EQ(bad.reason, ArcReason::kNone);
}

TEST(StagingFolderName, IsRecognisedAndNothingElseIs) {
  EXPECT_EQ(StagingFolderName(1234, 56), ".tmp-1234-56");
  EXPECT_TRUE(IsStagingFolderName(StagingFolderName(1234, 56)));
  EXPECT_TRUE(IsStagingFolderName(StagingFolderName(7, 0xffffffu)));
  for (const char* name : {".tmp-", ".tmp-12", ".tmp-12-", ".tmp--3", ".tmp-1a-2", "tmp-1-2",
                           ".tmp-1-2-3", "result.json", ".cfverify-checkpoint.jsonl.tmp-1-2"}) {
    EXPECT_FALSE(IsStagingFolderName(name)) << name;
  }
}

}  // namespace
}  // namespace cfverify::verify
