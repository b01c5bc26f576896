#pragma once

// Shared by verify.cc and reachability.cc; not part of the library's interface.

#include <vector>

#include "cfverify/common/pose.h"
#include "cfverify/control/controller.h"
#include "cfverify/graph/contact_state_graph.h"
#include "cfverify/verify/verify.h"

namespace cfverify::verify::internal {

// The graph's arcs by node index: their ends, and the arcs incident to each node (graph order).
struct ArcIndex {
  std::vector<int> from, to;
  std::vector<std::vector<int>> incident;
};
// Throws Error(kInvalidGraph) for an arc that names a node not in the graph.
ArcIndex IndexArcs(const graph::ContactStateGraph& g);

// How far apart two configurations of A (X_BA) are: control::DisplacementBound of their
// reference frames.
double ConfigDistance(const control::ControllerModel& m, const Pose& X_BA_1, const Pose& X_BA_2);

// B's highest point along the base frame's z axis, and how far to lift A above it
// (VerifyRequest::free_clearance).
struct LiftSpec {
  double b_top = 0.0;
  double clearance = 0.0;
};
LiftSpec ComputeLiftSpec(const control::ControllerModel& held, const VerifyRequest& request);
// X_BA moved along the base frame's z axis until A's lowest point is the clearance above B's
// highest one (unchanged when it already is).
Pose Lifted(const control::ControllerModel& held, const LiftSpec& spec, const Pose& X_BA);
// A's bounding-box diagonal.
double Diagonal(const control::ControllerModel& m);

// The chained reachability search (docs/verification.md, "Reachability"): fills
// result.reached, result.joins, result.reachable_nodes and result.reachable_arcs from the
// start, over the feasible arcs, running join motions where a chain needs one. Sequential and
// in graph order, so the thread count changes nothing.
void FindReachable(const Problem& p, const VerifyRequest& request, const ArcIndex& x,
                   int start_index, VerifyResult& result);

}  // namespace cfverify::verify::internal
