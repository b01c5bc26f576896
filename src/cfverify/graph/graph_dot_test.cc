#include "cfverify/graph/graph_dot.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cfverify/common/error.h"
#include "cfverify/common/testing.h"

namespace cfverify::graph {
namespace {

namespace fs = std::filesystem;
using contact::ContactFormation;
using contact::ElementKind;
using contact::PcType;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

ContactFormation Cf(PcType type, ElementKind ka, int ia, ElementKind kb, int ib) {
  ContactFormation cf;
  cf.pcs.push_back({type, {ka, ia}, {kb, ib}});
  return cf;
}

// The cube's graph without geometry (drawing needs none): 0 face-face, 1 and 2 edge-face,
// 4 vertex-face, 6 free.
ContactStateGraph CubeGraph() {
  using K = ElementKind;
  ContactStateGraph g;
  g.nodes = {{0, Cf(PcType::kFaceFace, K::kFace, 2, K::kFace, 3)},
             {1, Cf(PcType::kEdgeFace, K::kEdge, 9, K::kFace, 3)},
             {2, Cf(PcType::kEdgeFace, K::kEdge, 4, K::kFace, 3)},
             {4, Cf(PcType::kVertexFace, K::kVertex, 6, K::kFace, 3)},
             {6, {}}};
  g.arcs = {{0, 1}, {0, 2}, {1, 4}, {0, 6}, {1, 6}, {2, 6}, {4, 6}};
  g.Canonicalize();
  return g;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The statement line of node `id`, or "".
std::string NodeLine(const std::string& dot, int id) {
  const std::regex re("^  n" + std::to_string(id) + " \\[.*");
  for (const std::string& line : Lines(dot)) {
    if (std::regex_match(line, re)) return line;
  }
  return "";
}

std::string ArcLine(const std::string& dot, int from, int to) {
  const std::regex re("^  n" + std::to_string(from) + " -> n" + std::to_string(to) + "( \\[.*|;)");
  for (const std::string& line : Lines(dot)) {
    if (std::regex_match(line, re)) return line;
  }
  return "";
}

int CountMatching(const std::string& dot, const std::string& pattern) {
  const std::regex re(pattern);
  int n = 0;
  for (const std::string& line : Lines(dot)) n += std::regex_match(line, re) ? 1 : 0;
  return n;
}

// The node ids of each {rank=same; ...} row, top first.
std::vector<std::vector<int>> RankRows(const std::string& dot) {
  std::vector<std::vector<int>> rows;
  const std::regex node_re(" n([0-9]+);");
  for (const std::string& line : Lines(dot)) {
    if (line.find("{rank=same;") == std::string::npos) continue;
    rows.emplace_back();
    for (auto it = std::sregex_iterator(line.begin(), line.end(), node_re);
         it != std::sregex_iterator(); ++it) {
      rows.back().push_back(std::stoi((*it)[1]));
    }
  }
  return rows;
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(GraphDot, OneStatementPerNodeAndPerArc) {
  const ContactStateGraph g = CubeGraph();
  const std::string dot = GraphToDot(g);
  EXPECT_THAT(dot, HasSubstr("digraph contact_state_graph {"));
  EXPECT_EQ(CountMatching(dot, "^  n[0-9]+ \\[.*"), 5);
  EXPECT_EQ(CountMatching(dot, "^  n[0-9]+ -> n[0-9]+.*"), 7);
  for (const GraphNode& node : g.nodes) EXPECT_NE(NodeLine(dot, node.id), "") << node.id;
  for (const GraphArc& arc : g.arcs) EXPECT_NE(ArcLine(dot, arc.from, arc.to), "");
  EXPECT_EQ(ArcLine(dot, 4, 1), "");
}

TEST(GraphDot, LabelsShowIdAndCf) {
  ContactStateGraph g = CubeGraph();
  g.nodes[1].cf.pcs.push_back(
      {PcType::kVertexFace, {ElementKind::kVertex, 0}, {ElementKind::kFace, 1}});
  g.nodes[1].cf.Canonicalize();
  const std::string dot = GraphToDot(g);
  EXPECT_THAT(NodeLine(dot, 0), HasSubstr(R"d(label="0\nface-face(f2,f3)")d"));
  EXPECT_THAT(NodeLine(dot, 1), HasSubstr(R"d(label="1\nvertex-face(v0,f1)\nedge-face(e9,f3)")d"));
  EXPECT_THAT(NodeLine(dot, 6), HasSubstr(R"(label="6\nno contact")"));
}

TEST(GraphDot, StylesAreApplied) {
  DotStyle style;
  style.title = "revised graph";
  style.node_attributes[4] = {{"color", "red"}, {"penwidth", "3"}};
  style.node_attributes[6] = {{"shape", "ellipse"}};
  style.arc_attributes[{1, 4}] = {{"style", "dashed"}, {"color", "gray50"}};
  style.node_notes[4] = "joint limit";
  const std::string dot = GraphToDot(CubeGraph(), style);
  EXPECT_THAT(dot, HasSubstr(R"(label="revised graph")"));
  EXPECT_THAT(NodeLine(dot, 4), AllOf(HasSubstr(R"(color="red")"), HasSubstr(R"(penwidth="3")"),
                                      HasSubstr(R"(\nvertex-face(v6,f3)\njoint limit")")));
  EXPECT_THAT(NodeLine(dot, 6), HasSubstr(R"(shape="ellipse")"));
  EXPECT_THAT(NodeLine(dot, 0), Not(HasSubstr("color")));
  EXPECT_THAT(ArcLine(dot, 1, 4),
              AllOf(HasSubstr(R"(style="dashed")"), HasSubstr(R"(color="gray50")")));
  EXPECT_EQ(ArcLine(dot, 0, 1), "  n0 -> n1;");
}

TEST(GraphDot, RanksOrderedByDegreesOfFreedom) {
  const std::string dot = GraphToDot(CubeGraph());
  // face-face (3 DOF) on top, then edge-face (4), vertex-face (5), free (6) at the bottom.
  EXPECT_EQ(RankRows(dot), (std::vector<std::vector<int>>{{0}, {1, 2}, {4}, {6}}));
  // The rows are chained in order by invisible anchors.
  EXPECT_THAT(dot, AllOf(HasSubstr("rank_0 -> rank_1 [style=invis]"),
                         HasSubstr("rank_2 -> rank_3 [style=invis]")));
  EXPECT_THAT(dot, Not(HasSubstr("rank_3 -> rank_4")));
}

TEST(GraphDot, RankOverrides) {
  DotStyle style;
  style.node_ranks = {{2, 0}, {0, 1}};  // node 2 above node 0; the others keep their DOF rank
  const std::string dot = GraphToDot(CubeGraph(), style);
  EXPECT_EQ(RankRows(dot), (std::vector<std::vector<int>>{{2}, {0}, {1}, {4}, {6}}));
}

TEST(GraphDot, EscapesQuotesAndBackslashes) {
  DotStyle style;
  style.title = R"(say "hi" \ bye)";
  style.node_notes[0] = "a \"quoted\"\nreason";
  style.node_attributes[0] = {{"tooltip", R"(C:\path)"}};
  style.arc_attributes[{0, 1}] = {{"weird key", "x"}};
  const std::string dot = GraphToDot(CubeGraph(), style);
  EXPECT_THAT(dot, HasSubstr(R"(label="say \"hi\" \\ bye")"));
  EXPECT_THAT(NodeLine(dot, 0),
              AllOf(HasSubstr(R"(\na \"quoted\"\nreason")"), HasSubstr(R"(tooltip="C:\\path")")));
  EXPECT_THAT(ArcLine(dot, 0, 1), HasSubstr(R"("weird key"="x")"));
}

TEST(GraphDot, DeterministicWhateverTheOrder) {
  ContactStateGraph shuffled = CubeGraph();
  std::reverse(shuffled.nodes.begin(), shuffled.nodes.end());
  std::reverse(shuffled.arcs.begin(), shuffled.arcs.end());
  EXPECT_EQ(GraphToDot(shuffled), GraphToDot(CubeGraph()));
}

TEST(GraphDot, RenderSvgWritesAnSvgFile) {
  const cfverify::testing::TempFolder tmp("cfverify-dot-test");
  DotStyle style;
  style.title = R"(quotes " and \ backslashes)";
  style.node_notes[0] = "note \"here\"";
  const fs::path svg = tmp.path() / "graph.svg";
  RenderSvg(GraphToDot(CubeGraph(), style), svg);
  const std::string text = ReadFile(svg);
  EXPECT_TRUE(text.rfind("<?xml", 0) == 0 || text.find("<svg") != std::string::npos)
      << text.substr(0, 200);
  EXPECT_THAT(text, AllOf(HasSubstr("<svg"), HasSubstr("face&#45;face(f2,f3)")));
  // Only the output in the folder: no temporaries left behind.
  int files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(tmp.path())) ++files;
  EXPECT_EQ(files, 1);
}

TEST(GraphDot, RenderSvgIntoAMissingFolderIsAnIoError) {
  const cfverify::testing::TempFolder tmp("cfverify-dot-test");
  EXPECT_CFV_ERROR(RenderSvg(GraphToDot(CubeGraph()), tmp.path() / "missing" / "g.svg"),
                   ErrorCode::kIoError, HasSubstr("g.svg"));
}

TEST(GraphDot, RenderSvgQuotesDotsErrors) {
  const cfverify::testing::TempFolder tmp("cfverify-dot-test");
  EXPECT_CFV_ERROR(RenderSvg("digraph { a -> }", tmp.path() / "g.svg"), ErrorCode::kIoError,
                   AllOf(HasSubstr("g.svg"), HasSubstr("dot -Tsvg"), HasSubstr("syntax error")));
  EXPECT_FALSE(fs::exists(tmp.path() / "g.svg"));
}

TEST(GraphDot, RenderSvgWithoutDotIsAnIoError) {
  const cfverify::testing::TempFolder tmp("cfverify-dot-test");
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  ::setenv("PATH", tmp.path().c_str(), 1);  // an empty folder: no `dot` on the path
  try {
    RenderSvg(GraphToDot(CubeGraph()), tmp.path() / "g.svg");
    ADD_FAILURE() << "expected an error without dot";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kIoError);
    EXPECT_THAT(std::string(e.what()), HasSubstr("install graphviz"));
  }
  ::setenv("PATH", saved.c_str(), 1);
  EXPECT_FALSE(fs::exists(tmp.path() / "g.svg"));
}

}  // namespace
}  // namespace cfverify::graph
