// Writes the browser test's pages into the given folder: viewer.html (and viewer.json, its data)
// of the test scene (test_scene.h: the Kuka 361, a cube on a box, a hand-made graph), and
// plan_viewer.html (and plan_viewer.json) of the same scene with a hand-made assembly plan.
//   cfverify_viewer_test_page OUTDIR

#include <cmath>
#include <exception>
#include <filesystem>
#include <functional>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include "cfverify/io/atomic_file.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/viewer/test_scene.h"
#include "cfverify/viewer/viewer_data.h"

namespace {

using namespace cfverify;

// A plan over the test scene (test data, not a planner's output), 8 s in five segments, each
// from rest to rest:
//   0 free (approach), 0 to 2 s: from A 25 cm above its face-face pose on B down to 3 cm above,
//     a joint-space line;
//   1 compliant (join, no CF), 2 to 3 s: straight down onto B's top;
//   2 compliant (join, keeps node 0's face-face CF), 3 to 6 s: A slid 4 cm along x on B's top,
//     so the middle of the plan (4 s) shows its four contacts;
//   3 compliant (arc 0 -> 1, makes node 1's edge-face CF), 6 to 7 s: a joint-space line to the
//     end of arc 0 -> 1's witness (configuration 2 of node 1);
//   4 free, 7 to 8 s: lifted 5 cm.
// The plan passes node 0, then node 1, its goal.
viewer::ViewerPlan MakeTestPlan(const viewer::testing::TestScene& t) {
  using viewer::ViewerPlan;
  using viewer::ViewerSegmentKind;
  robot::RobotWorkspace ws(t.robot);
  const Eigen::VectorXd& q0 = t.node_q[0];
  const Pose X_flat = robot::ForwardKinematics(t.robot, ws, q0, t.scene.X_tip_A);
  auto up = [](double dz, const Pose& X) { return Pose(Eigen::Translation3d(0, 0, dz)) * X; };
  auto along_x = [](double dx, const Pose& X) { return Pose(Eigen::Translation3d(dx, 0, 0)) * X; };
  const Eigen::VectorXd q_home = viewer::testing::SolveFor(t, up(0.25, X_flat), q0);
  const Eigen::VectorXd q_above = viewer::testing::SolveFor(t, up(0.03, X_flat), q0);
  const Eigen::VectorXd& q_tilted = t.states[1].configurations[2].q;  // the end of arc 0 -> 1
  const Pose X_tilted = robot::ForwardKinematics(t.robot, ws, q_tilted, t.scene.X_tip_A);
  const Eigen::VectorXd q_lifted = viewer::testing::SolveFor(t, up(0.05, X_tilted), q_tilted);
  const std::string cf_0 = t.graph.nodes[0].cf, cf_1 = t.graph.nodes[1].cf;

  ViewerPlan plan;
  double t_end = 0.0;
  // A segment of `rows` steps over `duration` s, at rest at both ends (the path parameter eased
  // by 1 - cos); q_at(s) gives the joint vector at s in [0, 1].
  auto add = [&](ViewerSegmentKind kind, std::string source, std::string cf, std::string why,
                 int node, int arc_from, int arc_to, int rows, double duration,
                 const std::function<Eigen::VectorXd(double)>& q_at) {
    ViewerPlan::Segment seg{
        kind,  std::move(source), std::move(cf), std::move(why), node, arc_from, arc_to, 0, 0,
        t_end, t_end + duration};
    seg.first_frame = plan.frames.empty() ? 0 : static_cast<int>(plan.frames.size()) - 1;
    for (int i = plan.frames.empty() ? 0 : 1; i <= rows; ++i) {
      const double u = static_cast<double>(i) / rows;
      const double s = 0.5 * (1.0 - std::cos(std::numbers::pi * u));
      plan.frames.push_back({t_end + duration * u, q_at(s), std::nullopt});
    }
    seg.last_frame = static_cast<int>(plan.frames.size()) - 1;
    t_end += duration;
    plan.segments.push_back(std::move(seg));
  };
  auto line = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return [a, b](double s) -> Eigen::VectorXd { return (1.0 - s) * a + s * b; };
  };
  // Each row solved by IK, nearest the row before it.
  auto cartesian = [&](std::function<Pose(double)> X_at, Eigen::VectorXd q_ref) {
    return [&t, X_at, q_ref](double s) mutable -> Eigen::VectorXd {
      q_ref = viewer::testing::SolveFor(t, X_at(s), q_ref);
      return q_ref;
    };
  };
  using K = ViewerSegmentKind;
  add(K::kFree, "approach", "", "test data: a joint-space line from home", 0, -1, -1, 300, 2.0,
      line(q_home, q_above));
  add(K::kCompliant, "join", "", "test data: A within the clearance of B, no contact", 0, -1, -1,
      150, 1.0, cartesian([&](double s) { return up(0.03 * (1.0 - s), X_flat); }, q_above));
  add(K::kCompliant, "join", cf_0, "keeps " + cf_0, 0, -1, -1, 300, 3.0,
      cartesian([&](double s) { return along_x(0.04 * s, X_flat); }, q0));
  add(K::kCompliant, "arc", cf_1, "makes " + cf_1, 1, 0, 1, 100, 1.0,
      line(plan.frames.back().q, q_tilted));
  add(K::kFree, "join", "", "test data: lifted", 1, -1, -1, 100, 1.0, line(q_tilted, q_lifted));
  plan.states = {0, 1};
  plan.goal = 1;
  return plan;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace cfverify;
  if (argc != 2) {
    std::cerr << "usage: cfverify_viewer_test_page OUTDIR\n";
    return 2;
  }
  try {
    const std::filesystem::path out = argv[1];
    std::filesystem::create_directories(out);
    const auto t = viewer::testing::MakeTestScene();
    const nlohmann::json data = viewer::BuildViewerData(t->scene, t->graph, t->states, t->motions);
    io::WriteFileAtomically(out / "viewer.json", data.dump(1));
    viewer::WriteViewerHtml(out / "viewer.html", data);
    const viewer::ViewerPlan plan = MakeTestPlan(*t);
    const nlohmann::json plan_data =
        viewer::BuildViewerData(t->scene, t->graph, t->states, t->motions, &plan);
    io::WriteFileAtomically(out / "plan_viewer.json", plan_data.dump(1));
    viewer::WriteViewerHtml(out / "plan_viewer.html", plan_data);
    for (const auto& n : t->graph.nodes) std::cout << "node " << n.id << ": " << n.cf << "\n";
    std::cout << (out / "viewer.html").string() << "\n"
              << (out / "plan_viewer.html").string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "cfverify_viewer_test_page: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
