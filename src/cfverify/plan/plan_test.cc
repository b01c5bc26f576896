// The plan on the bundled peg (data/scenarios/peg_in_hole.yaml): written as a plan directory,
// read back, and its trajectory replayed independently: continuous, within the position,
// velocity and acceleration limits, no link collision, no penetration beyond the contact
// tolerance, the CF along compliant segments as plan.json says, the free segments clear of B by
// the clearance, the last row in the goal state. Also: the same plan whatever the thread count,
// and the errors of a goal behind an obstacle, a goal the chain does not reach and a home in
// collision.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cfverify/common/data_dir.h"
#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/plan/plan.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/verify/scenario_problem.h"

namespace cfverify::plan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// The scenario verified once per process, and its plan.
struct Planned {
  verify::LoadedScenario l;
  verify::VerifyResult result;
  std::unique_ptr<robot::CollisionScene> scene;
  PlanRequest request;
};

verify::VerifyResult VerifyScenario(const verify::LoadedScenario& l, int threads) {
  verify::VerifyOptions options = verify::VerifyOptionsOf(l.scenario.verify);
  options.threads = threads;
  return verify::Verify(l.problem(), options);
}

std::unique_ptr<Planned> Load(const std::string& scenario, int threads = 2) {
  std::ostringstream log;
  auto p = std::make_unique<Planned>(Planned{
      verify::LoadScenarioForVerification(RepositoryDataDir() / "scenarios" / scenario, log),
      {},
      nullptr,
      {}});
  p->result = VerifyScenario(p->l, threads);
  p->scene = std::make_unique<robot::CollisionScene>(
      MakePlanningScene(*p->l.models.held, p->l.models.obstacles));
  if (p->l.scenario.plan) {
    p->request =
        MakePlanRequest(*p->l.scenario.plan, p->l.models.held->held()->robot(), p->l.graph);
  }
  return p;
}

const Planned& Peg() {
  static const std::unique_ptr<Planned> p = Load("peg_in_hole.yaml");
  return *p;
}

// ---- Reading the plan directory back ----

struct Row {
  double t = 0.0;
  int segment = 0;
  Eigen::VectorXd q, qd, qdd;
};

std::vector<Row> ReadTrajectory(const fs::path& path, int joints) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("time,segment,q_", 0), 0u) << line;
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::istringstream fields(line);
    std::string f;
    while (std::getline(fields, f, ',')) v.push_back(std::stod(f));
    EXPECT_EQ(v.size(), static_cast<size_t>(2 + 3 * joints)) << line;
    if (v.size() != static_cast<size_t>(2 + 3 * joints)) break;
    Row r;
    r.t = v[0];
    r.segment = static_cast<int>(v[1]);
    r.q = Eigen::Map<Eigen::VectorXd>(v.data() + 2, joints);
    r.qd = Eigen::Map<Eigen::VectorXd>(v.data() + 2 + joints, joints);
    r.qdd = Eigen::Map<Eigen::VectorXd>(v.data() + 2 + 2 * joints, joints);
    rows.push_back(r);
  }
  return rows;
}

Eigen::VectorXd JsonVector(const nlohmann::json& j) {
  const std::vector<double> v = j.get<std::vector<double>>();
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

fs::path FreshDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / StrCat("cfverify_plan_test_", ::getpid(), "_", name);
  fs::remove_all(dir);
  return dir;
}

TEST(PlanPeg, ReachesTheGoalAndReplaysIndependently) {
  const Planned& p = Peg();
  const control::ControllerModel& held = *p.l.models.held;
  const robot::RobotModel& robot = held.held()->robot();
  const int n = robot.num_joints();
  const Plan plan = MakePlan(p.l.problem(), p.result, *p.scene, p.request);
  const fs::path dir = FreshDir("peg");
  WritePlanDirectory(dir, plan, p.result);

  nlohmann::json doc;
  std::ifstream(dir / "plan.json") >> doc;
  const std::vector<Row> rows = ReadTrajectory(dir / "trajectory.csv", n);
  ASSERT_EQ(rows.size(), doc["rows"].get<size_t>());
  ASSERT_GE(rows.size(), 2u);
  const Eigen::VectorXd vmax = JsonVector(doc["limits"]["max_velocity"]);
  const Eigen::VectorXd amax = JsonVector(doc["limits"]["max_acceleration"]);
  const double clearance = doc["limits"]["clearance"];
  const double v_compliant = doc["limits"]["compliant_speed"];
  // The scenario's limits, scaled.
  const scenario::PlanSpec& spec = *p.l.scenario.plan;
  for (int j = 0; j < n; ++j) {
    EXPECT_DOUBLE_EQ(vmax[j], robot.joints()[j].max_velocity * spec.velocity_scaling);
    EXPECT_DOUBLE_EQ(amax[j], spec.max_acceleration[spec.max_acceleration.size() == 1 ? 0 : j] *
                                  spec.acceleration_scaling);
  }

  // Starts at home at rest, ends in the goal state at rest, at the goal configuration.
  EXPECT_EQ(rows.front().q, *spec.home);
  EXPECT_EQ(rows.front().qd.norm(), 0.0);
  EXPECT_EQ(rows.back().qd.norm(), 0.0);
  EXPECT_LT((rows.back().q - JsonVector(doc["goal"]["q"])).norm(), 1e-9);
  const int goal_id = doc["goal"]["id"];
  EXPECT_EQ(goal_id, p.request.goal);
  const graph::GraphNode& goal_node = p.l.graph.nodes[p.l.graph.IndexOfId(goal_id)];
  EXPECT_EQ(doc["goal"]["cf"], goal_node.cf.ToString());

  robot::RobotWorkspace rws(robot);
  robot::CollisionWorkspace held_ws(held.held()->scene());
  robot::CollisionWorkspace plan_ws(*p.scene);
  const double tol = held.params().contact_tolerance;
  const auto cf_at = [&](const Eigen::VectorXd& q, bool* penetrating) {
    const contact::ContactResult c = contact::DetectContacts(
        held.a(), held.b(), held.held()->PoseOfA(rws, q), held.X_WB(), {tol, false});
    *penetrating = c.penetrating;
    return c.cf.ToString();
  };
  bool penetrating = false;
  EXPECT_EQ(cf_at(rows.back().q, &penetrating), goal_node.cf.ToString());

  // Segment by segment: rows (first, last] have the segment's kind; the first row belongs to
  // the segment before (the plan's first row to the first segment).
  const nlohmann::json& segments = doc["segments"];
  ASSERT_FALSE(segments.empty());
  EXPECT_EQ(segments.front()["source"], "approach");
  EXPECT_EQ(segments.back()["rows"][1].get<size_t>(), rows.size() - 1);
  int compliant_rows = 0, free_rows = 0, contact_segments = 0;
  double worst_position = 0.0, worst_velocity = 0.0;  // consistency residuals (diagnostics)
  for (size_t k = 0; k < segments.size(); ++k) {
    const nlohmann::json& s = segments[k];
    const int first = s["rows"][0], last = s["rows"][1];
    ASSERT_LT(first, last) << "segment " << k;
    if (k > 0) {
      EXPECT_EQ(first, segments[k - 1]["rows"][1].get<int>());
    }
    const bool compliant = s["kind"] == "compliant";
    const std::string cf = compliant ? s["cf"].get<std::string>() : "{}";
    std::vector<std::string> allowed{cf};  // the segment's CF, and those it passes for a step
    if (compliant) {
      for (const auto& t : s["transient_cfs"]) allowed.push_back(t.get<std::string>());
    }
    if (cf != "{}") ++contact_segments;
    // Rest to rest.
    EXPECT_EQ(rows[first].qd.norm(), 0.0) << "segment " << k;
    EXPECT_EQ(rows[last].qd.norm(), 0.0) << "segment " << k;
    EXPECT_EQ(rows[first].segment, static_cast<int>(k)) << "segment " << k;
    for (int i = k == 0 ? first : first + 1; i <= last; ++i) {
      const Row& r = rows[i];
      // A row's segment is the one the robot runs from it (the last row: the last segment).
      if (i < last || k + 1 == segments.size()) {
        EXPECT_EQ(r.segment, static_cast<int>(k)) << "row " << i;
      }
      ASSERT_TRUE(robot.IsWithinLimits(r.q)) << "row " << i;
      if (auto hit = robot::FindFirstCollision(held.held()->scene(), held_ws, r.q)) {
        ADD_FAILURE() << "row " << i << ": " << hit->first_name << " collides with "
                      << hit->second_name;
      }
      const std::string detected = cf_at(r.q, &penetrating);
      ASSERT_FALSE(penetrating) << "row " << i;
      if (compliant) {
        ++compliant_rows;
        EXPECT_THAT(allowed, ::testing::Contains(detected)) << "row " << i << " of segment " << k;
      } else {
        ++free_rows;
        const auto near = robot::FindFirstWithin(*p.scene, plan_ws, r.q, clearance,
                                                 robot::kEnvironmentPairs | robot::kHeldPairs);
        EXPECT_FALSE(near) << "row " << i << " of free segment " << k << ": "
                           << near->pair.first_name << " and " << near->pair.second_name << " "
                           << near->distance << " m";
      }
      if (i == 0) continue;
      // Continuity and limits, and the rows consistent with their velocities and accelerations.
      const Row& a = rows[i - 1];
      const double dt = r.t - a.t;
      ASSERT_GT(dt, 0.0) << "row " << i;
      for (int j = 0; j < n; ++j) {
        EXPECT_LE(std::abs(r.qd[j]), vmax[j] * (1 + 1e-9)) << "row " << i << " joint " << j;
        EXPECT_LE(std::abs(r.qdd[j]), amax[j] * (1 + 1e-9)) << "row " << i << " joint " << j;
        const double dq = r.q[j] - a.q[j];
        // The mean velocity over the step within the limit.
        EXPECT_LE(std::abs(dq) / dt, vmax[j] * (1 + 1e-6)) << "row " << i << " joint " << j;
        // Positions consistent with the velocities: for a velocity whose rate stays within
        // amax on the step, the trapezoid rule misses the step by at most amax dt^2 / 4.
        const double position_residual = std::abs(dq - 0.5 * (a.qd[j] + r.qd[j]) * dt);
        const double bound = amax[j] * dt * dt / 4;
        worst_position = std::max(worst_position, position_residual / bound);
        EXPECT_LE(position_residual, bound * (1 + 1e-3) + 1e-12) << "row " << i << " joint " << j;
        // Velocities consistent with the acceleration limit.
        const double dv = (r.qd[j] - a.qd[j]) / dt;
        worst_velocity = std::max(worst_velocity, std::abs(dv) / amax[j]);
        EXPECT_LE(std::abs(dv), amax[j] * (1 + 1e-3)) << "row " << i << " joint " << j;
      }
      if (compliant) {
        // No point of A faster than the compliant speed.
        const Pose X_C0 = held.held()->PoseOfA(rws, a.q) * Eigen::Translation3d(held.p_AC());
        const Pose X_C1 = held.held()->PoseOfA(rws, r.q) * Eigen::Translation3d(held.p_AC());
        EXPECT_LE(control::DisplacementBound(held, X_C0, X_C1) / dt, v_compliant * 1.05)
            << "row " << i;
      }
    }
  }
  EXPECT_GT(free_rows, 0);
  EXPECT_GT(compliant_rows, 0);
  EXPECT_GT(contact_segments, 0);  // the plan makes the contacts of the goal
  RecordProperty("worst_position_residual", std::to_string(worst_position));
  RecordProperty("worst_velocity_fd", std::to_string(worst_velocity));
  std::cout << "rows " << rows.size() << ", segments " << segments.size() << ", duration "
            << plan.duration << " s, worst position residual / (amax dt^2 / 4) " << worst_position
            << ", worst |dqd/dt| / amax " << worst_velocity << "\n";

  // joint_trajectory.yaml has one point per row, times in sec + nanosec.
  std::ifstream yaml(dir / "joint_trajectory.yaml");
  std::string text((std::istreambuf_iterator<char>(yaml)), std::istreambuf_iterator<char>());
  size_t points = 0;
  for (size_t at = text.find("- positions:"); at != std::string::npos;
       at = text.find("- positions:", at + 1)) {
    ++points;
  }
  EXPECT_EQ(points, rows.size());
  EXPECT_THAT(text, HasSubstr("joint_names: [\"" + robot.joints()[0].name + "\""));
  fs::remove_all(dir);
}

TEST(PlanPeg, SamePlanWhateverTheThreadCount) {
  const Planned& p = Peg();
  const Plan a = MakePlan(p.l.problem(), p.result, *p.scene, p.request);
  const verify::VerifyResult one_thread = VerifyScenario(p.l, 1);
  const Plan b = MakePlan(p.l.problem(), one_thread, *p.scene, p.request);
  EXPECT_EQ(PlanTrajectoryCsv(a), PlanTrajectoryCsv(b));
  EXPECT_EQ(PlanToJson(a, p.result).dump(), PlanToJson(b, one_thread).dump());
}

TEST(PlanPeg, HomeInCollisionIsNamed) {
  const Planned& p = Peg();
  PlanRequest request = p.request;
  // Shoulder and elbow folded down onto the table the block stands on.
  request.q_home = p.request.q_home;
  request.q_home[1] = 1.9;
  request.q_home[2] = 1.9;
  robot::CollisionWorkspace ws(*p.scene);
  ASSERT_FALSE(ApproachStateProblem(*p.scene, ws, request.q_home, request.clearance).empty());
  try {
    MakePlan(p.l.problem(), p.result, *p.scene, request);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kNoPlan);
    EXPECT_THAT(e.what(), HasSubstr("plan.home"));
    EXPECT_THAT(e.what(), HasSubstr("home posture is not clear"));
  }
}

TEST(PlanPeg, GoalTheChainDoesNotReachNamesTheNearestReachedStates) {
  const Planned& p = Peg();
  // The verification as it would be had every arc at the goal failed: the goal still feasible,
  // no motion into it.
  verify::VerifyResult cut = p.result;
  const int goal = p.request.goal;
  int cut_arcs = 0;
  for (verify::ArcResult& a : cut.arcs) {
    if (a.from != goal && a.to != goal) continue;
    a.status = verify::ArcStatus::kInfeasible;
    a.reason = verify::ArcReason::kMotionFailed;
    a.motion = control::MotionStatus::kLinkCollision;
    a.message = "link_5 collides with table";
    a.trajectory.clear();
    a.end_configuration = -1;
    ++cut_arcs;
  }
  ASSERT_GT(cut_arcs, 0);
  std::erase(cut.reachable_nodes, goal);
  try {
    MakePlan(p.l.problem(), cut, *p.scene, p.request);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kNoPlan);
    EXPECT_THAT(e.what(), HasSubstr(StrCat("goal state ", goal, " ")));
    EXPECT_THAT(e.what(), HasSubstr("the reachable states nearest to it (1 arc away)"));
    EXPECT_THAT(e.what(), HasSubstr("infeasible (link_collision: link_5 collides with table)"));
  }
}

TEST(PlanCorner, GoalBehindTheObstacleNamesIt) {
  const std::unique_ptr<Planned> p = Load("cube_in_corner.yaml");
  int blocked = -1;
  for (const verify::NodeResult& node : p->result.nodes) {
    if (!node.feasible && node.message.find("plate") != std::string::npos) {
      blocked = node.id;
      break;
    }
  }
  ASSERT_GE(blocked, 0) << "the corner's plate blocks no state";
  PlanRequest request;
  const robot::RobotModel& robot = p->l.models.held->held()->robot();
  request.q_home = p->result.nodes[p->result.reached.front().config.node].q;
  request.goal = blocked;
  request.max_velocity = Eigen::VectorXd::Ones(robot.num_joints());
  request.max_acceleration = Eigen::VectorXd::Ones(robot.num_joints());
  try {
    MakePlan(p->l.problem(), p->result, *p->scene, request);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kNoPlan);
    EXPECT_THAT(e.what(), HasSubstr(StrCat("goal state ", blocked, " ")));
    EXPECT_THAT(e.what(), HasSubstr("infeasible"));
    EXPECT_THAT(e.what(), HasSubstr("plate"));
  }
}

// A plan to a state that holds only with its contacts open (the corner has six, each of which
// gains an edge-edge contact when closed) marks it in plan.json and names it in the summary.
TEST(PlanCorner, APlanToAToleranceOnlyStateNamesIt) {
  const std::unique_ptr<Planned> p = Load("cube_in_corner.yaml");
  int goal = -1;
  for (const int id : p->result.reachable_nodes) {
    if (p->result.nodes[id].tolerance_only) {
      goal = id;
      break;
    }
  }
  ASSERT_GE(goal, 0) << "no reachable state of the corner is tolerance-only";
  PlanRequest request;
  const robot::RobotModel& robot = p->l.models.held->held()->robot();
  // Home: the start configuration itself (the free state lifted clear of B).
  const verify::ConfigRef& start = p->result.reached.front().config;
  request.q_home = verify::ConfigurationQ(p->result.nodes[start.node], start.config);
  request.goal = goal;
  request.max_velocity = Eigen::VectorXd::Ones(robot.num_joints());
  request.max_acceleration = Eigen::VectorXd::Ones(robot.num_joints());
  const Plan plan = MakePlan(p->l.problem(), p->result, *p->scene, request);
  const nlohmann::json j = PlanToJson(plan, p->result);
  ASSERT_EQ(j["states"].size(), plan.states.size());
  for (size_t k = 0; k < plan.states.size(); ++k) {
    EXPECT_EQ(j["states"][k]["tolerance_only"].get<bool>(),
              p->result.nodes[plan.states[k]].tolerance_only)
        << k;
  }
  EXPECT_TRUE(j["states"].back()["tolerance_only"].get<bool>());
  EXPECT_THAT(PlanSummary(plan, p->result),
              HasSubstr("passes states that hold only with the contacts open: "));
  EXPECT_THAT(PlanSummary(plan, p->result), HasSubstr(StrCat(goal, " (plan.json")));
}

}  // namespace
}  // namespace cfverify::plan
