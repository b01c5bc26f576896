#include "cfverify/graph/neighbour_rules.h"

#include <algorithm>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "cfverify/contact/contact_detector.h"
#include "cfverify/contact/neighbours.h"
#include "cfverify/control/test_cases.h"
#include "cfverify/control/test_util.h"

namespace cfverify::graph {
namespace {

using contact::ContactFormation;
using contact::ContactGeometry;
using contact::ElementKind;
using contact::ElementRef;
using contact::PcType;
using Eigen::Vector3d;
namespace ct = control::testing;

struct Parts {
  std::shared_ptr<const ContactGeometry> cube = ct::BoxPart(Vector3d::Constant(0.1));
  std::shared_ptr<const ContactGeometry> table = ct::BoxPart(Vector3d(1.0, 1.0, 0.1));
  double tol = contact::DefaultTolerance(*cube, *table);
  ElementRef top = ct::FaceWithNormal(*table, Pose::Identity(), Vector3d::UnitZ());

  contact::ContactResult At(const Pose& X_BA) const {
    return contact::DetectContacts(*cube, *table, X_BA, Pose::Identity(), {tol, false});
  }
  std::vector<NeighbourHypothesis> Hypotheses(const Pose& X_BA, HypothesisStats* s = nullptr) {
    return HypothesizeNeighbours(*cube, *table, At(X_BA), X_BA, Vector3d::Zero(), 0.0866, s);
  }
};

std::set<std::string> Names(const std::vector<NeighbourHypothesis>& hs) {
  std::set<std::string> out;
  for (const auto& h : hs) out.insert(h.to.ToString());
  return out;
}

TEST(NeighbourRules, ClosureOfACubeFaceEdgeAndVertex) {
  Parts s;
  const ElementRef bottom = ct::FaceWithNormal(*s.cube, Pose::Identity(), -Vector3d::UnitZ());
  const auto face = ClosureOf(*s.cube, bottom);
  EXPECT_EQ(face.size(), 9u);  // the face, 4 edges, 4 vertices
  const auto edge = ClosureOf(*s.cube, {ElementKind::kEdge, 0});
  EXPECT_EQ(edge.size(), 3u);
  EXPECT_EQ(ClosureOf(*s.cube, {ElementKind::kVertex, 3}).size(), 1u);
  for (const ElementRef& e : face) EXPECT_TRUE(s.cube->InClosure(e, bottom)) << e.Name();
}

TEST(NeighbourRules, BoundaryPcsOfFaceFace) {
  Parts s;
  const ElementRef bottom = ct::FaceWithNormal(*s.cube, Pose::Identity(), -Vector3d::UnitZ());
  const contact::PrincipalContact ff{PcType::kFaceFace, bottom, s.top};
  const auto pcs = BoundaryPcs(*s.cube, *s.table, ff, ct::At({0, 0, 0.1}), s.tol);
  // (1 + 4 + 4) x (1 + 4 + 4) pairs, less face-face itself and the 16 vertex-vertex pairs.
  EXPECT_EQ(pcs.size(), 81u - 1u - 16u);
  int edge_face = 0, parallel = 0, crossing = 0;
  for (const auto& pc : pcs) {
    edge_face += pc.type == PcType::kEdgeFace ? 1 : 0;
    parallel += pc.type == PcType::kEdgeEdgeParallel ? 1 : 0;
    crossing += pc.type == PcType::kEdgeEdgeCross ? 1 : 0;
  }
  EXPECT_EQ(edge_face, 4);
  // Axis-aligned: each cube edge is parallel to 2 of the table face's 4 edges.
  EXPECT_EQ(parallel, 8);
  EXPECT_EQ(crossing, 8);
}

// The cube flat inside the table's top face (4 vertex-face ECs): its 4 bottom edges, its 4
// bottom vertices and the free state; nothing with the table's edges (no EC there), nothing
// keeping 3 corners and breaking the fourth (no motion does that).
TEST(NeighbourRules, CubeFlatInsideAFace) {
  Parts s;
  const Pose X = ct::At({0, 0, 0.1});
  HypothesisStats st;
  const auto hs = s.Hypotheses(X, &st);
  std::set<std::string> expected{"{}"};
  const ElementRef bottom = ct::FaceWithNormal(*s.cube, X, -Vector3d::UnitZ());
  const auto& face = s.cube->poly().faces()[bottom.index];
  for (int e : face.loops[0].edges) {
    expected.insert(ct::Cf({{PcType::kEdgeFace, {ElementKind::kEdge, e}, s.top}}).ToString());
  }
  for (int v : face.loops[0].vertices) {
    expected.insert(ct::Cf({{PcType::kVertexFace, {ElementKind::kVertex, v}, s.top}}).ToString());
  }
  EXPECT_EQ(Names(hs), expected);
  // keep / drop / 4 edges / 4 vertices, less "keep": the table's edges have no EC here.
  EXPECT_EQ(st.combinations, 9);
  const ContactFormation from = s.At(X).cf;
  for (const auto& h : hs) {
    EXPECT_TRUE(contact::IsLessConstrainedNeighbour(*s.cube, *s.table, from, h.to));
  }
  // The certificate twists: tipping onto an edge keeps its two ends and lifts the others.
  const auto ecs = s.At(X).ecs;
  for (const auto& h : hs) {
    for (size_t k = 0; k < ecs.size(); ++k) {
      const Vector3d p = ecs[k].point_W() - X.translation();
      const double vn = ecs[k].nhat_BA_W.dot(h.twist.head<3>() + h.twist.tail<3>().cross(p));
      if (h.kept[k]) {
        EXPECT_NEAR(vn, 0.0, 1e-9) << h.to.ToString();
      } else {
        EXPECT_GT(vn, 0.0) << h.to.ToString();
      }
    }
  }
}

// Half over the table's +x edge: 2 vertex-face and 2 edge-edge ECs. Tipping over the table's
// edge (face-edge) is now among the hypotheses.
TEST(NeighbourRules, CubeOverTheTablesEdge) {
  Parts s;
  const Pose X = ct::At({0.5, 0, 0.1});
  const auto r = s.At(X);
  ASSERT_EQ(r.ecs.size(), 4u);
  const ElementRef bottom = ct::FaceWithNormal(*s.cube, X, -Vector3d::UnitZ());
  const ElementRef edge =
      ct::EdgeBetween(*s.table, Pose::Identity(), Vector3d::UnitZ(), Vector3d::UnitX());
  const auto names = Names(s.Hypotheses(X));
  EXPECT_TRUE(names.count(ct::Cf({{PcType::kFaceEdge, bottom, edge}}).ToString()));
  EXPECT_TRUE(names.count("{}"));
}

// Keeping three corners of a face and breaking the fourth has no first-order motion; keeping
// two adjacent ones (an edge) has.
TEST(NeighbourRules, RelaxingTwistFollowsGordan) {
  Parts s;
  const Pose X = ct::At({0, 0, 0.1});
  const auto ecs = s.At(X).ecs;
  ASSERT_EQ(ecs.size(), 4u);
  std::vector<bool> three(4, true);
  three[0] = false;
  EXPECT_FALSE(RelaxingTwist(ecs, three, X.translation(), 0.0866));
  EXPECT_FALSE(RelaxingTwist(ecs, std::vector<bool>(4, true), X.translation(), 0.0866));
  EXPECT_TRUE(RelaxingTwist(ecs, std::vector<bool>(4, false), X.translation(), 0.0866));
  // Two corners sharing an edge (same x or same y) can stay while the others lift.
  int pairs_ok = 0;
  for (size_t i = 0; i < 4; ++i) {
    for (size_t j = i + 1; j < 4; ++j) {
      std::vector<bool> kept(4, false);
      kept[i] = kept[j] = true;
      const Vector3d d = ecs[i].point_W() - ecs[j].point_W();
      const bool adjacent = std::abs(d.x()) < 1e-9 || std::abs(d.y()) < 1e-9;
      // Two diagonal corners can stay too (tip about the diagonal lifts one of the other two
      // and lowers the other): no.
      EXPECT_EQ(RelaxingTwist(ecs, kept, X.translation(), 0.0866).has_value(), adjacent)
          << i << " " << j;
      pairs_ok += adjacent ? 1 : 0;
    }
  }
  EXPECT_EQ(pairs_ok, 4);
}

TEST(NeighbourRules, CfOrderAndPcConstraints) {
  EXPECT_EQ(contact::PcConstraints(PcType::kFaceFace), 3);
  EXPECT_EQ(contact::PcConstraints(PcType::kEdgeFace), 2);
  EXPECT_EQ(contact::PcConstraints(PcType::kEdgeEdgeParallel), 2);
  EXPECT_EQ(contact::PcConstraints(PcType::kVertexFace), 1);
  const ContactFormation none;
  const ContactFormation one =
      ct::Cf({{PcType::kVertexFace, {ElementKind::kVertex, 1}, {ElementKind::kFace, 0}}});
  EXPECT_TRUE(CfLess(none, one));
  EXPECT_FALSE(CfLess(one, none));
  EXPECT_FALSE(CfLess(one, one));
}

}  // namespace
}  // namespace cfverify::graph
