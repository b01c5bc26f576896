// The plan's files (docs/plan.md, "Outputs"): plan.json, trajectory.csv, joint_trajectory.yaml.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/common/pose.h"
#include "cfverify/io/atomic_file.h"
#include "cfverify/plan/plan.h"

namespace cfverify::plan {

namespace {

namespace fs = std::filesystem;
using verify::ChainSegment;
using verify::VerifyResult;

nlohmann::json Vec(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

template <int N>
nlohmann::json Vec(const Eigen::Matrix<double, N, 1>& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

nlohmann::json ContactsJson(const std::vector<ToolContact>& contacts) {
  nlohmann::json out = nlohmann::json::array();
  for (const ToolContact& c : contacts) {
    out.push_back({{"type", contact::EcTypeName(c.type)},
                   {"a", c.a.Name()},
                   {"b", c.b.Name()},
                   {"point", Vec<3>(c.p_T)},
                   {"normal", Vec<3>(c.n_T)}});
  }
  return out;
}

nlohmann::json DirectionsJson(const std::vector<Eigen::Matrix<double, 6, 1>>& directions) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& d : directions) out.push_back(Vec<6>(d));
  return out;
}

nlohmann::json MotionJson(const VerifyResult& r, const ChainMotion& m) {
  const ChainSegment& s = m.segment;
  nlohmann::json j;
  if (s.kind == ChainSegment::Kind::kJoin) {
    const verify::JoinMotion& join = r.joins[s.index];
    j = {{"kind", "join"}, {"node", r.nodes[join.node].id}, {"from", join.from}, {"to", join.to}};
  } else {
    const verify::ArcResult& a = r.arcs[s.index];
    j = {{"kind", "arc"}, {"from", a.from}, {"to", a.to}};
  }
  j["reversed"] = s.reversed;
  j["travel"] = m.travel;
  j["steps"] = m.steps;
  j["cost"] = m.cost;
  return j;
}

}  // namespace

nlohmann::json PlanToJson(const Plan& plan, const VerifyResult& result) {
  const std::vector<std::vector<verify::ListedConfiguration>> configs =
      verify::ListConfigurations(result);
  const verify::ListedConfiguration& goal_config =
      configs[plan.goal_config.node][plan.goal_config.config];
  nlohmann::json states = nlohmann::json::array();
  for (const int i : plan.states) {
    states.push_back({{"id", result.nodes[i].id},
                      {"cf", result.nodes[i].cf.ToString()},
                      {"tolerance_only", result.nodes[i].tolerance_only}});
  }
  nlohmann::json chain = nlohmann::json::array();
  double travel = 0.0;
  int steps = 0;
  for (const ChainMotion& m : plan.chain.motions) {
    chain.push_back(MotionJson(result, m));
    travel += m.travel;
    steps += m.steps;
  }
  double approach_travel = 0.0;
  for (size_t k = 1; k < plan.approach.path.size(); ++k) {
    approach_travel += (plan.approach.path[k] - plan.approach.path[k - 1]).norm();
  }
  nlohmann::json segments = nlohmann::json::array();
  for (size_t k = 0; k < plan.segments.size(); ++k) {
    const PlanSegment& s = plan.segments[k];
    nlohmann::json j = {{"index", k},
                        {"kind", SegmentKindName(s.kind)},
                        {"source", s.source},
                        {"state", result.nodes[s.node].id},
                        {"why", s.why},
                        {"rows", {s.first_row, s.last_row}},
                        {"t_start", s.t_start},
                        {"t_end", s.t_end},
                        {"duration", s.t_end - s.t_start},
                        {"travel", s.travel}};
    if (s.arc >= 0) j["arc"] = {{"from", result.arcs[s.arc].from}, {"to", result.arcs[s.arc].to}};
    if (s.join >= 0) {
      const verify::JoinMotion& join = result.joins[s.join];
      j["join"] = {{"node", result.nodes[join.node].id}, {"from", join.from}, {"to", join.to}};
    }
    if (s.kind == SegmentKind::kCompliant) {
      j["cf"] = s.cf.ToString();
      nlohmann::json transient = nlohmann::json::array();
      for (const contact::ContactFormation& cf : s.transient) transient.push_back(cf.ToString());
      j["transient_cfs"] = transient;
      j["contacts"] = {{"start", ContactsJson(s.contacts_start)},
                       {"end", ContactsJson(s.contacts_end)}};
      j["constrained"] = DirectionsJson(s.constrained);
      j["free"] = DirectionsJson(s.free);
    }
    segments.push_back(std::move(j));
  }
  return {
      {"format", "cfverify.plan/1"},
      {"joints", plan.joint_names},
      {"home", Vec(plan.approach.path.front())},
      {"start",
       {{"id", result.nodes[plan.start].id},
        {"configuration", result.reached.front().config.config},
        {"q", Vec(plan.approach.path.back())}}},
      {"goal",
       {{"id", result.nodes[plan.goal].id},
        {"cf", result.nodes[plan.goal].cf.ToString()},
        {"configuration", plan.goal_config.config},
        {"config", PoseToJson(goal_config.X_BA)},
        {"q", Vec(goal_config.q)}}},
      {"states", states},
      {"cost",
       {{"total", plan.chain.cost},
        {"travel", travel},
        {"steps", steps},
        {"step_cost", kStepCost}}},
      {"chain", chain},
      {"approach",
       {{"planner", "RRTConnect"},
        {"iterations", plan.approach.iterations},
        {"states_checked", plan.approach.states_checked},
        {"waypoints", plan.approach.path.size()},
        {"travel", approach_travel}}},
      {"limits",
       {{"max_velocity", Vec(plan.max_velocity)},
        {"max_acceleration", Vec(plan.max_acceleration)},
        {"compliant_speed", plan.compliant_speed},
        {"clearance", plan.clearance}}},
      {"segments", segments},
      {"duration", plan.duration},
      {"rows", plan.rows.size()},
      {"files", {{"trajectory", "trajectory.csv"}, {"joint_trajectory", "joint_trajectory.yaml"}}},
  };
}

std::string PlanTrajectoryCsv(const Plan& plan) {
  std::string out = "time,segment";
  for (const char* prefix : {"q_", "qd_", "qdd_"}) {
    for (const std::string& n : plan.joint_names) out += StrCat(",", prefix, n);
  }
  out += '\n';
  for (const PlanRow& row : plan.rows) {
    AppendShortest(out, row.t);
    out += StrCat(",", row.segment);
    for (const Eigen::VectorXd* v : {&row.q, &row.qd, &row.qdd}) {
      for (Eigen::Index j = 0; j < v->size(); ++j) {
        out += ',';
        AppendShortest(out, (*v)[j]);
      }
    }
    out += '\n';
  }
  return out;
}

std::string PlanJointTrajectoryYaml(const Plan& plan) {
  // YAML flow lists of numbers in shortest round-trip form (valid YAML floats).
  const auto list = [](std::string& out, const Eigen::VectorXd& v) {
    out += '[';
    for (Eigen::Index j = 0; j < v.size(); ++j) {
      if (j) out += ", ";
      AppendShortest(out, v[j]);
    }
    out += ']';
  };
  std::string out =
      "# trajectory_msgs/JointTrajectory (ROS 2): cfverify plan; times from the start of the "
      "motion\nheader:\n  stamp: {sec: 0, nanosec: 0}\n  frame_id: \"\"\njoint_names: [";
  for (size_t j = 0; j < plan.joint_names.size(); ++j) {
    out += StrCat(j ? ", " : "", "\"", plan.joint_names[j], "\"");
  }
  out += "]\npoints:\n";
  for (const PlanRow& row : plan.rows) {
    // Whole nanoseconds, rounded; the seconds carry what rounding to 1e9 leaves.
    const long long total_ns = std::llround(row.t * 1e9);
    out += "  - positions: ";
    list(out, row.q);
    out += "\n    velocities: ";
    list(out, row.qd);
    out += "\n    accelerations: ";
    list(out, row.qdd);
    out += StrCat("\n    effort: []\n    time_from_start: {sec: ", total_ns / 1000000000,
                  ", nanosec: ", total_ns % 1000000000, "}\n");
  }
  return out;
}

void WritePlanDirectory(const fs::path& out_dir, const Plan& plan, const VerifyResult& result,
                        const std::vector<std::pair<std::string, std::string>>& extra_files) {
  std::vector<std::pair<std::string, std::string>> files = extra_files;
  files.emplace_back("trajectory.csv", PlanTrajectoryCsv(plan));
  files.emplace_back("joint_trajectory.yaml", PlanJointTrajectoryYaml(plan));
  files.emplace_back("plan.json", PlanToJson(plan, result).dump(2) + "\n");  // last
  const fs::path staging = verify::CreateStagingFolder(out_dir);
  std::error_code ec;
  try {
    for (const auto& [name, content] : files) io::WriteFileAtomically(staging / name, content);
    for (const auto& [name, content] : files) fs::rename(staging / name, out_dir / name);
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(staging, ec);
    throw Error(ErrorCode::kIoError, StrCat(out_dir.string(), ": ", e.what()));
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }
  fs::remove_all(staging, ec);
}

std::string PlanSummary(const Plan& plan, const VerifyResult& result) {
  const auto f = [](double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", x);
    return std::string(buf);
  };
  std::string out = StrCat("plan: home -> state ", result.nodes[plan.start].id, " (free)");
  for (size_t k = 1; k < plan.states.size(); ++k) {
    out += StrCat(" -> ", result.nodes[plan.states[k]].id);
  }
  out += StrCat(" (goal ", result.nodes[plan.goal].cf.ToString(), ", configuration ",
                plan.goal_config.config, ")\n");
  // The states whose CF holds only with the contacts open (docs/verification.md): a plan
  // passes them with contacts a fraction of the tolerance from changing.
  std::string fragile;
  for (const int i : plan.states) {
    if (result.nodes[i].tolerance_only) {
      fragile += StrCat(fragile.empty() ? "" : ", ", result.nodes[i].id);
    }
  }
  if (!fragile.empty()) {
    out += StrCat("  passes states that hold only with the contacts open: ", fragile,
                  " (plan.json: states[].tolerance_only)\n");
  }
  int free = 0, compliant = 0;
  double t_free = 0.0, t_compliant = 0.0;
  for (const PlanSegment& s : plan.segments) {
    const double d = s.t_end - s.t_start;
    if (s.kind == SegmentKind::kFree) {
      ++free;
      t_free += d;
    } else {
      ++compliant;
      t_compliant += d;
    }
  }
  out += StrCat("segments: ", plan.segments.size(), " (", free, " free, ", f(t_free), " s; ",
                compliant, " compliant, ", f(t_compliant), " s); duration ", f(plan.duration),
                " s, ", plan.rows.size(), " rows\n");
  out += StrCat("approach: RRTConnect, ", plan.approach.iterations, " iterations, ",
                plan.approach.states_checked, " states checked, ", plan.approach.path.size(),
                " waypoints\n");
  out += StrCat("chain cost: ", f(plan.chain.cost), " (", plan.chain.motions.size(), " motions)\n");
  out += StrCat("time: search ", f(plan.search_seconds), " s, approach ", f(plan.approach_seconds),
                " s, timing ", f(plan.timing_seconds), " s\n");
  return out;
}

}  // namespace cfverify::plan
