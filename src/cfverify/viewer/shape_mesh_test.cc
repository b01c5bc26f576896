#include "cfverify/robot/shape_mesh.h"

#include <cmath>
#include <map>
#include <numbers>
#include <sstream>
#include <utility>

#include <gtest/gtest.h>

#include "cfverify/common/data_dir.h"
#include "cfverify/common/error.h"

namespace cfverify::robot {
namespace {

using Eigen::Vector3d;

// Every directed edge once, and its reverse once: closed and consistently oriented.
bool IsClosedAndOriented(const geometry::TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  for (const auto& [edge, count] : directed) {
    if (count != 1) return false;
    auto reverse = directed.find({edge.second, edge.first});
    if (reverse == directed.end() || reverse->second != 1) return false;
  }
  return !mesh.triangles.empty();
}

// Signed volume (divergence theorem): positive when the triangles face outward.
double Volume(const geometry::TriangleMesh& mesh) {
  double v = 0.0;
  for (const auto& t : mesh.triangles) {
    v += mesh.vertices_P[t[0]].dot(mesh.vertices_P[t[1]].cross(mesh.vertices_P[t[2]])) / 6.0;
  }
  return v;
}

TEST(ShapeMeshTest, CylinderIsClosedWithTheInscribedPrismVolume) {
  for (int n : {3, 8, 32, 64}) {
    const double r = 0.11, length = 0.3;
    const geometry::TriangleMesh mesh = MakeCylinderMesh(r, length, {.segments = n});
    EXPECT_TRUE(IsClosedAndOriented(mesh)) << n;
    EXPECT_EQ(mesh.triangles.size(), 4u * n);
    const double prism = 0.5 * n * r * r * std::sin(2.0 * std::numbers::pi / n) * length;
    EXPECT_NEAR(Volume(mesh), prism, 1e-12) << n;
    // Within the tessellation error of the exact cylinder.
    const double exact = std::numbers::pi * r * r * length;
    const double ratio = std::sin(2.0 * std::numbers::pi / n) * n / (2.0 * std::numbers::pi);
    EXPECT_NEAR(Volume(mesh), exact, (1.0 - ratio) * exact + 1e-12) << n;
    for (const Vector3d& v : mesh.vertices_P) {
      EXPECT_NEAR(std::abs(v.z()), 0.5 * length, 1e-15);
    }
  }
}

TEST(ShapeMeshTest, SphereIsClosedOnItsSurfaceWithNearlyItsVolume) {
  const double r = 0.075;
  const double exact = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  double previous_error = 1.0;
  for (int n : {8, 16, 32, 64}) {
    const geometry::TriangleMesh mesh = MakeSphereMesh(r, {.segments = n, .rings = n / 2});
    EXPECT_TRUE(IsClosedAndOriented(mesh)) << n;
    for (const Vector3d& v : mesh.vertices_P) EXPECT_NEAR(v.norm(), r, 1e-15);
    const double volume = Volume(mesh);
    EXPECT_LT(volume, exact);  // inscribed
    const double error = (exact - volume) / exact;
    EXPECT_LT(error, previous_error) << n;  // converges
    previous_error = error;
  }
  // The default tessellation (32 x 16) is within 2 % of the sphere.
  EXPECT_NEAR(Volume(MakeSphereMesh(r)), exact, 0.02 * exact);
}

TEST(ShapeMeshTest, RejectsNonPositiveSizes) {
  EXPECT_THROW(MakeCylinderMesh(0.0, 1.0), Error);
  EXPECT_THROW(MakeCylinderMesh(1.0, -1.0), Error);
  EXPECT_THROW(MakeSphereMesh(std::nan("")), Error);
}

std::vector<double> Numbers(const std::string& source) {
  std::istringstream in(source);
  std::string word;
  in >> word;
  std::vector<double> values;
  double x = 0.0;
  while (in >> x) values.push_back(x);
  return values;
}

TEST(ShapeMeshTest, CollisionShapeMeshesOfEveryPrimitive) {
  const std::string urdf = R"(<robot name="shapes">
    <link name="base"><collision><geometry><box size="0.1 0.2 0.3"/></geometry></collision></link>
    <link name="arm">
      <collision><geometry><cylinder radius="0.05" length="0.4"/></geometry></collision>
      <collision><origin xyz="0 0 0.3"/><geometry><sphere radius="0.06"/></geometry></collision>
    </link>
    <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
      <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  </robot>)";
  const RobotModel model = RobotModel::FromUrdfString(urdf, ".");
  const std::vector<geometry::TriangleMesh> meshes = CollisionShapeMeshes(model);
  ASSERT_EQ(meshes.size(), model.collision_shapes().size());
  ASSERT_EQ(meshes.size(), 3u);
  for (size_t k = 0; k < meshes.size(); ++k) {
    const CollisionShapeInfo& info = model.collision_shapes()[k];
    const geometry::TriangleMesh& mesh = meshes[k];
    EXPECT_TRUE(IsClosedAndOriented(mesh)) << info.source;
    const std::vector<double> size = Numbers(info.source);
    const double volume = Volume(mesh);
    switch (info.kind) {
      case ShapeKind::kBox:
        EXPECT_NEAR(volume, size[0] * size[1] * size[2], 1e-15);
        break;
      case ShapeKind::kCylinder: {
        const double exact = std::numbers::pi * size[0] * size[0] * size[1];
        EXPECT_NEAR(volume, exact, 0.01 * exact) << info.source;
        break;
      }
      case ShapeKind::kSphere: {
        const double exact = 4.0 / 3.0 * std::numbers::pi * std::pow(size[0], 3);
        EXPECT_NEAR(volume, exact, 0.02 * exact) << info.source;
        break;
      }
      case ShapeKind::kMesh:
        ADD_FAILURE() << "no mesh in this robot";
    }
  }
}

TEST(ShapeMeshTest, CollisionMeshesAreWhatFclHolds) {
  const RobotModel model =
      RobotModel::FromUrdfFile(RepositoryDataDir() / "robots/kuka_kr16_2/kr16_2.urdf");
  const std::vector<geometry::TriangleMesh> meshes = CollisionShapeMeshes(model);
  ASSERT_EQ(meshes.size(), model.collision_shapes().size());
  int num_meshes = 0;
  for (size_t k = 0; k < meshes.size(); ++k) {
    const CollisionShapeInfo& info = model.collision_shapes()[k];
    if (info.kind != ShapeKind::kMesh) continue;
    ++num_meshes;
    EXPECT_EQ(static_cast<int>(meshes[k].triangles.size()), info.num_triangles) << info.source;
    for (const auto& t : meshes[k].triangles) {
      for (int i : t) {
        ASSERT_GE(i, 0);
        ASSERT_LT(i, static_cast<int>(meshes[k].vertices_P.size()));
      }
    }
  }
  EXPECT_GT(num_meshes, 0);
}

TEST(ShapeMeshTest, ObjectShapeMeshOfEachKind) {
  EXPECT_NEAR(Volume(ObjectShapeMesh(ObjectShape::Box(Vector3d(1.0, 2.0, 3.0)))), 6.0, 1e-12);
  EXPECT_TRUE(IsClosedAndOriented(ObjectShapeMesh(ObjectShape::Cylinder(0.2, 0.5))));
  EXPECT_TRUE(IsClosedAndOriented(ObjectShapeMesh(ObjectShape::Sphere(0.2))));
  const geometry::TriangleMesh box = geometry::MakeBoxMesh(Vector3d(1.0, 1.0, 1.0));
  EXPECT_EQ(ObjectShapeMesh(ObjectShape::Mesh(box)).triangles.size(), box.triangles.size());
}

}  // namespace
}  // namespace cfverify::robot
