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

// The configurations of the test scene (test_scene.h), as a verification with chained
// reachability gives them: each posed by forward kinematics, with its origin and reached flag.
TEST(ViewerDataTest, StatesListTheirConfigurations) {
  const json& states = Data()["states"];
  const robot::RobotModel& model = Scene().robot;
  robot::RobotWorkspace ws(model);
  const std::vector<std::string> origins[] = {
      {"own", "sample"}, {"own", "sample", "arc"}, {"own", "arc"}};
  const std::vector<bool> reached[] = {{true, false}, {true, false, true}, {false, true}};
  for (int id = 0; id < 3; ++id) {
    const json& list = states[std::to_string(id)]["configurations"];
    ASSERT_EQ(list.size(), origins[id].size()) << "node " << id;
    const ViewerState& input = Scene().states[id];
    for (size_t k = 0; k < list.size(); ++k) {
      const std::string what = "node " + std::to_string(id) + " configuration " + std::to_string(k);
      EXPECT_EQ(list[k]["origin"], origins[id][k]) << what;
      EXPECT_EQ(list[k]["reached"], reached[id][k]) << what;
      const Eigen::VectorXd& q = input.configurations[k].q;
      ASSERT_EQ(list[k]["q"].size(), 6u) << what;
      for (int i = 0; i < 6; ++i) EXPECT_NEAR(list[k]["q"][i].get<double>(), q[i], 1e-8) << what;
      ExpectNearPose(PoseOf(list[k]["bodies"]["A"]),
                     robot::ForwardKinematics(model, ws, q, Scene().scene.X_tip_A), what);
      const std::vector<Pose> X_base_link = robot::ComputeLinkPoses(model, ws, q);
      EXPECT_EQ(list[k]["bodies"].size(), 8u) << what;  // 7 links and A
      ExpectNearPose(PoseOf(list[k]["bodies"]["link_3"]), X_base_link[model.FindLink("link_3")],
                     what);
      // Every configuration keeps A on B's top in the state's CF: its contacts are computed.
      EXPECT_FALSE(list[k]["contacts"].empty()) << what;
    }
    // Configuration 0 is the state's chosen one.
    EXPECT_EQ(list[0]["q"], states[std::to_string(id)]["q"]);
    EXPECT_EQ(list[0]["bodies"], states[std::to_string(id)]["bodies"]);
  }
  EXPECT_EQ(states["0"]["configurations"][1]["sample"], 1);
  EXPECT_EQ(states["1"]["configurations"][1]["sample"], 2);
  EXPECT_EQ(states["1"]["configurations"][2]["arc"], (json{{"from", 0}, {"to", 1}}));
  EXPECT_EQ(states["2"]["configurations"][1]["arc"], (json{{"from", 1}, {"to", 2}}));
  EXPECT_FALSE(states["1"]["configurations"][0].contains("arc"));
  EXPECT_FALSE(states["1"]["configurations"][0].contains("sample"));
  EXPECT_TRUE(states["3"]["configurations"].empty());  // infeasible: none
  // Different configurations put A elsewhere.
  EXPECT_GT((PoseOf(states["1"]["configurations"][2]["bodies"]["A"]).translation() -
             PoseOf(states["1"]["configurations"][0]["bodies"]["A"]).translation())
                .norm(),
            0.03);
}

// Each feasible arc names the configurations its witness joins; its motion starts at the
// first and ends at the second.
TEST(ViewerDataTest, ArcsNameTheConfigurationsTheirWitnessJoins) {
  const json& arcs = Data()["graph"]["arcs"];
  ASSERT_EQ(arcs.size(), 3u);
  EXPECT_EQ(arcs[0]["start_configuration"], 0);
  EXPECT_EQ(arcs[0]["end_configuration"], 2);
  EXPECT_TRUE(arcs[1]["start_configuration"].is_null());  // infeasible
  EXPECT_TRUE(arcs[1]["end_configuration"].is_null());
  EXPECT_EQ(arcs[2]["start_configuration"], 0);
  EXPECT_EQ(arcs[2]["end_configuration"], 1);
  for (const json& arc : arcs) {
    if (arc["motion"].is_null()) continue;
    const json& frames = Data()["motions"][arc["motion"].get<int>()]["frames"];
    const json& start = Data()["states"][std::to_string(arc["from"].get<int>())]["configurations"]
                              [arc["start_configuration"].get<int>()];
    const json& end = Data()["states"][std::to_string(arc["to"].get<int>())]["configurations"]
                            [arc["end_configuration"].get<int>()];
    EXPECT_EQ(frames.front()["q"], start["q"]) << arc;
    EXPECT_EQ(frames.back()["q"], end["q"]) << arc;
  }
}

TEST(ViewerDataTest, RejectsConfigurationsTheStateLacks) {
  const ViewerScene& scene = Scene().scene;
  ViewerGraph graph;
  graph.nodes = {Node(0), Node(1)};
  std::vector<ViewerState> states = {State(0, Scene().node_q[0]), State(1, Scene().node_q[1])};
  states[0].configurations = {
      testing::Configuration(ViewerConfigOrigin::kOwn, Scene().node_q[0], true)};
  ViewerArc arc;
  arc.from = 0;
  arc.to = 1;
  arc.status = ViewerArcStatus::kFeasible;
  arc.start_configuration = 0;
  graph.arcs = {arc};
  EXPECT_NO_THROW(BuildViewerData(scene, graph, states, {}));
  graph.arcs[0].end_configuration = 0;  // node 1 lists none
  try {
    BuildViewerData(scene, graph, states, {});
    ADD_FAILURE() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    EXPECT_NE(std::string(e.what()).find("configuration 0 of node 1"), std::string::npos)
        << e.what();
  }
  graph.arcs[0].end_configuration.reset();
  graph.arcs[0].start_configuration = 1;  // node 0 lists one
  EXPECT_THROW(BuildViewerData(scene, graph, states, {}), Error);
  graph.arcs[0].start_configuration = 0;
  states[0].configurations.push_back(states[0].configurations[0]);
  states[0].configurations[1].q = Eigen::VectorXd::Zero(5);
  try {
    BuildViewerData(scene, graph, states, {});
    ADD_FAILURE() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("node 0 configuration 1"), std::string::npos) << e.what();
  }
  states[0].configurations[1].q.resize(0);
  EXPECT_THROW(BuildViewerData(scene, graph, states, {}), Error);
}

TEST(ViewerDataTest, FrameLimitSharesTheTotalBudget) {
  // Everything fits: the per-motion limit.
  EXPECT_EQ(MotionFrameLimit({400, 121}, 300, 20000), 300);
  EXPECT_EQ(MotionFrameLimit({}, 300, 10), 300);
  EXPECT_EQ(MotionFrameLimit({5000, 5000}, 300, 0), 300);  // no total limit
  // 250 + 100 + 50 = 400: short motions keep every frame, the long one the rest.
  EXPECT_EQ(MotionFrameLimit({1000, 100, 50}, 300, 400), 250);
  EXPECT_EQ(MotionFrameLimit({1000, 100, 50}, 300, 399), 249);
  // Ten motions of 500 frames in 1000 frames: 100 each.
  EXPECT_EQ(MotionFrameLimit(std::vector<int>(10, 500), 300, 1000), 100);
  // Too many motions: first and last frames only, over the budget.
  EXPECT_EQ(MotionFrameLimit(std::vector<int>(10, 500), 300, 15), 2);
  // The size of the generated graph of docs/viewer.md: 1372 witnesses of hundreds of steps.
  std::vector<int> witnesses;
  std::mt19937_64 rng(5);
  for (int i = 0; i < 1372; ++i) {
    witnesses.push_back(std::uniform_int_distribution<int>(40, 2000)(rng));
  }
  const int budget = 20000;
  const int limit = MotionFrameLimit(witnesses, 300, budget);
  long long total = 0, over = 0;
  for (int n : witnesses) total += std::min(n, limit);
  for (int n : witnesses) over += std::min(n, limit + 1);
  EXPECT_LE(total, budget);
  EXPECT_GT(over, budget);          // the largest limit that fits
  EXPECT_EQ(limit, budget / 1372);  // every witness is longer than the limit
}

TEST(ViewerDataTest, TotalFrameBudgetSubsamplesEveryMotion) {
  const testing::TestScene& t = Scene();
  std::vector<ViewerMotion> motions = t.motions;  // 121 and 400 frames
  ViewerOptions options;
  options.max_total_frames = 150;  // limit L: min(121, L) + min(400, L) <= 150: L = 75
  const json data = BuildViewerData(t.scene, t.graph, t.states, motions, options);
  ASSERT_EQ(data["motions"].size(), 2u);
  size_t total = 0;
  for (size_t m = 0; m < 2; ++m) {
    const json& frames = data["motions"][m]["frames"];
    EXPECT_EQ(frames.size(), 75u) << m;
    EXPECT_EQ(data["motions"][m]["num_steps"], motions[m].frames.size());
    EXPECT_EQ(frames.front()["step"], 0);
    EXPECT_EQ(frames.back()["step"], motions[m].frames.size() - 1);
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(frames.back()["q"][i].get<double>(), motions[m].frames.back().q[i], 1e-8);
    }
    total += frames.size();
  }
  EXPECT_LE(total, 150u);
  // Small graphs keep the per-motion limit: the default budget changes nothing here.
  EXPECT_EQ(Data()["motions"][0]["frames"].size(), 121u);
  EXPECT_EQ(Data()["motions"][1]["frames"].size(), 300u);
  // Both cut to the same limit.
  options.max_total_frames = 200;  // min(121, L) + min(400, L) <= 200: L = 100
  const json d2 = BuildViewerData(t.scene, t.graph, t.states, motions, options);
  EXPECT_EQ(d2["motions"][0]["frames"].size(), 100u);
  EXPECT_EQ(d2["motions"][1]["frames"].size(), 100u);
  // The short motion keeps all its frames, the long one the rest.
  options.max_total_frames = 350;  // 121 + L <= 350: L = 229
  const json d3 = BuildViewerData(t.scene, t.graph, t.states, motions, options);
  EXPECT_EQ(d3["motions"][0]["frames"].size(), 121u);
  EXPECT_EQ(d3["motions"][1]["frames"].size(), 229u);
}

// max_data_bytes: the motions get what the rest of the document leaves, at the size of their
// frames.
TEST(ViewerDataTest, DataSizeTargetBoundsTheMotions) {
  const testing::TestScene& t = Scene();
  ViewerOptions unlimited;
  unlimited.max_data_bytes = 0;
  const json full = BuildViewerData(t.scene, t.graph, t.states, t.motions, unlimited);
  EXPECT_EQ(full, Data());  // the default target does not cut the small test scene
  json without_motions = full;
  without_motions["motions"] = json::array();
  const long long fixed = static_cast<long long>(without_motions.dump().size());
  const long long motions_bytes = static_cast<long long>(full["motions"].dump().size());
  const long long frame_bytes = motions_bytes / 421;  // 121 + 300 frames
  ASSERT_GT(frame_bytes, 300);

  // Room for about 150 frames: 75 each, within a few frames (the frame size is estimated).
  ViewerOptions options;
  options.max_data_bytes = fixed + 150 * frame_bytes;
  const json cut = BuildViewerData(t.scene, t.graph, t.states, t.motions, options);
  const size_t kept_0 = cut["motions"][0]["frames"].size();
  const size_t kept_1 = cut["motions"][1]["frames"].size();
  EXPECT_EQ(kept_0, kept_1);  // the same limit; both are longer
  EXPECT_NEAR(static_cast<double>(kept_0 + kept_1), 150.0, 12.0);
  EXPECT_LT(static_cast<double>(cut.dump().size()), 1.05 * options.max_data_bytes);
  EXPECT_EQ(cut["motions"][1]["frames"].back()["step"], 399);
  EXPECT_EQ(cut["states"], full["states"]);  // states and configurations are never cut

  // An explicit frame budget below the size target's wins.
  options.max_total_frames = 40;
  const json fewer = BuildViewerData(t.scene, t.graph, t.states, t.motions, options);
  EXPECT_EQ(fewer["motions"][0]["frames"].size(), 20u);
  EXPECT_EQ(fewer["motions"][1]["frames"].size(), 20u);

  // No room at all: the first and last frame of each motion.
  options.max_total_frames = 0;
  options.max_data_bytes = fixed / 2;
  const json ends = BuildViewerData(t.scene, t.graph, t.states, t.motions, options);
  for (const json& m : ends["motions"]) {
    ASSERT_EQ(m["frames"].size(), 2u);
    EXPECT_EQ(m["frames"][0]["step"], 0);
    EXPECT_EQ(m["frames"][1]["step"], m["num_steps"].get<int>() - 1);
  }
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
