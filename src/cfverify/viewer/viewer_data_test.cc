#include "cfverify/viewer/viewer_data.h"

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "cfverify/common/error.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/viewer/test_scene.h"

namespace cfverify::viewer {
namespace {

using nlohmann::json;

const testing::TestScene& Scene() {
  static const auto t = testing::MakeTestScene();
  return *t;
}

const json& Data() {
  static const json data =
      BuildViewerData(Scene().scene, Scene().graph, Scene().states, Scene().motions);
  return data;
}

Pose PoseOf(const json& a) {
  EXPECT_EQ(a.size(), 7u);
  const Eigen::Quaterniond q(a[3].get<double>(), a[4].get<double>(), a[5].get<double>(),
                             a[6].get<double>());
  Pose X = Pose::Identity();
  X.linear() = q.normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
  return X;
}

ViewerNode Node(int id) {
  ViewerNode n;
  n.id = id;
  return n;
}

ViewerState State(int node, const Eigen::VectorXd& q) {
  ViewerState s;
  s.node = node;
  s.q = q;
  return s;
}

void ExpectNearPose(const Pose& X, const Pose& Y, const std::string& what) {
  EXPECT_LT((X.translation() - Y.translation()).norm(), 1e-6) << what;
  EXPECT_LT((X.linear() - Y.linear()).norm(), 1e-6) << what;
}

TEST(ViewerDataTest, OneBodyPerLinkWithGeometryPlusPartsAndObstacles) {
  const json& data = Data();
  EXPECT_EQ(data["format"], "cfverify.viewer/1");
  const robot::RobotModel& model = Scene().robot;
  std::set<std::string> links_with_geometry;
  for (const robot::LinkInfo& link : model.links()) {
    if (link.num_collision_shapes > 0) links_with_geometry.insert(link.name);
  }
  EXPECT_EQ(links_with_geometry.size(), 7u);  // Kuka 361: base_link, link_1 .. link_6
  std::set<std::string> link_bodies;
  std::map<std::string, std::string> kinds;
  for (const json& body : data["bodies"]) {
    kinds[body["name"]] = body["kind"];
    if (body["kind"] == "link") {
      link_bodies.insert(body["name"].get<std::string>());
      const int link = model.FindLink(body["name"].get<std::string>());
      ASSERT_GE(link, 0);
      EXPECT_EQ(static_cast<int>(body["shapes"].size()), model.links()[link].num_collision_shapes);
    }
    for (const json& shape : body["shapes"]) {
      const json& mesh = data["meshes"][shape["mesh"].get<std::string>()];
      ASSERT_TRUE(mesh.is_object()) << shape["mesh"];
      const size_t num_vertices = mesh["vertices"].size() / 3;
      EXPECT_EQ(mesh["vertices"].size() % 3, 0u);
      EXPECT_EQ(mesh["triangles"].size() % 3, 0u);
      EXPECT_GT(mesh["triangles"].size(), 0u);
      for (const json& i : mesh["triangles"]) EXPECT_LT(i.get<size_t>(), num_vertices);
    }
  }
  EXPECT_EQ(link_bodies, links_with_geometry);
  EXPECT_EQ(kinds["A"], "A");
  EXPECT_EQ(kinds["B"], "B");
  EXPECT_EQ(kinds["table"], "obstacle");
  EXPECT_EQ(kinds.size(), 10u);
}

TEST(ViewerDataTest, StatePosesAreForwardKinematics) {
  const json& data = Data();
  const robot::RobotModel& model = Scene().robot;
  robot::RobotWorkspace ws(model);
  for (const ViewerState& s : Scene().states) {
    const json& state = data["states"][std::to_string(s.node)];
    ASSERT_TRUE(state.is_object()) << s.node;
    if (s.q.size() == 0) {
      EXPECT_TRUE(state["q"].is_null());
      EXPECT_EQ(state["bodies"].size(), 1u);  // A alone
      ExpectNearPose(PoseOf(state["bodies"]["A"]), *s.X_base_A, "infeasible node's A");
      continue;
    }
    // A rides on the tip: X_base_A = FK(q) X_tip_A.
    ExpectNearPose(PoseOf(state["bodies"]["A"]),
                   robot::ForwardKinematics(model, ws, s.q, Scene().scene.X_tip_A),
                   "node " + std::to_string(s.node) + " A");
    const std::vector<Pose> X_base_link = robot::ComputeLinkPoses(model, ws, s.q);
    for (const auto& [name, pose] : state["bodies"].items()) {
      if (name == "A") continue;
      ExpectNearPose(PoseOf(pose), X_base_link[model.FindLink(name)], name);
    }
    // The last link with geometry (link_6) carries the flange 0.120 m along its z.
    ExpectNearPose(PoseOf(state["bodies"]["link_6"]) * Pose(Eigen::Translation3d(0, 0, 0.12)),
                   robot::ForwardKinematics(model, ws, s.q), "tip");
  }
}

TEST(ViewerDataTest, RandomJointVectorsGiveTheirForwardKinematics) {
  const robot::RobotModel& model = Scene().robot;
  robot::RobotWorkspace ws(model);
  std::mt19937_64 rng(3);
  std::vector<ViewerState> states;
  ViewerGraph graph;
  for (int id = 0; id < 5; ++id) {
    graph.nodes.push_back(Node(id));
    Eigen::VectorXd q(6);
    for (int i = 0; i < 6; ++i) {
      q[i] = std::uniform_real_distribution<double>(model.lower_limits()[i],
                                                    model.upper_limits()[i])(rng);
    }
    states.push_back(State(id, q));
    states.back().contacts.emplace();
  }
  const json data = BuildViewerData(Scene().scene, graph, states, {});
  for (const ViewerState& s : states) {
    const json& bodies = data["states"][std::to_string(s.node)]["bodies"];
    ExpectNearPose(PoseOf(bodies["A"]),
                   robot::ForwardKinematics(model, ws, s.q, Scene().scene.X_tip_A), "A");
    ExpectNearPose(PoseOf(bodies["link_6"]) * Pose(Eigen::Translation3d(0, 0, 0.12)),
                   robot::ForwardKinematics(model, ws, s.q), "tip");
    EXPECT_TRUE(data["states"][std::to_string(s.node)]["contacts"].empty());  // given: none
  }
}

TEST(ViewerDataTest, ContactsOfTheFaceFaceStateAreItsFourCorners) {
  const json& contacts = Data()["states"]["0"]["contacts"];
  ASSERT_EQ(contacts.size(), 4u);
  const double top = 0.8;  // B's top face
  for (const json& c : contacts) {
    EXPECT_NEAR(c["point"][2].get<double>(), top, 1e-4);
    EXPECT_NEAR(c["normal"][2].get<double>(), 1.0, 1e-6);  // from B up into A
  }
  EXPECT_EQ(Data()["graph"]["nodes"][0]["dof"], 3);
}

TEST(ViewerDataTest, SubsampleKeepsFirstAndLast) {
  for (auto [n, m] : {std::pair{400, 300}, std::pair{301, 300}, std::pair{1000, 2}, std::pair{7, 3},
                      std::pair{100000, 300}}) {
    const std::vector<int> kept = SubsampleFrames(n, m);
    ASSERT_EQ(static_cast<int>(kept.size()), m) << n << " " << m;
    EXPECT_EQ(kept.front(), 0);
    EXPECT_EQ(kept.back(), n - 1);
    for (size_t i = 1; i < kept.size(); ++i) EXPECT_LT(kept[i - 1], kept[i]);
  }
  EXPECT_EQ(SubsampleFrames(5, 300), (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(SubsampleFrames(1, 300), (std::vector<int>{0}));
  EXPECT_TRUE(SubsampleFrames(0, 300).empty());
}

TEST(ViewerDataTest, LongMotionsAreSubsampledKeepingTheEnds) {
  const json& motions = Data()["motions"];
  ASSERT_EQ(motions.size(), 2u);
  EXPECT_EQ(motions[0]["frames"].size(), 121u);  // short: every frame
  const json& long_motion = motions[1];
  const ViewerMotion& input = Scene().motions[1];
  EXPECT_EQ(long_motion["num_steps"], 400);
  ASSERT_EQ(long_motion["frames"].size(), 300u);
  EXPECT_EQ(long_motion["frames"].front()["step"], 0);
  EXPECT_EQ(long_motion["frames"].back()["step"], 399);
  const json& last_q = long_motion["frames"].back()["q"];
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(last_q[i].get<double>(), input.frames.back().q[i], 1e-8);
  }
  EXPECT_EQ(long_motion["frames"].back()["phase"], 3);
  EXPECT_EQ(long_motion["frames"].front()["phase"], 1);
}

TEST(ViewerDataTest, ArcsPointToTheirMotionByEnds) {
  const json& arcs = Data()["graph"]["arcs"];
  ASSERT_EQ(arcs.size(), 3u);
  EXPECT_EQ(arcs[0]["motion"], 0);
  EXPECT_TRUE(arcs[1]["motion"].is_null());
  EXPECT_EQ(arcs[1]["status"], "infeasible");
  EXPECT_EQ(arcs[2]["motion"], 1);
  EXPECT_EQ(Data()["graph"]["start"], 0);
}

TEST(ViewerDataTest, RejectsBadInput) {
  const ViewerScene& scene = Scene().scene;
  ViewerGraph graph;
  graph.nodes.push_back(Node(0));
  EXPECT_THROW(BuildViewerData(ViewerScene{}, graph, {}, {}), Error);
  try {
    BuildViewerData(scene, graph, {State(0, Eigen::VectorXd::Zero(5))}, {});
    ADD_FAILURE() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    EXPECT_NE(std::string(e.what()).find("node 0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(BuildViewerData(scene, graph, {State(9, Eigen::VectorXd::Zero(6))}, {}), Error);
  ViewerGraph bad_arc = graph;
  bad_arc.arcs.emplace_back();
  bad_arc.arcs.back().from = 0;
  bad_arc.arcs.back().to = 4;
  EXPECT_THROW(BuildViewerData(scene, bad_arc, {}, {}), Error);
  ViewerScene duplicate = scene;
  duplicate.obstacles.push_back(duplicate.obstacles.front());
  EXPECT_THROW(BuildViewerData(duplicate, graph, {}, {}), Error);
  ViewerMotion empty_q;
  empty_q.from = 0;
  empty_q.to = 0;
  empty_q.frames.emplace_back();
  EXPECT_THROW(BuildViewerData(scene, graph, {}, {empty_q}), Error);
}

// The page: template + data + script; nothing in the data closes its <script> element.
TEST(ViewerHtmlTest, InlinesEscapedDataAndTheScript) {
  json data = Data();
  data["title"] = "</script><script>alert(1)</script> <!-- x";
  const std::string html = ViewerHtml(data);
  size_t count = 0;
  for (size_t at = html.find("</script"); at != std::string::npos;
       at = html.find("</script", at + 1)) {
    ++count;
  }
  EXPECT_EQ(count, 2u);  // the data element and the script element
  EXPECT_EQ(html.find("<!-- x"), std::string::npos);
  const std::string open = "<script type=\"application/json\" id=\"cfverify-data\">";
  const size_t begin = html.find(open);
  ASSERT_NE(begin, std::string::npos);
  const size_t end = html.find("</script>", begin);
  EXPECT_EQ(json::parse(html.substr(begin + open.size(), end - begin - open.size())), data);
  EXPECT_NE(html.find("three.js"), std::string::npos);  // three's licence comment
  EXPECT_NE(html.find("cfverifyViewer"), std::string::npos);
  EXPECT_EQ(html.find("<!--CFVERIFY_"), std::string::npos);
  EXPECT_EQ(html.find(" src="), std::string::npos);  // no external script
  EXPECT_THROW(ViewerHtml(json{{"format", "cfverify.graph/1"}}), Error);
}

TEST(ViewerHtmlTest, WritesThePageFile) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("cfverify_viewer_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  WriteViewerHtml(dir / "viewer.html", Data());
  std::ifstream in(dir / "viewer.html");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), ViewerHtml(Data()));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace cfverify::viewer
