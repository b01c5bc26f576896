#pragma once

// The hand-made graph of the verification tests (verify_test.cc, checkpoint_test.cc): the
// 10 cm cube on a table held by the Kuka 361, and a fence that blocks one of its states.

#include <vector>

#include "cfverify/control/test_cases.h"
#include "cfverify/control/test_util.h"
#include "cfverify/graph/contact_state_graph.h"

namespace cfverify::verify::testing {

using contact::ContactFormation;
using contact::PcType;
using control::ControllerModel;
using Eigen::Vector3d;
using namespace control::testing;  // scenes, parts and poses of the control layer's tests

// ---- The hand-made graph: the 10 cm cube on a table, held by the Kuka 361 ----
//
// HeldTable(): the table's top at z = 0.6, the cube flat on it at (0.1, 0.85, 0.65), tool
// pointing down. Every configuration is built from the geometry:
//   0 face-face: flat;
//   1 edge-face: tipped 5 degrees about its -x bottom edge (the +x side lifts);
//   2 edge-face: tipped 5 degrees about its -y bottom edge (the +y side lifts, the -y face
//     leans out toward -y);
//   3 vertex-face: node 1 tipped a further 5 degrees about the x axis through the -x edge's +y
//     end (the -y end lifts, the cube leans toward +y);
//   4 no contact: node 3 lifted 2 mm.
// Arcs 0->1, 0->2, 1->3, 2->4, 3->4.
struct TableCase {
  Scene scene = HeldTable();
  ControllerModel reference = Held(scene);  // for element lookups and poses
  graph::ContactStateGraph graph;
  std::vector<Pose> X_WA;  // by node id, in the HeldTable() placement

  TableCase() {
    const ControllerModel& m = reference;
    const Pose flat = HeldCubeFlat();
    const Vector3d c = flat.translation();
    const auto top = FaceWithNormal(m.b(), m.X_WB(), kZ);
    const auto bottom = FaceWithNormal(m.a(), flat, -kZ);
    const auto edge_x = EdgeBetween(m.a(), flat, -kZ, -kX);
    const auto edge_y = EdgeBetween(m.a(), flat, -kZ, -kY);
    const Vector3d v_W = c + Vector3d(-0.05, 0.05, -0.05);
    const auto v = NearestVertex(m.a(), flat, v_W);
    const Pose p1 = RotatedAbout(flat, c + Vector3d(-0.05, 0, -0.05), -kY, 5 * kDeg);
    const Pose p2 = RotatedAbout(flat, c + Vector3d(0, -0.05, -0.05), kX, 5 * kDeg);
    const Pose p3 = RotatedAbout(p1, v_W, -kX, 5 * kDeg);
    const Pose p4 = At({0, 0, 0.002}) * p3;
    X_WA = {flat, p1, p2, p3, p4};
    const std::vector<ContactFormation> cfs = {
        Cf({{PcType::kFaceFace, bottom, top}}), Cf({{PcType::kEdgeFace, edge_x, top}}),
        Cf({{PcType::kEdgeFace, edge_y, top}}), Cf({{PcType::kVertexFace, v, top}}),
        ContactFormation{}};
    for (int id = 0; id < 5; ++id) {
      graph.nodes.push_back({id, cfs[id], m.X_WB().inverse() * X_WA[id]});
    }
    graph.arcs = {{0, 1}, {0, 2}, {1, 3}, {2, 4}, {3, 4}};
  }
};

inline const TableCase& Table() {
  static const TableCase c;
  return c;
}

// A 4 mm thick fence beside the cube's -y face (3.5 to 7.5 mm from it, from 65 to 105 mm above
// the table): only node 2, whose -y face leans out by up to 8.7 mm, reaches into it.
inline robot::EnvironmentObject Fence() {
  const Vector3d c = HeldCubeFlat().translation();
  return {"fence", robot::ObjectShape::Box({0.06, 0.004, 0.04}),
          At({c.x(), c.y() - 0.05 - 0.0055, 0.685})};
}

inline ControllerModel HeldWith(const Scene& s, std::vector<robot::EnvironmentObject> others) {
  control::HeldSetup held{
      control::MakeHeldScene(Kuka361(), *s.cube, *s.b, KukaGrasp(), s.X_WB, std::move(others)),
      KukaGrasp()};
  return ControllerModel(s.cube, s.b, s.X_WB, std::move(held));
}

}  // namespace cfverify::verify::testing
