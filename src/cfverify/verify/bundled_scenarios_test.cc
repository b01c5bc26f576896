// The bundled scenarios (data/scenarios, graphs generated from seeds): verified, written as a
// result directory, and read back: every witness CSV and every reachability chain replays
// independently (replay_testing.h), the generated peg keeps nearly every arc and reaches every
// state in both modes, on the Kuka 361, the UR5e and the Panda (whose joins close on the arm's
// self-motion), and the corner's plate blocks exactly the states where A overlaps it.
#include <unistd.h>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cfverify/common/data_dir.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/contact/neighbours.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/verify/replay_testing.h"
#include "cfverify/verify/scenario_problem.h"
#include "cfverify/verify/verify.h"

namespace cfverify::verify {
namespace {

namespace fs = std::filesystem;

struct CsvRow {
  int step = 0, phase = 0;
  Eigen::VectorXd q;
  std::string cf;
};

// Reads a witness CSV: header step,phase,<joints>,cf; the CF is the last, quoted field.
std::vector<CsvRow> ReadCsv(const fs::path& path, int joints) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("step,phase,", 0), 0u) << path;
  std::vector<CsvRow> rows;
  while (std::getline(in, line)) {
    CsvRow row;
    const size_t quote = line.find('"');
    row.cf = quote == std::string::npos ? line.substr(line.rfind(',') + 1)
                                        : line.substr(quote + 1, line.rfind('"') - quote - 1);
    std::istringstream fields(line.substr(0, quote == std::string::npos ? line.rfind(',') : quote));
    std::string f;
    std::getline(fields, f, ',');
    row.step = std::stoi(f);
    std::getline(fields, f, ',');
    row.phase = std::stoi(f);
    row.q.resize(joints);
    for (int j = 0; j < joints; ++j) {
      std::getline(fields, f, ',');
      row.q[j] = std::stod(f);
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string CfText(const contact::ContactFormation& cf) { return cf.ToString(); }

// A bundled scenario verified with its own options (or another mode) and written as a result
// directory, computed once per (scenario, mode).
struct BundledRun {
  LoadedScenario l;
  VerifyResult r;
  fs::path out;
  nlohmann::json doc;
  ~BundledRun() {
    std::error_code ec;
    if (!out.empty()) fs::remove_all(out, ec);
  }
};

// A bundled scenario verified in `mode` (default: the scenario's), computed once per (scenario,
// mode) and process.
const BundledRun& RunBundled(const std::string& name, std::optional<Mode> mode = std::nullopt) {
  static std::map<std::pair<std::string, Mode>, std::unique_ptr<BundledRun>> runs;
  std::ostringstream log;
  LoadedScenario l =
      LoadScenarioForVerification(RepositoryDataDir() / "scenarios" / (name + ".yaml"), log);
  VerifyOptions options = VerifyOptionsOf(l.scenario.verify);
  if (mode) options.mode = *mode;
  options.threads = 2;
  auto& run = runs[{name, options.mode}];
  if (!run) {
    run = std::make_unique<BundledRun>();
    run->l = std::move(l);
    run->r = Verify(run->l.problem(), options);
    std::printf("[ %s ] %s", name.c_str(), Summary(run->r).c_str());
    // One folder per process: ctest runs the scenarios in parallel processes.
    run->out = fs::temp_directory_path() /
               ("cfverify_bundled_" + name + "_" + std::string(ModeName(options.mode)) + "_" +
                std::to_string(::getpid()));
    fs::remove_all(run->out);
    WriteResultDirectory(run->out, run->l.graph, run->r);
    run->doc = nlohmann::json::parse(std::ifstream(run->out / "result.json"));
  }
  return *run;
}

const nlohmann::json& NodeJson(const nlohmann::json& doc, int id) {
  for (const auto& n : doc.at("nodes")) {
    if (n.at("id") == id) return n;
  }
  throw std::runtime_error("no node");
}

Eigen::VectorXd JsonVector(const nlohmann::json& j) {
  const std::vector<double> v = j.get<std::vector<double>>();
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

contact::ContactFormation CfOf(const BundledRun& run, int id) {
  for (const NodeResult& n : run.r.nodes) {
    if (n.id == id) return n.cf;
  }
  throw std::runtime_error("no node");
}

std::vector<testing::ReplayRow> Rows(const std::vector<CsvRow>& csv) {
  std::vector<testing::ReplayRow> rows;
  for (const CsvRow& c : csv) rows.push_back({c.q, c.cf});
  return rows;
}

class BundledScenario : public ::testing::TestWithParam<std::string> {};

// Every witness CSV, read back, replays from the from-state's configuration it names (in
// result.json; a reached one) to the to-state's configuration it joins, through CF_i's closure
// and CF_j.
TEST_P(BundledScenario, EveryWitnessCsvReplays) {
  const BundledRun& run = RunBundled(GetParam());
  const control::ControllerModel& m = *run.l.models.held;
  int replayed = 0;
  for (const auto& arc : run.doc.at("arcs")) {
    if (arc.at("status") != "feasible") continue;
    SCOPED_TRACE(::testing::Message() << "arc " << arc.at("from") << "->" << arc.at("to"));
    const int from = arc.at("from"), to = arc.at("to");
    const std::vector<CsvRow> rows =
        ReadCsv(run.out / arc.at("trajectory").get<std::string>(), m.held()->robot().num_joints());
    ASSERT_GE(rows.size(), 2u);
    // The CSV's numbers are exact (shortest round trip).
    const auto& start = NodeJson(run.doc, from)
                            .at("configurations")
                            .at(arc.at("start_configuration").get<size_t>());
    EXPECT_EQ(rows.front().q, JsonVector(start.at("q")));
    // An arc between reached states is reachable exactly when its start is a reached
    // configuration (a chain leads there); a join to it may fail.
    const auto& reached_nodes = run.r.reachable_nodes;
    if (std::binary_search(reached_nodes.begin(), reached_nodes.end(), from) &&
        std::binary_search(reached_nodes.begin(), reached_nodes.end(), to)) {
      EXPECT_EQ(start.at("reached").get<bool>(),
                std::binary_search(run.r.reachable_arcs.begin(), run.r.reachable_arcs.end(),
                                   std::pair{from, to}));
    }
    const auto& end =
        NodeJson(run.doc, to).at("configurations").at(arc.at("end_configuration").get<size_t>());
    EXPECT_EQ(rows.back().q, JsonVector(end.at("q")));
    EXPECT_EQ(end.at("origin"), "arc");
    EXPECT_EQ(rows.back().cf, CfText(CfOf(run, to)));
    EXPECT_TRUE(
        testing::Replays(m, Rows(rows), testing::RelaxationCfs(m, CfOf(run, from), CfOf(run, to))));
    ++replayed;
  }
  EXPECT_GT(replayed, 0);
}

// The chain of every reachable state, read back from result.json and the CSVs, is one
// continuous joint motion from the start configuration to a reached configuration of the state:
// each segment starts exactly where the previous one ended, and every row replays.
TEST_P(BundledScenario, EveryChainIsOneContinuousMotion) {
  const BundledRun& run = RunBundled(GetParam());
  const control::ControllerModel& m = *run.l.models.held;
  const int n = m.held()->robot().num_joints();
  const nlohmann::json& doc = run.doc;
  ASSERT_FALSE(doc.at("start").is_null());
  const Eigen::VectorXd q_start = JsonVector(NodeJson(doc, doc.at("start"))
                                                 .at("configurations")
                                                 .at(doc.at("start_configuration").get<size_t>())
                                                 .at("q"));
  int reversed = 0, joins = 0;
  for (const auto& chain : doc.at("reachable").at("chains")) {
    const int id = chain.at("node");
    SCOPED_TRACE(::testing::Message() << "chain to " << id);
    std::vector<CsvRow> motion;
    for (const auto& segment : chain.at("segments")) {
      std::vector<CsvRow> rows = ReadCsv(run.out / segment.at("trajectory").get<std::string>(), n);
      ASSERT_GE(rows.size(), 1u);
      if (segment.at("kind") == "arc" && segment.at("reversed").get<bool>()) {
        std::reverse(rows.begin(), rows.end());
        ++reversed;
      }
      if (segment.at("kind") == "join") ++joins;
      if (!motion.empty()) {
        ASSERT_EQ(rows.front().q, motion.back().q) << "a gap before " << segment.dump();
        rows.erase(rows.begin());
      }
      motion.insert(motion.end(), rows.begin(), rows.end());
    }
    if (id == doc.at("start")) {
      EXPECT_TRUE(motion.empty());
      continue;
    }
    ASSERT_FALSE(motion.empty());
    EXPECT_EQ(motion.front().q, q_start);
    // It ends at a reached configuration of the state, in the state's CF.
    EXPECT_EQ(motion.back().cf, CfText(CfOf(run, id)));
    bool at_reached = false;
    for (const auto& c : NodeJson(doc, id).at("configurations")) {
      at_reached |= c.at("reached").get<bool>() && JsonVector(c.at("q")) == motion.back().q;
    }
    EXPECT_TRUE(at_reached);
    EXPECT_TRUE(
        testing::Replays(m, Rows(motion), [](const contact::ContactFormation&) { return true; }));
  }
  // The free state is the start: the chains run the relaxations backwards into the contacts.
  EXPECT_GT(reversed, 0);
  EXPECT_GT(joins, 0);
}

// The flagship case (issue of the generated graphs): the peg generated from three seeds, in
// both modes: at least 95 % of the arcs between feasible states feasible, every feasible state
// reachable, and the two modes agree.
TEST(BundledPeg, NearlyEveryArcIsFeasibleAndEveryStateReachable) {
  const BundledRun& t = RunBundled("peg_in_hole", Mode::kTraversal);
  const BundledRun& p = RunBundled("peg_in_hole", Mode::kParallel);
  for (const BundledRun* run : {&t, &p}) {
    SCOPED_TRACE(ModeName(run->r.mode));
    int between_feasible = 0, feasible = 0;
    std::vector<int> feasible_nodes;
    for (const NodeResult& n : run->r.nodes) {
      if (n.feasible) feasible_nodes.push_back(n.id);
    }
    for (const ArcResult& a : run->r.arcs) {
      if (a.reason == ArcReason::kInfeasibleNode) continue;
      ++between_feasible;
      feasible += a.status == ArcStatus::kFeasible ? 1 : 0;
    }
    EXPECT_GE(run->r.nodes.size(), 20u);
    EXPECT_GE(feasible, 0.95 * between_feasible) << feasible << " of " << between_feasible;
    EXPECT_EQ(run->r.reachable_nodes, feasible_nodes);
  }
  EXPECT_EQ(t.r.reachable_nodes, p.r.reachable_nodes);
  EXPECT_EQ(t.r.reachable_arcs, p.r.reachable_arcs);
  for (size_t k = 0; k < t.r.arcs.size(); ++k) {
    if (t.r.arcs[k].status == ArcStatus::kUnchecked) continue;
    EXPECT_EQ(t.r.arcs[k].status, p.r.arcs[k].status) << k;
    EXPECT_EQ(t.r.arcs[k].trajectory.size(), p.r.arcs[k].trajectory.size()) << k;
  }
}

// The corner, generated: the plate blocks some states; each of them names the plate, and A at
// its configuration really overlaps the plate (FCL, independently of the collision scene);
// every other state is reachable.
TEST(BundledCorner, ThePlateBlocksExactlyTheStatesWhereAHitsItAndTheRestIsReachable) {
  const BundledRun& run = RunBundled("cube_in_corner");
  const scenario::Scenario& s = run.l.scenario;
  ASSERT_EQ(s.obstacles.size(), 1u);
  ASSERT_TRUE(s.part_a.box.has_value());
  const scenario::ObstacleSpec& plate = s.obstacles[0];
  ASSERT_TRUE(plate.shape.box.has_value());
  auto overlaps_plate = [&](const Pose& X_BA) {
    const Eigen::Vector3d a = *s.part_a.box, b = *plate.shape.box;
    fcl::CollisionObjectd oa(std::make_shared<fcl::Boxd>(a.x(), a.y(), a.z()),
                             Eigen::Isometry3d((s.X_base_B * X_BA).matrix()));
    fcl::CollisionObjectd ob(std::make_shared<fcl::Boxd>(b.x(), b.y(), b.z()),
                             Eigen::Isometry3d(plate.X_base_O.matrix()));
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    return fcl::collide(&oa, &ob, request, result) > 0;
  };
  int blocked = 0;
  std::vector<int> feasible;
  for (const NodeResult& n : run.r.nodes) {
    SCOPED_TRACE(::testing::Message() << "node " << n.id << " " << n.cf.ToString());
    if (n.feasible) {
      feasible.push_back(n.id);
      EXPECT_FALSE(overlaps_plate(n.X_BA));
      continue;
    }
    ++blocked;
    EXPECT_EQ(n.reason, NodeReason::kLinkCollision);
    EXPECT_THAT(n.message, ::testing::HasSubstr("obstacle 'plate'"));
    EXPECT_EQ(n.samples_tried, 0);  // samples: 0: its own configuration is the one tried
    EXPECT_TRUE(overlaps_plate(n.X_BA));
  }
  EXPECT_GT(blocked, 0) << "the revised graph must differ from the input";
  EXPECT_GT(feasible.size(), 0u);
  EXPECT_EQ(run.r.reachable_nodes, feasible);
  // Tipping the cube about one vertex lays the next bottom edge on a floor; the paper's
  // relaxation lands it, phase 2's second try holds it off. result.json says which arcs needed
  // that try, only feasible ones, and counts them.
  int with_springs = 0;
  for (const auto& arc : run.doc.at("arcs")) {
    if (!arc.at("phase2_unintended_springs").get<bool>()) continue;
    ++with_springs;
    EXPECT_EQ(arc.at("status"), "feasible") << arc.at("from") << "->" << arc.at("to");
  }
  EXPECT_GT(with_springs, 0);
  EXPECT_EQ(run.doc.at("counts").at("feasible_arcs_unintended_springs"), with_springs);
}

// The peg on the UR5e (closed-form IK of the UR family) and on the Panda (7 joints, the sampled
// IK set): the graphs generated from the peg's seeds, at least 95 % of the arcs between feasible
// states feasible, and every feasible state reachable.
class BundledArm : public ::testing::TestWithParam<std::string> {};

TEST_P(BundledArm, NearlyEveryArcIsFeasibleAndEveryStateReachable) {
  const BundledRun& run = RunBundled(GetParam());
  ASSERT_TRUE(run.l.scenario.graph.generate.has_value()) << "a generated graph";
  int between_feasible = 0, feasible = 0;
  std::vector<int> feasible_nodes;
  for (const NodeResult& n : run.r.nodes) {
    if (n.feasible) feasible_nodes.push_back(n.id);
  }
  for (const ArcResult& a : run.r.arcs) {
    if (a.reason == ArcReason::kInfeasibleNode) continue;
    ++between_feasible;
    feasible += a.status == ArcStatus::kFeasible ? 1 : 0;
  }
  EXPECT_GE(run.r.nodes.size(), 20u);
  EXPECT_GE(feasible_nodes.size(), 0.9 * run.r.nodes.size());
  EXPECT_GE(feasible, 0.95 * between_feasible) << feasible << " of " << between_feasible;
  EXPECT_EQ(run.r.reachable_nodes, feasible_nodes);
  // Nearly every feasible arc's start is joined to the chain.
  EXPECT_GE(run.r.reachable_arcs.size(), 0.85 * feasible)
      << run.r.reachable_arcs.size() << " of " << feasible;
}

// The Panda's joins end at the reached configuration's pose elsewhere on its self-motion and
// are closed by a self-motion: read back from the CSVs, its rows move the joints by more than a
// joint step while A, posed by forward kinematics here, stays where it is (the rows' replay is
// EveryChainIsOneContinuousMotion's).
TEST(BundledPanda, JoinsCloseOnTheSelfMotionWhileAStays) {
  const BundledRun& run = RunBundled("panda_peg_in_hole");
  const control::ControllerModel& m = *run.l.models.held;
  const int n = m.held()->robot().num_joints();
  ASSERT_EQ(n, 7);
  robot::RobotWorkspace rws(m.held()->robot());
  int self_motions = 0;
  for (const auto& join : run.doc.at("joins")) {
    const int self_steps = join.at("self_motion_steps");
    if (self_steps == 0) continue;
    SCOPED_TRACE(join.dump());
    ++self_motions;
    const std::vector<CsvRow> rows = ReadCsv(run.out / join.at("trajectory").get<std::string>(), n);
    ASSERT_GT(rows.size(), static_cast<size_t>(self_steps));
    ASSERT_LE(self_steps, join.at("steps").get<int>());
    const Pose X_WA_0 = m.held()->PoseOfA(rws, rows[0].q);
    double moved = 0.0, drift = 0.0;
    for (int i = 1; i <= self_steps; ++i) {
      moved = std::max(moved, (rows[i].q - rows[0].q).lpNorm<Eigen::Infinity>());
      const Pose X_WA = m.held()->PoseOfA(rws, rows[i].q);
      const Eigen::AngleAxisd dR(X_WA.linear() * X_WA_0.linear().transpose());
      drift = std::max(
          drift, (X_WA.translation() - X_WA_0.translation()).norm() + dR.angle() * m.max_radius());
    }
    EXPECT_GT(moved, control::kMaxJointStep);
    EXPECT_LE(drift, m.params().contact_tolerance);
  }
  EXPECT_GT(self_motions, 0);
}

INSTANTIATE_TEST_SUITE_P(Demo, BundledScenario,
                         ::testing::Values("peg_in_hole", "cube_in_corner", "ur5e_peg_in_hole",
                                           "panda_peg_in_hole"));
INSTANTIATE_TEST_SUITE_P(Demo, BundledArm,
                         ::testing::Values("ur5e_peg_in_hole", "panda_peg_in_hole"));

}  // namespace
}  // namespace cfverify::verify
