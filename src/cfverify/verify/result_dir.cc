// The result directory of `cfverify verify` (docs/verification.md): result.json, graph.dot,
// graph.svg and one CSV per feasible arc, staged in a fresh folder and moved into place.
#include <unistd.h>
#include <filesystem>
#include <random>
#include <set>
#include <system_error>

#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/graph/graph_dot.h"
#include "cfverify/io/atomic_file.h"
#include "cfverify/verify/verify.h"

namespace cfverify::verify {

namespace fs = std::filesystem;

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

std::vector<std::string> WriteResultDirectory(const fs::path& out_dir,
                                              const graph::ContactStateGraph& graph,
                                              const VerifyResult& result) {
  std::vector<std::string> warnings;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) {
    throw Error(ErrorCode::kIoError,
                StrCat(out_dir.string(), ": cannot create the folder: ", ec.message()));
  }
  // A fresh staging folder inside out_dir (same file system: the moves are renames).
  std::random_device rd;
  const fs::path staging =
      out_dir / StrCat(".tmp-", ::getpid(), "-", std::to_string(rd() & 0xffffffu));
  fs::create_directory(staging, ec);
  if (ec) {
    throw Error(ErrorCode::kIoError,
                StrCat(staging.string(), ": cannot create the staging folder: ", ec.message()));
  }
  try {
    fs::create_directory(staging / "arcs");
    for (const ArcResult& a : result.arcs) {
      if (a.status != ArcStatus::kFeasible) continue;
      io::WriteFileAtomically(staging / ArcCsvName(a.from, a.to),
                              TrajectoryCsv(a.trajectory, result.joint_names));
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

    // Into place: the arcs folder (the previous one moved aside first, then removed), the
    // drawings, result.json last.
    const fs::path old_arcs = staging / "old-arcs";
    if (fs::exists(out_dir / "arcs")) fs::rename(out_dir / "arcs", old_arcs);
    fs::rename(staging / "arcs", out_dir / "arcs");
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

}  // namespace cfverify::verify
