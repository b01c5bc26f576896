#include "cfverify/contact/contact_types.h"

#include <gtest/gtest.h>

#include "cfverify/common/error.h"

namespace cfverify::contact {
namespace {

TEST(PcType, NamesRoundTripAndDegeneracyFollowsThePaper) {
  const PcType all[] = {PcType::kFaceFace,         PcType::kFaceEdge,   PcType::kEdgeFace,
                        PcType::kFaceVertex,       PcType::kVertexFace, PcType::kEdgeEdgeCross,
                        PcType::kEdgeEdgeParallel, PcType::kEdgeVertex, PcType::kVertexEdge,
                        PcType::kVertexVertex};
  int degenerate = 0;
  for (PcType t : all) {
    EXPECT_EQ(ParsePcType(PcTypeName(t)), t);
    degenerate += IsDegenerate(t);
  }
  EXPECT_EQ(degenerate, 4);  // edge-edge parallel, edge-vertex, vertex-edge, vertex-vertex
  EXPECT_EQ(PcTypeName(PcType::kEdgeFace), "edge-face");  // A's element first
  EXPECT_THROW(ParsePcType("face-plane"), Error);
}

TEST(PcType, TableGivesAElementFirst) {
  EXPECT_EQ(PcTypeOf(ElementKind::kEdge, ElementKind::kFace, false), PcType::kEdgeFace);
  EXPECT_EQ(PcTypeOf(ElementKind::kFace, ElementKind::kEdge, false), PcType::kFaceEdge);
  EXPECT_EQ(PcTypeOf(ElementKind::kEdge, ElementKind::kEdge, true), PcType::kEdgeEdgeParallel);
  EXPECT_EQ(PcTypeOf(ElementKind::kVertex, ElementKind::kEdge, false), PcType::kVertexEdge);
}

TEST(ElementRef, ParsesAndRejects) {
  EXPECT_EQ(ParseElementRef("f12"), (ElementRef{ElementKind::kFace, 12}));
  EXPECT_EQ(ParseElementRef("v0").Name(), "v0");
  EXPECT_THROW(ParseElementRef("x3"), Error);
  EXPECT_THROW(ParseElementRef("f"), Error);
  EXPECT_THROW(ParseElementRef("e-1"), Error);
  EXPECT_THROW(ParseElementRef("e1x"), Error);
}

TEST(ContactFormation, CanonicalFormIsOrderIndependent) {
  ContactFormation a, b;
  const PrincipalContact p1{PcType::kFaceFace, {ElementKind::kFace, 3}, {ElementKind::kFace, 0}};
  const PrincipalContact p2{PcType::kEdgeFace, {ElementKind::kEdge, 2}, {ElementKind::kFace, 5}};
  a.pcs = {p1, p2};
  b.pcs = {p2, p1, p2};
  a.Canonicalize();
  b.Canonicalize();
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.ToString(), "{edge-face(e2,f5) face-face(f3,f0)}");
}

}  // namespace
}  // namespace cfverify::contact
