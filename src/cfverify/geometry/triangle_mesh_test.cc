#include "cfverify/geometry/triangle_mesh.h"

#include <cmath>
#include <limits>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include "cfverify/common/data_dir.h"
#include "cfverify/common/testing.h"

#include "cfverify/common/error.h"
#include "cfverify/geometry/polyhedron.h"

namespace cfverify::geometry {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using Vec3 = Eigen::Vector3d;

std::string DataPath(const std::string& relative) {
  return (RepositoryDataDir() / relative).string();
}

// Signed volume of a closed, outward-oriented mesh (divergence theorem).
double Volume(const TriangleMesh& mesh) {
  double v6 = 0.0;
  for (const auto& [a, b, c] : mesh.triangles) {
    v6 += mesh.vertices_P[a].dot(mesh.vertices_P[b].cross(mesh.vertices_P[c]));
  }
  return v6 / 6.0;
}

Eigen::AlignedBox3d Bounds(const TriangleMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (const auto& p : mesh.vertices_P) box.extend(p);
  return box;
}

TEST(TriangleMeshTest, AsciiStlIsATriangleSoup) {
  const TriangleMesh mesh = LoadTriangleMesh(DataPath("meshes/cube.stl"));
  EXPECT_EQ(mesh.triangles.size(), 12u);
  EXPECT_EQ(mesh.vertices_P.size(), 36u);  // STL stores every triangle's own 3 vertices
  EXPECT_EQ(mesh.source, DataPath("meshes/cube.stl"));
  EXPECT_DOUBLE_EQ(Volume(mesh), 8.0);  // side 2, outward counter-clockwise triangles
  EXPECT_EQ(Bounds(mesh).min(), Vec3(-0.5, 0.0, 0.5));
  EXPECT_EQ(Bounds(mesh).max(), Vec3(1.5, 2.0, 2.5));
}

TEST(TriangleMeshTest, EveryFormatGivesTheSameCube) {
  // Binary STL (float32; the coordinates are exact in float), OBJ and PLY with quads that
  // assimp triangulates, OFF with triangles.
  for (const char* file :
       {"meshes/cube_binary.stl", "meshes/cube.obj", "meshes/cube.ply", "meshes/cube.off"}) {
    SCOPED_TRACE(file);
    const TriangleMesh mesh = LoadTriangleMesh(DataPath(file));
    EXPECT_EQ(mesh.triangles.size(), 12u);
    EXPECT_DOUBLE_EQ(Volume(mesh), 8.0);
    EXPECT_EQ(Bounds(mesh).min(), Vec3(-0.5, 0.0, 0.5));
    EXPECT_EQ(Bounds(mesh).max(), Vec3(1.5, 2.0, 2.5));
  }
}

TEST(TriangleMeshTest, ScaleMultipliesEveryCoordinate) {
  const TriangleMesh m = LoadTriangleMesh(DataPath("meshes/cube.stl"), 0.25);
  EXPECT_EQ(Bounds(m).min(), Vec3(-0.125, 0.0, 0.125));
  EXPECT_DOUBLE_EQ(Volume(m), 8.0 / 64.0);
}

TEST(TriangleMeshTest, MillimetrePartsLoadWithTheirTriangleCounts) {
  // Counts from data/parts/agh_peg_hole/SOURCE.txt.
  const std::vector<std::pair<const char*, size_t>> parts = {
      {"4gon_peg.stl", 12},           {"6gon_peg.stl", 20},      {"8gon_peg.stl", 28},
      {"4gon_box_t5mm.stl", 32},      {"6gon_box_t5mm.stl", 40}, {"8gon_box_t5mm.stl", 48},
      {"insertion_box_t5mm.stl", 148}};
  for (const auto& [file, triangles] : parts) {
    SCOPED_TRACE(file);
    const TriangleMesh mesh =
        LoadTriangleMesh(DataPath(std::string("parts/agh_peg_hole/") + file), 0.001);
    EXPECT_EQ(mesh.triangles.size(), triangles);
    EXPECT_NEAR(Bounds(mesh).max().z(),
                std::string(file).find("peg") != std::string::npos ? 0.05 : 0.025, 1e-12);
  }
}

TEST(TriangleMeshTest, ZeroNegativeAndNonFiniteScaleAreInvalidArgument) {
  for (double scale : {0.0, -0.001, std::numeric_limits<double>::infinity(), std::nan("")}) {
    EXPECT_CFV_ERROR(LoadTriangleMesh(DataPath("meshes/cube.stl"), scale),
                     ErrorCode::kInvalidArgument, HasSubstr("scale must be a finite number > 0"));
  }
}

TEST(TriangleMeshTest, MissingFileIsFileNotFound) {
  EXPECT_CFV_ERROR(LoadTriangleMesh(DataPath("meshes/no_such_file.stl")), ErrorCode::kFileNotFound,
                   AllOf(HasSubstr("no_such_file.stl"), HasSubstr("no such file")));
}

TEST(TriangleMeshTest, UnknownExtensionIsUnknownFormat) {
  EXPECT_CFV_ERROR(LoadTriangleMesh(DataPath("meshes/bad/cube.xyz")), ErrorCode::kUnknownFormat,
                   HasSubstr("unknown mesh format '.xyz'"));
}

TEST(TriangleMeshTest, EmptyFileIsAnEmptyMesh) {
  EXPECT_CFV_ERROR(LoadTriangleMesh(DataPath("meshes/bad/empty.stl")), ErrorCode::kEmptyMesh,
                   AllOf(HasSubstr("empty.stl"), HasSubstr("empty")));
}

TEST(TriangleMeshTest, NanCoordinateInObjIsInvalidMesh) {
  EXPECT_CFV_ERROR(LoadTriangleMesh(DataPath("meshes/bad/cube_nan.obj")), ErrorCode::kInvalidMesh,
                   AllOf(HasSubstr("cube_nan.obj"), HasSubstr("non-finite coordinate")));
}

TEST(TriangleMeshTest, NanCoordinateInAsciiStlIsInvalidMesh) {
  EXPECT_CFV_ERROR(LoadTriangleMesh(DataPath("meshes/bad/cube_nan.stl")), ErrorCode::kInvalidMesh,
                   AllOf(HasSubstr("cube_nan.stl: vertex 0"), HasSubstr("non-finite coordinate")));
}

TEST(TriangleMeshTest, LinePrimitivesAreInvalidMesh) {
  EXPECT_CFV_ERROR(LoadTriangleMesh(DataPath("meshes/bad/lines.obj")), ErrorCode::kInvalidMesh,
                   HasSubstr("(a point or line)"));
}

// The hexagonal top and bottom of an L-shaped prism are non-convex: cut by ear clipping, the
// mesh is a closed solid of volume 3 (a fan from the first vertex would overlap the notch).
TEST(TriangleMeshTest, NonConvexPolygonsAreCutByEarClipping) {
  const TriangleMesh mesh = LoadTriangleMesh(DataPath("meshes/l_prism.obj"));
  EXPECT_EQ(mesh.triangles.size(), 2u * 4u + 6u * 2u);
  EXPECT_NEAR(Volume(mesh), 3.0, 1e-12);
  const Polyhedron poly = Polyhedron::FromMesh(mesh);
  EXPECT_EQ(poly.faces().size(), 8u);
  EXPECT_NEAR(poly.volume(), 3.0, 1e-12);
}

// assimp's PLY reader never returns on this header (found by fuzz_mesh); the loader's own
// header check refuses it first.
TEST(TriangleMeshTest, MalformedPlyHeaderIsAParseErrorNotAHang) {
  EXPECT_CFV_ERROR(LoadTriangleMesh(DataPath("meshes/bad/ply_unknown_property_type.ply")),
                   ErrorCode::kParseError,
                   AllOf(HasSubstr("ply_unknown_property_type.ply:6: invalid PLY header"),
                         HasSubstr("'property flo0'")));
}

// assimp aborts the process on this face line (found by fuzz_mesh); the loader's own OFF check
// refuses it first.
TEST(TriangleMeshTest, GarbageInAnOffFaceIsAParseErrorNotAnAbort) {
  EXPECT_CFV_ERROR(LoadTriangleMesh(DataPath("meshes/bad/off_garbage_in_face.off")),
                   ErrorCode::kParseError,
                   AllOf(HasSubstr("off_garbage_in_face.off:13: invalid OFF file"),
                         HasSubstr("is not a number")));
}

TEST(TriangleMeshTest, LimitsAreReportedWhenHit) {
  MeshLimits limits;
  limits.max_triangles = 11;  // the cube has 12
  EXPECT_CFV_ERROR(LoadTriangleMesh(DataPath("meshes/cube.stl"), 1.0, limits),
                   ErrorCode::kLimitExceeded,
                   AllOf(HasSubstr("12 triangles, over the limit of 11"),
                         HasSubstr("MeshLimits::max_triangles")));
  limits = MeshLimits{};
  limits.max_file_bytes = 100;
  EXPECT_CFV_ERROR(LoadTriangleMesh(DataPath("meshes/cube.stl"), 1.0, limits),
                   ErrorCode::kLimitExceeded, HasSubstr("the mesh file is"));
  limits.max_file_bytes = 1 << 20;
  EXPECT_EQ(LoadTriangleMesh(DataPath("meshes/cube.stl"), 1.0, limits).triangles.size(), 12u);
}

TEST(TriangleMeshTest, BoxMeshIsClosedAndOutward) {
  const TriangleMesh box = MakeBoxMesh(Vec3(1, 2, 4));
  EXPECT_EQ(box.vertices_P.size(), 8u);
  EXPECT_EQ(box.triangles.size(), 12u);
  EXPECT_DOUBLE_EQ(Volume(box), 8.0);
  EXPECT_EQ(Bounds(box).min(), Vec3(-0.5, -1, -2));
}

TEST(TriangleMeshTest, BoxMeshRejectsNonPositiveSides) {
  EXPECT_CFV_ERROR(MakeBoxMesh(Vec3(1, 0, 1)), ErrorCode::kInvalidArgument,
                   HasSubstr("every side length must be finite and > 0"));
  EXPECT_CFV_ERROR(MakeBoxMesh(Vec3(1, std::nan(""), 1)), ErrorCode::kInvalidArgument,
                   HasSubstr("every side length must be finite and > 0"));
}

TEST(TriangleMeshTest, IcosphereIsAClosedSphereOfTheRightSize) {
  for (int levels = 0; levels <= 3; ++levels) {
    const TriangleMesh m = MakeIcosphereMesh(0.05, levels);
    const int faces = 20 << (2 * levels);
    ASSERT_EQ(static_cast<int>(m.triangles.size()), faces);
    // Closed genus 0 (V - E + F = 2 with E = 3F / 2): every midpoint shared by two triangles.
    EXPECT_EQ(static_cast<int>(m.vertices_P.size()), faces / 2 + 2);
    Vec3 sum = Vec3::Zero();
    for (const Vec3& v : m.vertices_P) {
      EXPECT_NEAR(v.norm(), 0.05, 1e-15);
      sum += v;
    }
    EXPECT_LT(sum.norm(), 1e-12);  // centred
    // Outward: each triangle's normal points away from the centre.
    for (const auto& t : m.triangles) {
      const Vec3& a = m.vertices_P[t[0]];
      const Vec3 n = (m.vertices_P[t[1]] - a).cross(m.vertices_P[t[2]] - a);
      ASSERT_GT(n.dot(a), 0.0);
    }
  }
  EXPECT_CFV_ERROR(MakeIcosphereMesh(0.0, 1), ErrorCode::kInvalidArgument,
                   HasSubstr("icosphere: expected a finite radius > 0"));
  EXPECT_CFV_ERROR(MakeIcosphereMesh(1.0, -1), ErrorCode::kInvalidArgument,
                   HasSubstr("levels in [0, 10]"));
}

}  // namespace
}  // namespace cfverify::geometry
