#include "cfverify/robot/shape_mesh.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/robot/robot_model_internal.h"

namespace cfverify::robot {

using Eigen::Vector3d;

namespace {

void CheckSize(double value, const char* what) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw Error(ErrorCode::kInvalidArgument, StrCat(what, " must be finite and > 0, got ", value));
  }
}

}  // namespace

geometry::TriangleMesh MakeCylinderMesh(double radius, double length,
                                        const ShapeMeshOptions& options) {
  CheckSize(radius, "cylinder radius");
  CheckSize(length, "cylinder length");
  const int n = std::max(options.segments, 3);
  geometry::TriangleMesh mesh;
  mesh.source = "cylinder";
  const double h = 0.5 * length;
  // Vertices: bottom ring 0..n-1, top ring n..2n-1, bottom centre 2n, top centre 2n+1.
  for (int ring = 0; ring < 2; ++ring) {
    for (int i = 0; i < n; ++i) {
      const double t = 2.0 * std::numbers::pi * i / n;
      mesh.vertices_P.emplace_back(radius * std::cos(t), radius * std::sin(t), ring ? h : -h);
    }
  }
  const int bottom = 2 * n;
  const int top = 2 * n + 1;
  mesh.vertices_P.emplace_back(0.0, 0.0, -h);
  mesh.vertices_P.emplace_back(0.0, 0.0, h);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    // Side quad, counter-clockwise seen from outside.
    mesh.triangles.push_back({i, j, n + j});
    mesh.triangles.push_back({i, n + j, n + i});
    mesh.triangles.push_back({bottom, j, i});
    mesh.triangles.push_back({top, n + i, n + j});
  }
  return mesh;
}

geometry::TriangleMesh MakeSphereMesh(double radius, const ShapeMeshOptions& options) {
  CheckSize(radius, "sphere radius");
  const int n = std::max(options.segments, 3);
  const int rings = std::max(options.rings, 2);
  geometry::TriangleMesh mesh;
  mesh.source = "sphere";
  // Vertices: south pole 0, rings 1..rings-1 of n vertices each, north pole last.
  mesh.vertices_P.emplace_back(0.0, 0.0, -radius);
  for (int r = 1; r < rings; ++r) {
    const double phi = std::numbers::pi * r / rings;  // from the south pole
    const double z = -radius * std::cos(phi);
    const double rho = radius * std::sin(phi);
    for (int i = 0; i < n; ++i) {
      const double t = 2.0 * std::numbers::pi * i / n;
      mesh.vertices_P.emplace_back(rho * std::cos(t), rho * std::sin(t), z);
    }
  }
  const int north = static_cast<int>(mesh.vertices_P.size());
  mesh.vertices_P.emplace_back(0.0, 0.0, radius);
  auto at = [n](int r, int i) { return 1 + (r - 1) * n + (i % n); };
  for (int i = 0; i < n; ++i) {
    mesh.triangles.push_back({0, at(1, i + 1), at(1, i)});
    mesh.triangles.push_back({north, at(rings - 1, i), at(rings - 1, i + 1)});
  }
  for (int r = 1; r + 1 < rings; ++r) {
    for (int i = 0; i < n; ++i) {
      mesh.triangles.push_back({at(r, i), at(r, i + 1), at(r + 1, i + 1)});
      mesh.triangles.push_back({at(r, i), at(r + 1, i + 1), at(r + 1, i)});
    }
  }
  return mesh;
}

std::vector<geometry::TriangleMesh> CollisionShapeMeshes(const RobotModel& model,
                                                         const ShapeMeshOptions& options) {
  const internal::RobotModelData& data = model.data();
  std::vector<geometry::TriangleMesh> meshes;
  meshes.reserve(data.shapes.size());
  for (size_t k = 0; k < data.shapes.size(); ++k) {
    const fcl::CollisionGeometryd* g = data.shapes[k].geometry.get();
    geometry::TriangleMesh mesh;
    if (const auto* box = dynamic_cast<const fcl::Boxd*>(g)) {
      mesh = geometry::MakeBoxMesh(box->side);
    } else if (const auto* cylinder = dynamic_cast<const fcl::Cylinderd*>(g)) {
      mesh = MakeCylinderMesh(cylinder->radius, cylinder->lz, options);
    } else if (const auto* sphere = dynamic_cast<const fcl::Sphered*>(g)) {
      mesh = MakeSphereMesh(sphere->radius, options);
    } else if (const auto* bvh = dynamic_cast<const fcl::BVHModel<fcl::OBBRSSd>*>(g)) {
      mesh.vertices_P.reserve(bvh->num_vertices);
      for (int i = 0; i < bvh->num_vertices; ++i) mesh.vertices_P.push_back(bvh->vertices[i]);
      mesh.triangles.reserve(bvh->num_tris);
      for (int i = 0; i < bvh->num_tris; ++i) {
        const fcl::Triangle& t = bvh->tri_indices[i];
        mesh.triangles.push_back(
            {static_cast<int>(t[0]), static_cast<int>(t[1]), static_cast<int>(t[2])});
      }
    } else {
      throw Error(ErrorCode::kInternal,
                  StrCat(model.source(), ": collision shape ", k, " of link '",
                         data.links[data.shapes[k].link].name, "' has an unexpected FCL type"));
    }
    mesh.source = k < data.shape_info.size() ? data.shape_info[k].source : mesh.source;
    meshes.push_back(std::move(mesh));
  }
  return meshes;
}

geometry::TriangleMesh ObjectShapeMesh(const ObjectShape& shape, const ShapeMeshOptions& options) {
  switch (shape.kind) {
    case ShapeKind::kMesh:
      return shape.mesh;
    case ShapeKind::kBox:
      return geometry::MakeBoxMesh(shape.box_size);
    case ShapeKind::kCylinder:
      return MakeCylinderMesh(shape.radius, shape.length, options);
    case ShapeKind::kSphere:
      return MakeSphereMesh(shape.radius, options);
  }
  throw Error(ErrorCode::kInternal, "ObjectShapeMesh: unknown shape kind");
}

}  // namespace cfverify::robot
