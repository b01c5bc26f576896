#include "cfverify/contact/closing.h"

#include <cmath>

#include <gtest/gtest.h>

#include "cfverify/common/error.h"
#include "cfverify/contact/closing_testing.h"
#include "cfverify/geometry/triangle_mesh.h"

namespace cfverify::contact {
namespace {

using Eigen::Vector3d;
using geometry::MakeBoxMesh;
using geometry::Polyhedron;

constexpr double kTol = 1e-5;
constexpr double kB = 0.05;  // B: a 0.1 m box centred at the origin
constexpr double kH = 0.01;  // A: a 0.02 m cube

ContactGeometry Box(double side) {
  return ContactGeometry(Polyhedron::FromMesh(MakeBoxMesh(Vector3d::Constant(side))));
}

ContactOptions Options() {
  ContactOptions o;
  o.tolerance = kTol;
  o.compute_distance = false;
  return o;
}

// A's edge across B's top +x edge, s from B's vertex (kB, -kB, kB), g apart.
Pose CrossingPose(double s, double g) {
  return testing::CubeEdgeAcrossBoxEdge(Vector3d::Constant(kB), kH, s, g);
}

class ClosingTest : public ::testing::Test {
 protected:
  ContactGeometry a_ = Box(2 * kH);
  ContactGeometry b_ = Box(2 * kB);
  ContactResult Detect(const Pose& X_WA) {
    return DetectContacts(a_, b_, X_WA, Pose::Identity(), Options());
  }
  // The crossing at CrossingPose(s, g), checked to be one, then closed.
  ClosedContacts CloseCrossing(const Pose& X, ContactResult* at) {
    *at = Detect(X);
    EXPECT_EQ(at->cf.pcs.size(), 1u) << at->cf.ToString();
    EXPECT_TRUE(!at->cf.pcs.empty() && at->cf.pcs[0].type == PcType::kEdgeEdgeCross)
        << at->cf.ToString();
    return CloseContacts(a_, b_, X, Pose::Identity(), *at, Options(), 1e-3 * kTol);
  }
};

TEST_F(ClosingTest, ACrossingFarFromTheVertexStaysAnEdgeEdgeContactWithItsGapClosed) {
  const Pose X = CrossingPose(5 * kTol, 0.9 * kTol);
  ContactResult at;
  const ClosedContacts c = CloseCrossing(X, &at);
  ASSERT_FALSE(at.cf.pcs.empty());
  EXPECT_TRUE(c.same_cf) << c.result.cf.ToString();
  EXPECT_LE(c.max_gap, 1e-3 * kTol);
  EXPECT_GE(c.moves, 1);
  // The least-norm closing move of one crossing is a translation along its normal (the
  // bisector n) by the gap: A's edge then passes through B's edge.
  const Vector3d moved = c.X_WA.translation() - X.translation();
  EXPECT_NEAR(moved.norm(), 0.9 * kTol, 1e-3 * kTol);
  EXPECT_NEAR(moved.normalized().dot(Vector3d(-1, 0, -1).normalized()), 1.0, 1e-6);
}

TEST_F(ClosingTest, ACrossingNearTheVertexBecomesThatVertexsContactOnceClosed) {
  // 0.8 tolerances from v: sqrt(0.8^2 + 0.9^2) = 1.20 tolerances while open, so the pair is a
  // crossing; closed, v is 0.8 tolerances from A's edge: an edge-vertex contact.
  const Pose X = CrossingPose(0.8 * kTol, 0.9 * kTol);
  ContactResult at;
  const ClosedContacts c = CloseCrossing(X, &at);
  ASSERT_FALSE(at.cf.pcs.empty());
  EXPECT_FALSE(c.same_cf);
  ASSERT_EQ(c.result.cf.pcs.size(), 1u) << c.result.cf.ToString();
  EXPECT_EQ(c.result.cf.pcs[0].type, PcType::kEdgeVertex) << c.result.cf.ToString();
  EXPECT_EQ(c.result.cf.pcs[0].a, at.cf.pcs[0].a);  // A's same edge
  const Vector3d v = b_.poly().vertices()[c.result.cf.pcs[0].b.index].p_P;
  EXPECT_LT((v - Vector3d(kB, -kB, kB)).norm(), 1e-12);
}

TEST_F(ClosingTest, ATiltedFaceFaceContactIsClosedFlat) {
  // A flat on B's top face, 5 um above it and turned 1e-4 rad about x (its ends 1 um higher
  // and lower): a face-face contact with four ECs of gaps 4 to 6 um.
  Pose X = Pose::Identity();
  X.linear() = Eigen::AngleAxisd(1e-4, Vector3d::UnitX()).toRotationMatrix();
  X.translation() = Vector3d(0.01, 0.005, kB + kH + 5e-6);
  const ContactResult at = Detect(X);
  ASSERT_EQ(at.cf.pcs.size(), 1u) << at.cf.ToString();
  ASSERT_EQ(at.cf.pcs[0].type, PcType::kFaceFace);
  ASSERT_EQ(at.ecs.size(), 4u);
  const ClosedContacts c = CloseContacts(a_, b_, X, Pose::Identity(), at, Options(), 1e-3 * kTol);
  EXPECT_TRUE(c.same_cf);
  EXPECT_LE(c.max_gap, 1e-3 * kTol);
  // Closed: A's bottom face lies in B's top plane.
  EXPECT_NEAR(c.X_WA.translation().z(), kB + kH, 1e-3 * kTol);
  EXPECT_NEAR((c.X_WA.linear() * Vector3d::UnitZ()).dot(Vector3d::UnitZ()), 1.0, 1e-12);
}

TEST_F(ClosingTest, AQueryWithoutContactIsRejected) {
  const Pose X = CrossingPose(5 * kTol, 3 * kTol);
  const ContactResult apart = Detect(X);
  ASSERT_TRUE(apart.ecs.empty());
  EXPECT_THROW(CloseContacts(a_, b_, X, Pose::Identity(), apart, Options(), 1e-3 * kTol), Error);
}

}  // namespace
}  // namespace cfverify::contact
