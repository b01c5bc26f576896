#include "cfverify/graph/contact_state_graph.h"

#include <algorithm>
#include <climits>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <Eigen/SVD>
#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/common/read_file.h"
#include "cfverify/contact/contact_json.h"
#include "cfverify/contact/neighbours.h"
#include "cfverify/io/atomic_file.h"

namespace cfverify::graph {
namespace {

using nlohmann::json;

constexpr std::string_view kFormat = "cfverify.graph/1";

// Singular values of the scaled EC wrench matrix below this times the largest one count as
// zero.
constexpr double kRankThreshold = 1e-6;

bool ByArcOrder(const GraphArc& x, const GraphArc& y) {
  return x.from != y.from ? x.from < y.from : x.to < y.to;
}

std::string JsonTypeName(const json& j) { return j.type_name(); }

// ---- Reading: every structural problem is a kParseError naming where it is ----

// `where` (a file name) prefixes the message when there is one.
[[noreturn]] void ParseFail(std::string_view where, const std::string& what) {
  throw Error(ErrorCode::kParseError, where.empty() ? what : StrCat(where, ": ", what));
}

[[noreturn]] void GraphFail(std::string_view where, const std::string& what) {
  throw Error(ErrorCode::kInvalidGraph, where.empty() ? what : StrCat(where, ": ", what));
}

// Rejects keys of `object` not in `allowed` (comma-separated in the message).
void CheckKeys(const json& object, std::initializer_list<std::string_view> allowed,
               std::string_view where, std::string_view what) {
  for (const auto& [key, value] : object.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    std::string list;
    for (std::string_view k : allowed) list += StrCat(list.empty() ? "" : ", ", k);
    ParseFail(where, StrCat(what, " has an unknown key '", key, "' (allowed: ", list, ")"));
  }
}

const json& Member(const json& object, const char* key, std::string_view where,
                   std::string_view what) {
  if (!object.contains(key)) ParseFail(where, StrCat(what, " has no '", key, "'"));
  return object.at(key);
}

int ReadId(const json& j, std::string_view where, std::string_view what) {
  if (!j.is_number_integer()) {
    ParseFail(where, StrCat(what, " must be an integer, got ", j.dump()));
  }
  const auto value = j.get<std::int64_t>();
  if (value < 0 || value > INT_MAX) {
    GraphFail(where, StrCat(what, " must be an integer >= 0, got ", value));
  }
  return static_cast<int>(value);
}

std::string ReadString(const json& j, std::string_view where, std::string_view what) {
  if (!j.is_string()) ParseFail(where, StrCat(what, " must be a string, got ", j.dump()));
  return j.get<std::string>();
}

contact::PrincipalContact ReadPc(const json& j, std::string_view where, const std::string& what) {
  if (!j.is_object()) ParseFail(where, StrCat(what, " must be an object, got ", j.dump()));
  CheckKeys(j, {"type", "a", "b"}, where, what);
  const std::string type = ReadString(Member(j, "type", where, what), where, what + " type");
  const std::string a = ReadString(Member(j, "a", where, what), where, what + " a");
  const std::string b = ReadString(Member(j, "b", where, what), where, what + " b");
  contact::PrincipalContact pc;
  try {
    pc.type = contact::ParsePcType(type);
  } catch (const Error& e) {
    GraphFail(where, StrCat(what, ": ", e.what()));
  }
  try {
    pc.a = contact::ParseElementRef(a);
  } catch (const Error& e) {
    GraphFail(where, StrCat(what, " a (A's element): ", e.what()));
  }
  try {
    pc.b = contact::ParseElementRef(b);
  } catch (const Error& e) {
    GraphFail(where, StrCat(what, " b (B's element): ", e.what()));
  }
  // The type must be the one of the two elements' kinds.
  const bool parallel = pc.type == contact::PcType::kEdgeEdgeParallel;
  if (contact::PcTypeOf(pc.a.kind, pc.b.kind, parallel) != pc.type) {
    GraphFail(where, StrCat(what, ": a ", contact::PcTypeName(pc.type), " PC cannot join ", a,
                            " of A and ", b, " of B"));
  }
  return pc;
}

GraphNode ReadNode(const json& j, std::string_view where, size_t position) {
  const std::string what = StrCat("nodes[", position, "]");
  if (!j.is_object()) ParseFail(where, StrCat(what, " must be an object, got ", j.dump()));
  CheckKeys(j, {"id", "cf", "config", "dof"}, where, what);
  GraphNode node;
  node.id = ReadId(Member(j, "id", where, what), where, what + " id");
  const std::string named = StrCat("node ", node.id);
  const json& cf = Member(j, "cf", where, named);
  if (!cf.is_array()) ParseFail(where, StrCat(named, " cf must be an array, got ", cf.dump()));
  for (size_t i = 0; i < cf.size(); ++i) {
    node.cf.pcs.push_back(ReadPc(cf[i], where, StrCat(named, " cf[", i, "]")));
  }
  const size_t listed = node.cf.pcs.size();
  node.cf.Canonicalize();
  if (node.cf.pcs.size() != listed) {
    GraphFail(where, StrCat(named, ": its cf names the same pair of elements twice"));
  }
  // "dof" is informative only: checked for type, ignored.
  if (j.contains("dof") && !j.at("dof").is_number_integer()) {
    ParseFail(where, StrCat(named, " dof must be an integer, got ", j.at("dof").dump()));
  }
  const json& config = Member(j, "config", where, named);
  if (config.is_object()) {
    CheckKeys(config, {"position", "quaternion_wxyz"}, where, named + " config");
  }
  const std::string config_where = StrCat(where, ": ", named, " config");
  try {
    node.X_BA = PoseFromJson(config, config_where);
  } catch (const Error& e) {
    // A pose of the wrong shape is not a graph document; a non-unit quaternion or a
    // non-finite value is an inconsistent one.
    throw Error(
        e.code() == ErrorCode::kParseError ? ErrorCode::kParseError : ErrorCode::kInvalidGraph,
        e.what());
  }
  const json& q = config.at("quaternion_wxyz");
  for (int i = 0; i < 4; ++i) node.quaternion_wxyz_read[i] = q[i].get<double>();
  return node;
}

GraphArc ReadArc(const json& j, std::string_view where, size_t position) {
  const std::string what = StrCat("arcs[", position, "]");
  if (!j.is_object()) ParseFail(where, StrCat(what, " must be an object, got ", j.dump()));
  CheckKeys(j, {"from", "to"}, where, what);
  GraphArc arc;
  arc.from = ReadId(Member(j, "from", where, what), where, what + " from");
  arc.to = ReadId(Member(j, "to", where, what), where, what + " to");
  return arc;
}

// Ids unique, arcs between existing nodes, no self-arc, no repeated arc. Works on any order.
void CheckStructure(const ContactStateGraph& graph, std::string_view where) {
  std::map<int, size_t> first_of_id;
  for (size_t i = 0; i < graph.nodes.size(); ++i) {
    const int id = graph.nodes[i].id;
    if (id < 0) GraphFail(where, StrCat("node id ", id, " is negative"));
    const auto [it, inserted] = first_of_id.emplace(id, i);
    if (!inserted) {
      GraphFail(where, StrCat("node id ", id, " appears twice (nodes[", it->second, "] and nodes[",
                              i, "])"));
    }
  }
  std::set<std::pair<int, int>> seen;
  for (const GraphArc& arc : graph.arcs) {
    const std::string name = StrCat("arc ", arc.from, " -> ", arc.to);
    if (!first_of_id.count(arc.from)) GraphFail(where, StrCat(name, ": no node has id ", arc.from));
    if (!first_of_id.count(arc.to)) GraphFail(where, StrCat(name, ": no node has id ", arc.to));
    if (arc.from == arc.to) GraphFail(where, StrCat(name, " joins a node to itself"));
    if (!seen.emplace(arc.from, arc.to).second) GraphFail(where, StrCat(name, " appears twice"));
  }
}

// The quaternion to write for a node: the one read, while it still gives X_BA's rotation.
Eigen::Vector4d QuaternionToWrite(const GraphNode& node) {
  const auto& r = node.quaternion_wxyz_read;
  if (r[0] != 0.0 || r[1] != 0.0 || r[2] != 0.0 || r[3] != 0.0) {
    const Eigen::Vector4d q(r[0], r[1], r[2], r[3]);
    const double norm = q.norm();
    if (std::isfinite(norm) && std::abs(norm - 1.0) <= kQuaternionNormTolerance) {
      const Eigen::Matrix3d R =
          Eigen::Quaterniond(r[0], r[1], r[2], r[3]).normalized().toRotationMatrix();
      if (R == node.X_BA.linear()) return q;
    }
  }
  const Eigen::Quaterniond q(node.X_BA.linear());
  return {q.w(), q.x(), q.y(), q.z()};
}

std::string ElementCounts(const geometry::Polyhedron& poly) {
  return StrCat(poly.faces().size(), " faces, ", poly.edges().size(), " edges, ",
                poly.vertices().size(), " vertices");
}

bool ElementExists(const geometry::Polyhedron& poly, contact::ElementRef e) {
  const size_t n = e.kind == contact::ElementKind::kFace   ? poly.faces().size()
                   : e.kind == contact::ElementKind::kEdge ? poly.edges().size()
                                                           : poly.vertices().size();
  return e.index >= 0 && static_cast<size_t>(e.index) < n;
}

}  // namespace

// ---- ContactStateGraph ----

void ContactStateGraph::Canonicalize() {
  for (GraphNode& node : nodes) node.cf.Canonicalize();
  std::stable_sort(nodes.begin(), nodes.end(),
                   [](const GraphNode& x, const GraphNode& y) { return x.id < y.id; });
  std::sort(arcs.begin(), arcs.end(), ByArcOrder);
  arcs.erase(std::unique(arcs.begin(), arcs.end()), arcs.end());
}

int ContactStateGraph::IndexOfId(int id) const {
  for (size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

int ContactStateGraph::IndexOfCf(const contact::ContactFormation& cf) const {
  for (size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].cf == cf) return static_cast<int>(i);
  }
  return -1;
}

std::optional<int> ContactStateGraph::FreeNodeId() const {
  for (const GraphNode& node : nodes) {
    if (node.cf.empty()) return node.id;
  }
  return std::nullopt;
}

std::vector<int> ContactStateGraph::ArcsOf(int id) const {
  std::vector<int> out;
  for (size_t i = 0; i < arcs.size(); ++i) {
    if (arcs[i].from == id || arcs[i].to == id) out.push_back(static_cast<int>(i));
  }
  return out;
}

// ---- Degrees of freedom ----

int DegreesOfFreedom(const contact::ContactGeometry& a, const contact::ContactGeometry& b,
                     const Pose& X_BA, double tolerance) {
  contact::ContactOptions options;
  options.tolerance = tolerance;
  options.compute_distance = false;
  const contact::ContactResult r = contact::DetectContacts(a, b, X_BA, Pose::Identity(), options);
  const int n = static_cast<int>(r.ecs.size());
  if (n == 0) return 6;
  // Moments about the ECs' centroid, divided by their spread, so that the force and moment
  // rows have the same scale (neither changes the rank).
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& ec : r.ecs) centroid += ec.point_W();
  centroid /= n;
  double spread = 0.0;
  for (const auto& ec : r.ecs) spread = std::max(spread, (ec.point_W() - centroid).norm());
  if (!(spread > 0.0)) spread = 1.0;
  Eigen::MatrixXd W(6, n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d& nhat = r.ecs[i].nhat_BA_W;
    const Eigen::Vector3d p = (r.ecs[i].point_W() - centroid) / spread;
    W.col(i).head<3>() = nhat;
    W.col(i).tail<3>() = p.cross(nhat);
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(W);
  const Eigen::VectorXd& s = svd.singularValues();
  int rank = 0;
  for (Eigen::Index i = 0; i < s.size(); ++i) rank += s[i] > kRankThreshold * s[0] ? 1 : 0;
  return 6 - rank;
}

int NominalDegreesOfFreedom(const contact::ContactFormation& cf) {
  int constraints = 0;
  for (const auto& pc : cf.pcs) constraints += contact::PcConstraints(pc.type);
  return std::max(0, 6 - constraints);
}

// ---- The file form ----

json GraphToJson(const ContactStateGraph& graph) {
  std::vector<const GraphNode*> nodes;
  for (const GraphNode& node : graph.nodes) nodes.push_back(&node);
  std::stable_sort(nodes.begin(), nodes.end(),
                   [](const GraphNode* x, const GraphNode* y) { return x->id < y->id; });
  std::vector<GraphArc> arcs = graph.arcs;
  std::sort(arcs.begin(), arcs.end(), ByArcOrder);

  json doc;
  doc["format"] = kFormat;
  json& out_nodes = doc["nodes"] = json::array();
  for (const GraphNode* node : nodes) {
    contact::ContactFormation cf = node->cf;
    cf.Canonicalize();
    const Eigen::Vector3d p = node->X_BA.translation();
    const Eigen::Vector4d q = QuaternionToWrite(*node);
    out_nodes.push_back(
        {{"id", node->id},
         {"cf", contact::ContactFormationToJson(cf)},
         {"config",
          {{"position", {p.x(), p.y(), p.z()}}, {"quaternion_wxyz", {q[0], q[1], q[2], q[3]}}}}});
  }
  json& out_arcs = doc["arcs"] = json::array();
  for (const GraphArc& arc : arcs) out_arcs.push_back({{"from", arc.from}, {"to", arc.to}});
  return doc;
}

ContactStateGraph GraphFromJson(const json& doc, std::string_view where_in) {
  const std::string where = where_in.empty() ? std::string("graph") : std::string(where_in);
  if (!doc.is_object()) {
    ParseFail(where, StrCat("a graph document is a JSON object, got ", JsonTypeName(doc)));
  }
  CheckKeys(doc, {"format", "nodes", "arcs", "description"}, where, "the graph document");
  const json& format = Member(doc, "format", where, "the graph document");
  if (!format.is_string() || format.get<std::string>() != kFormat) {
    ParseFail(where, StrCat("'format' is ", format.dump(), "; expected \"", kFormat, "\""));
  }
  if (doc.contains("description") && !doc.at("description").is_string()) {
    ParseFail(where, StrCat("'description' must be a string, got ", doc.at("description").dump()));
  }
  const json& nodes = Member(doc, "nodes", where, "the graph document");
  const json& arcs = Member(doc, "arcs", where, "the graph document");
  if (!nodes.is_array()) ParseFail(where, StrCat("'nodes' must be an array, got ", nodes.dump()));
  if (!arcs.is_array()) ParseFail(where, StrCat("'arcs' must be an array, got ", arcs.dump()));

  ContactStateGraph graph;
  for (size_t i = 0; i < nodes.size(); ++i) graph.nodes.push_back(ReadNode(nodes[i], where, i));
  for (size_t i = 0; i < arcs.size(); ++i) graph.arcs.push_back(ReadArc(arcs[i], where, i));
  CheckStructure(graph, where);
  graph.Canonicalize();
  return graph;
}

ContactStateGraph LoadGraphFile(const std::filesystem::path& path, std::uintmax_t max_bytes) {
  const std::string name = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw Error(ErrorCode::kFileNotFound, StrCat(name, ": no such file"));
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw Error(ErrorCode::kFileNotFound, StrCat(name, ": is a directory, not a graph file"));
  }
  const std::string text = ReadFileWithLimit(path, "graph file", max_bytes);
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    // nlohmann's message without its "[json.exception.parse_error.N] " tag.
    std::string why = e.what();
    if (const size_t close = why.find("] "); why.rfind("[json.", 0) == 0 && close != why.npos) {
      why = why.substr(close + 2);
    }
    throw Error(ErrorCode::kParseError, StrCat(name, ": not valid JSON: ", why));
  }
  return GraphFromJson(doc, name);
}

void SaveGraphFile(const std::filesystem::path& path, const ContactStateGraph& graph) {
  CheckStructure(graph, path.string());
  io::WriteFileAtomically(path, GraphToJson(graph).dump(2) + "\n");
}

// ---- Validation against the parts ----

GraphValidationReport ValidateGraph(const ContactStateGraph& graph,
                                    const contact::ContactGeometry& a,
                                    const contact::ContactGeometry& b,
                                    const GraphValidationOptions& options) {
  CheckStructure(graph, "");
  GraphValidationReport report;
  contact::ContactOptions contact_options;
  contact_options.tolerance =
      options.tolerance > 0.0 ? options.tolerance : contact::DefaultTolerance(a, b);
  contact_options.compute_distance = false;
  contact::ContactWorkspace workspace;
  contact::ContactResult result;

  // Nodes in id order, so that the first problem reported does not depend on the input order.
  std::vector<const GraphNode*> nodes;
  for (const GraphNode& node : graph.nodes) nodes.push_back(&node);
  std::stable_sort(nodes.begin(), nodes.end(),
                   [](const GraphNode* x, const GraphNode* y) { return x->id < y->id; });
  std::map<int, const GraphNode*> by_id;

  for (const GraphNode* node : nodes) {
    by_id[node->id] = node;
    contact::ContactFormation cf = node->cf;
    cf.Canonicalize();
    // Every element it names exists in its part.
    for (const auto& pc : cf.pcs) {
      if (!ElementExists(a.poly(), pc.a)) {
        GraphFail("", StrCat("node ", node->id, ": element ", pc.a.Name(), " of ", cf.ToString(),
                             " does not exist in A (", ElementCounts(a.poly()), ")"));
      }
      if (!ElementExists(b.poly(), pc.b)) {
        GraphFail("", StrCat("node ", node->id, ": element ", pc.b.Name(), " of ", cf.ToString(),
                             " does not exist in B (", ElementCounts(b.poly()), ")"));
      }
    }
    // Its configuration gives exactly its CF, without penetration.
    contact::DetectContacts(a, b, node->X_BA, Pose::Identity(), contact_options, workspace, result);
    if (result.penetrating) {
      GraphFail("", StrCat("node ", node->id, ": its configuration penetrates B by ", result.depth,
                           " m (", result.closest_a.Name(), " of A in ", result.closest_b.Name(),
                           " of B; tolerance ", result.tolerance, " m)"));
    }
    if (result.cf != cf) {
      GraphFail("", StrCat("node ", node->id, ": its configuration gives ", result.cf.ToString(),
                           " but the node says ", cf.ToString(), " (tolerance ", result.tolerance,
                           " m)"));
    }
    const int first = graph.IndexOfCf(node->cf);
    if (first >= 0 && graph.nodes[first].id != node->id) {
      report.duplicate_cfs.emplace_back(graph.nodes[first].id, node->id);
    }
  }
  std::sort(report.duplicate_cfs.begin(), report.duplicate_cfs.end());
  for (const auto& [first, duplicate] : report.duplicate_cfs) {
    report.warnings.push_back(StrCat("node ", duplicate, " has the same CF as node ", first, ": ",
                                     by_id[first]->cf.ToString()));
  }

  // Every arc goes from a CF to a less constrained neighbour of it.
  std::vector<GraphArc> arcs = graph.arcs;
  std::sort(arcs.begin(), arcs.end(), ByArcOrder);
  for (const GraphArc& arc : arcs) {
    const GraphNode& from = *by_id.at(arc.from);
    const GraphNode& to = *by_id.at(arc.to);
    const std::string why = contact::WhyNotLessConstrainedNeighbour(a, b, from.cf, to.cf);
    if (why.empty()) continue;
    const std::string name = StrCat("arc ", arc.from, " -> ", arc.to);
    if (contact::IsLessConstrainedNeighbour(a, b, to.cf, from.cf)) {
      GraphFail("", StrCat(name, " is reversed: node ", arc.from, " ", from.cf.ToString(),
                           " is a less constrained neighbour of node ", arc.to, " ",
                           to.cf.ToString(), ", so the arc goes ", arc.to, " -> ", arc.from));
    }
    GraphFail("", StrCat(name, ": node ", arc.to, " ", to.cf.ToString(),
                         " is not a less constrained neighbour of node ", arc.from, " ",
                         from.cf.ToString(), ": ", why));
  }

  // Nodes no arc reaches, in a graph with more than one node.
  if (nodes.size() > 1) {
    std::set<int> joined;
    for (const GraphArc& arc : arcs) joined.insert(arc.from), joined.insert(arc.to);
    for (const GraphNode* node : nodes) {
      if (!joined.count(node->id)) {
        report.warnings.push_back(
            StrCat("node ", node->id, " ", node->cf.ToString(), " has no arcs"));
      }
    }
  }
  return report;
}

}  // namespace cfverify::graph
