#pragma once

// The contact state graph of a free A and a fixed B (docs/graph.md): each node a contact
// formation (CF) with one CF-compliant configuration of A, each arc a transition from a CF to a
// less constrained neighbouring CF. The file form is "cfverify.graph/1" (docs/design.md,
// section 5):
//   {"format": "cfverify.graph/1",
//    "nodes": [{"id": 0, "cf": [{"type": "face-face", "a": "f3", "b": "f0"}], "config": POSE}],
//    "arcs": [{"from": 0, "to": 1}]}
// `config` is X_BA (A in B's frame); `from` is the more constrained end.

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "cfverify/common/pose.h"
#include "cfverify/common/read_file.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/contact/contact_types.h"

namespace cfverify::graph {

struct GraphNode {
  int id = -1;                   // unique, >= 0; stable across runs for the same inputs
  contact::ContactFormation cf;  // canonical; empty for the state with no contact
  Pose X_BA = Pose::Identity();  // a CF-compliant configuration of A, in B's frame
  // The quaternion (w, x, y, z) a graph file gave for X_BA, kept so that a graph read and
  // written again is the same text. GraphToJson writes it while it still gives X_BA's rotation
  // exactly, the quaternion of X_BA otherwise. All zero: none.
  std::array<double, 4> quaternion_wxyz_read = {0.0, 0.0, 0.0, 0.0};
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

  void Canonicalize();  // sorts nodes and arcs, drops repeated arcs, canonicalizes every CF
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
// The rank is that of the 6 x n matrix of the ECs' [n; p x n], with p taken from the ECs'
// centroid and scaled by their spread, counting singular values above 1e-6 times the largest.
// `tolerance` <= 0 selects contact::DefaultTolerance(a, b).
int DegreesOfFreedom(const contact::ContactGeometry& a, const contact::ContactGeometry& b,
                     const Pose& X_BA, double tolerance);

// A geometry-free estimate from the PC types alone, for drawings and summaries without the
// parts: 6 minus the constraints each PC type imposes at most (face-face 3; edge-face,
// face-edge and edge-edge-parallel 2; every other type 1), at least 0. Exact for a single
// non-degenerate PC; never above DegreesOfFreedom at a compliant configuration.
int NominalDegreesOfFreedom(const contact::ContactFormation& cf);

// ---- The file form ----

// JSON <-> graph. GraphFromJson checks the structure only (format tag, types, ids unique and
// >= 0, arcs naming existing nodes, no self-arc, element names that parse); `where` prefixes
// messages (the file name). Throws Error(kParseError) for JSON that is not a graph document
// (wrong format tag, missing or unknown key, wrong JSON type) and Error(kInvalidGraph) for an
// inconsistent one, naming the node or arc (docs/graph.md, "File format"). GraphToJson writes
// nodes by id and arcs by (from, to) whatever the graph's order; a document it wrote reads
// back to one it writes again identically.
nlohmann::json GraphToJson(const ContactStateGraph& graph);
ContactStateGraph GraphFromJson(const nlohmann::json& doc, std::string_view where);

// Reads and structure-checks a graph file (Error(kFileNotFound), kParseError, kInvalidGraph;
// kLimitExceeded for a file larger than max_bytes).
ContactStateGraph LoadGraphFile(const std::filesystem::path& path,
                                std::uintmax_t max_bytes = kDefaultMaxGraphBytes);
// Writes it atomically (Error(kIoError)); Error(kInvalidGraph), writing nothing, for a graph
// that would not load (duplicate ids, arcs naming missing nodes, self-arcs, repeated arcs).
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
// Error(kInvalidGraph) on the first problem, naming the node or arc; the graph's structure
// (ids, arcs) is checked too, so a graph built by hand can be validated directly. Repeated
// CFs and nodes without arcs are reported, not thrown.
GraphValidationReport ValidateGraph(const ContactStateGraph& graph,
                                    const contact::ContactGeometry& a,
                                    const contact::ContactGeometry& b,
                                    const GraphValidationOptions& options = {});

}  // namespace cfverify::graph
