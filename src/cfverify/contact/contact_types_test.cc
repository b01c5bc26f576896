#include "cfverify/contact/contact_types.h"

#include <string>
#include <string_view>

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

TEST(ContactFormation, ParsesWhatToStringWrites) {
  ContactFormation cf;
  cf.pcs = {{PcType::kFaceFace, {ElementKind::kFace, 3}, {ElementKind::kFace, 0}},
            {PcType::kEdgeEdgeParallel, {ElementKind::kEdge, 2}, {ElementKind::kEdge, 5}},
            {PcType::kVertexFace, {ElementKind::kVertex, 7}, {ElementKind::kFace, 1}}};
  cf.Canonicalize();
  EXPECT_EQ(ParseContactFormation(cf.ToString()), cf);
  // Without braces, other spacing and order: the same canonical CF.
  EXPECT_EQ(ParseContactFormation(" vertex-face(v7, f1)  face-face(f3,f0) "
                                  "edge-edge-parallel(e2,e5)"),
            cf);
  EXPECT_TRUE(ParseContactFormation("{}").empty());
  EXPECT_TRUE(ParseContactFormation("").empty());
}

TEST(ContactFormation, ParseNamesTheBadContact) {
  const auto message = [](std::string_view text) {
    try {
      ParseContactFormation(text);
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("{face-face(f1,f2)").find("without its closing"), std::string::npos);
  EXPECT_NE(message("{face-face(f1 f2)}").find("'face-face(f1 f2)' needs two elements"),
            std::string::npos);
  EXPECT_NE(message("{face-face(f1,f2) edge-face}").find("'edge-face' is not a principal"),
            std::string::npos);
  EXPECT_NE(message("{face-edge(f1,f2)}").find("a face-edge contact cannot join f1 and f2"),
            std::string::npos);
  EXPECT_NE(message("{corner(f1,f2)}").find("'corner' is not a principal contact type"),
            std::string::npos);
}

}  // namespace
}  // namespace cfverify::contact
