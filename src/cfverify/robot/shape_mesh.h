#pragma once

// Triangle meshes of collision shapes, for drawing them (the result viewer): the robot's link
// shapes as FCL holds them, and the primitives of environment objects. Primitives are
// tessellated; meshes are returned as loaded (scaled), triangle for triangle.

#include <vector>

#include "cfverify/geometry/triangle_mesh.h"
#include "cfverify/robot/collision.h"
#include "cfverify/robot/robot_model.h"

namespace cfverify::robot {

// How finely primitives are tessellated. The meshes are inscribed: every vertex lies on the
// exact surface, so the volume is slightly smaller (cylinder: by the factor
// sin(2 pi / n) n / (2 pi), n = segments; 0.6 % for 32).
struct ShapeMeshOptions {
  int segments = 32;  // around a cylinder's axis and a sphere's z axis; at least 3
  int rings = 16;     // a sphere's latitude bands, pole to pole; at least 2
};

// A closed, outward-oriented cylinder of `radius` and `length` along z, centred on its frame:
// `segments` side quads and two fans. Throws Error(kInvalidArgument) on a non-positive size.
geometry::TriangleMesh MakeCylinderMesh(double radius, double length,
                                        const ShapeMeshOptions& options = {});

// A closed, outward-oriented UV sphere of `radius` centred on its frame.
geometry::TriangleMesh MakeSphereMesh(double radius, const ShapeMeshOptions& options = {});

// One mesh per entry of model.collision_shapes() (same order), in the shape's own frame (place
// it with CollisionShapeInfo::X_link_shape): boxes as 12 triangles, cylinders and spheres
// tessellated, meshes with the vertices and triangles FCL holds (scale applied).
std::vector<geometry::TriangleMesh> CollisionShapeMeshes(const RobotModel& model,
                                                         const ShapeMeshOptions& options = {});

// The mesh of an environment or held object's shape, in its own frame (kMesh: a copy).
geometry::TriangleMesh ObjectShapeMesh(const ObjectShape& shape,
                                       const ShapeMeshOptions& options = {});

}  // namespace cfverify::robot
