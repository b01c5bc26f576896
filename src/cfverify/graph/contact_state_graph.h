#pragma once

// The contact state graph of a free A and a fixed B (docs/graph.md): each node a contact
// formation (CF) with one CF-compliant configuration of A, each arc a transition from a CF to a
// less constrained neighbouring CF. The file form is "cfverify.graph/1" (docs/design.md,
// section 5):
//   {"format": "cfverify.graph/1",
//    "nodes": [{"id": 0, "cf": [{"type": "face-face", "a": "f3", "b": "f0"}], "config": POSE}],
//    "arcs": [{"from": 0, "to": 1}]}
// `config` is X_BA (A in B's frame); `from` is the more constrained end.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "cfverify/common/pose.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/contact/contact_types.h"

namespace cfverify::graph {

struct GraphNode {
  int id = -1;                   // unique, >= 0; stable across runs for the same inputs
  contact::ContactFormation cf;  // canonical; empty for the state with no contact
  Pose X_BA = Pose::Identity();  // a CF-compliant configuration of A, in B's frame
};

struct GraphArc {
  int from = -1;  // node id of the more constrained end (CF_i)
  int to = -1;    // node id of the less constrained neighbour (CF_j)
  friend bool operator==(const GraphArc&, const GraphArc&) = default;
};

// Nodes sorted by id, arcs sorted by (from, to); no two nodes with the same id, no duplicate
// arc. Build one by hand (then call Canonicalize) or with LoadGraphFile / GenerateGraph.
struct ContactStateGraph {
  std::vector<GraphNode> nodes;
  std::vector<GraphArc> arcs;

  void Canonicalize();  // sorts nodes and arcs, canonicalizes every CF
  // Index in `nodes` of the node with this id, or -1.
  int IndexOfId(int id) const;
  // Index in `nodes` of the node with this CF, or -1 (the first one if there are several).
  int IndexOfCf(const contact::ContactFormation& cf) const;
  // The id of the node with no contact, if the graph has one.
  std::optional<int> FreeNodeId() const;
  // Arcs (indices into `arcs`) with node `id` at either end, in arc order.
  std::vector<int> ArcsOf(int id) const;
};

// Degrees of freedom of A in a CF at a configuration: 6 - rank of the EC wrench space
// (docs/design.md, section 2), from the ECs contact detection finds at X_BA.
int DegreesOfFreedom(const contact::ContactGeometry& a, const contact::ContactGeometry& b,
                     const Pose& X_BA, double tolerance);

// ---- The file form ----

// JSON <-> graph. GraphFromJson checks the structure only (format tag, types, ids unique and
// >= 0, arcs naming existing nodes, no self-arc, element names that parse); `where` prefixes
// messages (the file name). Throws Error(kParseError) for JSON that is not a graph document
// and Error(kInvalidGraph) for an inconsistent one, naming the node or arc.
nlohmann::json GraphToJson(const ContactStateGraph& graph);
ContactStateGraph GraphFromJson(const nlohmann::json& doc, std::string_view where);

// Reads and structure-checks a graph file (Error(kFileNotFound), kParseError, kInvalidGraph).
ContactStateGraph LoadGraphFile(const std::filesystem::path& path);
// Writes it atomically (Error(kIoError)).
void SaveGraphFile(const std::filesystem::path& path, const ContactStateGraph& graph);

// ---- Validation against the parts ----

struct GraphValidationOptions {
  double tolerance = 0.0;  // contact tolerance, m; 0: contact::DefaultTolerance(A, B)
};

struct GraphValidationReport {
  // Nodes that share a CF with an earlier node: (first id, duplicate id). Reported, not fatal.
  std::vector<std::pair<int, int>> duplicate_cfs;
  std::vector<std::string> warnings;  // human-readable, one per line
};

// Re-classifies each node's configuration by contact detection and checks that it gives the
// node's CF without penetration beyond the tolerance ("node 7: its configuration gives
// {edge-face(e2,f0)} but the node says {face-face(f1,f0)}"), that every element named exists
// in A or B, and that every arc goes from a CF to a less constrained neighbour of it
// (contact::IsLessConstrainedNeighbour; a reversed arc is named as such). Throws
// Error(kInvalidGraph) on the first problem, naming the node or arc.
GraphValidationReport ValidateGraph(const ContactStateGraph& graph,
                                    const contact::ContactGeometry& a,
                                    const contact::ContactGeometry& b,
                                    const GraphValidationOptions& options = {});

}  // namespace cfverify::graph
