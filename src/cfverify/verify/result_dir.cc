// The result of a verification as documents (result.json, the witness CSVs, graph.dot, the
// summary) and as a result directory, staged in a fresh folder and moved into place
// (docs/verification.md).
#include <unistd.h>
#include <algorithm>
#include <charconv>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <string_view>
#include <system_error>

#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/contact/contact_json.h"
#include "cfverify/graph/graph_dot.h"
#include "cfverify/io/atomic_file.h"
#include "cfverify/verify/verify.h"

namespace cfverify::verify {

namespace fs = std::filesystem;
using Eigen::VectorXd;

std::string ResultToDot(const graph::ContactStateGraph& graph, const VerifyResult& result) {
  graph::DotStyle style;
  style.title = StrCat("cfverify: ", ModeName(result.mode), " verification from node ",
                       result.start ? std::to_string(*result.start) : std::string("(none)"));
  const std::set<int> reachable(result.reachable_nodes.begin(), result.reachable_nodes.end());
  const std::set<std::pair<int, int>> reachable_arcs(result.reachable_arcs.begin(),
                                                     result.reachable_arcs.end());
  for (const NodeResult& n : result.nodes) {
    auto& attrs = style.node_attributes[n.id];
    if (!n.feasible) {
      attrs["style"] = "rounded,dashed";
      attrs["color"] = "gray40";
      style.node_notes[n.id] = std::string(NodeReasonName(n.reason));
    } else if (reachable.count(n.id)) {
      attrs["penwidth"] = "3";
    }
    if (result.start && n.id == *result.start) attrs["peripheries"] = "2";
  }
  for (const ArcResult& a : result.arcs) {
    auto& attrs = style.arc_attributes[{a.from, a.to}];
    switch (a.status) {
      case ArcStatus::kFeasible:
        attrs["style"] = "solid";
        if (reachable_arcs.count({a.from, a.to})) attrs["penwidth"] = "3";
        break;
      case ArcStatus::kInfeasible:
        attrs["style"] = "dashed";
        attrs["color"] = "gray40";
        break;
      case ArcStatus::kUnchecked:
        attrs["style"] = "dotted";
        attrs["color"] = "gray70";
        break;
    }
  }
  return graph::GraphToDot(graph, style);
}

std::string StagingFolderName(long pid, std::uint32_t number) {
  return StrCat(".tmp-", pid, "-", number);
}

bool IsStagingFolderName(std::string_view name) {
  if (!name.starts_with(".tmp-")) return false;
  name.remove_prefix(5);
  const size_t dash = name.find('-');
  auto digits = [](std::string_view s) {
    return !s.empty() &&
           std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  return dash != std::string_view::npos && digits(name.substr(0, dash)) &&
         digits(name.substr(dash + 1));
}

fs::path CreateStagingFolder(const fs::path& out_dir) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) {
    throw Error(ErrorCode::kIoError,
                StrCat(out_dir.string(), ": cannot create the folder: ", ec.message()));
  }
  std::random_device rd;
  const fs::path staging = out_dir / StagingFolderName(::getpid(), rd() & 0xffffffu);
  fs::create_directory(staging, ec);
  if (ec) {
    throw Error(ErrorCode::kIoError,
                StrCat(staging.string(), ": cannot create the staging folder: ", ec.message()));
  }
  return staging;
}

std::vector<std::string> WriteResultDirectory(const fs::path& out_dir,
                                              const graph::ContactStateGraph& graph,
                                              const VerifyResult& result) {
  std::vector<std::string> warnings;
  std::error_code ec;
  const fs::path staging = CreateStagingFolder(out_dir);
  try {
    fs::create_directory(staging / "arcs");
    for (const ArcResult& a : result.arcs) {
      if (a.status != ArcStatus::kFeasible) continue;
      io::WriteFileAtomically(staging / ArcCsvName(a.from, a.to),
                              TrajectoryCsv(a.trajectory, result.joint_names));
    }
    fs::create_directory(staging / "joins");
    for (const JoinMotion& j : result.joins) {
      io::WriteFileAtomically(staging / JoinCsvName(result.nodes[j.node].id, j.from, j.to),
                              TrajectoryCsv(j.trajectory, result.joint_names));
    }
    const std::string dot = ResultToDot(graph, result);
    io::WriteFileAtomically(staging / "graph.dot", dot);
    bool svg = true;
    try {
      graph::RenderSvg(dot, staging / "graph.svg");
    } catch (const Error& e) {
      svg = false;
      warnings.push_back(StrCat("graph.svg not written: ", e.what()));
    }
    io::WriteFileAtomically(staging / "result.json", ResultToJson(result).dump(2) + "\n");

    // Into place: the arcs and joins folders (the previous ones moved aside first, then
    // removed), the
    // drawings, result.json last.
    for (const char* folder : {"arcs", "joins"}) {
      const fs::path old = staging / StrCat("old-", folder);
      if (fs::exists(out_dir / folder)) fs::rename(out_dir / folder, old);
      fs::rename(staging / folder, out_dir / folder);
    }
    fs::rename(staging / "graph.dot", out_dir / "graph.dot");
    if (svg) {
      fs::rename(staging / "graph.svg", out_dir / "graph.svg");
    } else {
      fs::remove(out_dir / "graph.svg", ec);
    }
    fs::rename(staging / "result.json", out_dir / "result.json");
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(staging, ec);
    throw Error(ErrorCode::kIoError, StrCat(out_dir.string(), ": ", e.what()));
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }
  fs::remove_all(staging, ec);
  return warnings;
}

// ---- Documents: result.json, the witness CSVs, the summary ----

namespace {

nlohmann::json VectorJson(const VectorXd& q) {
  if (q.size() == 0) return nullptr;
  return std::vector<double>(q.data(), q.data() + q.size());
}

}  // namespace

std::string ArcCsvName(int from, int to) { return StrCat("arcs/arc_", from, "_", to, ".csv"); }

std::string JoinCsvName(int node_id, int from, int to) {
  return StrCat("joins/join_", node_id, "_", from, "_", to, ".csv");
}

std::string TrajectoryCsv(const std::vector<control::TrajectoryPoint>& trajectory,
                          const std::vector<std::string>& joint_names) {
  std::string out = "step,phase";
  for (const std::string& n : joint_names) out += "," + n;
  out += ",cf\n";
  for (size_t i = 0; i < trajectory.size(); ++i) {
    const control::TrajectoryPoint& p = trajectory[i];
    out += std::to_string(i);
    out += ',';
    out += std::to_string(p.phase);
    for (Eigen::Index j = 0; j < p.q.size(); ++j) {
      out += ',';
      AppendShortest(out, p.q[j]);
    }
    out += ",\"";
    out += p.cf.ToString();
    out += "\"\n";
  }
  return out;
}

namespace {

// Every configuration of each node (ListConfigurations) as result.json lists them.
std::vector<nlohmann::json> ConfigurationsJson(const VerifyResult& r) {
  std::vector<nlohmann::json> out;
  for (const std::vector<ListedConfiguration>& list : ListConfigurations(r)) {
    nlohmann::json node = nlohmann::json::array();
    for (const ListedConfiguration& c : list) {
      nlohmann::json j = {{"origin", ConfigOriginName(c.origin)},
                          {"config", PoseToJson(c.X_BA)},
                          {"q", VectorJson(c.q)},
                          {"reached", c.reached}};
      if (c.origin == ConfigOrigin::kSample) j["sample"] = c.sample;
      if (c.origin == ConfigOrigin::kLifted) j["source"] = c.source;
      if (c.origin == ConfigOrigin::kArc) {
        j["arc"] = {{"from", r.arcs[c.arc].from}, {"to", r.arcs[c.arc].to}};
      }
      node.push_back(std::move(j));
    }
    out.push_back(std::move(node));
  }
  return out;
}

nlohmann::json SegmentJson(const VerifyResult& r, const ChainSegment& s) {
  if (s.kind == ChainSegment::Kind::kJoin) {
    const JoinMotion& j = r.joins[s.index];
    const int id = r.nodes[j.node].id;
    return {{"kind", "join"},
            {"node", id},
            {"from", j.from},
            {"to", j.to},
            {"trajectory", JoinCsvName(id, j.from, j.to)}};
  }
  const ArcResult& a = r.arcs[s.index];
  return {{"kind", "arc"},
          {"from", a.from},
          {"to", a.to},
          {"reversed", s.reversed},
          {"trajectory", ArcCsvName(a.from, a.to)}};
}

}  // namespace

nlohmann::json ResultToJson(const VerifyResult& r) {
  nlohmann::json nodes = nlohmann::json::array();
  std::map<std::string, int> node_reasons, arc_reasons;
  int feasible_nodes = 0, tolerance_only = 0, tolerance_only_infeasible = 0;
  const std::vector<nlohmann::json> configurations = ConfigurationsJson(r);
  for (size_t i = 0; i < r.nodes.size(); ++i) {
    const NodeResult& n = r.nodes[i];
    int reached = 0;
    for (const nlohmann::json& c : configurations[i]) reached += c["reached"].get<bool>() ? 1 : 0;
    nodes.push_back(
        {{"id", n.id},
         {"cf", contact::ContactFormationToJson(n.cf)},
         {"feasible", n.feasible},
         {"reason", NodeReasonName(n.reason)},
         {"message", n.message},
         {"q", VectorJson(n.q)},
         {"config", PoseToJson(n.X_BA)},
         {"sample", n.sample},
         {"samples_tried", n.samples_tried},
         {"tolerance_only", n.tolerance_only},
         {"closed", n.tolerance_only
                        ? nlohmann::json{{"cf", contact::ContactFormationToJson(n.closed_cf)},
                                         {"penetrating", n.closed_penetrating}}
                        : nlohmann::json()},
         {"ik_solutions", n.ik_solutions},
         {"usable_solutions", static_cast<int>(n.candidates.size())},
         {"configurations", configurations[i]},
         {"reached_configurations", reached}});
    if (n.feasible) {
      ++feasible_nodes;
    } else {
      ++node_reasons[std::string(NodeReasonName(n.reason))];
    }
    tolerance_only += n.tolerance_only;
    tolerance_only_infeasible += n.tolerance_only && !n.feasible;
  }
  nlohmann::json arcs = nlohmann::json::array();
  int counts[3] = {0, 0, 0};
  int with_springs = 0;
  for (const ArcResult& a : r.arcs) {
    ++counts[static_cast<int>(a.status)];
    with_springs += a.phase2_unintended_springs;
    if (a.status == ArcStatus::kInfeasible) ++arc_reasons[std::string(ArcReasonName(a))];
    arcs.push_back(
        {{"from", a.from},
         {"to", a.to},
         {"status", ArcStatusName(a.status)},
         {"reason", ArcReasonName(a)},
         {"message", a.message},
         {"trajectory", a.status == ArcStatus::kFeasible ? nlohmann::json(ArcCsvName(a.from, a.to))
                                                         : nlohmann::json()},
         {"steps", a.steps},
         {"phase_steps", a.phase_steps},
         {"failed_phase", a.failed_phase},
         {"escapes", a.escapes},
         {"phase2_unintended_springs", a.phase2_unintended_springs},
         {"attempts", a.attempts},
         {"start_configuration", a.start_configuration},
         {"target_configuration", a.target_configuration},
         {"end_configuration",
          a.end_configuration >= 0 ? nlohmann::json(a.end_configuration) : nlohmann::json()}});
  }
  nlohmann::json joins = nlohmann::json::array();
  for (const JoinMotion& j : r.joins) {
    const int id = r.nodes[j.node].id;
    joins.push_back({{"node", id},
                     {"from", j.from},
                     {"to", j.to},
                     {"steps", j.steps},
                     {"self_motion_steps", j.self_motion_steps},
                     {"trajectory", JoinCsvName(id, j.from, j.to)}});
  }
  nlohmann::json chains = nlohmann::json::array();
  for (size_t i = 0; i < r.nodes.size(); ++i) {
    if (!std::binary_search(r.reachable_nodes.begin(), r.reachable_nodes.end(), r.nodes[i].id)) {
      continue;
    }
    nlohmann::json segments = nlohmann::json::array();
    for (const ChainSegment& s : ChainTo(r, static_cast<int>(i))) {
      segments.push_back(SegmentJson(r, s));
    }
    chains.push_back({{"node", r.nodes[i].id}, {"segments", std::move(segments)}});
  }
  nlohmann::json reachable_arcs = nlohmann::json::array();
  for (const auto& [f, t] : r.reachable_arcs) reachable_arcs.push_back({{"from", f}, {"to", t}});
  return {
      {"format", "cfverify.result/1"},
      {"mode", ModeName(r.mode)},
      {"arc_check", ArcCheckName(r.arc_check)},
      {"seed", r.seed},
      {"samples", r.samples},
      {"joints", r.joint_names},
      {"start", r.start ? nlohmann::json(*r.start) : nlohmann::json()},
      {"start_configuration",
       r.reached.empty() ? nlohmann::json() : nlohmann::json(r.reached.front().config.config)},
      {"nodes", nodes},
      {"arcs", arcs},
      {"reachable", {{"nodes", r.reachable_nodes}, {"arcs", reachable_arcs}, {"chains", chains}}},
      {"joins", joins},
      {"counts",
       {{"nodes", r.nodes.size()},
        {"feasible_nodes", feasible_nodes},
        {"infeasible_nodes", static_cast<int>(r.nodes.size()) - feasible_nodes},
        {"tolerance_only_nodes", tolerance_only},
        {"tolerance_only_infeasible_nodes", tolerance_only_infeasible},
        {"arcs", r.arcs.size()},
        {"feasible_arcs", counts[static_cast<int>(ArcStatus::kFeasible)]},
        {"feasible_arcs_unintended_springs", with_springs},
        {"infeasible_arcs", counts[static_cast<int>(ArcStatus::kInfeasible)]},
        {"unchecked_arcs", counts[static_cast<int>(ArcStatus::kUnchecked)]},
        {"reachable_nodes", r.reachable_nodes.size()},
        {"reachable_arcs", r.reachable_arcs.size()}}},
      {"reasons", {{"nodes", node_reasons}, {"arcs", arc_reasons}}}};
}

std::string Summary(const VerifyResult& r) {
  int feasible_nodes = 0, tolerance_only = 0, tolerance_only_infeasible = 0;
  std::map<std::string, int> node_reasons, arc_reasons;
  int counts[3] = {0, 0, 0};
  std::vector<double> node_times, arc_times;
  for (const NodeResult& n : r.nodes) {
    node_times.push_back(n.seconds);
    tolerance_only += n.tolerance_only;
    tolerance_only_infeasible += n.tolerance_only && !n.feasible;
    if (n.feasible) {
      ++feasible_nodes;
    } else {
      ++node_reasons[std::string(NodeReasonName(n.reason))];
    }
  }
  int with_springs = 0;
  for (const ArcResult& a : r.arcs) {
    ++counts[static_cast<int>(a.status)];
    with_springs += a.phase2_unintended_springs;
    if (a.status == ArcStatus::kInfeasible) ++arc_reasons[std::string(ArcReasonName(a))];
    if (a.status != ArcStatus::kUnchecked && a.reason != ArcReason::kInfeasibleNode) {
      arc_times.push_back(a.seconds);
    }
  }
  auto median = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  auto histogram = [](const std::map<std::string, int>& h) {
    std::string s;
    for (const auto& [what, count] : h) s += StrCat(s.empty() ? "" : ", ", what, " ", count);
    return s.empty() ? std::string("none") : s;
  };
  std::ostringstream out;
  out.precision(3);
  out << "nodes: " << r.nodes.size() << ", feasible " << feasible_nodes << ", infeasible "
      << r.nodes.size() - feasible_nodes << " (" << histogram(node_reasons) << ")\n";
  if (tolerance_only > 0) {
    const bool one = tolerance_only == 1;
    out << "  " << tolerance_only << (one ? " state holds" : " states hold")
        << " only with the contacts open at " << (one ? "its" : "their") << " configuration ("
        << tolerance_only_infeasible << " infeasible): closed, another CF holds (result.json:"
        << " tolerance_only)\n";
  }
  out << "arcs: " << r.arcs.size() << ", feasible " << counts[1] << ", infeasible " << counts[2]
      << " (" << histogram(arc_reasons) << "), unchecked " << counts[0] << "\n";
  if (with_springs > 0) {
    out << "  of the feasible arcs, " << with_springs
        << " have a witness whose phase 2 needed its second try, with unintended springs\n";
  }
  out << "start: " << (r.start ? std::to_string(*r.start) : std::string("none (no feasible node)"))
      << "; reachable subgraph: " << r.reachable_nodes.size() << " nodes, "
      << r.reachable_arcs.size() << " arcs (" << ModeName(r.mode) << " mode)\n";
  out << "time: " << r.seconds << " s (node checks " << r.node_seconds << " s, median "
      << median(node_times) * 1e3 << " ms; arc checks " << r.arc_seconds << " s, median "
      << median(arc_times) * 1e3 << " ms)\n";
  return out.str();
}

}  // namespace cfverify::verify
