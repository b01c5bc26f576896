#pragma once

// Drawings of a contact state graph with GraphViz (docs/graph.md, "Drawings"): DOT text, and
// SVG rendered by GraphViz's `dot` program. Nodes are ranked by their number of degrees of
// freedom (most constrained at the top, the free state at the bottom), as in the paper's
// figures; each node shows its id and its CF.

#include <filesystem>
#include <map>
#include <string>
#include <string_view>

#include "cfverify/graph/contact_state_graph.h"

namespace cfverify::graph {

// How to draw each element; anything not listed is drawn plainly. Attribute values are DOT
// attributes, e.g. {"style", "dashed"}, {"penwidth", "3"}, {"color", "gray50"}.
struct DotStyle {
  std::string title;                                                  // graph label (empty: none)
  std::map<int, std::map<std::string, std::string>> node_attributes;  // by node id
  std::map<std::pair<int, int>, std::map<std::string, std::string>> arc_attributes;  // (from, to)
  std::map<int, std::string> node_notes;  // an extra line under a node's CF (e.g. a reason)
  // By node id: overrides the rank, which is otherwise NominalDegreesOfFreedom of the node's
  // CF. Lower ranks are drawn higher; pass DegreesOfFreedom per node for the exact ranks.
  std::map<int, int> node_ranks;
};

// The DOT text; deterministic for a given graph and style. Labels and attributes are escaped.
std::string GraphToDot(const ContactStateGraph& graph, const DotStyle& style = {});

// Renders DOT text to SVG with `dot -Tsvg`, written atomically to `svg_path`. Throws
// Error(kIoError) when `dot` is missing or fails (its stderr is quoted).
void RenderSvg(std::string_view dot_text, const std::filesystem::path& svg_path);

}  // namespace cfverify::graph
