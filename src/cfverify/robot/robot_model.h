#pragma once

// The immutable robot model: a serial chain read from a URDF, with its joint limits, the links
// that ride on it and their collision geometry. Built once (FromUrdfFile), never changed by an
// algorithm, shared freely between threads; everything mutable lives in a RobotWorkspace
// (kinematics.h). Units: metres, radians. Frames: `base` is the chain's base link frame, `tip`
// the chain's tip link frame; every pose is X_base_<frame> unless named otherwise.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "cfverify/common/pose.h"
#include "cfverify/common/read_file.h"

namespace cfverify::robot {

namespace internal {
struct RobotModelData;  // KDL chain, FCL geometry: robot_model_internal.h
}  // namespace internal

// The movable joint types of a chain. URDF `fixed` joints are folded into the link geometry and
// never count as joints; `floating`, `planar` and mimic joints are rejected.
enum class JointType {
  kRevolute,    // rotation about `axis_J`, limits [lower, upper] in rad (URDF lower < upper)
  kContinuous,  // rotation without limits: lower = -inf, upper = +inf
  kPrismatic,   // translation along `axis_J`, limits [lower, upper] in m
};

// "revolute", "continuous" or "prismatic".
std::string_view JointTypeName(JointType type);

// One movable joint of the chain, in chain order (joint 0 is nearest the base).
struct JointInfo {
  std::string name;
  JointType type = JointType::kRevolute;
  double lower = 0.0;         // rad or m; -inf for continuous joints
  double upper = 0.0;         // rad or m; +inf for continuous joints
  double max_velocity = 0.0;  // URDF <limit velocity=..> (rad/s or m/s); 0: none given
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitZ();  // unit axis in the joint (= child link) frame
  std::string parent_link;
  std::string child_link;
};

// A link that moves with the chain. Links are numbered: 0 is the base link, 1..S the child
// links of the chain's segments in order (S = number of URDF joints, fixed ones included, from
// base to tip), then the links hanging off a chain link through fixed joints only (a flange, a
// sensor, a tool frame beyond the tip), which move rigidly with it. Links below the base or
// behind a movable joint that is not on the chain are not part of the model.
struct LinkInfo {
  std::string name;
  int body = 0;     // rigid body it belongs to: the number of movable joints between base and link
  int parent = -1;  // index of the parent link (-1 for the base link)
  bool on_chain = true;  // on the path from base to tip
  int num_collision_shapes = 0;
};

// Shapes a link's <collision> elements may hold.
enum class ShapeKind { kMesh, kBox, kCylinder, kSphere };

// One collision shape of a link as loaded (for reports; the FCL object is internal).
struct CollisionShapeInfo {
  int link = 0;  // index into RobotModel::links()
  ShapeKind kind = ShapeKind::kMesh;
  Pose X_link_shape = Pose::Identity();  // URDF <collision><origin>
  std::string source;     // mesh: the resolved file path; primitive: "box 0.1 0.2 0.3"
  int num_triangles = 0;  // meshes only
};

// Which inverse kinematics SolveIk uses for this chain (ik.h).
enum class IkKind {
  kClosedForm,  // 6 revolute joints of one of the ClosedFormFamily geometries: up to 8 branches,
                // exact, complete within the limits
  kNumerical,   // anything else: KDL Levenberg-Marquardt from seeded restarts
  kRedundant,   // 7 revolute joints: infinitely many solutions per pose; SolveIk returns a
                // sampled set (points along every self-motion curve found, the curves seeded
                // with one joint fixed at values over its range), never claimed complete
};

// "closed_form", "numerical", "redundant".
std::string_view IkKindName(IkKind kind);

// The 6R geometries the closed form handles, detected from the chain at q = 0 (not from names).
enum class ClosedFormFamily {
  // Axes 2 and 3 parallel, axis 1 not parallel to them, axes 4, 5, 6 meeting in one point (the
  // wrist centre): KR16-2, Kuka 361, most six-axis industrial arms.
  kSphericalWrist,
  // Axes 2, 3 and 4 parallel, axis 1 not parallel to them, axis 5 not parallel to them, axes 5
  // and 6 meeting in one point and not parallel: the Universal Robots family (UR3/5/10/16 and
  // their e-series), whose wrist is not spherical.
  kParallelMiddleAxes,
};

// "spherical_wrist", "parallel_middle_axes".
std::string_view ClosedFormFamilyName(ClosedFormFamily family);

// Geometry of a chain that admits the closed form, measured at q = 0 in the base frame (metres).
// Filled only when ik_kind() == kClosedForm; reported by `cfverify robot`.
struct ClosedFormIkInfo {
  ClosedFormFamily family = ClosedFormFamily::kSphericalWrist;
  bool shoulder_axes_perpendicular = false;  // axis 1 perpendicular to axis 2 (ortho-parallel)
  // kSphericalWrist: the point where axes 4-6 meet. kParallelMiddleAxes: the point where axes
  // 5 and 6 meet, which the q1 equation uses in its place (UR5e: (0.8172, 0.1333, 0.0628),
  // tool0 moved back 0.0996 along axis 6).
  Eigen::Vector3d wrist_centre_base = Eigen::Vector3d::Zero();
  double shoulder_offset = 0.0;  // distance between axes 1 and 2 (KR16: 0.26)
  double upper_arm = 0.0;        // distance between axes 2 and 3 (KR16: 0.68, UR5e: 0.425)
  // kSphericalWrist: distance of the wrist centre from axis 3 (KR16: hypot(.67, .035)).
  // kParallelMiddleAxes: distance between axes 3 and 4 (UR5e: 0.3922).
  double forearm = 0.0;
  double elbow_offset = 0.0;    // distance of the wrist centre (kParallelMiddleAxes: of axis
                                // 4) from the plane through axes 2 and 3 at q = 0 (KR16:
                                // 0.035, Kuka 361 and UR5e: 0)
  double lateral_offset = 0.0;  // signed distance along axis 2 from the common normal of axes
                                // 1 and 2 to the wrist centre (KR16, Kuka 361: 0; UR5e:
                                // 0.1333 - 0.0997 sign included, see docs/robot.md)
  // kParallelMiddleAxes: distance from axis 4 to the point where axes 5 and 6 meet (UR5e:
  // 0.0997); 0 for kSphericalWrist.
  double wrist_offset = 0.0;
};

// Filled only when ik_kind() == kRedundant; reported by `cfverify robot`.
struct RedundantIkInfo {
  int default_sampled_joint = 0;  // the joint SolveIk sweeps unless IkOptions says otherwise
  // Axes 1, 2, 3 meet in one point, axis 2 is perpendicular to axis 1 and axis 3 is along axis
  // 1 at q = 0 (a spherical shoulder, Panda): T1 T2 T3 is a rotation about that point that
  // (q1 + pi, -q2, q3 + pi) reproduces exactly, so every solution found brings a second one.
  bool shoulder_dual = false;
};

// How a RobotModel is read from a URDF.
struct RobotLoadOptions {
  // Base link of the chain. Empty: the URDF's root link.
  std::string base_link;
  // Tip link of the chain. Empty: the single leaf link below the base that is reached through
  // at least one movable joint (links hanging off through fixed joints only, such as KR16's
  // `base`, are not candidates); several such leaves are an error that names them.
  std::string tip_link;
  // Folders searched for `package://NAME/rest`: DIR/NAME/rest, and DIR/rest when DIR itself is
  // named NAME. After these, the URDF's own folder is tried the same way, then every ancestor
  // folder of the URDF that is named NAME.
  std::vector<std::filesystem::path> package_paths;
  // false: skip <collision> elements altogether (kinematics only; no mesh is read).
  bool load_collision = true;
  // A larger URDF file is refused (Error(kLimitExceeded)).
  std::uintmax_t max_urdf_bytes = kDefaultMaxUrdfBytes;
};

// A validated serial chain. Cheap to copy (it shares its immutable data). Thread-safe: every
// method is const and touches no mutable state.
class RobotModel {
 public:
  // Reads `urdf_path` and builds the chain from options.base_link to options.tip_link.
  // Relative mesh paths resolve against the URDF's folder; visual elements are ignored (their
  // files need not exist). Throws Error:
  //   kFileNotFound   the URDF, or a collision mesh (message names the link and the path);
  //   kParseError     malformed XML or a URDF that urdfdom rejects (its messages are quoted);
  //   kInvalidRobot   unknown base/tip link, tip not below base ("no chain"), several leaves,
  //                   a revolute or prismatic joint without limits (urdfdom reports a <limit>
  //                   without lower/upper as lower = upper = 0; cfverify treats that as
  //                   missing), lower > upper, a zero axis, floating/planar/mimic joints on
  //                   the chain, a non-positive primitive size or mesh scale;
  //   plus the mesh loader's errors (kUnknownFormat, kParseError, kEmptyMesh, kInvalidMesh)
  //   prefixed with the link's name.
  // Cost: the URDF parse plus one BVH build per collision mesh (milliseconds).
  static RobotModel FromUrdfFile(const std::filesystem::path& urdf_path,
                                 const RobotLoadOptions& options = {});

  // Same from URDF text; `base_dir` plays the role of the URDF's folder; `source_name` names
  // the text in messages.
  static RobotModel FromUrdfString(const std::string& urdf_xml,
                                   const std::filesystem::path& base_dir,
                                   const RobotLoadOptions& options = {},
                                   const std::string& source_name = "<urdf string>");

  const std::string& name() const;    // the URDF's robot name
  const std::string& source() const;  // file name or source_name, for messages
  const std::string& base_link() const;
  const std::string& tip_link() const;
  int num_joints() const;  // movable joints on the chain (KR16, Kuka 361: 6)
  const std::vector<JointInfo>& joints() const;
  const std::vector<LinkInfo>& links() const;
  int tip_link_index() const;                 // index of the tip link in links()
  int FindLink(std::string_view name) const;  // index in links(), -1 if absent
  const std::vector<CollisionShapeInfo>& collision_shapes() const;

  // Joint limits as vectors (rad or m; +-inf for continuous joints).
  const Eigen::VectorXd& lower_limits() const;
  const Eigen::VectorXd& upper_limits() const;

  // Throws Error(kInvalidArgument) unless q has num_joints() finite values:
  // "expected 6 joint values, got 5", "joint value 3 (joint_a3) is not finite: nan".
  // `where` prefixes the message. Cost: O(n), no allocation unless it throws.
  void CheckJointVector(const Eigen::VectorXd& q, std::string_view where = "q") const;

  // True when every q_i lies in [lower_i - tolerance, upper_i + tolerance].
  bool IsWithinLimits(const Eigen::VectorXd& q, double tolerance = 0.0) const;

  // The inverse kinematics that applies, and the chain's measured wrist geometry (closed form)
  // or the reason the closed form does not apply (numerical, redundant), e.g. "axes 4, 5, 6 do
  // not meet in a point (axes 5 and 6 are 0.1 m apart)".
  IkKind ik_kind() const;
  const ClosedFormIkInfo& closed_form_info() const;
  const RedundantIkInfo& redundant_info() const;
  const std::string& ik_reason() const;

  // Internal data for the robot layer's own .cc files and benchmarks (KDL and FCL types).
  const internal::RobotModelData& data() const { return *data_; }
  const std::shared_ptr<const internal::RobotModelData>& shared_data() const { return data_; }

 private:
  explicit RobotModel(std::shared_ptr<const internal::RobotModelData> data);
  std::shared_ptr<const internal::RobotModelData> data_;
};

// Resolves a URDF resource name (package://NAME/rest, file:///abs, absolute or relative path)
// to an existing file, trying the folders described at RobotLoadOptions::package_paths.
// Returns the empty path when nothing exists; `tried` (if given) receives every candidate.
std::filesystem::path ResolveUrdfResource(const std::string& uri,
                                          const std::filesystem::path& urdf_dir,
                                          const std::vector<std::filesystem::path>& package_paths,
                                          std::vector<std::filesystem::path>* tried = nullptr);

}  // namespace cfverify::robot
