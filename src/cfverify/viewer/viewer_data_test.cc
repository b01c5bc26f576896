#include "cfverify/viewer/viewer_data.h"

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "cfverify/common/error.h"
#include "cfverify/contact/contact_detector.h"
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

// ---- The plan ----

// A plan over the test scene (test data): a free segment of 900 rows from configuration 1 of
// node 0 to its configuration 0 (A on B's top all along: its contacts are not drawn), then A
// slid 4 cm along x on B's top (121 rows, compliant, labelled as arc 0 -> 1) and slid back at a
// time law that slows down (121 rows, compliant). Every frame of the compliant segments has A
// face-face on B (inverse kinematics of each row).
ViewerPlan TestPlan() {
  const testing::TestScene& t = Scene();
  ViewerPlan plan;
  const Eigen::VectorXd& q_a = t.states[0].configurations[1].q;
  const Eigen::VectorXd& q_b = t.node_q[0];
  ViewerPlan::Segment free;
  free.kind = ViewerSegmentKind::kFree;
  free.source = "approach";
  free.why = "test data";
  free.node = 0;
  free.first_frame = 0;
  free.last_frame = 899;
  free.t_start = 0.0;
  free.t_end = 2.0;
  for (int k = 0; k < 900; ++k) {
    const double s = k / 899.0;
    plan.frames.push_back({2.0 * s, (1.0 - s) * q_a + s * q_b, std::nullopt});
  }
  plan.segments.push_back(free);
  // The slide: 121 joint vectors from q_b, A k / 3000 m along x.
  robot::RobotWorkspace ws(t.robot);
  const Pose X_flat = robot::ForwardKinematics(t.robot, ws, q_b, t.scene.X_tip_A);
  std::vector<Eigen::VectorXd> slide = {q_b};
  for (int k = 1; k <= 120; ++k) {
    slide.push_back(testing::SolveFor(t, Pose(Eigen::Translation3d(k / 3000.0, 0.0, 0.0)) * X_flat,
                                      slide.back()));
  }
  ViewerPlan::Segment arc;
  arc.kind = ViewerSegmentKind::kCompliant;
  arc.source = "arc";
  arc.cf = t.graph.nodes[1].cf;
  arc.why = "makes " + arc.cf;
  arc.node = 1;
  arc.arc_from = 0;
  arc.arc_to = 1;
  arc.first_frame = 899;
  arc.last_frame = 1019;
  arc.t_start = 2.0;
  arc.t_end = 3.0;
  for (int k = 1; k <= 120; ++k) {
    plan.frames.push_back({2.0 + k / 120.0, slide[k], std::nullopt});
  }
  plan.segments.push_back(arc);
  ViewerPlan::Segment back = arc;
  back.source = "arc_reversed";
  back.cf = t.graph.nodes[0].cf;
  back.why = "makes " + back.cf;
  back.node = 0;
  back.first_frame = 1019;
  back.last_frame = 1139;
  back.t_start = 3.0;
  back.t_end = 3.5;
  for (int k = 1; k <= 120; ++k) {
    const double u = k / 120.0;
    plan.frames.push_back({3.0 + 0.5 * std::sqrt(u), slide[120 - k], std::nullopt});
  }
  plan.segments.push_back(back);
  plan.states = {0, 1, 0};
  plan.goal = 0;
  return plan;
}

json PlanData(const ViewerPlan& plan, const ViewerOptions& options = {}) {
  return BuildViewerData(Scene().scene, Scene().graph, Scene().states, Scene().motions, &plan,
                         options);
}

// The segment run from frame k to the next (the last frame: the last segment).
int SegmentOf(const json& segments, int k) {
  for (size_t s = 0; s < segments.size(); ++s) {
    if (k < segments[s]["last_frame"].get<int>()) return static_cast<int>(s);
  }
  return static_cast<int>(segments.size()) - 1;
}

TEST(ViewerPlanTest, NoPlanNoKey) {
  EXPECT_FALSE(Data().contains("plan"));
  const json data =
      BuildViewerData(Scene().scene, Scene().graph, Scene().states, Scene().motions, nullptr);
  EXPECT_EQ(data, Data());
}

// Within the budget every row is a frame, posed by forward kinematics, with its time, its row
// and its segment; segments name their rows and kept frames.
TEST(ViewerPlanTest, FramesArePosedByForwardKinematics) {
  const ViewerPlan input = TestPlan();
  const json plan = PlanData(input)["plan"];
  ASSERT_TRUE(plan.is_object());
  EXPECT_EQ(plan["num_rows"], 1140);
  EXPECT_DOUBLE_EQ(plan["duration"].get<double>(), 3.5);
  EXPECT_EQ(plan["states"], (json{0, 1, 0}));
  EXPECT_EQ(plan["goal"], 0);
  const json& frames = plan["frames"];
  ASSERT_EQ(frames.size(), 1140u);  // 1140 <= 1500: every row
  const robot::RobotModel& model = Scene().robot;
  robot::RobotWorkspace ws(model);
  for (int k = 0; k < 1140; k += 37) {
    const json& f = frames[k];
    EXPECT_EQ(f["row"], k);
    EXPECT_NEAR(f["t"].get<double>(), input.frames[k].t, 1e-9);
    const Eigen::VectorXd& q = input.frames[k].q;
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(f["q"][i].get<double>(), q[i], 1e-8);
    ExpectNearPose(PoseOf(f["bodies"]["A"]),
                   robot::ForwardKinematics(model, ws, q, Scene().scene.X_tip_A),
                   "frame " + std::to_string(k));
    ExpectNearPose(PoseOf(f["bodies"]["link_4"]),
                   robot::ComputeLinkPoses(model, ws, q)[model.FindLink("link_4")],
                   "frame " + std::to_string(k));
  }
  const json& segments = plan["segments"];
  ASSERT_EQ(segments.size(), 3u);
  EXPECT_EQ(segments[0]["kind"], "free");
  EXPECT_EQ(segments[0]["source"], "approach");
  EXPECT_EQ(segments[0]["cf"], "");
  EXPECT_TRUE(segments[0]["arc"].is_null());
  EXPECT_EQ(segments[1]["kind"], "compliant");
  EXPECT_EQ(segments[1]["arc"], (json{{"from", 0}, {"to", 1}}));
  EXPECT_EQ(segments[1]["why"], "makes " + Scene().graph.nodes[1].cf);
  EXPECT_EQ(segments[2]["source"], "arc_reversed");
  EXPECT_EQ(segments[2]["node"], 0);
  for (size_t s = 0; s < 3; ++s) {
    EXPECT_EQ(segments[s]["first_frame"], input.segments[s].first_frame);
    EXPECT_EQ(segments[s]["last_frame"], input.segments[s].last_frame);
    EXPECT_EQ(segments[s]["first_row"], input.segments[s].first_frame);
    EXPECT_EQ(segments[s]["last_row"], input.segments[s].last_frame);
    EXPECT_DOUBLE_EQ(segments[s]["t_start"].get<double>(), input.segments[s].t_start);
    EXPECT_DOUBLE_EQ(segments[s]["t_end"].get<double>(), input.segments[s].t_end);
  }
  // A frame's segment is the one run from it; a boundary frame starts the next segment.
  EXPECT_EQ(frames[0]["segment"], 0);
  EXPECT_EQ(frames[898]["segment"], 0);
  EXPECT_EQ(frames[899]["segment"], 1);
  EXPECT_EQ(frames[1019]["segment"], 2);
  EXPECT_EQ(frames[1139]["segment"], 2);
  // Deterministic.
  EXPECT_EQ(PlanData(input)["plan"], plan);
}

// Over the budget: every segment's first and last row, the rest evenly in time at one density.
TEST(ViewerPlanTest, FramesAreSubsampledWithinTheBudget) {
  const ViewerPlan input = TestPlan();
  ViewerOptions options;
  options.max_plan_frames = 200;
  const json plan = PlanData(input, options)["plan"];
  const json& frames = plan["frames"];
  const json& segments = plan["segments"];
  EXPECT_LE(frames.size(), 200u);
  EXPECT_GE(frames.size(), 195u);
  EXPECT_EQ(plan["num_rows"], 1140);
  EXPECT_EQ(frames.front()["row"], 0);
  EXPECT_EQ(frames.back()["row"], 1139);
  for (size_t k = 1; k < frames.size(); ++k) {
    EXPECT_LT(frames[k - 1]["row"].get<int>(), frames[k]["row"].get<int>());
    EXPECT_LE(frames[k - 1]["t"].get<double>(), frames[k]["t"].get<double>());
  }
  ASSERT_EQ(segments.size(), 3u);
  EXPECT_EQ(segments[0]["first_frame"], 0);
  EXPECT_EQ(segments.back()["last_frame"].get<size_t>(), frames.size() - 1);
  std::vector<double> density;
  for (size_t s = 0; s < 3; ++s) {
    const int first = segments[s]["first_frame"].get<int>();
    const int last = segments[s]["last_frame"].get<int>();
    // Segments meet at shared frames, at their first and last rows.
    if (s > 0) {
      EXPECT_EQ(first, segments[s - 1]["last_frame"].get<int>());
    }
    EXPECT_EQ(frames[first]["row"], input.segments[s].first_frame) << s;
    EXPECT_EQ(frames[last]["row"], input.segments[s].last_frame) << s;
    for (int k = first; k <= last; ++k) {
      EXPECT_EQ(frames[k]["segment"], SegmentOf(segments, k)) << k;
    }
    // Evenly in time: no gap longer than the segment's mean by more than the rows' spacing
    // allows, also where the rows' times are not even (the last segment's).
    const double duration = input.segments[s].t_end - input.segments[s].t_start;
    const double mean = duration / (last - first);
    double row_gap = 0.0;
    for (int r = input.segments[s].first_frame + 1; r <= input.segments[s].last_frame; ++r) {
      row_gap = std::max(row_gap, input.frames[r].t - input.frames[r - 1].t);
    }
    for (int k = first + 1; k <= last; ++k) {
      const double gap = frames[k]["t"].get<double>() - frames[k - 1]["t"].get<double>();
      EXPECT_LE(gap, mean + 2.0 * row_gap) << "segment " << s << " frame " << k;
    }
    density.push_back((last - first - 1) / duration);
  }
  // One density (frames per second) for every segment.
  EXPECT_NEAR(density[1], density[0], 2.5);
  EXPECT_NEAR(density[2], density[0], 2.5);
}

TEST(ViewerPlanTest, SubsampleKeepsShortSegmentsAndEveryEnd) {
  ViewerPlan plan;
  auto add = [&](int rows, double duration, bool quadratic) {
    ViewerPlan::Segment seg;
    const double t0 = plan.frames.empty() ? 0.0 : plan.frames.back().t;
    seg.first_frame = plan.frames.empty() ? 0 : static_cast<int>(plan.frames.size()) - 1;
    for (int i = plan.frames.empty() ? 0 : 1; i <= rows; ++i) {
      const double u = static_cast<double>(i) / rows;
      plan.frames.push_back({t0 + duration * (quadratic ? u * u : u), {}, std::nullopt});
    }
    seg.last_frame = static_cast<int>(plan.frames.size()) - 1;
    plan.segments.push_back(seg);
  };
  add(1000, 1.0, false);
  add(3, 5.0, false);  // long and few rows: all kept
  add(5000, 10.0, true);
  add(1, 0.0, false);  // no duration: its ends only
  add(2000, 4.0, false);
  const int n = static_cast<int>(plan.frames.size());
  const std::vector<int> kept = SubsamplePlanFrames(plan, 500);
  EXPECT_LE(kept.size(), 500u);
  EXPECT_GE(kept.size(), 490u);
  for (size_t i = 1; i < kept.size(); ++i) EXPECT_LT(kept[i - 1], kept[i]);
  const std::set<int> set(kept.begin(), kept.end());
  for (const ViewerPlan::Segment& seg : plan.segments) {
    EXPECT_TRUE(set.contains(seg.first_frame)) << seg.first_frame;
    EXPECT_TRUE(set.contains(seg.last_frame)) << seg.last_frame;
  }
  for (int k = plan.segments[1].first_frame; k <= plan.segments[1].last_frame; ++k) {
    EXPECT_TRUE(set.contains(k)) << k;
  }
  // The density: about (500 - 6 - 2) / 15 frames per second in the long segments.
  auto kept_in = [&](int s) {
    int count = 0;
    for (int k : kept) count += k > plan.segments[s].first_frame && k < plan.segments[s].last_frame;
    return count;
  };
  EXPECT_NEAR(kept_in(0) / 1.0, kept_in(2) / 10.0, 1.5);
  EXPECT_NEAR(kept_in(4) / 4.0, kept_in(2) / 10.0, 1.5);
  // The quadratic time law: kept frames evenly in time, not in rows.
  double max_gap = 0.0;
  int previous = plan.segments[2].first_frame;
  for (int k : kept) {
    if (k <= plan.segments[2].first_frame || k > plan.segments[2].last_frame) continue;
    max_gap = std::max(max_gap, plan.frames[k].t - plan.frames[previous].t);
    previous = k;
  }
  EXPECT_LT(max_gap, 1.5 * 10.0 / (kept_in(2) + 1));
  // Room for everything: every frame; no room: the ends only.
  EXPECT_EQ(SubsamplePlanFrames(plan, n).size(), static_cast<size_t>(n));
  const std::vector<int> ends = SubsamplePlanFrames(plan, 3);
  EXPECT_EQ(ends.size(), 6u);  // 5 segments: 6 distinct ends, over the budget
  EXPECT_EQ(ends.front(), 0);
  EXPECT_EQ(ends.back(), n - 1);
}

// Contacts are drawn on the frames of compliant segments only (computed at A's pose), never on
// a free segment's, though A rests on B there.
TEST(ViewerPlanTest, ContactsOnlyOnCompliantFrames) {
  ViewerPlan input = TestPlan();
  const json plan = PlanData(input)["plan"];
  const json& frames = plan["frames"];
  const testing::TestScene& t = Scene();
  robot::RobotWorkspace ws(t.robot);
  int compliant_with_contacts = 0;
  for (size_t k = 0; k < frames.size(); ++k) {
    const bool compliant = k >= 899;  // the boundary frame 899 ends the free segment
    const Pose X_base_A = robot::ForwardKinematics(t.robot, ws, input.frames[k].q, t.scene.X_tip_A);
    const size_t found =
        contact::DetectContacts(*t.contact_A, *t.contact_B, X_base_A, t.scene.X_base_B).ecs.size();
    if (compliant) {
      EXPECT_EQ(found, 4u) << k;  // face-face all along
      EXPECT_EQ(frames[k]["contacts"].size(), found) << k;
      compliant_with_contacts += found > 0;
    } else {
      EXPECT_TRUE(frames[k]["contacts"].empty()) << k;
    }
  }
  EXPECT_EQ(compliant_with_contacts, 241);
  // The free segment's ends hold A on B: the contacts are there, not drawn.
  const Pose X_0 = robot::ForwardKinematics(t.robot, ws, input.frames[0].q, t.scene.X_tip_A);
  EXPECT_EQ(contact::DetectContacts(*t.contact_A, *t.contact_B, X_0, t.scene.X_base_B).ecs.size(),
            4u);
  EXPECT_EQ(frames[899]["contacts"].size(), 4u);  // the boundary: the compliant segment's start
  // Contacts given are written as given, on any frame.
  input.frames[5].contacts =
      std::vector<ViewerContact>{{Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d::UnitX()}};
  input.frames[1000].contacts = std::vector<ViewerContact>{};
  const json given = PlanData(input)["plan"]["frames"];
  ASSERT_EQ(given[5]["contacts"].size(), 1u);
  EXPECT_EQ(given[5]["contacts"][0]["normal"], (json{1.0, 0.0, 0.0}));
  EXPECT_TRUE(given[1000]["contacts"].empty());
}

// The plan is written whole: the motions share what the size target leaves after it.
TEST(ViewerPlanTest, SizeTargetCutsTheMotionsNotThePlan) {
  ViewerOptions options;
  options.max_data_bytes = 1000;
  const json data = PlanData(TestPlan(), options);
  EXPECT_EQ(data["plan"]["frames"].size(), 1140u);
  for (const json& m : data["motions"]) EXPECT_EQ(m["frames"].size(), 2u);
}

TEST(ViewerPlanTest, RejectsBadPlans) {
  const ViewerPlan good = TestPlan();
  ASSERT_NO_THROW(PlanData(good));
  auto expect_error = [](const ViewerPlan& plan, const std::string& part) {
    try {
      PlanData(plan);
      ADD_FAILURE() << "no throw: " << part;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument) << e.what();
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  ViewerPlan p = good;
  p.frames.clear();
  expect_error(p, "no frames");
  p = good;
  p.segments.clear();
  expect_error(p, "no segments");
  p = good;
  p.segments[0].first_frame = 1;
  expect_error(p, "segment 0 runs from frame 1");
  p = good;
  p.segments[1].first_frame = 900;  // a gap after segment 0
  expect_error(p, "segment 1 runs from frame 900");
  p = good;
  p.segments[2].last_frame = 1138;  // the last frame in none
  expect_error(p, "segment 2 runs from frame 1019 to 1138");
  p = good;
  p.segments[2].last_frame = 1140;
  expect_error(p, "segment 2");
  p = good;
  p.segments[1].last_frame = 800;  // ends before it starts
  p.segments[2].first_frame = 800;
  expect_error(p, "segment 1");
  p = good;
  p.segments[1].t_end = std::nan("");
  expect_error(p, "segment 1 has times");
  p = good;
  p.frames[500].t = 0.1;
  expect_error(p, "frame 500 has time");
  p = good;
  p.frames[0].t = std::numeric_limits<double>::infinity();
  expect_error(p, "frame 0 has time");
  p = good;
  p.frames[7].q = Eigen::VectorXd::Zero(5);
  expect_error(p, "plan frame 7");
  p = good;
  p.frames[8].q.resize(0);
  expect_error(p, "plan frame 8");
  p = good;
  p.frames[9].q[2] = std::nan("");
  expect_error(p, "plan frame 9");
  p = good;
  p.states = {0, 9};
  expect_error(p, "the plan's states names no node 9");
  p = good;
  p.goal = 7;
  expect_error(p, "the plan's goal names no node 7");
  p = good;
  p.segments[1].node = 5;
  expect_error(p, "segment 1 names no node 5");
  p = good;
  p.segments[1].arc_to = -1;
  expect_error(p, "segment 1 arc names no node -1");
  p = good;
  p.goal = -1;  // none
  EXPECT_TRUE(PlanData(p)["plan"]["goal"].is_null());
}

TEST(ViewerPlanTest, ThePagePlaysThePlan) {
  const ViewerPlan plan = TestPlan();
  const std::string html = ViewerHtml(PlanData(plan));
  EXPECT_NE(html.find("id=\"plan-panel\""), std::string::npos);
  EXPECT_NE(html.find("\"plan\":{"), std::string::npos);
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
