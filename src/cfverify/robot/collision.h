#pragma once

// Collision checking of the robot's links with FCL: each link against the environment (B and
// obstacles, meshes or primitives), self-collision, and the held part A against the links.
//
// A CollisionScene is immutable (robot + environment + held A + which pairs are checked); a
// CollisionWorkspace holds the per-thread state. Bodies are named: every robot link that has
// collision geometry (by its URDF link name), every environment object, and the held object.
// Answers name the pair, robot link first: ("link_3", "table"), ("link_5", "link_1"),
// ("link_4", "A").
//
// Pitfall: meshes are triangle surfaces. A mesh entirely inside a primitive (box, cylinder,
// sphere) collides, because primitives are solid; but a primitive or a mesh entirely inside
// another mesh, touching none of its triangles, is NOT reported. Robot links are connected, so
// an arm moving into an obstacle crosses its surface first; tiny obstacles deep inside a link
// mesh go unnoticed.
//
// Frames: the environment is given in the robot's base frame. Distances in metres.

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "cfverify/common/pose.h"
#include "cfverify/geometry/triangle_mesh.h"
#include "cfverify/robot/robot_model.h"

namespace cfverify::robot {

// Geometry of an environment object or of the held part, in its own frame.
struct ObjectShape {
  ShapeKind kind = ShapeKind::kBox;
  geometry::TriangleMesh mesh;                         // kMesh
  Eigen::Vector3d box_size = Eigen::Vector3d::Ones();  // kBox: full side lengths, centred
  double radius = 0.0;                                 // kCylinder, kSphere
  double length = 0.0;                                 // kCylinder: along z, centred

  static ObjectShape Mesh(geometry::TriangleMesh mesh);
  static ObjectShape Box(const Eigen::Vector3d& size);
  static ObjectShape Cylinder(double radius, double length);
  static ObjectShape Sphere(double radius);
};

// A fixed object of the environment (B, a table, a fixture).
struct EnvironmentObject {
  std::string name;  // unique among links and objects; used in answers
  ObjectShape shape;
  Pose X_base_object = Pose::Identity();
};

// The part held by the manipulator, rigidly attached to the tip: X_base_A = X_base_tip * X_tip_A.
struct HeldObject {
  std::string name = "A";
  ObjectShape shape;
  Pose X_tip_A = Pose::Identity();
  // Skip A against the links of the rigid body that holds it (the tip link and every link
  // fixed to it: KR16's link_6 and tool0), which it touches by design.
  bool ignore_holding_body = true;
  // Environment objects A is also checked against (by name). Empty by default: A against B is
  // the contact layer's business, and A must touch B in every contact state.
  std::vector<std::string> check_against;
};

struct CollisionSceneSpec {
  std::vector<EnvironmentObject> environment;
  std::optional<HeldObject> held;
  // Link against link, except the same rigid body and adjacent bodies (bodies k and k + 1 are
  // joined by movable joint k, so links fixed to either count as adjacent too).
  bool self_collision = true;
  // More pairs to skip, by name (links, objects, the held part), in either order.
  std::vector<std::pair<std::string, std::string>> excluded_pairs;
};

enum class BodyKind { kLink, kEnvironment, kHeld };

// Immutable; cheap to copy; thread-safe. Keeps its robot model alive.
class CollisionScene {
 public:
  // Throws Error(kInvalidArgument) on a duplicate or empty name, an excluded pair or a
  // check_against name that names nothing, or an invalid shape (non-positive size, empty
  // mesh). Cost: one BVH build per mesh.
  CollisionScene(const RobotModel& robot, const CollisionSceneSpec& spec);

  const RobotModel& robot() const;
  int num_bodies() const;
  std::string_view body_name(int body) const;
  BodyKind body_kind(int body) const;
  // Body pairs that are checked, in checking order (robot against environment, held part
  // against links and objects, then link against link), and the kind of each (PairKinds bit).
  const std::vector<std::pair<int, int>>& checked_pairs() const;
  const std::vector<unsigned>& checked_pair_kinds() const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::shared_ptr<const Impl> impl_;
};

// Per-thread state of collision queries (shape poses, FCL requests, a RobotWorkspace).
class CollisionWorkspace {
 public:
  explicit CollisionWorkspace(const CollisionScene& scene);
  ~CollisionWorkspace();
  CollisionWorkspace(CollisionWorkspace&&) noexcept;
  CollisionWorkspace& operator=(CollisionWorkspace&&) noexcept;

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// Which kinds of checked pairs a query looks at (a bit set).
enum PairKinds : unsigned {
  kEnvironmentPairs = 1,  // robot link against an environment object
  kHeldPairs = 2,         // the held part against a link or an object it is checked against
  kSelfPairs = 4,         // link against link
  kAllPairs = 7,
};

// Two bodies in collision (or nearest each other); names point into the scene (valid while it
// lives).
struct BodyPair {
  int first = -1;
  int second = -1;
  std::string_view first_name;
  std::string_view second_name;
};

// The first colliding pair at q in checked_pairs() order, or nullopt when collision-free.
// Cost: world AABBs of every shape, FCL narrow phase only where AABBs overlap.
std::optional<BodyPair> FindFirstCollision(const CollisionScene& scene, CollisionWorkspace& ws,
                                           const Eigen::VectorXd& q, unsigned kinds = kAllPairs);

// Every colliding pair at q, in checked_pairs() order.
std::vector<BodyPair> FindAllCollisions(const CollisionScene& scene, CollisionWorkspace& ws,
                                        const Eigen::VectorXd& q, unsigned kinds = kAllPairs);

// A checked pair closer than a margin.
struct PairWithin {
  BodyPair pair;
  double distance = 0.0;  // m; 0 when the pair collides
};

// The first checked pair of the given kinds (in checked_pairs() order) closer than `margin` (m,
// >= 0; a colliding pair counts, at distance 0), or nullopt when every pair is at least `margin`
// apart. Only pairs whose world AABBs, grown by the margin, overlap are measured (FCL distance),
// so it costs little more than FindFirstCollision when little is near. margin 0 answers as
// FindFirstCollision does.
std::optional<PairWithin> FindFirstWithin(const CollisionScene& scene, CollisionWorkspace& ws,
                                          const Eigen::VectorXd& q, double margin,
                                          unsigned kinds = kAllPairs);

struct DistanceReport {
  // Smallest distance between two checked bodies (m); 0 when some pair collides (no
  // penetration depth is computed). +inf when nothing is checked.
  double distance = 0.0;
  BodyPair pair;  // the nearest (or a colliding) pair
  // Nearest points on pair.first and pair.second, base frame (meaningful when distance > 0).
  Eigen::Vector3d p_base_first = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_base_second = Eigen::Vector3d::Zero();
};

// Minimum distance over the checked pairs of the given kinds at q, for margins (e.g.
// kEnvironmentPairs: the robot's clearance from obstacles). Exact for separated pairs (FCL GJK /
// BVH distance); far more expensive than FindFirstCollision (every pair is measured, no AABB
// pruning).
DistanceReport ComputeMinimumDistance(const CollisionScene& scene, CollisionWorkspace& ws,
                                      const Eigen::VectorXd& q, unsigned kinds = kAllPairs);

}  // namespace cfverify::robot
