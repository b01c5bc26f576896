#include "cfverify/robot/collision.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "cfverify/common/error.h"
#include "cfverify/geometry/triangle_mesh.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/robot/test_util.h"

namespace cfverify::robot {
namespace {

using Eigen::Vector3d;
using testing::At;
using ::testing::HasSubstr;
using testing::Kr16;
using testing::Kuka361;
using testing::Q;

bool HasPair(const std::vector<BodyPair>& pairs, std::string_view a, std::string_view b) {
  return std::any_of(pairs.begin(), pairs.end(), [&](const BodyPair& p) {
    return (p.first_name == a && p.second_name == b) || (p.first_name == b && p.second_name == a);
  });
}

std::string Describe(const std::vector<BodyPair>& pairs) {
  std::ostringstream out;
  for (const auto& p : pairs) out << "(" << p.first_name << ", " << p.second_name << ") ";
  return out.str();
}

// --- Free configurations ----------------------------------------------------------------------

TEST(Collision, Kuka361HomeIsFree) {
  CollisionScene scene(Kuka361(), {});
  CollisionWorkspace ws(scene);
  EXPECT_EQ(FindFirstCollision(scene, ws, Eigen::VectorXd::Zero(6)), std::nullopt);
}

TEST(Collision, Kr16HomeIsFree) {
  CollisionScene scene(Kr16(), {});
  CollisionWorkspace ws(scene);
  const auto pairs = FindAllCollisions(scene, ws, Eigen::VectorXd::Zero(6));
  EXPECT_TRUE(pairs.empty()) << Describe(pairs);
}

TEST(Collision, AdjacentAndSameBodyPairsAreNotChecked) {
  CollisionScene scene(Kr16(), {});
  // Bodies base_link, link_1..link_6 (tool0 and base carry no geometry): 21 pairs minus the 6
  // adjacent ones.
  EXPECT_EQ(scene.num_bodies(), 7);
  EXPECT_EQ(scene.checked_pairs().size(), 15u);
  for (const auto& [a, b] : scene.checked_pairs()) {
    const int la = Kr16().FindLink(scene.body_name(a));
    const int lb = Kr16().FindLink(scene.body_name(b));
    EXPECT_GE(std::abs(Kr16().links()[la].body - Kr16().links()[lb].body), 2)
        << scene.body_name(a) << " " << scene.body_name(b);
  }
}

// --- A link inside an obstacle --------------------------------------------------------------

TEST(Collision, Kuka361UpperArmThroughATableIsNamed) {
  // At q = 0 the upper arm (link_2's box) spans z 1.06..1.46; link_1 ends at z 1.18 and link_3
  // starts at z 1.39. A 0.1 m thick slab at z 1.24..1.34 cuts link_2 only.
  CollisionSceneSpec spec;
  spec.environment.push_back(
      {"table", ObjectShape::Box(Vector3d(0.4, 0.4, 0.1)), At(Vector3d(0, 0, 1.29))});
  CollisionScene scene(Kuka361(), spec);
  CollisionWorkspace ws(scene);
  const auto first = FindFirstCollision(scene, ws, Eigen::VectorXd::Zero(6));
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->first_name, "link_2");
  EXPECT_EQ(first->second_name, "table");
  const auto all = FindAllCollisions(scene, ws, Eigen::VectorXd::Zero(6));
  ASSERT_EQ(all.size(), 1u) << Describe(all);
  // Raised by 0.4 m the slab is above the wrist: free.
  CollisionSceneSpec high;
  high.environment.push_back(
      {"table", ObjectShape::Box(Vector3d(0.4, 0.4, 0.1)), At(Vector3d(0, 0, 2.5))});
  CollisionScene high_scene(Kuka361(), high);
  CollisionWorkspace high_ws(high_scene);
  EXPECT_EQ(FindFirstCollision(high_scene, high_ws, Eigen::VectorXd::Zero(6)), std::nullopt);
}

TEST(Collision, Kr16MeshLinkInsideABoxIsNamed) {
  // A box around link_3's mesh (its vertices' world AABB, grown by 1 cm): the mesh lies inside
  // the solid box, so FCL reports it.
  const Eigen::VectorXd q = Q({0.3, -0.8, 0.6, 0.4, 0.9, -0.2});
  RobotWorkspace rws(Kr16());
  const Pose X_link3 = ComputeLinkPoses(Kr16(), rws, q)[Kr16().FindLink("link_3")];
  const auto& shapes = Kr16().collision_shapes();
  const auto shape = std::find_if(shapes.begin(), shapes.end(), [](const CollisionShapeInfo& s) {
    return Kr16().links()[s.link].name == "link_3";
  });
  ASSERT_NE(shape, shapes.end());
  const geometry::TriangleMesh mesh = geometry::LoadTriangleMesh(shape->source);
  Eigen::AlignedBox3d box;
  for (const Vector3d& v : mesh.vertices_P) box.extend(X_link3 * (shape->X_link_shape * v));
  CollisionSceneSpec spec;
  spec.environment.push_back(
      {"crate", ObjectShape::Box(box.sizes() + Vector3d::Constant(0.02)), At(box.center())});
  CollisionScene scene(Kr16(), spec);
  CollisionWorkspace ws(scene);
  const auto all = FindAllCollisions(scene, ws, q);
  EXPECT_TRUE(HasPair(all, "link_3", "crate")) << Describe(all);
  for (const auto& p : all) EXPECT_EQ(p.second_name, "crate");  // no self-collision here
}

TEST(Collision, MeshObstacleAgainstTheFlange) {
  // A 10 cm mesh cube centred 4.5 cm beyond KR16's flange point: its face 0.5 cm behind the
  // flange plane cuts link_6's flange disk (the last 12 mm before the flange).
  RobotWorkspace rws(Kr16());
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  const Pose X_tool = ForwardKinematics(Kr16(), rws, q);
  CollisionSceneSpec spec;
  spec.environment.push_back({"B",
                              ObjectShape::Mesh(geometry::MakeBoxMesh(Vector3d::Constant(0.1))),
                              X_tool * At(Vector3d(0, 0, 0.045))});
  CollisionScene scene(Kr16(), spec);
  CollisionWorkspace ws(scene);
  const auto first = FindFirstCollision(scene, ws, q);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->first_name, "link_6");
  EXPECT_EQ(first->second_name, "B");
  // 0.3 m further out along the tool axis it is free.
  CollisionSceneSpec far = spec;
  far.environment[0].X_base_object = X_tool * At(Vector3d(0, 0, 0.3));
  CollisionScene far_scene(Kr16(), far);
  CollisionWorkspace far_ws(far_scene);
  EXPECT_EQ(FindFirstCollision(far_scene, far_ws, q), std::nullopt);
}

TEST(Collision, MeshInsideMeshIsNotSeenButInsideSolidPrimitiveIs) {
  // The documented pitfall: centred on the flange, a 10 cm cube encloses link_6's whole disk
  // (radius 39 mm, 12 mm thick). As a triangle mesh it touches none of link_6's triangles: not
  // reported. As a solid box primitive it is.
  RobotWorkspace rws(Kr16());
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  const Pose X_tool = ForwardKinematics(Kr16(), rws, q);
  for (const bool as_mesh : {true, false}) {
    CollisionSceneSpec spec;
    spec.environment.push_back(
        {"B",
         as_mesh ? ObjectShape::Mesh(geometry::MakeBoxMesh(Vector3d::Constant(0.1)))
                 : ObjectShape::Box(Vector3d::Constant(0.1)),
         X_tool});
    CollisionScene scene(Kr16(), spec);
    CollisionWorkspace ws(scene);
    EXPECT_EQ(HasPair(FindAllCollisions(scene, ws, q), "link_6", "B"), !as_mesh);
  }
}

TEST(Collision, ExcludedPairIsSkipped) {
  CollisionSceneSpec spec;
  spec.environment.push_back(
      {"table", ObjectShape::Box(Vector3d(0.4, 0.4, 0.1)), At(Vector3d(0, 0, 1.29))});
  spec.excluded_pairs = {{"table", "link_2"}};
  CollisionScene scene(Kuka361(), spec);
  CollisionWorkspace ws(scene);
  EXPECT_EQ(FindFirstCollision(scene, ws, Eigen::VectorXd::Zero(6)), std::nullopt);
}

// --- The arm folded onto itself ---------------------------------------------------------------

TEST(Collision, Kuka361FoldedArmHitsItsColumn) {
  // q2 = 90 deg, q3 = 2.39 rad: by the wrist-centre formula dWh = 0.48 + 0.645 sin(q2 + q3)
  // = 0.009, dWv = 0.645 cos(q2 + q3) = -0.441: the wrist centre is at (0, 0.009, 0.579),
  // inside link_1's column (radius 0.25, z 0.5..0.95), and so is the wrist sphere (link_5).
  const Eigen::VectorXd q = Q({0, M_PI / 2, 2.39, 0, 0, 0});
  const double dWh = 0.48 * std::sin(q[1]) + 0.645 * std::sin(q[1] + q[2]);
  const double dWv = 0.48 * std::cos(q[1]) + 0.645 * std::cos(q[1] + q[2]);
  ASSERT_LT(std::abs(dWh) + 0.075, 0.25);
  ASSERT_GT(1.02 + dWv - 0.075, 0.5);
  ASSERT_LT(1.02 + dWv + 0.075, 0.95);
  CollisionScene scene(Kuka361(), {});
  CollisionWorkspace ws(scene);
  const auto all = FindAllCollisions(scene, ws, q);
  EXPECT_TRUE(HasPair(all, "link_5", "link_1")) << Describe(all);
  EXPECT_TRUE(FindFirstCollision(scene, ws, q).has_value());
  // Without self-collision checking nothing is reported.
  CollisionSceneSpec no_self;
  no_self.self_collision = false;
  CollisionScene quiet(Kuka361(), no_self);
  CollisionWorkspace quiet_ws(quiet);
  EXPECT_EQ(FindFirstCollision(quiet, quiet_ws, q), std::nullopt);
}

// Parity of the crossings of the ray p + t d (t > 0) with the closed triangle surface: odd means
// inside. An independent check of FCL (Moller-Trumbore).
bool InsideClosedMesh(const geometry::TriangleMesh& mesh, const Pose& X, const Vector3d& p) {
  const Vector3d d = Vector3d(0.5377, 0.3189, 0.7808).normalized();  // generic direction
  int crossings = 0;
  for (const auto& t : mesh.triangles) {
    const Vector3d a = X * mesh.vertices_P[t[0]];
    const Vector3d b = X * mesh.vertices_P[t[1]];
    const Vector3d c = X * mesh.vertices_P[t[2]];
    const Vector3d e1 = b - a, e2 = c - a, h = d.cross(e2);
    const double det = e1.dot(h);
    if (std::abs(det) < 1e-14) continue;
    const Vector3d s = p - a;
    const double u = s.dot(h) / det;
    const Vector3d qv = s.cross(e1);
    const double v = d.dot(qv) / det;
    const double dist = e2.dot(qv) / det;
    if (u >= 0 && v >= 0 && u + v <= 1 && dist > 0) ++crossings;
  }
  return crossings % 2 == 1;
}

TEST(Collision, Kr16FoldedArmHitsItsColumn) {
  // A3 folded to 2.68 rad (its limit is 2.6878) brings the wrist down into the column. By
  // construction (ray-parity point-in-mesh, independent of FCL): some vertices of link_5's
  // closed, connected mesh lie inside link_1's closed mesh and some outside, so the two surfaces
  // cross.
  const Eigen::VectorXd q = Q({0, 0, 2.68, 0, 0, 0});
  RobotWorkspace rws(Kr16());
  const std::vector<Pose> X_links = ComputeLinkPoses(Kr16(), rws, q);
  auto mesh_of = [](const std::string& link) {
    for (const auto& s : Kr16().collision_shapes()) {
      if (Kr16().links()[s.link].name == link) return geometry::LoadTriangleMesh(s.source);
    }
    return geometry::TriangleMesh{};
  };
  const geometry::TriangleMesh link1 = mesh_of("link_1");
  const geometry::TriangleMesh link5 = mesh_of("link_5");
  const Pose X1 = X_links[Kr16().FindLink("link_1")];
  const Pose X5 = X_links[Kr16().FindLink("link_5")];
  int inside = 0, outside = 0;
  for (const Vector3d& v : link5.vertices_P) {
    (InsideClosedMesh(link1, X1, X5 * v) ? inside : outside)++;
  }
  ASSERT_GT(inside, 0) << "the construction no longer puts link_5 into link_1";
  ASSERT_GT(outside, 0);
  CollisionScene scene(Kr16(), {});
  CollisionWorkspace ws(scene);
  const auto all = FindAllCollisions(scene, ws, q);
  EXPECT_TRUE(HasPair(all, "link_5", "link_1")) << Describe(all);
  EXPECT_TRUE(FindFirstCollision(scene, ws, q, kSelfPairs).has_value());
  EXPECT_FALSE(FindFirstCollision(scene, ws, q, kEnvironmentPairs).has_value());
}

// --- The held part ----------------------------------------------------------------------------

CollisionSceneSpec HeldBar(const Pose& X_tip_A, bool ignore_holding_body = true) {
  CollisionSceneSpec spec;
  HeldObject held;
  held.shape = ObjectShape::Box(Vector3d(0.04, 0.04, 0.3));
  held.X_tip_A = X_tip_A;
  held.ignore_holding_body = ignore_holding_body;
  spec.held = held;
  return spec;
}

TEST(Collision, HeldPartPointingAwayIsFree) {
  // Kuka 361 at q = 0: the bar spans 0..0.3 m beyond the flange, away from the arm.
  CollisionScene scene(Kuka361(), HeldBar(At(Vector3d(0, 0, 0.15))));
  CollisionWorkspace ws(scene);
  EXPECT_EQ(FindFirstCollision(scene, ws, Eigen::VectorXd::Zero(6)), std::nullopt);
}

TEST(Collision, HeldPartThroughTheWristIsNamed) {
  // Centred 0.3 m behind the flange, the bar spans 0.03..0.33 m below the wrist centre: it cuts
  // the wrist sphere (link_5, radius 0.075) and the forearm tube (link_4, 0.145..0.345 below).
  CollisionScene scene(Kuka361(), HeldBar(At(Vector3d(0, 0, -0.3))));
  CollisionWorkspace ws(scene);
  const auto all = FindAllCollisions(scene, ws, Eigen::VectorXd::Zero(6));
  EXPECT_TRUE(HasPair(all, "link_4", "A")) << Describe(all);
  EXPECT_TRUE(HasPair(all, "link_5", "A")) << Describe(all);
  EXPECT_FALSE(HasPair(all, "link_6", "A"));
}

TEST(Collision, HoldingBodyIsIgnoredUnlessAsked) {
  // An 8 cm cube centred on the flange overlaps the flange disk (link_6, 0.09..0.12 above the
  // wrist centre) but not the wrist sphere (up to 0.075).
  auto spec = [](bool ignore) {
    CollisionSceneSpec s;
    HeldObject held;
    held.shape = ObjectShape::Box(Vector3d::Constant(0.08));
    held.ignore_holding_body = ignore;
    s.held = held;
    return s;
  };
  CollisionScene ignoring(Kuka361(), spec(true));
  CollisionWorkspace ws1(ignoring);
  EXPECT_EQ(FindFirstCollision(ignoring, ws1, Eigen::VectorXd::Zero(6)), std::nullopt);
  CollisionScene checking(Kuka361(), spec(false));
  CollisionWorkspace ws2(checking);
  const auto first = FindFirstCollision(checking, ws2, Eigen::VectorXd::Zero(6));
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->first_name, "link_6");
  EXPECT_EQ(first->second_name, "A");
}

TEST(Collision, HeldPartAgainstListedObstacle) {
  CollisionSceneSpec spec = HeldBar(At(Vector3d(0, 0, 0.15)));
  // A post at the bar's far end, clear of the robot.
  spec.environment.push_back(
      {"post", ObjectShape::Cylinder(0.05, 0.2), At(Vector3d(0, 0, 2.265 + 0.28))});
  {
    CollisionScene scene(Kuka361(), spec);  // A is not checked against the post by default
    CollisionWorkspace ws(scene);
    EXPECT_EQ(FindFirstCollision(scene, ws, Eigen::VectorXd::Zero(6)), std::nullopt);
  }
  spec.held->check_against = {"post"};
  CollisionScene scene(Kuka361(), spec);
  CollisionWorkspace ws(scene);
  const auto first = FindFirstCollision(scene, ws, Eigen::VectorXd::Zero(6));
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->first_name, "A");
  EXPECT_EQ(first->second_name, "post");
}

// --- Distances --------------------------------------------------------------------------------

TEST(CollisionDistance, PedestalToABoxByHand) {
  // Kuka 361 at q = 0: the pedestal (radius 0.35, z 0..0.5) is the nearest body to a 0.2 m box
  // centred at (1, 0, 0.25): its face at x = 0.9 is 0.55 m away. (The column, radius 0.25 from
  // z = 0.5, is sqrt(0.65^2 + 0.15^2) = 0.667 m away.)
  CollisionSceneSpec spec;
  spec.environment.push_back(
      {"box", ObjectShape::Box(Vector3d::Constant(0.2)), At(Vector3d(1.0, 0, 0.25))});
  CollisionScene scene(Kuka361(), spec);
  CollisionWorkspace ws(scene);
  const DistanceReport d =
      ComputeMinimumDistance(scene, ws, Eigen::VectorXd::Zero(6), kEnvironmentPairs);
  EXPECT_NEAR(d.distance, 0.55, 1e-6);
  EXPECT_EQ(d.pair.first_name, "base_link");
  EXPECT_EQ(d.pair.second_name, "box");
  EXPECT_NEAR(d.p_base_first.x(), 0.35, 1e-5);
  EXPECT_NEAR(d.p_base_second.x(), 0.9, 1e-5);
  EXPECT_NEAR((d.p_base_first - d.p_base_second).norm(), d.distance, 1e-5);
}

TEST(CollisionDistance, MeshLinkToMeshObstacleIsConsistent) {
  // KR16 at q = 0 and a mesh cube 0.2 m beyond the flange along the tool axis: the flange
  // (link_6) is nearest, about 0.2 - 0.05 = 0.15 m away (link_6's disk ends at the flange).
  RobotWorkspace rws(Kr16());
  const Pose X_tool = ForwardKinematics(Kr16(), rws, Eigen::VectorXd::Zero(6));
  CollisionSceneSpec spec;
  spec.environment.push_back({"B",
                              ObjectShape::Mesh(geometry::MakeBoxMesh(Vector3d::Constant(0.1))),
                              X_tool * At(Vector3d(0, 0, 0.2))});
  CollisionScene scene(Kr16(), spec);
  CollisionWorkspace ws(scene);
  const DistanceReport d =
      ComputeMinimumDistance(scene, ws, Eigen::VectorXd::Zero(6), kEnvironmentPairs);
  EXPECT_EQ(d.pair.first_name, "link_6");
  EXPECT_NEAR(d.distance, 0.15, 2e-3);
  EXPECT_NEAR((d.p_base_first - d.p_base_second).norm(), d.distance, 1e-9);
}

TEST(CollisionDistance, SelfPairsCountByDefault) {
  // Kuka 361 at q = 0: the elbow housing (link_3, radius 0.11 about z = 1.5) and the shoulder
  // housing (link_1, radius 0.16 about z = 1.02) are the nearest non-adjacent pair:
  // 1.5 - 0.11 - 1.18 = 0.21 m.
  CollisionScene scene(Kuka361(), {});
  CollisionWorkspace ws(scene);
  const DistanceReport d = ComputeMinimumDistance(scene, ws, Eigen::VectorXd::Zero(6));
  EXPECT_NEAR(d.distance, 0.21, 1e-6);
  EXPECT_EQ(d.pair.first_name, "link_3");
  EXPECT_EQ(d.pair.second_name, "link_1");
}

TEST(CollisionDistance, ZeroWhenColliding) {
  CollisionSceneSpec spec;
  spec.environment.push_back(
      {"table", ObjectShape::Box(Vector3d(0.4, 0.4, 0.1)), At(Vector3d(0, 0, 1.29))});
  CollisionScene scene(Kuka361(), spec);
  CollisionWorkspace ws(scene);
  const DistanceReport d = ComputeMinimumDistance(scene, ws, Eigen::VectorXd::Zero(6));
  EXPECT_EQ(d.distance, 0.0);
  EXPECT_EQ(d.pair.first_name, "link_2");
}

TEST(Collision, ThreadsWithOwnWorkspacesAgree) {
  // One immutable scene shared by two threads, one workspace each.
  CollisionSceneSpec spec;
  spec.environment.push_back({"B",
                              ObjectShape::Mesh(geometry::MakeBoxMesh(Vector3d(0.6, 0.6, 0.4))),
                              At(Vector3d(1.0, 0.0, 0.3))});
  const CollisionScene scene(Kr16(), spec);
  std::mt19937_64 rng(77);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < 200; ++i) qs.push_back(testing::RandomJointVector(Kr16(), rng));
  std::vector<int> expected;
  {
    CollisionWorkspace ws(scene);
    for (const auto& q : qs) expected.push_back(FindFirstCollision(scene, ws, q) ? 1 : 0);
  }
  std::vector<int> mismatches(2, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      CollisionWorkspace ws(scene);
      for (size_t i = 0; i < qs.size(); ++i) {
        if ((FindFirstCollision(scene, ws, qs[i]) ? 1 : 0) != expected[i]) ++mismatches[t];
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(mismatches[0] + mismatches[1], 0);
  EXPECT_GT(std::count(expected.begin(), expected.end(), 1), 10);  // both answers occur
  EXPECT_GT(std::count(expected.begin(), expected.end(), 0), 10);
}

// --- Pairs within a margin -----------------------------------------------------------------

// Kuka 361 at q = 0 with two obstacles at gaps derived by hand: a 0.2 m box centred at
// (1, 0, 0.25) is 0.55 m from the pedestal (base_link, radius 0.35) and 0.667 m from the column;
// a ball of radius 0.1 centred 0.15 m above the flange (z 2.265) is 0.05 m from the flange disk
// (link_6, top face at z 2.265), 0.095 m from the wrist sphere (link_5, radius 0.075 about
// z 2.145), 0.315 m from the forearm tube (link_4, up to z 2.0) and 0.54 m from link_3's tube
// (up to z 1.775).
CollisionSceneSpec BoxAndBall() {
  CollisionSceneSpec spec;
  spec.environment.push_back(
      {"box", ObjectShape::Box(Vector3d::Constant(0.2)), At(Vector3d(1.0, 0, 0.25))});
  spec.environment.push_back(
      {"ball", ObjectShape::Sphere(0.1), At(Vector3d(0, 0, 2.265 + 0.05 + 0.1))});
  return spec;
}

void ExpectWithin(const std::optional<PairWithin>& found, std::string_view first,
                  std::string_view second, double distance, double tolerance = 1e-6) {
  ASSERT_TRUE(found.has_value()) << "expected (" << first << ", " << second << ")";
  EXPECT_EQ(found->pair.first_name, first);
  EXPECT_EQ(found->pair.second_name, second);
  EXPECT_NEAR(found->distance, distance, tolerance);
}

TEST(CollisionWithin, GapsByHandJustBelowAndAbove) {
  CollisionScene scene(Kuka361(), BoxAndBall());
  CollisionWorkspace ws(scene);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  EXPECT_EQ(FindFirstWithin(scene, ws, q, 0.049, kEnvironmentPairs), std::nullopt);
  ExpectWithin(FindFirstWithin(scene, ws, q, 0.051, kEnvironmentPairs), "link_6", "ball", 0.05);
  // Within 0.2 m: link_5 (0.095) comes before link_6 (0.05) in checked_pairs() order.
  ExpectWithin(FindFirstWithin(scene, ws, q, 0.2, kEnvironmentPairs), "link_5", "ball", 0.095);
  EXPECT_EQ(FindFirstWithin(scene, ws, q, 0.094, kEnvironmentPairs)->pair.first_name, "link_6");
  // Within 0.56 m the pedestal and the box (0.55) come first of all.
  ExpectWithin(FindFirstWithin(scene, ws, q, 0.56, kEnvironmentPairs), "base_link", "box", 0.55);
  ExpectWithin(FindFirstWithin(scene, ws, q, 0.32, kEnvironmentPairs), "link_4", "ball", 0.315);
  ExpectWithin(FindFirstWithin(scene, ws, q, 0.31, kEnvironmentPairs), "link_5", "ball", 0.095);
}

TEST(CollisionWithin, CollidingPairIsAtDistanceZero) {
  // The slab through the upper arm (Kuka361UpperArmThroughATable), 0.06 m above the shoulder
  // housing (link_1, up to z 1.18), which comes first in checked_pairs() order.
  CollisionSceneSpec spec;
  spec.environment.push_back(
      {"table", ObjectShape::Box(Vector3d(0.4, 0.4, 0.1)), At(Vector3d(0, 0, 1.29))});
  CollisionScene scene(Kuka361(), spec);
  CollisionWorkspace ws(scene);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  // (FCL's GJK is 2.5e-5 m off on the housing's curved side.)
  ExpectWithin(FindFirstWithin(scene, ws, q, 0.07), "link_1", "table", 0.06, 1e-4);
  for (const double margin : {0.0, 1e-4, 0.01, 0.05}) {
    SCOPED_TRACE(margin);
    const auto found = FindFirstWithin(scene, ws, q, margin);
    ASSERT_TRUE(found.has_value());
    EXPECT_EQ(found->pair.first_name, "link_2");
    EXPECT_EQ(found->pair.second_name, "table");
    EXPECT_EQ(found->distance, 0.0);
  }
}

TEST(CollisionWithin, KindsFilter) {
  // At q = 0: link_3 is 0.21 m from link_1 (SelfPairsCountByDefault). A 0.3 m bar held on the
  // flange (z 2.265..2.565) is 0.045 m from the wrist sphere (top at z 2.22) and 0.03 m from a
  // post whose bottom is at z 2.595; the post is 0.33 m from the flange disk. (A box: FCL's
  // default GJK solver, libccd, puts a cylinder post 0.349 m from the flange disk.)
  CollisionSceneSpec spec = HeldBar(At(Vector3d(0, 0, 0.15)));
  spec.environment.push_back(
      {"post", ObjectShape::Box(Vector3d(0.1, 0.1, 0.2)), At(Vector3d(0, 0, 2.565 + 0.03 + 0.1))});
  spec.held->check_against = {"post"};
  CollisionScene scene(Kuka361(), spec);
  CollisionWorkspace ws(scene);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  ExpectWithin(FindFirstWithin(scene, ws, q, 0.04, kHeldPairs), "A", "post", 0.03);
  ExpectWithin(FindFirstWithin(scene, ws, q, 0.04), "A", "post", 0.03);
  EXPECT_EQ(FindFirstWithin(scene, ws, q, 0.04, kEnvironmentPairs | kSelfPairs), std::nullopt);
  // Links against A come before A against the objects.
  ExpectWithin(FindFirstWithin(scene, ws, q, 0.05, kHeldPairs), "link_5", "A", 0.045);
  ExpectWithin(FindFirstWithin(scene, ws, q, 0.3, kSelfPairs), "link_3", "link_1", 0.21);
  EXPECT_EQ(FindFirstWithin(scene, ws, q, 0.2, kSelfPairs), std::nullopt);
  ExpectWithin(FindFirstWithin(scene, ws, q, 0.34, kEnvironmentPairs), "link_6", "post", 0.33);
  EXPECT_EQ(FindFirstWithin(scene, ws, q, 0.32, kEnvironmentPairs), std::nullopt);
  EXPECT_EQ(FindFirstWithin(scene, ws, q, 1.0, 0u), std::nullopt);  // no kind: nothing checked
}

// Kuka 361 with a crate in front of it and a bar in its hand, checked against the crate: random
// postures collide, come close or stay clear.
CollisionSceneSpec CrateAndBar() {
  CollisionSceneSpec spec = HeldBar(At(Vector3d(0, 0, 0.15)));
  spec.environment.push_back(
      {"crate", ObjectShape::Box(Vector3d(0.6, 0.6, 0.5)), At(Vector3d(0.0, 1.0, 0.8))});
  spec.held->check_against = {"crate"};
  return spec;
}

TEST(CollisionWithin, MarginZeroAnswersAsFindFirstCollision) {
  CollisionScene scene(Kuka361(), CrateAndBar());
  CollisionWorkspace ws(scene);
  std::mt19937_64 rng(2024);
  int colliding = 0;
  for (int i = 0; i < 400; ++i) {
    const Eigen::VectorXd q = testing::RandomJointVector(Kuka361(), rng);
    for (const unsigned kinds : {unsigned{kAllPairs}, unsigned{kEnvironmentPairs | kHeldPairs}}) {
      const auto collision = FindFirstCollision(scene, ws, q, kinds);
      const auto within = FindFirstWithin(scene, ws, q, 0.0, kinds);
      ASSERT_EQ(collision.has_value(), within.has_value()) << q.transpose();
      if (!collision) continue;
      ++colliding;
      EXPECT_EQ(collision->first, within->pair.first);
      EXPECT_EQ(collision->second, within->pair.second);
      EXPECT_EQ(within->distance, 0.0);
    }
  }
  EXPECT_GT(colliding, 40);
  EXPECT_LT(colliding, 760);
}

TEST(CollisionWithin, AgreesWithMinimumDistanceOnRandomPostures) {
  // FindFirstWithin(m) finds a pair iff the minimum distance is < m; the pair it names is closer
  // than m and no closer than the minimum. Postures within 1e-6 of a margin are skipped (ties).
  CollisionScene scene(Kuka361(), CrateAndBar());
  CollisionWorkspace ws(scene);
  std::mt19937_64 rng(99);
  int found_count = 0, clear_count = 0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::VectorXd q = testing::RandomJointVector(Kuka361(), rng);
    for (const unsigned kinds : {unsigned{kAllPairs}, unsigned{kEnvironmentPairs | kHeldPairs}}) {
      const double d = ComputeMinimumDistance(scene, ws, q, kinds).distance;
      for (const double m : {0.02, 0.1, 0.3}) {
        if (std::abs(d - m) < 1e-6) continue;
        const auto found = FindFirstWithin(scene, ws, q, m, kinds);
        ASSERT_EQ(found.has_value(), d < m) << "d " << d << " m " << m << " q " << q.transpose();
        if (!found) {
          ++clear_count;
          continue;
        }
        ++found_count;
        EXPECT_LT(found->distance, m);
        EXPECT_GE(found->distance, d - 1e-9);
      }
    }
  }
  EXPECT_GT(found_count, 100);
  EXPECT_GT(clear_count, 100);
}

TEST(CollisionWithin, MarginMustBeANumberAtLeastZero) {
  CollisionScene scene(Kuka361(), {});
  CollisionWorkspace ws(scene);
  for (const double margin : {-0.01, std::nan("")}) {
    try {
      FindFirstWithin(scene, ws, Eigen::VectorXd::Zero(6), margin);
      ADD_FAILURE() << "expected an error for margin " << margin;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
      EXPECT_THAT(e.what(), HasSubstr("margin"));
    }
  }
}

// --- Bad input --------------------------------------------------------------------------------

template <typename F>
void ExpectInvalid(F&& f, const std::string& substring) {
  try {
    f();
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    EXPECT_THAT(e.what(), HasSubstr(substring));
  }
}

TEST(CollisionErrors, NamesMustBeUniqueAndKnown) {
  CollisionSceneSpec dup;
  dup.environment.push_back({"t", ObjectShape::Box(Vector3d::Ones()), Pose::Identity()});
  dup.environment.push_back({"t", ObjectShape::Box(Vector3d::Ones()), Pose::Identity()});
  ExpectInvalid([&] { CollisionScene(Kr16(), dup); }, "'t' is used twice");
  CollisionSceneSpec link_name;
  link_name.environment.push_back({"link_2", ObjectShape::Box(Vector3d::Ones()), Pose::Identity()});
  ExpectInvalid([&] { CollisionScene(Kr16(), link_name); }, "'link_2' is a link of the robot");
  CollisionSceneSpec unknown;
  unknown.excluded_pairs = {{"link_2", "tabel"}};
  ExpectInvalid([&] { CollisionScene(Kr16(), unknown); }, "'tabel'");
}

TEST(CollisionErrors, InvalidShapes) {
  CollisionSceneSpec flat;
  flat.environment.push_back({"plate", ObjectShape::Box(Vector3d(1, 1, 0)), Pose::Identity()});
  ExpectInvalid([&] { CollisionScene(Kr16(), flat); }, "environment object 'plate': box size");
  CollisionSceneSpec empty;
  empty.environment.push_back({"ghost", ObjectShape::Mesh({}), Pose::Identity()});
  ExpectInvalid([&] { CollisionScene(Kr16(), empty); }, "mesh has no triangles");
}

TEST(CollisionErrors, WrongJointCount) {
  CollisionScene scene(Kr16(), {});
  CollisionWorkspace ws(scene);
  ExpectInvalid([&] { FindFirstCollision(scene, ws, Eigen::VectorXd::Zero(7)); },
                "expected 6 joint values, got 7");
}

}  // namespace
}  // namespace cfverify::robot
