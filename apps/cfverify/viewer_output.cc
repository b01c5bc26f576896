#include "viewer_output.h"

#include <algorithm>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/graph/contact_state_graph.h"
#include "cfverify/viewer/viewer_data.h"

namespace cfverify::cli {

namespace {

viewer::ViewerConfigOrigin ViewerOrigin(verify::ConfigOrigin origin) {
  switch (origin) {
    case verify::ConfigOrigin::kOwn:
      return viewer::ViewerConfigOrigin::kOwn;
    case verify::ConfigOrigin::kSample:
      return viewer::ViewerConfigOrigin::kSample;
    case verify::ConfigOrigin::kLifted:
      return viewer::ViewerConfigOrigin::kLifted;
    case verify::ConfigOrigin::kArc:
      return viewer::ViewerConfigOrigin::kArc;
  }
  return viewer::ViewerConfigOrigin::kOwn;
}

// What a result's page shows: the scene, the graph, each state's configurations and each
// feasible arc's witness motion.
struct ViewerInputs {
  viewer::ViewerScene scene;
  viewer::ViewerGraph graph;
  std::vector<viewer::ViewerState> states;
  std::vector<viewer::ViewerMotion> motions;
};

ViewerInputs MakeViewerInputs(const verify::LoadedScenario& l, const verify::VerifyResult& result) {
  const scenario::ScenarioModels& m = l.models;
  ViewerInputs in;
  viewer::ViewerScene& scene = in.scene;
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
  const std::vector<std::vector<verify::ListedConfiguration>> configurations =
      verify::ListConfigurations(result);
  std::map<int, int> index_of_id;
  for (size_t i = 0; i < result.nodes.size(); ++i) {
    index_of_id[result.nodes[i].id] = static_cast<int>(i);
  }

  viewer::ViewerGraph& graph = in.graph;
  graph.start = result.start;
  std::vector<viewer::ViewerState>& states = in.states;
  for (size_t i = 0; i < result.nodes.size(); ++i) {
    const verify::NodeResult& n = result.nodes[i];
    graph.nodes.push_back({n.id, n.cf.empty() ? "" : n.cf.ToString(),
                           graph::NominalDegreesOfFreedom(n.cf), n.feasible, reachable_node(n.id),
                           std::string(verify::NodeReasonName(n.reason)), n.message});
    viewer::ViewerState s;
    s.node = n.id;
    if (n.feasible) {
      s.q = n.q;
      // Every configuration, numbered as result.json numbers them.
      for (const verify::ListedConfiguration& lc : configurations[i]) {
        viewer::ViewerConfiguration c;
        c.q = lc.q;
        c.reached = lc.reached;
        c.origin = ViewerOrigin(lc.origin);
        c.sample = lc.sample;
        c.source = lc.source;
        if (lc.arc >= 0) {
          c.arc_from = result.arcs[lc.arc].from;
          c.arc_to = result.arcs[lc.arc].to;
        }
        s.configurations.push_back(std::move(c));
      }
    } else {
      s.X_base_A = l.scenario.X_base_B * n.X_BA;  // no joint vector: A alone, where it would be
    }
    states.push_back(std::move(s));
  }
  // The place of configuration k of node index i in its state's list (nullopt: not listed).
  auto listed = [&](int i, int k) -> std::optional<int> {
    if (k < 0 || k >= static_cast<int>(configurations[i].size())) return std::nullopt;
    return k;
  };

  std::vector<viewer::ViewerMotion>& motions = in.motions;
  for (const verify::ArcResult& a : result.arcs) {
    const bool reachable =
        std::binary_search(result.reachable_arcs.begin(), result.reachable_arcs.end(),
                           std::pair<int, int>{a.from, a.to});
    const viewer::ViewerArcStatus status =
        a.status == verify::ArcStatus::kFeasible     ? viewer::ViewerArcStatus::kFeasible
        : a.status == verify::ArcStatus::kInfeasible ? viewer::ViewerArcStatus::kInfeasible
                                                     : viewer::ViewerArcStatus::kUnchecked;
    viewer::ViewerArc arc;
    arc.from = a.from;
    arc.to = a.to;
    arc.status = status;
    arc.reachable = reachable;
    arc.reason = verify::ArcReasonName(a);
    arc.message = a.message;
    if (a.status == verify::ArcStatus::kFeasible) {
      arc.start_configuration = listed(index_of_id.at(a.from), a.start_configuration);
      arc.end_configuration = listed(index_of_id.at(a.to), a.end_configuration);
    }
    graph.arcs.push_back(std::move(arc));
    if (a.status != verify::ArcStatus::kFeasible) continue;
    viewer::ViewerMotion motion{a.from, a.to, {}};
    for (const control::TrajectoryPoint& p : a.trajectory) {
      motion.frames.push_back({p.phase, p.cf.empty() ? "" : p.cf.ToString(), p.q, std::nullopt});
    }
    motions.push_back(std::move(motion));
  }
  return in;
}

// The plan as the page plays it: node indices become ids, rows frames.
viewer::ViewerPlan MakeViewerPlan(const verify::VerifyResult& result, const plan::Plan& plan) {
  const int num_nodes = static_cast<int>(result.nodes.size());
  auto id_of = [&](int index) {
    if (index < 0 || index >= num_nodes) {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat("viewer: the plan names node index ", index, " of ", num_nodes));
    }
    return result.nodes[index].id;
  };
  viewer::ViewerPlan out;
  for (const plan::PlanSegment& s : plan.segments) {
    viewer::ViewerPlan::Segment seg;
    seg.kind = s.kind == plan::SegmentKind::kCompliant ? viewer::ViewerSegmentKind::kCompliant
                                                       : viewer::ViewerSegmentKind::kFree;
    seg.source = s.source;
    seg.cf = s.cf.empty() ? "" : s.cf.ToString();
    seg.why = s.why;
    if (s.node >= 0) seg.node = id_of(s.node);
    if (s.arc >= 0 && s.arc < static_cast<int>(result.arcs.size())) {
      seg.arc_from = result.arcs[s.arc].from;
      seg.arc_to = result.arcs[s.arc].to;
    }
    seg.first_frame = s.first_row;
    seg.last_frame = s.last_row;
    seg.t_start = s.t_start;
    seg.t_end = s.t_end;
    out.segments.push_back(std::move(seg));
  }
  for (const plan::PlanRow& row : plan.rows) out.frames.push_back({row.t, row.q, std::nullopt});
  for (int i : plan.states) out.states.push_back(id_of(i));
  if (plan.goal >= 0) out.goal = id_of(plan.goal);
  return out;
}

}  // namespace

void WriteViewer(const verify::LoadedScenario& l, const verify::VerifyResult& result,
                 const std::filesystem::path& out_dir) {
  const ViewerInputs in = MakeViewerInputs(l, result);
  viewer::WriteViewerHtml(out_dir / "viewer.html",
                          viewer::BuildViewerData(in.scene, in.graph, in.states, in.motions));
}

std::string PlanViewerHtml(const verify::LoadedScenario& l, const verify::VerifyResult& result,
                           const plan::Plan& plan) {
  ViewerInputs in = MakeViewerInputs(l, result);
  in.scene.title += ": assembly plan";
  const viewer::ViewerPlan viewer_plan = MakeViewerPlan(result, plan);
  return viewer::ViewerHtml(
      viewer::BuildViewerData(in.scene, in.graph, in.states, in.motions, &viewer_plan));
}

}  // namespace cfverify::cli
