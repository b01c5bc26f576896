#include "cfverify/graph/graph_dot.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/io/atomic_file.h"

extern char** environ;

namespace cfverify::graph {
namespace {

namespace fs = std::filesystem;

// A DOT double-quoted string: backslashes and quotes escaped, newlines as DOT's centred-line
// escape "\n".
std::string Quoted(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c != '\r') {
      out += c;
    }
  }
  return out + "\"";
}

// An attribute name: bare when it is a DOT identifier, quoted otherwise.
std::string AttributeName(std::string_view name) {
  const bool identifier = !name.empty() && !std::isdigit(static_cast<unsigned char>(name[0])) &&
                          std::all_of(name.begin(), name.end(), [](char c) {
                            return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
                          });
  return identifier ? std::string(name) : Quoted(name);
}

// " [k1="v1", k2="v2"]" from the attributes, in key order; "" when there are none.
std::string AttributeList(const std::map<std::string, std::string>& attributes) {
  if (attributes.empty()) return "";
  std::string out = " [";
  bool first = true;
  for (const auto& [key, value] : attributes) {
    out += StrCat(first ? "" : ", ", AttributeName(key), "=", Quoted(value));
    first = false;
  }
  return out + "]";
}

// The label of a node: its id, then one PC per line (or "no contact"), then its note.
std::string NodeLabel(const GraphNode& node, const DotStyle& style) {
  std::string label = std::to_string(node.id);
  if (node.cf.empty()) label += "\nno contact";
  for (const auto& pc : node.cf.pcs) {
    label += StrCat("\n", contact::PcTypeName(pc.type), "(", pc.a.Name(), ",", pc.b.Name(), ")");
  }
  if (const auto it = style.node_notes.find(node.id); it != style.node_notes.end()) {
    label += "\n" + it->second;
  }
  return label;
}

// Removes a folder tree when it goes out of scope.
struct TempDir {
  fs::path path;
  ~TempDir() {
    std::error_code ec;
    if (!path.empty()) fs::remove_all(path, ec);
  }
};

std::string ReadWhole(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

std::string GraphToDot(const ContactStateGraph& graph, const DotStyle& style) {
  std::vector<const GraphNode*> nodes;
  for (const GraphNode& node : graph.nodes) nodes.push_back(&node);
  std::stable_sort(nodes.begin(), nodes.end(),
                   [](const GraphNode* x, const GraphNode* y) { return x->id < y->id; });
  std::vector<GraphArc> arcs = graph.arcs;
  std::sort(arcs.begin(), arcs.end(), [](const GraphArc& x, const GraphArc& y) {
    return x.from != y.from ? x.from < y.from : x.to < y.to;
  });

  // Ranks: the override, else the nominal DOF; lower ranks drawn higher.
  std::map<int, std::vector<int>> ranks;  // rank -> node ids
  for (const GraphNode* node : nodes) {
    const auto it = style.node_ranks.find(node->id);
    const int rank = it != style.node_ranks.end() ? it->second : NominalDegreesOfFreedom(node->cf);
    ranks[rank].push_back(node->id);
  }

  std::ostringstream out;
  out << "digraph contact_state_graph {\n";
  out << "  graph [rankdir=TB, nodesep=0.3, ranksep=0.6";
  if (!style.title.empty()) out << ", label=" << Quoted(style.title) << ", labelloc=t";
  out << "];\n";
  out << "  node [shape=box, fontname=\"Helvetica\", fontsize=10];\n";
  out << "  edge [arrowsize=0.7];\n";
  for (const GraphNode* node : nodes) {
    std::map<std::string, std::string> attributes = {{"label", NodeLabel(*node, style)}};
    if (const auto it = style.node_attributes.find(node->id); it != style.node_attributes.end()) {
      for (const auto& [key, value] : it->second) attributes[key] = value;
    }
    out << "  n" << node->id << AttributeList(attributes) << ";\n";
  }
  // One row per rank, held in order by a chain of invisible anchors (rank_0 -> rank_1 ...), so
  // that rows keep their order even where no arc joins them.
  int row = 0;
  for (const auto& [rank, ids] : ranks) {
    out << "  rank_" << row << " [style=invis, shape=point, width=0, height=0, label=\"\"];\n";
    out << "  {rank=same; rank_" << row << ";";
    for (const int id : ids) out << " n" << id << ";";
    out << "}  // rank " << rank << "\n";
    ++row;
  }
  for (int i = 0; i + 1 < row; ++i) {
    out << "  rank_" << i << " -> rank_" << i + 1 << " [style=invis];\n";
  }
  for (const GraphArc& arc : arcs) {
    std::map<std::string, std::string> attributes;
    if (const auto it = style.arc_attributes.find({arc.from, arc.to});
        it != style.arc_attributes.end()) {
      attributes = it->second;
    }
    out << "  n" << arc.from << " -> n" << arc.to << AttributeList(attributes) << ";\n";
  }
  out << "}\n";
  return out.str();
}

void RenderSvg(std::string_view dot_text, const fs::path& svg_path) {
  const std::string name = svg_path.string();
  // The DOT text, dot's output and its messages go through files in a private temp folder.
  TempDir tmp;
  {
    std::error_code ec;
    std::string tmpl = (fs::temp_directory_path(ec) / "cfverify-dot-XXXXXX").string();
    if (ec || ::mkdtemp(tmpl.data()) == nullptr) {
      throw Error(ErrorCode::kIoError,
                  StrCat(name, ": cannot create a temporary folder: ", std::strerror(errno)));
    }
    tmp.path = tmpl;
  }
  const fs::path in_path = tmp.path / "graph.dot";
  const fs::path out_path = tmp.path / "graph.svg";
  const fs::path err_path = tmp.path / "dot.err";
  io::WriteFileAtomically(in_path, dot_text);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, in_path.c_str(), O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0600);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0600);
  char arg0[] = "dot";
  char arg1[] = "-Tsvg";
  char* argv[] = {arg0, arg1, nullptr};
  pid_t pid = -1;
  const int spawned = posix_spawnp(&pid, "dot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    throw Error(ErrorCode::kIoError,
                StrCat(name, ": cannot run GraphViz's `dot` (", std::strerror(spawned),
                       "); install graphviz to draw graphs"));
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      throw Error(ErrorCode::kIoError,
                  StrCat(name, ": waiting for `dot` failed: ", std::strerror(errno)));
    }
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string err = ReadWhole(err_path);
    while (!err.empty() && std::isspace(static_cast<unsigned char>(err.back()))) err.pop_back();
    const std::string how = WIFEXITED(status) ? StrCat("exited with code ", WEXITSTATUS(status))
                                              : StrCat("was killed by signal ", WTERMSIG(status));
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
      throw Error(ErrorCode::kIoError,
                  StrCat(name, ": cannot run GraphViz's `dot` (", how,
                         "); install graphviz to draw graphs", err.empty() ? "" : ": ", err));
    }
    throw Error(ErrorCode::kIoError,
                StrCat(name, ": `dot -Tsvg` ", how, err.empty() ? "" : ": ", err));
  }
  io::WriteFileAtomically(svg_path, ReadWhole(out_path));
}

}  // namespace cfverify::graph
