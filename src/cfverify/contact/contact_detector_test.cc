#include "cfverify/contact/contact_detector.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cfverify/common/data_dir.h"
#include "cfverify/geometry/triangle_mesh.h"

namespace cfverify::contact {
namespace {

using Eigen::AngleAxisd;
using Eigen::Vector3d;
using geometry::MakeBoxMesh;
using geometry::Polyhedron;

const std::string kData = RepositoryDataDir().string();
constexpr double kSide = 0.1;  // the cube A
constexpr double kHalf = kSide / 2;
constexpr double kTableTop = 0.05;  // table B: 1 x 1 x 0.1 box centred at the origin

ContactGeometry Box(double sx, double sy, double sz) {
  return ContactGeometry(Polyhedron::FromMesh(MakeBoxMesh({sx, sy, sz})));
}
ContactGeometry Mesh(const std::string& file, double scale = 1.0) {
  return ContactGeometry(Polyhedron::FromMesh(geometry::LoadTriangleMesh(kData + file, scale)));
}

Pose At(const Vector3d& p, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) {
  Pose X = Pose::Identity();
  X.linear() = R;
  X.translation() = p;
  return X;
}

// The face of `g` whose outward normal is `n` (in g's frame) and, when `offset` is given, whose
// plane is n . p = offset.
ElementRef FaceWithNormal(const ContactGeometry& g, const Vector3d& n,
                          double offset = std::numeric_limits<double>::quiet_NaN()) {
  const auto& faces = g.poly().faces();
  for (size_t f = 0; f < faces.size(); ++f) {
    if (faces[f].normal_P.dot(n.normalized()) > 1 - 1e-9 &&
        (std::isnan(offset) || std::abs(faces[f].offset - offset) < 1e-9)) {
      return {ElementKind::kFace, static_cast<int>(f)};
    }
  }
  ADD_FAILURE() << "no face with normal " << n.transpose();
  return {};
}

// The edge of g between the faces with normals n1 and n2.
ElementRef EdgeBetween(const ContactGeometry& g, const Vector3d& n1, const Vector3d& n2) {
  const int f1 = FaceWithNormal(g, n1).index, f2 = FaceWithNormal(g, n2).index;
  const auto& edges = g.poly().edges();
  for (size_t e = 0; e < edges.size(); ++e) {
    if ((edges[e].face_left == f1 && edges[e].face_right == f2) ||
        (edges[e].face_left == f2 && edges[e].face_right == f1)) {
      return {ElementKind::kEdge, static_cast<int>(e)};
    }
  }
  ADD_FAILURE() << "no edge between the faces";
  return {};
}

int CountEcs(const ContactResult& r, EcType type) {
  int n = 0;
  for (const auto& ec : r.ecs) n += ec.type == type;
  return n;
}

class CubeOnTable : public ::testing::Test {
 protected:
  ContactGeometry cube_ = Box(kSide, kSide, kSide);
  ContactGeometry table_ = Box(1.0, 1.0, 0.1);
  ContactResult Detect(const Pose& X_WA) {
    return DetectContacts(cube_, table_, X_WA, Pose::Identity());
  }
};

TEST_F(CubeOnTable, FlatInsideIsOneFaceFaceWithFourVertexFaceEcs) {
  const ContactResult r = Detect(At({0.1, -0.2, kTableTop + kHalf}));
  ASSERT_EQ(r.cf.pcs.size(), 1u) << r.cf.ToString();
  EXPECT_EQ(r.cf.pcs[0].type, PcType::kFaceFace);
  EXPECT_EQ(r.cf.pcs[0].a, FaceWithNormal(cube_, -Vector3d::UnitZ()));
  EXPECT_EQ(r.cf.pcs[0].b, FaceWithNormal(table_, Vector3d::UnitZ()));
  ASSERT_EQ(r.ecs.size(), 4u);
  for (const auto& ec : r.ecs) {
    EXPECT_EQ(ec.type, EcType::kVertexFace);
    EXPECT_TRUE(ec.nhat_BA_W.isApprox(Vector3d::UnitZ(), 1e-12));
    EXPECT_NEAR(ec.point_W().z(), kTableTop, 1e-12);
    EXPECT_NEAR(std::abs(ec.point_W().x() - 0.1), kHalf, 1e-12);
    EXPECT_NEAR(std::abs(ec.point_W().y() + 0.2), kHalf, 1e-12);
  }
  EXPECT_FALSE(r.penetrating);
}

TEST_F(CubeOnTable, HalfOverTheEdgeHasTwoVertexFaceAndTwoEdgeEdgeEcs) {
  // The table ends at x = 0.5; the cube spans x in [0.45, 0.55].
  const ContactResult r = Detect(At({0.5, 0.0, kTableTop + kHalf}));
  ASSERT_EQ(r.cf.pcs.size(), 1u) << r.cf.ToString();
  EXPECT_EQ(r.cf.pcs[0].type, PcType::kFaceFace);
  ASSERT_EQ(r.ecs.size(), 4u);
  EXPECT_EQ(CountEcs(r, EcType::kVertexFace), 2);
  EXPECT_EQ(CountEcs(r, EcType::kEdgeEdge), 2);
  for (const auto& ec : r.ecs) {
    const double expected_x = ec.type == EcType::kVertexFace ? 0.45 : 0.5;
    EXPECT_NEAR(ec.point_W().x(), expected_x, 1e-12);
    EXPECT_NEAR(std::abs(ec.point_W().y()), kHalf, 1e-12);
    EXPECT_TRUE(ec.nhat_BA_W.isApprox(Vector3d::UnitZ(), 1e-12));
  }
}

TEST_F(CubeOnTable, FaceVertexEcOfAFaceFaceContactHasItsPointOnA) {
  // Over the table's corner, half a tolerance above it: the contact region is the quarter
  // [0.45, 0.5]^2 and the table's corner vertex (0.5, 0.5, 0.05) lies under the cube's bottom
  // face: a face-vertex EC whose point on A is on the cube's bottom plane and whose distance is
  // +0.5 tolerance (apart).
  const double tol = DefaultTolerance(cube_, table_);
  const ContactResult r = Detect(At({0.5, 0.5, kTableTop + kHalf + 0.5 * tol}));
  ASSERT_EQ(r.cf.pcs.size(), 1u) << r.cf.ToString();
  ASSERT_EQ(CountEcs(r, EcType::kFaceVertex), 1);
  for (const auto& ec : r.ecs) {
    EXPECT_NEAR(ec.distance, 0.5 * tol, 1e-12);
    EXPECT_NEAR(ec.p_A_W.z(), kTableTop + 0.5 * tol, 1e-12);
    EXPECT_NEAR(ec.p_B_W.z(), kTableTop, 1e-12);
    EXPECT_NEAR((ec.p_A_W - ec.p_B_W).dot(ec.nhat_BA_W), ec.distance, 1e-15);
  }
}

TEST_F(CubeOnTable, OnOneEdgeIsEdgeFaceWithTwoEcs) {
  // Turned 45 degrees about x: the lowest edge runs along x, h sqrt(2) below the centre.
  const Eigen::Matrix3d R = AngleAxisd(M_PI / 4, Vector3d::UnitX()).toRotationMatrix();
  const ContactResult r = Detect(At({0, 0, kTableTop + kHalf * std::sqrt(2.0)}, R));
  ASSERT_EQ(r.cf.pcs.size(), 1u) << r.cf.ToString();
  EXPECT_EQ(r.cf.pcs[0].type, PcType::kEdgeFace);
  EXPECT_EQ(r.cf.pcs[0].a, EdgeBetween(cube_, -Vector3d::UnitZ(), -Vector3d::UnitY()));
  ASSERT_EQ(r.ecs.size(), 2u);
  for (const auto& ec : r.ecs) {
    EXPECT_EQ(ec.type, EcType::kVertexFace);
    EXPECT_NEAR(std::abs(ec.point_W().x()), kHalf, 1e-12);
    EXPECT_NEAR(ec.point_W().z(), kTableTop, 1e-12);
  }
}

TEST_F(CubeOnTable, OnOneVertexIsVertexFace) {
  // The diagonal (1, 1, 1) turned onto +z: vertex (-h, -h, -h) is lowest, h sqrt(3) below.
  const Eigen::Matrix3d R =
      Eigen::Quaterniond::FromTwoVectors(Vector3d(1, 1, 1), Vector3d::UnitZ()).toRotationMatrix();
  const ContactResult r = Detect(At({0, 0, kTableTop + kHalf * std::sqrt(3.0)}, R));
  ASSERT_EQ(r.cf.pcs.size(), 1u) << r.cf.ToString();
  EXPECT_EQ(r.cf.pcs[0].type, PcType::kVertexFace);
  ASSERT_EQ(r.ecs.size(), 1u);
  EXPECT_TRUE(r.ecs[0].point_W().isApprox(Vector3d(0, 0, kTableTop), 1e-12));
}

TEST_F(CubeOnTable, EdgeCrossingTheTableEdgeIsEdgeEdge) {
  // Lowest edge along x (45 degrees about x), then tilted by beta about y so that it descends
  // beyond the table: it touches the table's edge x = 0.5, z = 0.05 at its midpoint only.
  const double beta = 0.2;
  const Eigen::Matrix3d R =
      (AngleAxisd(beta, Vector3d::UnitY()) * AngleAxisd(M_PI / 4, Vector3d::UnitX()))
          .toRotationMatrix();
  const Vector3d contact(0.5, 0.0, kTableTop);
  const ContactResult r = Detect(At(contact - R * Vector3d(0, -kHalf, -kHalf), R));
  ASSERT_EQ(r.cf.pcs.size(), 1u) << r.cf.ToString();
  EXPECT_EQ(r.cf.pcs[0].type, PcType::kEdgeEdgeCross);
  EXPECT_EQ(r.cf.pcs[0].b, EdgeBetween(table_, Vector3d::UnitZ(), Vector3d::UnitX()));
  ASSERT_EQ(r.ecs.size(), 1u);
  EXPECT_TRUE(r.ecs[0].point_W().isApprox(contact, 1e-12));
  // Normal: perpendicular to both edges, (cos b, 0, -sin b) x (0, 1, 0) up to sign, upward.
  EXPECT_TRUE(r.ecs[0].nhat_BA_W.isApprox(Vector3d(std::sin(beta), 0, std::cos(beta)), 1e-12));
}

TEST_F(CubeOnTable, TableEdgeUnderTheCubeFaceIsFaceEdge) {
  // The cube's bottom face tilted by alpha about y rests on the table's edge x = 0.5 at the
  // body point (-0.02, 0, -h); the cube overhangs towards +x.
  const double alpha = 0.3;
  const Eigen::Matrix3d R = AngleAxisd(alpha, Vector3d::UnitY()).toRotationMatrix();
  const Vector3d contact(0.5, 0.0, kTableTop);
  const ContactResult r = Detect(At(contact - R * Vector3d(-0.02, 0, -kHalf), R));
  ASSERT_EQ(r.cf.pcs.size(), 1u) << r.cf.ToString();
  EXPECT_EQ(r.cf.pcs[0].type, PcType::kFaceEdge);
  EXPECT_EQ(r.cf.pcs[0].a, FaceWithNormal(cube_, -Vector3d::UnitZ()));
  EXPECT_EQ(r.cf.pcs[0].b, EdgeBetween(table_, Vector3d::UnitZ(), Vector3d::UnitX()));
  // The table edge crosses the face's two boundary edges at y = +-h.
  ASSERT_EQ(r.ecs.size(), 2u);
  for (const auto& ec : r.ecs) {
    EXPECT_EQ(ec.type, EcType::kEdgeEdge);
    EXPECT_NEAR(ec.p_B_W.x(), 0.5, 1e-12);
    EXPECT_NEAR(std::abs(ec.p_B_W.y()), kHalf, 1e-12);
    EXPECT_TRUE(ec.nhat_BA_W.isApprox(Vector3d(std::sin(alpha), 0, std::cos(alpha)), 1e-12));
  }
}

TEST_F(CubeOnTable, VertexOnTheTableEdgeIsDegenerateVertexEdge) {
  const Eigen::Matrix3d R =
      Eigen::Quaterniond::FromTwoVectors(Vector3d(1, 1, 1), Vector3d::UnitZ()).toRotationMatrix();
  const ContactResult r = Detect(At({0.5, 0, kTableTop + kHalf * std::sqrt(3.0)}, R));
  ASSERT_EQ(r.cf.pcs.size(), 1u) << r.cf.ToString();
  EXPECT_EQ(r.cf.pcs[0].type, PcType::kVertexEdge);
  EXPECT_TRUE(IsDegenerate(r.cf.pcs[0].type));
  ASSERT_EQ(r.ecs.size(), 1u);
  EXPECT_TRUE(r.ecs[0].degenerate);
  // The normal is perpendicular to the table edge (along y).
  EXPECT_NEAR(r.ecs[0].nhat_BA_W.y(), 0.0, 1e-12);
}

TEST_F(CubeOnTable, EdgeAlongTheTableEdgeIsDegenerateParallelEdgeEdge) {
  // Turned 45 degrees about y: the lowest edge runs along y; put it on the table edge.
  const Eigen::Matrix3d R = AngleAxisd(M_PI / 4, Vector3d::UnitY()).toRotationMatrix();
  const ContactResult r = Detect(At({0.5, 0, kTableTop + kHalf * std::sqrt(2.0)}, R));
  ASSERT_EQ(r.cf.pcs.size(), 1u) << r.cf.ToString();
  EXPECT_EQ(r.cf.pcs[0].type, PcType::kEdgeEdgeParallel);
  EXPECT_EQ(r.ecs.size(), 2u);
}

TEST_F(CubeOnTable, AnEdgeOnTheTopIsCreditedToTheTableEdgeWithinTheToleranceOfIt) {
  // The lowest edge (along y) lies on the table's top, parallel to its edge x = 0.5 and a
  // little inside it. Within the tolerance of that convex edge the whole stretch belongs to
  // the edge: a parallel edge-edge contact. At 1.5 tolerances it lies over the face: edge-face
  // (and the cube's edges that rise at 45 degrees from its ends pass 1.5 / sqrt(2) tolerances
  // from the table edge, too far for a crossing).
  const double tol = DefaultTolerance(cube_, table_);
  const Eigen::Matrix3d R = AngleAxisd(M_PI / 4, Vector3d::UnitY()).toRotationMatrix();
  const double z = kTableTop + kHalf * std::sqrt(2.0);
  const ContactResult near = Detect(At({0.5 - 0.9 * tol, 0, z}, R));
  ASSERT_EQ(near.cf.pcs.size(), 1u) << near.cf.ToString();
  EXPECT_EQ(near.cf.pcs[0].type, PcType::kEdgeEdgeParallel) << near.cf.ToString();
  const ContactResult far = Detect(At({0.5 - 1.5 * tol, 0, z}, R));
  ASSERT_EQ(far.cf.pcs.size(), 1u) << far.cf.ToString();
  EXPECT_EQ(far.cf.pcs[0].type, PcType::kEdgeFace) << far.cf.ToString();
  EXPECT_EQ(far.cf.pcs[0].b, FaceWithNormal(table_, Vector3d::UnitZ()));
}

TEST_F(CubeOnTable, VertexOnTheTableCornerIsDegenerateVertexVertex) {
  const Eigen::Matrix3d R =
      Eigen::Quaterniond::FromTwoVectors(Vector3d(1, 1, 1), Vector3d::UnitZ()).toRotationMatrix();
  const ContactResult r = Detect(At({0.5, 0.5, kTableTop + kHalf * std::sqrt(3.0)}, R));
  ASSERT_EQ(r.cf.pcs.size(), 1u) << r.cf.ToString();
  EXPECT_EQ(r.cf.pcs[0].type, PcType::kVertexVertex);
}

TEST_F(CubeOnTable, ApartGivesDistanceAndClosestElements) {
  const ContactResult r = Detect(At({0, 0, kTableTop + kHalf + 0.01}));
  EXPECT_FALSE(r.in_contact());
  EXPECT_FALSE(r.penetrating);
  EXPECT_NEAR(r.distance, 0.01, 1e-12);
  // A bottom vertex of the cube over the table's top face.
  EXPECT_EQ(r.closest_a.kind, ElementKind::kVertex);
  EXPECT_EQ(r.closest_b, FaceWithNormal(table_, Vector3d::UnitZ()));
  EXPECT_NEAR(r.closest_p_A_W.z() - r.closest_p_B_W.z(), 0.01, 1e-12);
}

TEST_F(CubeOnTable, InterpenetratingGivesTheDepth) {
  const ContactResult r = Detect(At({0, 0, kTableTop + kHalf - 0.01}));
  EXPECT_TRUE(r.penetrating);
  EXPECT_NEAR(r.depth, 0.01, 1e-12);
  EXPECT_NEAR(r.distance, -0.01, 1e-12);
}

TEST_F(CubeOnTable, EdgesCrossedDeeplyAreDetectedWithoutAVertexInside) {
  // The edge-edge crossing above, pushed 5 mm below the table's edge: the two edges interlock,
  // and no vertex of either part is inside the other (the cube's edge rises out of the top face
  // at x = 0.5 - 0.005 / tan(beta), its far end hangs beyond the table).
  const double beta = 0.3, delta = 0.005;
  const Eigen::Matrix3d R =
      (AngleAxisd(beta, Vector3d::UnitY()) * AngleAxisd(M_PI / 4, Vector3d::UnitX()))
          .toRotationMatrix();
  const Vector3d crossing(0.5, 0.0, kTableTop - delta);
  const ContactResult r = Detect(At(crossing - R * Vector3d(0, -kHalf, -kHalf), R));
  EXPECT_TRUE(r.penetrating);
  // The estimate is local: at least the lines' distance delta cos(beta), at most a few times it.
  EXPECT_GE(r.depth, delta * std::cos(beta) - 1e-12);
  EXPECT_LE(r.depth, 2 * delta);
}

TEST(ContactDetector, VertexOfBUnderAFaceOfAIsFaceVertex) {
  // B is the cube turned vertex up (the diagonal (1, 1, 1) onto +z puts the vertex (h, h, h)
  // h sqrt(3) above its centre); A is a plate whose bottom face rests on that vertex.
  const ContactGeometry plate = Box(1.0, 1.0, 0.1);
  const ContactGeometry cube = Box(kSide, kSide, kSide);
  const Eigen::Matrix3d R =
      Eigen::Quaterniond::FromTwoVectors(Vector3d(1, 1, 1), Vector3d::UnitZ()).toRotationMatrix();
  const double apex = kHalf * std::sqrt(3.0);
  const ContactResult r =
      DetectContacts(plate, cube, At({0.1, 0.2, apex + 0.05}), At(Vector3d::Zero(), R));
  ASSERT_EQ(r.cf.pcs.size(), 1u) << r.cf.ToString();
  EXPECT_EQ(r.cf.pcs[0].type, PcType::kFaceVertex);
  EXPECT_EQ(r.cf.pcs[0].a, FaceWithNormal(plate, -Vector3d::UnitZ()));
  ASSERT_EQ(r.ecs.size(), 1u);
  EXPECT_EQ(r.ecs[0].type, EcType::kFaceVertex);
  EXPECT_TRUE(r.ecs[0].p_B_W.isApprox(Vector3d(0, 0, apex), 1e-12));
  EXPECT_TRUE(r.ecs[0].nhat_BA_W.isApprox(Vector3d::UnitZ(), 1e-12));  // from B up into A
}

TEST(ContactDetector, NonConvexAOverAFixedPeg) {
  // Roles of the peg-in-hole case swapped: A is the block with the through-hole, B the fixed
  // peg. Moved by -0.3536 mm in x, the hole's +x wall lies on the peg's +x face.
  const ContactGeometry block = Mesh("/parts/agh_peg_hole/4gon_box_t5mm.stl", 0.001);
  const ContactGeometry peg = Mesh("/parts/agh_peg_hole/4gon_peg.stl", 0.001);
  const ContactResult r = DetectContacts(block, peg, At({-0.0003536, 0, 0}), Pose::Identity());
  ASSERT_EQ(r.cf.pcs.size(), 1u) << r.cf.ToString();
  EXPECT_EQ(r.cf.pcs[0].type, PcType::kFaceFace);
  EXPECT_EQ(r.cf.pcs[0].a, FaceWithNormal(block, -Vector3d::UnitX(), -0.0144957));
  EXPECT_EQ(r.cf.pcs[0].b, FaceWithNormal(peg, Vector3d::UnitX()));
  EXPECT_EQ(CountEcs(r, EcType::kEdgeEdge), 4);
  for (const auto& ec : r.ecs) EXPECT_TRUE(ec.nhat_BA_W.isApprox(Vector3d::UnitX(), 1e-9));
}

TEST(ContactDetector, CubeInACornerIsThreeFaceFace) {
  const ContactGeometry cube = Box(kSide, kSide, kSide);
  const ContactGeometry corner = Mesh("/meshes/corner_block.obj");
  // The corner's inner faces are x = 0, y = 0, z = 0 bounding the removed octant.
  const ContactResult r =
      DetectContacts(cube, corner, At(Vector3d::Constant(kHalf)), Pose::Identity());
  ASSERT_EQ(r.cf.pcs.size(), 3u) << r.cf.ToString();
  for (const auto& pc : r.cf.pcs) EXPECT_EQ(pc.type, PcType::kFaceFace);
  EXPECT_EQ(r.ecs.size(), 12u);  // four corners of each cube face on each wall
  EXPECT_FALSE(r.penetrating);
}

TEST(ContactDetector, AghPegAgainstOneWallOfItsHole) {
  const ContactGeometry peg = Mesh("/parts/agh_peg_hole/4gon_peg.stl", 0.001);
  const ContactGeometry block = Mesh("/parts/agh_peg_hole/4gon_box_t5mm.stl", 0.001);
  // Hole half-width 14.4957 mm, peg half-width 14.1421 mm: shifted by the difference, the peg's
  // +x face lies on the hole's +x wall. The peg (100 mm) is longer than the block (50 mm), so
  // the contact region is the wall's height times the peg's width: its corners are where the
  // peg face's long edges cross the wall's top and bottom edges, 4 edge-edge ECs.
  const ContactResult r = DetectContacts(peg, block, At({0.0003536, 0, 0}), Pose::Identity());
  ASSERT_EQ(r.cf.pcs.size(), 1u) << r.cf.ToString();
  EXPECT_EQ(r.cf.pcs[0].type, PcType::kFaceFace);
  EXPECT_EQ(r.cf.pcs[0].a, FaceWithNormal(peg, Vector3d::UnitX()));
  EXPECT_EQ(r.cf.pcs[0].b, FaceWithNormal(block, -Vector3d::UnitX(), -0.0144957));
  ASSERT_EQ(r.ecs.size(), 4u);
  for (const auto& ec : r.ecs) {
    EXPECT_EQ(ec.type, EcType::kEdgeEdge);
    EXPECT_NEAR(std::abs(ec.point_W().z()), 0.025, 1e-9);
    EXPECT_NEAR(std::abs(ec.point_W().y()), 0.0141421, 1e-9);
    EXPECT_TRUE(ec.nhat_BA_W.isApprox(-Vector3d::UnitX(), 1e-9));
  }
}

TEST(ContactDetector, AghPegOnTheRimOverTheHoleHasANonConvexRegion) {
  const ContactGeometry peg = Mesh("/parts/agh_peg_hole/4gon_peg.stl", 0.001);
  const ContactGeometry block = Mesh("/parts/agh_peg_hole/4gon_box_t5mm.stl", 0.001);
  // Peg bottom on the block top (z = 25 mm) shifted 10 mm in x: it covers the strip
  // x in [14.4957, 24.1421] mm of the top face; the rest is over the hole.
  const ContactResult r = DetectContacts(peg, block, At({0.010, 0, 0.075}), Pose::Identity());
  ASSERT_EQ(r.cf.pcs.size(), 1u) << r.cf.ToString();
  EXPECT_EQ(r.cf.pcs[0].type, PcType::kFaceFace);
  EXPECT_EQ(CountEcs(r, EcType::kVertexFace), 2);  // the peg's corners at x = 24.1421 mm
  EXPECT_EQ(CountEcs(r, EcType::kEdgeEdge), 2);    // its edges y = +-14.1421 over the hole rim
  for (const auto& ec : r.ecs) {
    const double x = ec.type == EcType::kVertexFace ? 0.0241421 : 0.0144957;
    EXPECT_NEAR(ec.point_W().x(), x, 1e-9);
  }
}

// Invariants on random poses: moving A toward B by the separation flips contact, and the
// contact set does not change under a rigid motion of both parts together.
TEST(ContactInvariants, MovingBySeparationFlipsContact) {
  const ContactGeometry cube = Box(kSide, kSide, kSide);
  const ContactGeometry table = Box(1.0, 1.0, 0.1);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), gap(0.001, 0.05);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Matrix3d R =
        (AngleAxisd(angle(rng), Vector3d::UnitZ()) * AngleAxisd(angle(rng), Vector3d::UnitY()) *
         AngleAxisd(angle(rng), Vector3d::UnitX()))
            .toRotationMatrix();
    const Pose X = At({0.1, 0.1, kTableTop + kSide + gap(rng)}, R);
    const ContactResult apart = DetectContacts(cube, table, X, Pose::Identity());
    ASSERT_FALSE(apart.in_contact());
    const double d = apart.distance, tol = apart.tolerance;
    ASSERT_GT(d, tol);
    auto moved = [&](double by) {
      return DetectContacts(cube, table, At(X.translation() - Vector3d(0, 0, by), R),
                            Pose::Identity());
    };
    EXPECT_FALSE(moved(d - 2 * tol).in_contact());
    const ContactResult touching = moved(d - 0.5 * tol);
    EXPECT_TRUE(touching.in_contact());
    EXPECT_FALSE(touching.penetrating);
    EXPECT_TRUE(moved(d + 0.5 * tol).in_contact());
    EXPECT_TRUE(moved(d + 3 * tol).penetrating);
  }
}

TEST(ContactInvariants, ContactSetIsInvariantUnderRigidMotionOfBoth) {
  const ContactGeometry peg = Mesh("/parts/agh_peg_hole/4gon_peg.stl", 0.001);
  const ContactGeometry block = Mesh("/parts/agh_peg_hole/4gon_box_t5mm.stl", 0.001);
  const ContactGeometry cube = Box(kSide, kSide, kSide);
  const ContactGeometry corner = Mesh("/meshes/corner_block.obj");
  struct Case {
    const ContactGeometry* a;
    const ContactGeometry* b;
    Pose X_BA;
  };
  const std::vector<Case> cases = {
      {&peg, &block, At({0.0003536, 0, 0})},
      {&peg, &block, At({0.0003536, 0.0003536, 0})},
      {&peg, &block, At({0.010, 0, 0.075})},
      {&cube, &corner, At(Vector3d::Constant(kHalf))},
  };
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const Case& c : cases) {
    const ContactResult ref = DetectContacts(*c.a, *c.b, c.X_BA, Pose::Identity());
    ASSERT_TRUE(ref.in_contact());
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::Quaterniond q = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
      const Pose X_WB = At(Vector3d(u(rng), u(rng), u(rng)), q.toRotationMatrix());
      const ContactResult r = DetectContacts(*c.a, *c.b, X_WB * c.X_BA, X_WB);
      EXPECT_EQ(r.cf, ref.cf) << r.cf.ToString() << " vs " << ref.cf.ToString();
      ASSERT_EQ(r.ecs.size(), ref.ecs.size());
      for (size_t i = 0; i < r.ecs.size(); ++i) {
        EXPECT_TRUE(r.ecs[i].point_W().isApprox(X_WB * ref.ecs[i].point_W(), 1e-9));
        EXPECT_TRUE(r.ecs[i].nhat_BA_W.isApprox(X_WB.linear() * ref.ecs[i].nhat_BA_W, 1e-9));
      }
    }
  }
}

TEST(ContactDetector, WorkspaceReuseGivesIdenticalResults) {
  const ContactGeometry cube = Box(kSide, kSide, kSide);
  const ContactGeometry table = Box(1.0, 1.0, 0.1);
  ContactWorkspace ws;
  ContactResult first, again;
  const Pose X = At({0.5, 0.0, kTableTop + kHalf});
  DetectContacts(cube, table, X, Pose::Identity(), {}, ws, first);
  DetectContacts(cube, table, At({0, 0, 1}), Pose::Identity(), {}, ws, again);
  DetectContacts(cube, table, X, Pose::Identity(), {}, ws, again);
  EXPECT_EQ(first.cf, again.cf);
  ASSERT_EQ(first.ecs.size(), again.ecs.size());
  for (size_t i = 0; i < first.ecs.size(); ++i) {
    EXPECT_EQ(first.ecs[i].p_A_W, again.ecs[i].p_A_W);
  }
}

// ---- The shared rules: closure of a PC, parallel edges ----

TEST(PairInClosure, FollowsTheBoundaryElementsOfBothElements) {
  const ContactGeometry cube = Box(kSide, kSide, kSide);
  const ContactGeometry table = Box(1.0, 1.0, 0.1);
  const ElementRef bottom = FaceWithNormal(cube, -Vector3d::UnitZ());
  const ElementRef top = FaceWithNormal(table, Vector3d::UnitZ());
  const ElementRef cube_top = FaceWithNormal(cube, Vector3d::UnitZ());
  const PrincipalContact pc{PcType::kFaceFace, bottom, top};
  const auto& face = cube.poly().faces()[bottom.index];
  const ElementRef edge{ElementKind::kEdge, face.loops[0].edges[0]};
  const ElementRef vertex{ElementKind::kVertex, face.loops[0].vertices[0]};
  const ElementRef top_vertex{ElementKind::kVertex,
                              cube.poly().faces()[cube_top.index].loops[0].vertices[0]};
  EXPECT_TRUE(PairInClosure(cube, table, bottom, top, pc));
  EXPECT_TRUE(PairInClosure(cube, table, edge, top, pc));
  EXPECT_TRUE(PairInClosure(cube, table, vertex, top, pc));
  EXPECT_FALSE(PairInClosure(cube, table, top_vertex, top, pc));  // not on the bottom face
  EXPECT_FALSE(PairInClosure(cube, table, cube_top, top, pc));
  // B's side too: a vertex of B's face is in its closure, the face is not in the vertex's.
  const ElementRef table_vertex{ElementKind::kVertex,
                                table.poly().faces()[top.index].loops[0].vertices[0]};
  EXPECT_TRUE(PairInClosure(cube, table, vertex, table_vertex, pc));
  const PrincipalContact vv{PcType::kVertexVertex, vertex, table_vertex};
  EXPECT_FALSE(PairInClosure(cube, table, vertex, top, vv));
  // Against a CF: in the closure of any of its PCs.
  ContactFormation cf;
  cf.pcs = {vv, pc};
  EXPECT_TRUE(PairInClosure(cube, table, edge, top, cf));
  cf.pcs = {vv};
  EXPECT_FALSE(PairInClosure(cube, table, edge, top, cf));
}

TEST(EdgesParallel, SineTimesTheShorterLengthAgainstTheTolerance) {
  const double tol = 1e-5, la = 0.1, lb = 0.2;
  const Vector3d ua = Vector3d::UnitX();
  // Parallel while the shorter edge's far end strays at most tol: sin(angle) * 0.1 <= 1e-5.
  const double limit = std::asin(tol / la);
  for (const double angle : {0.0, 0.5 * limit, 0.99 * limit}) {
    const Vector3d ub(std::cos(angle), std::sin(angle), 0.0);
    EXPECT_TRUE(EdgesParallel(ua, ub, la, lb, tol)) << angle;
    EXPECT_TRUE(EdgesParallel(ub, ua, lb, la, tol)) << angle;   // symmetric
    EXPECT_TRUE(EdgesParallel(ua, -ub, la, lb, tol)) << angle;  // direction does not matter
  }
  for (const double angle : {1.01 * limit, 0.1, 0.5 * std::numbers::pi}) {
    const Vector3d ub(std::cos(angle), 0.0, std::sin(angle));
    EXPECT_FALSE(EdgesParallel(ua, ub, la, lb, tol)) << angle;
  }
  // The longer edge does not decide: the same angle with a shorter A is parallel again.
  const Vector3d ub(std::cos(1.5 * limit), std::sin(1.5 * limit), 0.0);
  EXPECT_FALSE(EdgesParallel(ua, ub, la, lb, tol));
  EXPECT_TRUE(EdgesParallel(ua, ub, 0.5 * la, lb, tol));
}

}  // namespace
}  // namespace cfverify::contact
