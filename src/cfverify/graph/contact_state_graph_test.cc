#include "cfverify/graph/contact_state_graph.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/testing.h"
#include "cfverify/contact/contact_json.h"
#include "cfverify/control/test_util.h"

namespace cfverify::graph {
namespace {

namespace fs = std::filesystem;
using contact::ContactFormation;
using contact::ContactGeometry;
using contact::ElementKind;
using contact::ElementRef;
using contact::PcType;
using contact::PrincipalContact;
using control::testing::At;
using control::testing::BoxPart;
using control::testing::EdgeBetween;
using control::testing::FaceWithNormal;
using control::testing::NearestVertex;
using control::testing::RotatedAbout;
using Eigen::Vector3d;
using nlohmann::json;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr double kDeg = M_PI / 180.0;

ContactFormation Cf(std::initializer_list<PrincipalContact> pcs) {
  ContactFormation cf;
  cf.pcs = pcs;
  cf.Canonicalize();
  return cf;
}

// A 10 cm cube A on a 1 m x 1 m x 0.1 m box B centred at the origin (top face at z = 0.05):
// resting flat, tipped by 5 degrees about a bottom edge, on one bottom vertex, and lifted free.
class CubeOnBox : public ::testing::Test {
 protected:
  std::shared_ptr<const ContactGeometry> a = BoxPart({0.1, 0.1, 0.1});
  std::shared_ptr<const ContactGeometry> b = BoxPart({1.0, 1.0, 0.1});
  const Pose flat = At({0, 0, 0.1});
  const Pose tipped = RotatedAbout(flat, {0.05, 0, 0.05}, Vector3d::UnitY(), 5 * kDeg);
  const Pose tipped_other = RotatedAbout(flat, {-0.05, 0, 0.05}, Vector3d::UnitY(), -5 * kDeg);
  const Pose on_vertex = RotatedAbout(flat, {0.05, 0.05, 0.05}, {1, -1, 0}, -10 * kDeg);
  const Pose lifted = At({0, 0, 0.3});

  const ElementRef a_bottom = FaceWithNormal(*a, flat, -Vector3d::UnitZ());
  const ElementRef b_top = FaceWithNormal(*b, Pose::Identity(), Vector3d::UnitZ());
  const ElementRef a_edge = EdgeBetween(*a, flat, -Vector3d::UnitZ(), Vector3d::UnitX());
  const ElementRef a_other_edge = EdgeBetween(*a, flat, -Vector3d::UnitZ(), -Vector3d::UnitX());
  const ElementRef a_vertex = NearestVertex(*a, flat, {0.05, 0.05, 0.05});

  ContactFormation FaceFace() const { return Cf({{PcType::kFaceFace, a_bottom, b_top}}); }
  ContactFormation EdgeFace() const { return Cf({{PcType::kEdgeFace, a_edge, b_top}}); }
  ContactFormation OtherEdgeFace() const { return Cf({{PcType::kEdgeFace, a_other_edge, b_top}}); }
  ContactFormation VertexFace() const { return Cf({{PcType::kVertexFace, a_vertex, b_top}}); }

  // Nodes 0 face-face, 1 edge-face, 2 vertex-face, 3 free; arcs downwards.
  ContactStateGraph Good() const {
    ContactStateGraph g;
    g.nodes = {{0, FaceFace(), flat},
               {1, EdgeFace(), tipped},
               {2, VertexFace(), on_vertex},
               {3, {}, lifted}};
    g.arcs = {{0, 1}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
    g.Canonicalize();
    return g;
  }

  GraphValidationReport Validate(const ContactStateGraph& g) const {
    return ValidateGraph(g, *a, *b);
  }
};

fs::path GraphData(const std::string& name) {
  return control::testing::DataDir() / "graphs" / "test" / name;
}

// ---- The parts' geometry as the tests assume it ----

TEST_F(CubeOnBox, DetectionGivesTheHandBuiltCfs) {
  EXPECT_EQ(contact::DetectContacts(*a, *b, flat, Pose::Identity()).cf, FaceFace());
  EXPECT_EQ(contact::DetectContacts(*a, *b, tipped, Pose::Identity()).cf, EdgeFace());
  EXPECT_EQ(contact::DetectContacts(*a, *b, on_vertex, Pose::Identity()).cf, VertexFace());
  EXPECT_TRUE(contact::DetectContacts(*a, *b, lifted, Pose::Identity()).cf.empty());
}

// ---- Degrees of freedom ----

TEST_F(CubeOnBox, DegreesOfFreedomFromTheEcWrenchSpace) {
  EXPECT_EQ(DegreesOfFreedom(*a, *b, flat, 0.0), 3);
  EXPECT_EQ(DegreesOfFreedom(*a, *b, tipped, 0.0), 4);
  EXPECT_EQ(DegreesOfFreedom(*a, *b, on_vertex, 0.0), 5);
  EXPECT_EQ(DegreesOfFreedom(*a, *b, lifted, 0.0), 6);
  // Half over B's edge: two vertex-face and two edge-edge ECs, still a plane contact.
  EXPECT_EQ(DegreesOfFreedom(*a, *b, At({0.5, 0, 0.1}), 0.0), 3);
}

TEST_F(CubeOnBox, DegreesOfFreedomInACorner) {
  // A in the corner of an L-shaped B (a block standing on a slab): two face-face PCs, whose
  // normals are orthogonal: only the translation along the corner line is left.
  const auto l_shape = control::testing::Part(control::testing::MakeBlockOnSlab(
      {-0.5, -0.5, -0.05}, {0.5, 0.5, 0.05}, {0.2, -0.3, 0.05}, {0.4, 0.3, 0.3}));
  const Pose in_corner = At({0.15, 0, 0.1});
  const auto r = contact::DetectContacts(*a, *l_shape, in_corner, Pose::Identity());
  ASSERT_EQ(r.cf.pcs.size(), 2u) << r.cf.ToString();
  EXPECT_EQ(DegreesOfFreedom(*a, *l_shape, in_corner, 0.0), 1);
  EXPECT_EQ(NominalDegreesOfFreedom(r.cf), 0);  // the estimate is a lower bound
}

TEST_F(CubeOnBox, NominalDegreesOfFreedomFromPcTypes) {
  EXPECT_EQ(NominalDegreesOfFreedom(FaceFace()), 3);
  EXPECT_EQ(NominalDegreesOfFreedom(EdgeFace()), 4);
  EXPECT_EQ(NominalDegreesOfFreedom(VertexFace()), 5);
  EXPECT_EQ(NominalDegreesOfFreedom({}), 6);
}

// ---- The graph's helpers ----

TEST_F(CubeOnBox, LookupsAndCanonicalOrder) {
  ContactStateGraph g;
  g.nodes = {{3, {}, lifted}, {1, EdgeFace(), tipped}, {0, FaceFace(), flat}};
  g.arcs = {{1, 3}, {0, 3}, {0, 1}, {0, 3}};
  g.Canonicalize();
  ASSERT_EQ(g.nodes.size(), 3u);
  EXPECT_EQ(g.nodes[0].id, 0);
  EXPECT_EQ(g.nodes[2].id, 3);
  EXPECT_EQ(g.arcs, (std::vector<GraphArc>{{0, 1}, {0, 3}, {1, 3}}));
  EXPECT_EQ(g.IndexOfId(1), 1);
  EXPECT_EQ(g.IndexOfId(7), -1);
  EXPECT_EQ(g.IndexOfCf(EdgeFace()), 1);
  EXPECT_EQ(g.IndexOfCf(VertexFace()), -1);
  EXPECT_EQ(g.FreeNodeId(), 3);
  EXPECT_EQ(g.ArcsOf(3), (std::vector<int>{1, 2}));
  g.nodes.pop_back();
  EXPECT_FALSE(g.FreeNodeId().has_value());
}

// ---- Validation against the parts ----

TEST_F(CubeOnBox, ValidatorAcceptsTheRightGraph) {
  const GraphValidationReport report = Validate(Good());
  EXPECT_TRUE(report.duplicate_cfs.empty());
  EXPECT_TRUE(report.warnings.empty()) << report.warnings.front();
}

TEST_F(CubeOnBox, WrongCfNamesTheNodeAndBothCfs) {
  ContactStateGraph g = Good();
  g.nodes[1].cf = FaceFace();  // the tipped configuration gives edge-face
  EXPECT_CFV_ERROR(Validate(g), ErrorCode::kInvalidGraph,
                   AllOf(HasSubstr("node 1:"), HasSubstr("gives " + EdgeFace().ToString()),
                         HasSubstr("node says " + FaceFace().ToString())));
}

TEST_F(CubeOnBox, ContactWhereTheNodeSaysFree) {
  ContactStateGraph g = Good();
  g.nodes[3].X_BA = flat;
  EXPECT_CFV_ERROR(
      Validate(g), ErrorCode::kInvalidGraph,
      AllOf(HasSubstr("node 3:"), HasSubstr(FaceFace().ToString()), HasSubstr("node says {}")));
}

TEST_F(CubeOnBox, PenetratingConfigurationIsRejected) {
  ContactStateGraph g = Good();
  g.nodes[0].X_BA = At({0, 0, 0.09});  // 1 cm into B
  EXPECT_CFV_ERROR(Validate(g), ErrorCode::kInvalidGraph,
                   AllOf(HasSubstr("node 0:"), HasSubstr("penetrates B by 0.0")));
}

TEST_F(CubeOnBox, DanglingArcIsRejected) {
  ContactStateGraph g = Good();
  g.arcs.push_back({2, 9});
  EXPECT_CFV_ERROR(Validate(g), ErrorCode::kInvalidGraph,
                   AllOf(HasSubstr("arc 2 -> 9"), HasSubstr("no node has id 9")));
}

TEST_F(CubeOnBox, ReversedArcIsNamedAsSuch) {
  ContactStateGraph g = Good();
  g.arcs = {{0, 1}, {2, 1}, {1, 3}, {2, 3}, {0, 3}};
  g.Canonicalize();
  EXPECT_CFV_ERROR(Validate(g), ErrorCode::kInvalidGraph,
                   AllOf(HasSubstr("arc 2 -> 1 is reversed"), HasSubstr(VertexFace().ToString()),
                         HasSubstr(EdgeFace().ToString())));
  ContactStateGraph from_free = Good();
  from_free.arcs.push_back({3, 0});
  EXPECT_CFV_ERROR(Validate(from_free), ErrorCode::kInvalidGraph,
                   HasSubstr("arc 3 -> 0 is reversed"));
}

TEST_F(CubeOnBox, ArcBetweenNonNeighboursIsRejected) {
  ContactStateGraph g = Good();
  g.nodes.push_back({4, OtherEdgeFace(), tipped_other});
  g.arcs.push_back({1, 4});  // tipped about one edge, then about the opposite one
  g.Canonicalize();
  EXPECT_CFV_ERROR(Validate(g), ErrorCode::kInvalidGraph,
                   AllOf(HasSubstr("arc 1 -> 4:"), HasSubstr("is not a less constrained neighbour"),
                         Not(HasSubstr("reversed"))));
}

TEST_F(CubeOnBox, UnknownElementIsRejected) {
  ContactStateGraph g = Good();
  g.nodes[0].cf = Cf({{PcType::kFaceFace, {ElementKind::kFace, 99}, b_top}});
  EXPECT_CFV_ERROR(Validate(g), ErrorCode::kInvalidGraph,
                   AllOf(HasSubstr("node 0:"), HasSubstr("f99"), HasSubstr("does not exist in A"),
                         HasSubstr("6 faces, 12 edges, 8 vertices")));
  g = Good();
  g.nodes[2].cf = Cf({{PcType::kVertexFace, a_vertex, {ElementKind::kFace, 6}}});
  EXPECT_CFV_ERROR(Validate(g), ErrorCode::kInvalidGraph,
                   AllOf(HasSubstr("node 2:"), HasSubstr("f6"), HasSubstr("does not exist in B")));
}

TEST_F(CubeOnBox, DuplicateCfIsReportedNotFatal) {
  ContactStateGraph g = Good();
  g.nodes.push_back({7, FaceFace(), At({0.2, 0.1, 0.1})});
  g.arcs.push_back({7, 3});
  g.Canonicalize();
  const GraphValidationReport report = Validate(g);
  EXPECT_EQ(report.duplicate_cfs, (std::vector<std::pair<int, int>>{{0, 7}}));
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_THAT(report.warnings[0], AllOf(HasSubstr("node 7"), HasSubstr("node 0")));
}

TEST_F(CubeOnBox, IsolatedNodeIsAWarning) {
  ContactStateGraph g = Good();
  g.arcs = {{0, 1}, {1, 3}, {0, 3}};
  const GraphValidationReport report = Validate(g);
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_THAT(report.warnings[0], HasSubstr("node 2"));
}

TEST_F(CubeOnBox, DuplicateIdsAndArcsAreErrors) {
  ContactStateGraph g = Good();
  g.nodes.push_back({1, EdgeFace(), tipped});
  EXPECT_CFV_ERROR(Validate(g), ErrorCode::kInvalidGraph, HasSubstr("node id 1 appears twice"));
  g = Good();
  g.arcs.push_back({0, 1});
  EXPECT_CFV_ERROR(Validate(g), ErrorCode::kInvalidGraph, HasSubstr("arc 0 -> 1 appears twice"));
  g = Good();
  g.arcs.push_back({2, 2});
  EXPECT_CFV_ERROR(Validate(g), ErrorCode::kInvalidGraph, HasSubstr("arc 2 -> 2 joins a node"));
}

TEST_F(CubeOnBox, ToleranceOptionIsUsed) {
  // 1 mm above B: apart at the default tolerance (17 um), face-face at 2 mm.
  ContactStateGraph g;
  g.nodes = {{0, FaceFace(), At({0, 0, 0.101})}};
  EXPECT_CFV_ERROR(Validate(g), ErrorCode::kInvalidGraph, HasSubstr("gives {}"));
  GraphValidationOptions options;
  options.tolerance = 0.002;
  EXPECT_NO_THROW(ValidateGraph(g, *a, *b, options));
}

// ---- JSON ----

TEST_F(CubeOnBox, JsonHasTheDocumentedShape) {
  const json doc = GraphToJson(Good());
  EXPECT_EQ(doc.at("format"), "cfverify.graph/1");
  ASSERT_EQ(doc.at("nodes").size(), 4u);
  const json& n0 = doc.at("nodes")[0];
  EXPECT_EQ(n0.at("id"), 0);
  EXPECT_EQ(n0.at("cf"), contact::ContactFormationToJson(FaceFace()));
  EXPECT_EQ(n0.at("cf")[0].at("type"), "face-face");
  EXPECT_EQ(n0.at("config"), PoseToJson(flat));
  EXPECT_EQ(doc.at("nodes")[3].at("cf"), json::array());
  EXPECT_EQ(doc.at("arcs")[0], (json{{"from", 0}, {"to", 1}}));
  EXPECT_EQ(doc.at("arcs").size(), 5u);
}

TEST_F(CubeOnBox, JsonIsInCanonicalOrderWhateverTheGraphOrder) {
  ContactStateGraph shuffled = Good();
  std::reverse(shuffled.nodes.begin(), shuffled.nodes.end());
  std::reverse(shuffled.arcs.begin(), shuffled.arcs.end());
  EXPECT_EQ(GraphToJson(shuffled).dump(), GraphToJson(Good()).dump());
}

TEST_F(CubeOnBox, JsonRoundTripsBitExactly) {
  const json doc = GraphToJson(Good());
  const ContactStateGraph back = GraphFromJson(doc, "test");
  EXPECT_EQ(GraphToJson(back).dump(2), doc.dump(2));
  for (size_t i = 0; i < back.nodes.size(); ++i) {
    EXPECT_EQ(back.nodes[i].cf, Good().nodes[i].cf);
    EXPECT_TRUE(back.nodes[i].X_BA.isApprox(Good().nodes[i].X_BA, 1e-15));
  }
}

TEST(GraphJson, RandomPosesRoundTripBitExactlyThroughText) {
  // Rotations whose quaternion -> matrix -> quaternion is not exact: the quaternion read is
  // kept and written again.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  ContactStateGraph g;
  for (int i = 0; i < 300; ++i) {
    GraphNode node;
    node.id = 2 * i + 1;
    node.X_BA = Pose::Identity();
    node.X_BA.linear() = Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng))
                             .normalized()
                             .toRotationMatrix();
    node.X_BA.translation() = Vector3d(normal(rng), normal(rng), normal(rng)) * 0.1;
    g.nodes.push_back(node);
  }
  const std::string text = GraphToJson(g).dump();
  const ContactStateGraph once = GraphFromJson(json::parse(text), "random");
  const std::string again = GraphToJson(once).dump();
  EXPECT_EQ(again, text);
  EXPECT_EQ(GraphToJson(GraphFromJson(json::parse(again), "random")).dump(), text);
  // A rotation changed after reading is written from the new rotation.
  ContactStateGraph moved = once;
  moved.nodes[0].X_BA.linear() = Eigen::Matrix3d::Identity();
  const ContactStateGraph moved_back = GraphFromJson(GraphToJson(moved), "moved");
  EXPECT_TRUE(moved_back.nodes[0].X_BA.linear().isIdentity(0.0));
}

TEST(GraphJson, HandWrittenDocumentIsCanonicalized) {
  const json doc = json::parse(R"({
    "format": "cfverify.graph/1",
    "description": "hand written",
    "nodes": [
      {"id": 5, "cf": [], "config": {"position": [0, 0, 1], "quaternion_wxyz": [1, 0, 0, 0]}},
      {"id": 2, "dof": 4,
       "cf": [{"type": "vertex-face", "a": "v3", "b": "f1"}, {"type": "edge-face", "a": "e2", "b": "f0"}],
       "config": {"position": [0, 0, 0.1], "quaternion_wxyz": [0, 1, 0, 0]}}],
    "arcs": [{"from": 2, "to": 5}]})");
  const ContactStateGraph g = GraphFromJson(doc, "hand.json");
  ASSERT_EQ(g.nodes.size(), 2u);
  EXPECT_EQ(g.nodes[0].id, 2);
  EXPECT_EQ(g.nodes[0].cf.ToString(), "{vertex-face(v3,f1) edge-face(e2,f0)}");
  EXPECT_EQ(g.FreeNodeId(), 5);
  EXPECT_TRUE(g.nodes[0].X_BA.linear().isApprox(
      Eigen::AngleAxisd(M_PI, Vector3d::UnitX()).toRotationMatrix(), 1e-15));
  // Written again: canonical, without the ignored fields, and then stable.
  const json written = GraphToJson(g);
  EXPECT_FALSE(written.contains("description"));
  EXPECT_FALSE(written.at("nodes")[0].contains("dof"));
  EXPECT_EQ(written.at("nodes")[0].at("config").at("quaternion_wxyz"), json::parse("[0, 1, 0, 0]"));
  EXPECT_EQ(GraphToJson(GraphFromJson(written, "again")).dump(), written.dump());
}

// The document of a valid two-node graph, to break one piece at a time.
json TwoNodeDoc() {
  return json::parse(R"({"format": "cfverify.graph/1",
    "nodes": [{"id": 0, "cf": [{"type": "face-face", "a": "f0", "b": "f5"}],
               "config": {"position": [0, 0, 0.1], "quaternion_wxyz": [1, 0, 0, 0]}},
              {"id": 1, "cf": [],
               "config": {"position": [0, 0, 0.3], "quaternion_wxyz": [1, 0, 0, 0]}}],
    "arcs": [{"from": 0, "to": 1}]})");
}

TEST(GraphJson, StructureErrorsAreParseErrors) {
  EXPECT_NO_THROW(GraphFromJson(TwoNodeDoc(), "g.json"));
  EXPECT_CFV_ERROR(GraphFromJson(json::array(), "g.json"), ErrorCode::kParseError,
                   AllOf(HasSubstr("g.json:"), HasSubstr("JSON object, got array")));
  json doc = TwoNodeDoc();
  doc["format"] = "cfverify.graph/2";
  EXPECT_CFV_ERROR(
      GraphFromJson(doc, "g.json"), ErrorCode::kParseError,
      AllOf(HasSubstr("\"cfverify.graph/2\""), HasSubstr("expected \"cfverify.graph/1\"")));
  doc = TwoNodeDoc();
  doc.erase("format");
  EXPECT_CFV_ERROR(GraphFromJson(doc, "g.json"), ErrorCode::kParseError, HasSubstr("no 'format'"));
  doc = TwoNodeDoc();
  doc.erase("arcs");
  EXPECT_CFV_ERROR(GraphFromJson(doc, "g.json"), ErrorCode::kParseError, HasSubstr("no 'arcs'"));
  doc = TwoNodeDoc();
  doc["colour"] = "red";
  EXPECT_CFV_ERROR(GraphFromJson(doc, "g.json"), ErrorCode::kParseError,
                   HasSubstr("unknown key 'colour'"));
  doc = TwoNodeDoc();
  doc["nodes"][1]["name"] = "free";
  EXPECT_CFV_ERROR(GraphFromJson(doc, "g.json"), ErrorCode::kParseError,
                   AllOf(HasSubstr("nodes[1]"), HasSubstr("unknown key 'name'")));
  doc = TwoNodeDoc();
  doc["nodes"][0]["cf"][0]["depth"] = 0;
  EXPECT_CFV_ERROR(GraphFromJson(doc, "g.json"), ErrorCode::kParseError,
                   AllOf(HasSubstr("node 0 cf[0]"), HasSubstr("unknown key 'depth'")));
  doc = TwoNodeDoc();
  doc["nodes"][0]["config"]["frame"] = "B";
  EXPECT_CFV_ERROR(GraphFromJson(doc, "g.json"), ErrorCode::kParseError,
                   AllOf(HasSubstr("node 0 config"), HasSubstr("unknown key 'frame'")));
  doc = TwoNodeDoc();
  doc["arcs"][0]["weight"] = 1;
  EXPECT_CFV_ERROR(GraphFromJson(doc, "g.json"), ErrorCode::kParseError,
                   AllOf(HasSubstr("arcs[0]"), HasSubstr("unknown key 'weight'")));
  doc = TwoNodeDoc();
  doc["nodes"][0]["id"] = 1.5;
  EXPECT_CFV_ERROR(GraphFromJson(doc, "g.json"), ErrorCode::kParseError,
                   HasSubstr("nodes[0] id must be an integer, got 1.5"));
  doc = TwoNodeDoc();
  doc["nodes"][0]["config"]["position"] = json::array({0, 0});
  EXPECT_CFV_ERROR(
      GraphFromJson(doc, "g.json"), ErrorCode::kParseError,
      AllOf(HasSubstr("node 0 config"), HasSubstr("'position' must be an array of 3")));
  doc = TwoNodeDoc();
  doc["nodes"][0]["cf"] = "face-face";
  EXPECT_CFV_ERROR(GraphFromJson(doc, "g.json"), ErrorCode::kParseError,
                   HasSubstr("node 0 cf must be an array"));
  doc = TwoNodeDoc();
  doc["description"] = 3;
  EXPECT_CFV_ERROR(GraphFromJson(doc, "g.json"), ErrorCode::kParseError,
                   HasSubstr("'description' must be a string"));
}

TEST(GraphJson, InconsistentContentIsAnInvalidGraph) {
  auto expect_invalid = [](const json& doc, const std::string& what) {
    EXPECT_CFV_ERROR(GraphFromJson(doc, "g.json"), ErrorCode::kInvalidGraph,
                     AllOf(HasSubstr("g.json: "), HasSubstr(what)));
  };
  json doc = TwoNodeDoc();
  doc["nodes"][1]["id"] = 0;
  expect_invalid(doc, "node id 0 appears twice (nodes[0] and nodes[1])");
  doc = TwoNodeDoc();
  doc["nodes"][1]["id"] = -4;
  expect_invalid(doc, "nodes[1] id must be an integer >= 0, got -4");
  doc = TwoNodeDoc();
  doc["arcs"].push_back({{"from", 0}, {"to", 8}});
  expect_invalid(doc, "arc 0 -> 8: no node has id 8");
  doc = TwoNodeDoc();
  doc["arcs"].push_back({{"from", 1}, {"to", 1}});
  expect_invalid(doc, "arc 1 -> 1 joins a node to itself");
  doc = TwoNodeDoc();
  doc["arcs"].push_back({{"from", 0}, {"to", 1}});
  expect_invalid(doc, "arc 0 -> 1 appears twice");
  doc = TwoNodeDoc();
  doc["nodes"][0]["cf"][0]["a"] = "face0";
  expect_invalid(doc, "node 0 cf[0] a (A's element): 'face0' is not an element name");
  doc = TwoNodeDoc();
  doc["nodes"][0]["cf"][0]["b"] = "f-1";
  expect_invalid(doc, "node 0 cf[0] b (B's element): 'f-1' is not an element name");
  doc = TwoNodeDoc();
  doc["nodes"][0]["cf"][0]["type"] = "face-fase";
  expect_invalid(doc, "'face-fase' is not a principal contact type");
  doc = TwoNodeDoc();
  doc["nodes"][0]["cf"][0]["a"] = "e3";
  expect_invalid(doc, "a face-face PC cannot join e3 of A and f5 of B");
  doc = TwoNodeDoc();
  doc["nodes"][0]["cf"].push_back(doc["nodes"][0]["cf"][0]);
  expect_invalid(doc, "node 0: its cf names the same pair of elements twice");
  doc = TwoNodeDoc();
  doc["nodes"][0]["config"]["quaternion_wxyz"] = json::array({2, 0, 0, 0});
  expect_invalid(doc, "node 0 config: quaternion_wxyz");
}

// ---- Files ----

TEST(GraphFile, LoadErrorsHaveTheirCodes) {
  EXPECT_CFV_ERROR(LoadGraphFile(GraphData("no_such_graph.json")), ErrorCode::kFileNotFound,
                   AllOf(HasSubstr("no_such_graph.json"), HasSubstr("no such file")));
  EXPECT_CFV_ERROR(LoadGraphFile(GraphData("")), ErrorCode::kFileNotFound,
                   HasSubstr("is a directory"));
  EXPECT_CFV_ERROR(LoadGraphFile(GraphData("malformed.json")), ErrorCode::kParseError,
                   AllOf(HasSubstr("malformed.json: not valid JSON"), HasSubstr("line")));
  EXPECT_CFV_ERROR(LoadGraphFile(GraphData("dangling_arc.json")), ErrorCode::kInvalidGraph,
                   AllOf(HasSubstr("dangling_arc.json"), HasSubstr("no node has id 9")));
  EXPECT_CFV_ERROR(LoadGraphFile(GraphData("duplicate_id.json")), ErrorCode::kInvalidGraph,
                   AllOf(HasSubstr("duplicate_id.json"), HasSubstr("node id 1 appears twice")));
  EXPECT_CFV_ERROR(LoadGraphFile(GraphData("bad_element_name.json")), ErrorCode::kInvalidGraph,
                   AllOf(HasSubstr("bad_element_name.json"), HasSubstr("'g1' is not an element")));
}

TEST_F(CubeOnBox, FixturesValidateAsTheirNamesSay) {
  // The fixtures are graphs of box:0.1,0.1,0.1 on box:1,1,0.1, as built by Good().
  const ContactStateGraph good = LoadGraphFile(GraphData("good.json"));
  EXPECT_EQ(GraphToJson(good), GraphToJson(Good()));
  EXPECT_TRUE(Validate(good).warnings.empty());
  EXPECT_CFV_ERROR(Validate(LoadGraphFile(GraphData("wrong_cf.json"))), ErrorCode::kInvalidGraph,
                   AllOf(HasSubstr("node 1:"), HasSubstr("gives " + EdgeFace().ToString())));
  EXPECT_CFV_ERROR(Validate(LoadGraphFile(GraphData("reversed_arc.json"))),
                   ErrorCode::kInvalidGraph, HasSubstr("arc 3 -> 0 is reversed"));
  EXPECT_CFV_ERROR(Validate(LoadGraphFile(GraphData("unknown_element.json"))),
                   ErrorCode::kInvalidGraph, HasSubstr("does not exist in A"));
  const GraphValidationReport dup = Validate(LoadGraphFile(GraphData("duplicate_cf.json")));
  EXPECT_EQ(dup.duplicate_cfs, (std::vector<std::pair<int, int>>{{0, 4}}));
}

TEST_F(CubeOnBox, SaveThenLoadGivesTheSameGraph) {
  const cfverify::testing::TempFolder tmp("cfverify-graph-test");
  const fs::path path = tmp.path() / "g.json";
  SaveGraphFile(path, Good());
  const ContactStateGraph back = LoadGraphFile(path);
  EXPECT_EQ(GraphToJson(back), GraphToJson(Good()));
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), GraphToJson(Good()).dump(2) + "\n");
  // Written again from what was read: the same bytes.
  SaveGraphFile(tmp.path() / "again.json", back);
  std::ifstream in2(tmp.path() / "again.json");
  std::ostringstream text2;
  text2 << in2.rdbuf();
  EXPECT_EQ(text2.str(), text.str());
  // Nothing but the two files.
  int files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(tmp.path())) ++files;
  EXPECT_EQ(files, 2);
}

TEST_F(CubeOnBox, SaveErrors) {
  const cfverify::testing::TempFolder tmp("cfverify-graph-test");
  EXPECT_CFV_ERROR(SaveGraphFile(tmp.path() / "missing" / "g.json", Good()), ErrorCode::kIoError,
                   HasSubstr("g.json"));
  ContactStateGraph bad = Good();
  bad.arcs.push_back({0, 42});
  EXPECT_CFV_ERROR(SaveGraphFile(tmp.path() / "bad.json", bad), ErrorCode::kInvalidGraph,
                   HasSubstr("arc 0 -> 42"));
  EXPECT_FALSE(fs::exists(tmp.path() / "bad.json"));
}

}  // namespace
}  // namespace cfverify::graph
