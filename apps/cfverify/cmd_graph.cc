// `cfverify graph --in FILE [--a MESH --b MESH ...] [--dot FILE] [--svg FILE] [--json]`: reads a
// contact state graph file, prints a summary, validates it against the parts when they are
// given, and draws it (docs/graph.md).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/graph/contact_state_graph.h"
#include "cfverify/graph/graph_dot.h"
#include "cfverify/io/atomic_file.h"
#include "cli.h"
#include "part_spec.h"

namespace cfverify::cli {
namespace {

struct GraphArgs {
  std::string in;
  PartPairArgs parts;
  std::string dot, svg;
};

// "face-face", "edge-face+vertex-face" (PC types in type order, repeats kept), "free".
std::string Signature(const contact::ContactFormation& cf) {
  if (cf.empty()) return "free";
  std::vector<contact::PcType> types;
  for (const auto& pc : cf.pcs) types.push_back(pc.type);
  std::sort(types.begin(), types.end());
  std::string out;
  for (const auto type : types) out += StrCat(out.empty() ? "" : "+", contact::PcTypeName(type));
  return out;
}

struct Summary {
  // CF type signatures, most constrained first, with the nominal DOF that orders them.
  std::vector<std::pair<std::string, int>> signatures;  // (signature, count)
  std::map<int, int> dof_histogram;                     // DOF -> nodes
  std::map<int, int> dof_by_id;
  bool exact_dof = false;
  std::optional<int> free_node;
  std::vector<std::pair<int, int>> duplicate_cfs;  // (first id, duplicate id)
  std::vector<std::string> warnings;
  bool validated = false;
  double tolerance = 0.0;
};

Summary Summarize(const graph::ContactStateGraph& g) {
  Summary s;
  std::map<std::pair<int, std::string>, int> counts;  // (nominal DOF, signature) -> nodes
  for (const auto& node : g.nodes) {
    ++counts[{graph::NominalDegreesOfFreedom(node.cf), Signature(node.cf)}];
    s.dof_by_id[node.id] = graph::NominalDegreesOfFreedom(node.cf);
    const int first = g.IndexOfCf(node.cf);
    if (g.nodes[first].id != node.id) s.duplicate_cfs.emplace_back(g.nodes[first].id, node.id);
  }
  for (const auto& [key, n] : counts) s.signatures.emplace_back(key.second, n);
  s.free_node = g.FreeNodeId();
  return s;
}

nlohmann::json SummaryToJson(const std::string& file, const graph::ContactStateGraph& g,
                             const Summary& s, const GraphArgs& args) {
  nlohmann::json doc;
  doc["file"] = file;
  doc["nodes"] = g.nodes.size();
  doc["arcs"] = g.arcs.size();
  nlohmann::json types = nlohmann::json::object();
  for (const auto& [signature, n] : s.signatures) types[signature] = n;
  doc["cf_types"] = types;
  nlohmann::json dof = nlohmann::json::object();
  for (const auto& [d, n] : s.dof_histogram) dof[std::to_string(d)] = n;
  doc["dof"] = dof;
  doc["dof_source"] = s.exact_dof ? "parts" : "nominal";
  doc["free_node"] = s.free_node ? nlohmann::json(*s.free_node) : nlohmann::json();
  nlohmann::json dups = nlohmann::json::array();
  for (const auto& [first, dup] : s.duplicate_cfs) {
    dups.push_back({{"node", dup}, {"same_cf_as", first}});
  }
  doc["duplicate_cfs"] = dups;
  doc["validated"] = s.validated;
  if (s.validated) doc["tolerance"] = s.tolerance;
  doc["warnings"] = s.warnings;
  if (!args.dot.empty()) doc["dot"] = args.dot;
  if (!args.svg.empty()) doc["svg"] = args.svg;
  return doc;
}

void PrintText(const std::string& file, const graph::ContactStateGraph& g, const Summary& s,
               const GraphArgs& args) {
  std::cout << "graph " << file << ": " << g.nodes.size() << " nodes, " << g.arcs.size()
            << " arcs\n";
  std::cout << "  CF types:";
  for (size_t i = 0; i < s.signatures.size(); ++i) {
    std::cout << (i ? ", " : " ") << s.signatures[i].first << ": " << s.signatures[i].second;
  }
  std::cout << (s.signatures.empty() ? " none\n" : "\n");
  std::cout << "  degrees of freedom ("
            << (s.exact_dof ? "from the ECs at each configuration"
                            : "nominal, from the PC types; give --a and --b for exact counts")
            << "):";
  bool first = true;
  for (const auto& [d, n] : s.dof_histogram) {
    std::cout << (first ? " " : ", ") << d << ": " << n;
    first = false;
  }
  std::cout << (s.dof_histogram.empty() ? " none\n" : "\n");
  std::cout << "  free node: " << (s.free_node ? std::to_string(*s.free_node) : "none") << "\n";
  std::cout << "  duplicate CFs:";
  if (s.duplicate_cfs.empty()) std::cout << " none";
  for (size_t i = 0; i < s.duplicate_cfs.size(); ++i) {
    std::cout << (i ? ", " : " ") << "node " << s.duplicate_cfs[i].second << " repeats node "
              << s.duplicate_cfs[i].first;
  }
  std::cout << "\n";
  if (s.validated) {
    std::cout << "  validated against the parts (tolerance " << s.tolerance
              << " m): every node's configuration gives its CF, every arc goes to a less "
                 "constrained neighbour\n";
  } else {
    std::cout << "  not validated against the parts (give --a and --b)\n";
  }
  for (const std::string& w : s.warnings) std::cout << "  warning: " << w << "\n";
  if (!args.dot.empty()) std::cout << "  wrote " << args.dot << "\n";
  if (!args.svg.empty()) std::cout << "  wrote " << args.svg << "\n";
}

}  // namespace

void RegisterGraphCommand(CLI::App& app, CliContext& ctx) {
  auto args = std::make_shared<GraphArgs>();
  CLI::App* cmd = app.add_subcommand(
      "graph",
      "Read a contact state graph file (cfverify.graph/1), summarize it, validate it against "
      "parts A and B, and draw it (DOT, SVG)");
  cmd->add_option("--in", args->in, "Graph file (JSON, cfverify.graph/1)")->required();
  AddPartPairOptions(*cmd, args->parts, /*required=*/false,
                     "; with --b, validates every node and arc");
  cmd->add_option("--dot", args->dot, "Write the drawing as GraphViz DOT to this file");
  cmd->add_option("--svg", args->svg, "Render the drawing to SVG with GraphViz's dot");
  AddJsonFlag(*cmd, ctx);
  cmd->callback([args, &ctx] {
    const graph::ContactStateGraph g = graph::LoadGraphFile(args->in);
    Summary s = Summarize(g);

    if (args->parts.given()) {
      const contact::ContactGeometry a = args->parts.A();
      const contact::ContactGeometry b = args->parts.B();
      const double tolerance = args->parts.tolerance;
      graph::GraphValidationOptions options;
      options.tolerance = tolerance;
      graph::GraphValidationReport report;
      try {
        report = graph::ValidateGraph(g, a, b, options);
      } catch (const Error& e) {
        throw Error(e.code(), StrCat(args->in, ": ", e.what()));
      }
      s.validated = true;
      s.tolerance = tolerance > 0.0 ? tolerance : contact::DefaultTolerance(a, b);
      s.duplicate_cfs = report.duplicate_cfs;
      s.warnings = report.warnings;
      // Exact DOF, now that every configuration is known to give its CF.
      s.exact_dof = true;
      for (const auto& node : g.nodes) {
        s.dof_by_id[node.id] = graph::DegreesOfFreedom(a, b, node.X_BA, tolerance);
      }
    } else {
      for (const auto& [first, dup] : s.duplicate_cfs) {
        s.warnings.push_back(StrCat("node ", dup, " has the same CF as node ", first, ": ",
                                    g.nodes[g.IndexOfId(first)].cf.ToString()));
      }
    }
    for (const auto& [id, dof] : s.dof_by_id) ++s.dof_histogram[dof];

    if (!args->dot.empty() || !args->svg.empty()) {
      graph::DotStyle style;
      style.title = std::filesystem::path(args->in).filename().string();
      if (s.exact_dof) style.node_ranks = s.dof_by_id;
      const std::string dot = graph::GraphToDot(g, style);
      if (!args->dot.empty()) io::WriteFileAtomically(args->dot, dot);
      if (!args->svg.empty()) graph::RenderSvg(dot, args->svg);
    }

    if (ctx.json) {
      PrintJson(SummaryToJson(args->in, g, s, *args));
    } else {
      PrintText(args->in, g, s, *args);
    }
  });
}

}  // namespace cfverify::cli
