#include "viewer_output.h"

#include <algorithm>
#include <string>
#include <vector>

#include "cfverify/graph/contact_state_graph.h"
#include "cfverify/viewer/viewer_data.h"

namespace cfverify::cli {

void WriteViewer(const verify::LoadedScenario& l, const verify::VerifyResult& result,
                 const std::filesystem::path& out_dir) {
  const scenario::ScenarioModels& m = l.models;
  viewer::ViewerScene scene;
  scene.title = l.scenario.file.stem().string();
  scene.robot = &*m.robot;
  scene.mesh_A = m.a->poly().mesh();
  scene.X_tip_A = l.scenario.X_tip_A;
  scene.mesh_B = m.b->poly().mesh();
  scene.X_base_B = l.scenario.X_base_B;
  scene.obstacles = m.obstacles;
  scene.contact_A = m.a.get();
  scene.contact_B = m.b.get();
  scene.contact_options.tolerance = m.held->params().contact_tolerance;
  scene.contact_options.compute_distance = false;

  auto reachable_node = [&](int id) {
    return std::binary_search(result.reachable_nodes.begin(), result.reachable_nodes.end(), id);
  };
  viewer::ViewerGraph graph;
  graph.start = result.start;
  std::vector<viewer::ViewerState> states;
  for (const verify::NodeResult& n : result.nodes) {
    graph.nodes.push_back({n.id, n.cf.empty() ? "" : n.cf.ToString(),
                           graph::NominalDegreesOfFreedom(n.cf), n.feasible, reachable_node(n.id),
                           std::string(verify::NodeReasonName(n.reason)), n.message});
    viewer::ViewerState s;
    s.node = n.id;
    if (n.feasible) {
      s.q = n.q;
    } else {
      s.X_base_A = l.scenario.X_base_B * n.X_BA;  // no joint vector: A alone, where it would be
    }
    states.push_back(std::move(s));
  }
  std::vector<viewer::ViewerMotion> motions;
  for (const verify::ArcResult& a : result.arcs) {
    const bool reachable =
        std::binary_search(result.reachable_arcs.begin(), result.reachable_arcs.end(),
                           std::pair<int, int>{a.from, a.to});
    const viewer::ViewerArcStatus status =
        a.status == verify::ArcStatus::kFeasible     ? viewer::ViewerArcStatus::kFeasible
        : a.status == verify::ArcStatus::kInfeasible ? viewer::ViewerArcStatus::kInfeasible
                                                     : viewer::ViewerArcStatus::kUnchecked;
    graph.arcs.push_back(
        {a.from, a.to, status, reachable, std::string(verify::ArcReasonName(a)), a.message});
    if (a.status != verify::ArcStatus::kFeasible) continue;
    viewer::ViewerMotion motion{a.from, a.to, {}};
    for (const control::TrajectoryPoint& p : a.trajectory) {
      motion.frames.push_back({p.phase, p.cf.empty() ? "" : p.cf.ToString(), p.q, std::nullopt});
    }
    motions.push_back(std::move(motion));
  }
  viewer::WriteViewerHtml(out_dir / "viewer.html",
                          viewer::BuildViewerData(scene, graph, states, motions));
}

}  // namespace cfverify::cli
