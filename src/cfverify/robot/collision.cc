// Robot-link collision checking with FCL 0.7, through its geometry + transform overloads of
// collide() and distance(), so that the geometry stays shared and const: FCL's CollisionObject
// constructor writes into its (shared) geometry (computeLocalAABB), which would race between
// threads building workspaces.

#include "cfverify/robot/collision.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_request.h>
#include <fcl/narrowphase/collision_result.h>
#include <fcl/narrowphase/distance.h>
#include <fcl/narrowphase/distance_request.h>
#include <fcl/narrowphase/distance_result.h>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/robot/robot_model_internal.h"

namespace cfverify::robot {

using Eigen::Vector3d;

ObjectShape ObjectShape::Mesh(geometry::TriangleMesh mesh) {
  ObjectShape s;
  s.kind = ShapeKind::kMesh;
  s.mesh = std::move(mesh);
  return s;
}

ObjectShape ObjectShape::Box(const Vector3d& size) {
  ObjectShape s;
  s.kind = ShapeKind::kBox;
  s.box_size = size;
  return s;
}

ObjectShape ObjectShape::Cylinder(double radius, double length) {
  ObjectShape s;
  s.kind = ShapeKind::kCylinder;
  s.radius = radius;
  s.length = length;
  return s;
}

ObjectShape ObjectShape::Sphere(double radius) {
  ObjectShape s;
  s.kind = ShapeKind::kSphere;
  s.radius = radius;
  return s;
}

struct CollisionScene::Impl {
  struct Body {
    std::string name;
    BodyKind kind = BodyKind::kLink;
    int link = -1;  // kLink: index into robot.links()
  };
  // A shape of a body. Moving shapes (links, the held part) ride on link `link` at
  // X_link_shape; environment shapes are fixed at X_base_shape.
  struct Shape {
    std::shared_ptr<const fcl::CollisionGeometryd> geometry;
    int body = -1;
    bool moving = true;
    int link = -1;
    Pose X_link_shape = Pose::Identity();
    Pose X_base_shape = Pose::Identity();
    Vector3d aabb_center_S = Vector3d::Zero();
    Vector3d aabb_half_S = Vector3d::Zero();
  };
  struct ShapePair {
    int a = -1;
    int b = -1;
    int body_pair = -1;  // index into body_pairs
    unsigned kind = 0;   // PairKinds bit
  };

  explicit Impl(const RobotModel& model) : robot(model) {}

  RobotModel robot;
  std::vector<Body> bodies;
  std::vector<Shape> shapes;
  std::vector<std::pair<int, int>> body_pairs;
  std::vector<unsigned> body_pair_kinds;  // PairKinds bit of each body pair
  std::vector<ShapePair> shape_pairs;     // grouped by body pair, in body_pairs order
};

struct CollisionWorkspace::Impl {
  explicit Impl(const CollisionScene& s) : scene(s), robot_ws(s.robot()) {
    const auto& shapes = scene.impl().shapes;
    X_base_shape.resize(shapes.size());
    aabb_min.resize(shapes.size());
    aabb_max.resize(shapes.size());
    for (size_t i = 0; i < shapes.size(); ++i) {
      if (!shapes[i].moving) SetShapePose(static_cast<int>(i), shapes[i].X_base_shape);
    }
    distance_request.enable_nearest_points = true;
  }

  void SetShapePose(int i, const Pose& X) {
    const auto& shape = scene.impl().shapes[i];
    X_base_shape[i] = X;
    const Vector3d center = X * shape.aabb_center_S;
    const Vector3d half = X.linear().cwiseAbs() * shape.aabb_half_S;
    aabb_min[i] = center - half;
    aabb_max[i] = center + half;
  }

  // Poses and world AABBs of every moving shape at q.
  void Update(const Eigen::VectorXd& q) {
    const RobotModel& model = scene.robot();
    const std::vector<Pose>& X_base_link = ComputeLinkPoses(model, robot_ws, q);
    const auto& shapes = scene.impl().shapes;
    for (size_t i = 0; i < shapes.size(); ++i) {
      if (shapes[i].moving) {
        SetShapePose(static_cast<int>(i), X_base_link[shapes[i].link] * shapes[i].X_link_shape);
      }
    }
  }

  // Whether the world AABBs of shapes a and b overlap once one is grown by `margin` (>= 0): if
  // not, the shapes are more than `margin` apart along some axis.
  bool AabbOverlap(int a, int b, double margin = 0.0) const {
    return (aabb_min[a].array() - margin <= aabb_max[b].array()).all() &&
           (aabb_min[b].array() - margin <= aabb_max[a].array()).all();
  }

  bool Collide(int a, int b) {
    if (!AabbOverlap(a, b)) return false;
    const auto& shapes = scene.impl().shapes;
    collision_result.clear();
    fcl::collide(shapes[a].geometry.get(), X_base_shape[a], shapes[b].geometry.get(),
                 X_base_shape[b], collision_request, collision_result);
    return collision_result.isCollision();
  }

  // FCL's distance between shapes a and b, nearest points in distance_result. <= 0 when they
  // collide: FCL's value is then implementation defined (often -1).
  double Distance(int a, int b) {
    const auto& shapes = scene.impl().shapes;
    distance_result.clear();
    return fcl::distance(shapes[a].geometry.get(), X_base_shape[a], shapes[b].geometry.get(),
                         X_base_shape[b], distance_request, distance_result);
  }

  BodyPair MakePair(int body_pair) const {
    const auto& impl = scene.impl();
    const auto& [first, second] = impl.body_pairs[body_pair];
    return BodyPair{first, second, impl.bodies[first].name, impl.bodies[second].name};
  }

  CollisionScene scene;
  RobotWorkspace robot_ws;
  std::vector<Pose> X_base_shape;
  std::vector<Vector3d> aabb_min;
  std::vector<Vector3d> aabb_max;
  fcl::CollisionRequestd collision_request;  // one contact, no contact details: a yes/no query
  fcl::CollisionResultd collision_result;
  fcl::DistanceRequestd distance_request;
  fcl::DistanceResultd distance_result;
};

namespace {

std::shared_ptr<fcl::CollisionGeometryd> MakeGeometry(const ObjectShape& shape,
                                                      const std::string& where) {
  auto positive = [&where](double v, const char* what) {
    if (!std::isfinite(v) || v <= 0.0) {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat(where, ": ", what, " must be a finite number > 0, got ", v));
    }
  };
  switch (shape.kind) {
    case ShapeKind::kBox:
      for (int k = 0; k < 3; ++k) positive(shape.box_size[k], "box size");
      return std::make_shared<fcl::Boxd>(shape.box_size.x(), shape.box_size.y(),
                                         shape.box_size.z());
    case ShapeKind::kCylinder:
      positive(shape.radius, "cylinder radius");
      positive(shape.length, "cylinder length");
      return std::make_shared<fcl::Cylinderd>(shape.radius, shape.length);
    case ShapeKind::kSphere:
      positive(shape.radius, "sphere radius");
      return std::make_shared<fcl::Sphered>(shape.radius);
    case ShapeKind::kMesh: {
      const auto& mesh = shape.mesh;
      if (mesh.triangles.empty()) {
        throw Error(ErrorCode::kInvalidArgument, StrCat(where, ": mesh has no triangles"));
      }
      std::vector<fcl::Vector3d> vertices;
      vertices.reserve(mesh.vertices_P.size());
      for (size_t i = 0; i < mesh.vertices_P.size(); ++i) {
        if (!mesh.vertices_P[i].allFinite()) {
          throw Error(ErrorCode::kInvalidArgument,
                      StrCat(where, ": mesh vertex ", i, " is not finite"));
        }
        vertices.push_back(mesh.vertices_P[i]);
      }
      std::vector<fcl::Triangle> triangles;
      triangles.reserve(mesh.triangles.size());
      const int nv = static_cast<int>(vertices.size());
      for (size_t t = 0; t < mesh.triangles.size(); ++t) {
        for (int k = 0; k < 3; ++k) {
          if (mesh.triangles[t][k] < 0 || mesh.triangles[t][k] >= nv) {
            throw Error(ErrorCode::kInvalidArgument,
                        StrCat(where, ": triangle ", t, " indexes vertex ", mesh.triangles[t][k],
                               "; the mesh has ", nv));
          }
        }
        triangles.emplace_back(mesh.triangles[t][0], mesh.triangles[t][1], mesh.triangles[t][2]);
      }
      auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
      model->beginModel(static_cast<int>(triangles.size()), nv);
      model->addSubModel(vertices, triangles);
      model->endModel();
      return model;
    }
  }
  throw Error(ErrorCode::kInternal, "unknown shape kind");
}

CollisionScene::Impl::Shape MakeShape(std::shared_ptr<fcl::CollisionGeometryd> geometry) {
  CollisionScene::Impl::Shape shape;
  geometry->computeLocalAABB();  // still private to this scene: safe to write
  shape.aabb_center_S = 0.5 * (geometry->aabb_local.min_ + geometry->aabb_local.max_);
  shape.aabb_half_S = 0.5 * (geometry->aabb_local.max_ - geometry->aabb_local.min_);
  shape.geometry = std::move(geometry);
  return shape;
}

void CheckPose(const Pose& X, const std::string& where) {
  if (!X.matrix().allFinite()) {
    throw Error(ErrorCode::kInvalidArgument, StrCat(where, ": pose has a non-finite value"));
  }
}

// The scene's bodies as AddBodies numbers them: the robot's links with geometry first, then
// the environment objects, then the held part.
struct SceneBodies {
  int num_link_bodies = 0;
  std::vector<int> environment;
  int held = -1;
  std::set<std::string> link_names;  // every link's, with or without geometry (reserved)
};

// Adds every body and its shapes to `impl`, checking names (distinct, none an object named
// like a link) and poses.
SceneBodies AddBodies(CollisionScene::Impl& impl, const internal::RobotModelData& data,
                      const CollisionSceneSpec& spec) {
  SceneBodies out;
  std::vector<int> body_of_link(data.links.size(), -1);
  auto add_body = [&](const std::string& name, BodyKind kind, int link) {
    if (name.empty()) {
      throw Error(ErrorCode::kInvalidArgument, "collision scene: an object has an empty name");
    }
    for (const auto& b : impl.bodies) {
      if (b.name == name) {
        throw Error(ErrorCode::kInvalidArgument,
                    StrCat("collision scene: the name '", name,
                           "' is used twice (links, environment objects and the held part need "
                           "distinct names)"));
      }
    }
    impl.bodies.push_back({name, kind, link});
    return static_cast<int>(impl.bodies.size()) - 1;
  };
  // Robot links with geometry; link names are reserved even without geometry.
  std::set<std::string>& link_names = out.link_names;
  for (const LinkInfo& l : data.links) link_names.insert(l.name);
  for (size_t s = 0; s < data.shapes.size(); ++s) {
    const internal::ShapeData& src = data.shapes[s];
    if (body_of_link[src.link] < 0) {
      body_of_link[src.link] = add_body(data.links[src.link].name, BodyKind::kLink, src.link);
    }
    CollisionScene::Impl::Shape shape;
    shape.geometry = src.geometry;
    shape.body = body_of_link[src.link];
    shape.link = src.link;
    shape.X_link_shape = src.X_link_shape;
    shape.aabb_center_S = src.aabb_center_S;
    shape.aabb_half_S = src.aabb_half_S;
    impl.shapes.push_back(shape);
  }
  out.num_link_bodies = static_cast<int>(impl.bodies.size());
  auto check_not_link = [&](const std::string& name) {
    if (link_names.count(name)) {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat("collision scene: object name '", name, "' is a link of the robot"));
    }
  };
  for (const EnvironmentObject& object : spec.environment) {
    const std::string where = StrCat("environment object '", object.name, "'");
    check_not_link(object.name);
    CheckPose(object.X_base_object, where);
    const int body = add_body(object.name, BodyKind::kEnvironment, -1);
    out.environment.push_back(body);
    CollisionScene::Impl::Shape shape = MakeShape(MakeGeometry(object.shape, where));
    shape.body = body;
    shape.moving = false;
    shape.X_base_shape = object.X_base_object;
    impl.shapes.push_back(shape);
  }
  if (spec.held) {
    const HeldObject& held = *spec.held;
    const std::string where = StrCat("held object '", held.name, "'");
    check_not_link(held.name);
    CheckPose(held.X_tip_A, where);
    out.held = add_body(held.name, BodyKind::kHeld, -1);
    CollisionScene::Impl::Shape shape = MakeShape(MakeGeometry(held.shape, where));
    shape.body = out.held;
    shape.link = data.tip_link_index;
    shape.X_link_shape = held.X_tip_A;
    impl.shapes.push_back(shape);
  }
  return out;
}

// The body pairs to check, in order: links against the environment, the held part against
// links and the objects it is asked to check, link against link (not the same or adjacent
// rigid bodies); none of spec.excluded_pairs.
void AddBodyPairs(CollisionScene::Impl& impl, const internal::RobotModelData& data,
                  const CollisionSceneSpec& spec, const SceneBodies& bodies) {
  const std::set<std::string>& link_names = bodies.link_names;
  const int num_link_bodies = bodies.num_link_bodies, held_body = bodies.held;
  auto find_body = [&](const std::string& name, const char* what) {
    for (size_t b = 0; b < impl.bodies.size(); ++b) {
      if (impl.bodies[b].name == name) return static_cast<int>(b);
    }
    if (link_names.count(name)) return -1;  // a link without collision geometry: nothing to skip
    throw Error(ErrorCode::kInvalidArgument,
                StrCat("collision scene: ", what, " names '", name,
                       "', which is no link, environment object or held part"));
  };
  std::set<std::pair<int, int>> excluded;
  for (const auto& [first, second] : spec.excluded_pairs) {
    const int a = find_body(first, "an excluded pair");
    const int b = find_body(second, "an excluded pair");
    if (a >= 0 && b >= 0) {
      excluded.insert({a, b});
      excluded.insert({b, a});
    }
  }
  auto add_pair = [&](int a, int b, unsigned kind) {
    if (excluded.count({a, b})) return;
    impl.body_pairs.push_back({a, b});
    impl.body_pair_kinds.push_back(kind);
  };
  // 1. Links against the environment.
  for (int l = 0; l < num_link_bodies; ++l) {
    for (int e : bodies.environment) add_pair(l, e, kEnvironmentPairs);
  }
  // 2. The held part against links and the objects it is asked to check.
  if (held_body >= 0) {
    const int holding_body = data.links[data.tip_link_index].body;
    for (int l = 0; l < num_link_bodies; ++l) {
      const int rigid_body = data.links[impl.bodies[l].link].body;
      if (spec.held->ignore_holding_body && rigid_body == holding_body) continue;
      add_pair(l, held_body, kHeldPairs);
    }
    for (const std::string& name : spec.held->check_against) {
      const int b = find_body(name, "HeldObject::check_against");
      if (b < 0 || impl.bodies[b].kind != BodyKind::kEnvironment) {
        throw Error(ErrorCode::kInvalidArgument,
                    StrCat("collision scene: HeldObject::check_against names '", name,
                           "', which is not an environment object"));
      }
      add_pair(held_body, b, kHeldPairs);
    }
  }
  // 3. Link against link: not the same or adjacent rigid bodies.
  if (spec.self_collision) {
    for (int a = 0; a < num_link_bodies; ++a) {
      for (int b = a + 1; b < num_link_bodies; ++b) {
        const int body_a = data.links[impl.bodies[a].link].body;
        const int body_b = data.links[impl.bodies[b].link].body;
        if (std::abs(body_a - body_b) >= 2) add_pair(std::max(a, b), std::min(a, b), kSelfPairs);
      }
    }
  }
}

// The shape pairs of every body pair, grouped by body pair.
void AddShapePairs(CollisionScene::Impl& impl) {
  for (size_t p = 0; p < impl.body_pairs.size(); ++p) {
    const auto [a, b] = impl.body_pairs[p];
    for (size_t i = 0; i < impl.shapes.size(); ++i) {
      if (impl.shapes[i].body != a) continue;
      for (size_t j = 0; j < impl.shapes.size(); ++j) {
        if (impl.shapes[j].body != b) continue;
        impl.shape_pairs.push_back({static_cast<int>(i), static_cast<int>(j), static_cast<int>(p),
                                    impl.body_pair_kinds[p]});
      }
    }
  }
}

}  // namespace

CollisionScene::CollisionScene(const RobotModel& robot, const CollisionSceneSpec& spec) {
  auto impl = std::make_shared<Impl>(robot);
  const SceneBodies bodies = AddBodies(*impl, robot.data(), spec);
  AddBodyPairs(*impl, robot.data(), spec, bodies);
  AddShapePairs(*impl);
  impl_ = std::move(impl);
}

const RobotModel& CollisionScene::robot() const { return impl_->robot; }
int CollisionScene::num_bodies() const { return static_cast<int>(impl_->bodies.size()); }
std::string_view CollisionScene::body_name(int body) const { return impl_->bodies.at(body).name; }
BodyKind CollisionScene::body_kind(int body) const { return impl_->bodies.at(body).kind; }
const std::vector<std::pair<int, int>>& CollisionScene::checked_pairs() const {
  return impl_->body_pairs;
}
const std::vector<unsigned>& CollisionScene::checked_pair_kinds() const {
  return impl_->body_pair_kinds;
}

CollisionWorkspace::CollisionWorkspace(const CollisionScene& scene)
    : impl_(std::make_unique<Impl>(scene)) {}
CollisionWorkspace::~CollisionWorkspace() = default;
CollisionWorkspace::CollisionWorkspace(CollisionWorkspace&&) noexcept = default;
CollisionWorkspace& CollisionWorkspace::operator=(CollisionWorkspace&&) noexcept = default;

namespace {

void CheckWorkspace(const CollisionScene& scene, CollisionWorkspace& ws) {
  if (&ws.impl().scene.impl() != &scene.impl()) {
    throw Error(ErrorCode::kInvalidArgument,
                "CollisionWorkspace used with a CollisionScene it was not built for");
  }
}

}  // namespace

std::optional<BodyPair> FindFirstCollision(const CollisionScene& scene, CollisionWorkspace& ws,
                                           const Eigen::VectorXd& q, unsigned kinds) {
  CheckWorkspace(scene, ws);
  CollisionWorkspace::Impl& w = ws.impl();
  w.Update(q);
  for (const auto& pair : scene.impl().shape_pairs) {
    if (!(pair.kind & kinds)) continue;
    if (w.Collide(pair.a, pair.b)) return w.MakePair(pair.body_pair);
  }
  return std::nullopt;
}

std::vector<BodyPair> FindAllCollisions(const CollisionScene& scene, CollisionWorkspace& ws,
                                        const Eigen::VectorXd& q, unsigned kinds) {
  CheckWorkspace(scene, ws);
  CollisionWorkspace::Impl& w = ws.impl();
  w.Update(q);
  std::vector<BodyPair> pairs;
  int last_found = -1;
  for (const auto& pair : scene.impl().shape_pairs) {
    if (!(pair.kind & kinds) || pair.body_pair == last_found) continue;  // or already reported
    if (w.Collide(pair.a, pair.b)) {
      pairs.push_back(w.MakePair(pair.body_pair));
      last_found = pair.body_pair;
    }
  }
  return pairs;
}

std::optional<PairWithin> FindFirstWithin(const CollisionScene& scene, CollisionWorkspace& ws,
                                          const Eigen::VectorXd& q, double margin, unsigned kinds) {
  if (!(margin >= 0.0)) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat("FindFirstWithin: the margin must be a number >= 0, got ", margin));
  }
  if (margin == 0.0) {  // touching is not "closer than 0": the collision query answers
    const std::optional<BodyPair> pair = FindFirstCollision(scene, ws, q, kinds);
    if (!pair) return std::nullopt;
    return PairWithin{*pair, 0.0};
  }
  CheckWorkspace(scene, ws);
  CollisionWorkspace::Impl& w = ws.impl();
  w.Update(q);
  // Shape pairs come grouped by body pair in checked_pairs() order: the first shape pair within
  // the margin names the body pair; its remaining shape pairs may only bring it closer.
  std::optional<PairWithin> found;
  int found_body_pair = -1;
  for (const auto& pair : scene.impl().shape_pairs) {
    if (found && pair.body_pair != found_body_pair) break;
    if (!(pair.kind & kinds) || !w.AabbOverlap(pair.a, pair.b, margin)) continue;
    const double d = std::max(0.0, w.Distance(pair.a, pair.b));  // 0 when colliding
    if (!(d < margin)) continue;
    if (!found) {
      found = PairWithin{w.MakePair(pair.body_pair), d};
      found_body_pair = pair.body_pair;
    } else {
      found->distance = std::min(found->distance, d);
    }
    if (found->distance == 0.0) break;
  }
  return found;
}

DistanceReport ComputeMinimumDistance(const CollisionScene& scene, CollisionWorkspace& ws,
                                      const Eigen::VectorXd& q, unsigned kinds) {
  CheckWorkspace(scene, ws);
  CollisionWorkspace::Impl& w = ws.impl();
  w.Update(q);
  DistanceReport report;
  report.distance = std::numeric_limits<double>::infinity();
  for (const auto& pair : scene.impl().shape_pairs) {
    if (!(pair.kind & kinds)) continue;
    const double d = w.Distance(pair.a, pair.b);
    if (d <= 0.0) {  // in collision
      report.distance = 0.0;
      report.pair = w.MakePair(pair.body_pair);
      report.p_base_first = report.p_base_second = Vector3d::Constant(std::nan(""));
      return report;
    }
    if (d < report.distance) {
      report.distance = d;
      report.pair = w.MakePair(pair.body_pair);
      report.p_base_first = w.distance_result.nearest_points[0];
      report.p_base_second = w.distance_result.nearest_points[1];
    }
  }
  return report;
}

}  // namespace cfverify::robot
