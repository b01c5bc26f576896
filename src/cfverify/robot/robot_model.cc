// Reading a URDF (urdfdom) into a RobotModel: the KDL chain (converted here, not through
// kdl_parser), joint limits, links riding on the chain, their collision geometry (FCL).

#include "cfverify/robot/robot_model.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include <console_bridge/console.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>
#include <kdl/joint.hpp>
#include <kdl/segment.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/common/read_file.h"
#include "cfverify/geometry/triangle_mesh.h"
#include "cfverify/robot/robot_model_internal.h"

namespace cfverify::robot {

namespace fs = std::filesystem;
using internal::RobotModelData;

std::string_view JointTypeName(JointType type) {
  switch (type) {
    case JointType::kRevolute:
      return "revolute";
    case JointType::kContinuous:
      return "continuous";
    case JointType::kPrismatic:
      return "prismatic";
  }
  return "revolute";
}

std::string_view IkKindName(IkKind kind) {
  switch (kind) {
    case IkKind::kClosedForm:
      return "closed_form";
    case IkKind::kNumerical:
      return "numerical";
    case IkKind::kRedundant:
      return "redundant";
  }
  return "numerical";
}

std::string_view ClosedFormFamilyName(ClosedFormFamily family) {
  switch (family) {
    case ClosedFormFamily::kSphericalWrist:
      return "spherical_wrist";
    case ClosedFormFamily::kParallelMiddleAxes:
      return "parallel_middle_axes";
  }
  return "spherical_wrist";
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Collects urdfdom's console_bridge messages while it parses, so that a parse failure can quote
// them. console_bridge's handler is process-global: parses are serialised by a mutex, and other
// console_bridge users' messages during a parse are captured too (then dropped).
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages.push_back(text);
  }
  std::vector<std::string> messages;
};

urdf::ModelInterfaceSharedPtr ParseUrdf(const std::string& xml, const std::string& source) {
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  CapturingHandler capture;
  console_bridge::OutputHandler* previous = console_bridge::getOutputHandler();
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model;
  std::string exception_text;
  try {
    // TinyXML 2.6 (under urdfdom) steps over a multi-byte UTF-8 sequence by its lead byte's
    // length, so a sequence cut short by the end of the text jumps past the terminating NUL
    // and reads beyond the buffer (found by fuzz_urdf). Trailing NULs keep it inside.
    model = urdf::parseURDF(xml + std::string(16, '\0'));
  } catch (const std::exception& e) {
    exception_text = e.what();
  }
  console_bridge::useOutputHandler(previous);
  if (!model) {
    std::string why;
    for (const std::string& m : capture.messages) why += (why.empty() ? "" : "; ") + m;
    if (!exception_text.empty()) why += (why.empty() ? "" : "; ") + exception_text;
    if (why.empty()) why = "urdfdom gave no reason";
    throw Error(ErrorCode::kParseError, StrCat(source, ": malformed URDF: ", why));
  }
  return model;
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "'" : ", '") + n + "'";
  return out;
}

KDL::Frame ToKdl(const urdf::Pose& p) {
  return KDL::Frame(
      KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
      KDL::Vector(p.position.x, p.position.y, p.position.z));
}

Pose ToPose(const urdf::Pose& p) { return internal::ToPose(ToKdl(p)); }

// Appends the leaves of `link`'s subtree to `all`, and to `movable` those reached through at
// least one movable joint.
void CollectLeaves(const urdf::Link& link, bool through_movable, std::vector<std::string>* movable,
                   std::vector<std::string>* all) {
  if (link.child_links.empty()) {
    all->push_back(link.name);
    if (through_movable) movable->push_back(link.name);
    return;
  }
  for (const auto& child : link.child_links) {
    const auto& joint = child->parent_joint;
    const bool movable_joint = joint && joint->type != urdf::Joint::FIXED;
    CollectLeaves(*child, through_movable || movable_joint, movable, all);
  }
}

std::string DefaultTip(const urdf::ModelInterface& urdf, const std::string& base,
                       const std::string& source) {
  std::vector<std::string> movable;
  std::vector<std::string> all;
  CollectLeaves(*urdf.getLink(base), false, &movable, &all);
  if (movable.size() == 1) return movable.front();
  if (movable.empty()) {
    throw Error(ErrorCode::kInvalidRobot, StrCat(source, ": no leaf link below base link '", base,
                                                 "' is reached through a movable joint (leaves: ",
                                                 JoinNames(all), "); nothing to move"));
  }
  throw Error(ErrorCode::kInvalidRobot,
              StrCat(source, ": several leaf links below base link '", base, "' could be the tip: ",
                     JoinNames(movable), "; choose one (--tip LINK, RobotLoadOptions::tip_link)"));
}

std::string PrimitiveSource(const char* kind, std::initializer_list<double> values) {
  std::ostringstream out;
  out.precision(17);
  out << kind;
  for (double v : values) out << ' ' << v;
  return out.str();
}

void CheckPositive(double value, const std::string& what, const std::string& link,
                   const std::string& source) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw Error(ErrorCode::kInvalidRobot, StrCat(source, ": link '", link, "': collision ", what,
                                                 " must be a finite number > 0, got ", value));
  }
}

// Local AABB of a geometry in its own frame.
void SetLocalAabb(internal::ShapeData* shape, fcl::CollisionGeometryd* geometry) {
  geometry->computeLocalAABB();
  const fcl::AABBd& box = geometry->aabb_local;
  shape->aabb_center_S = 0.5 * (box.min_ + box.max_);
  shape->aabb_half_S = 0.5 * (box.max_ - box.min_);
}

class ModelBuilder {
 public:
  ModelBuilder(const urdf::ModelInterface& urdf, fs::path urdf_dir, const RobotLoadOptions& options,
               std::string source)
      : urdf_(urdf), urdf_dir_(std::move(urdf_dir)), options_(options) {
    data_->source = std::move(source);
    data_->name = urdf.getName();
  }

  std::shared_ptr<RobotModelData> Build() {
    SelectBaseAndTip();
    BuildChain();
    AttachFixedLinks();
    if (options_.load_collision) LoadCollisionShapes();
    data_->ik_kind = internal::ClassifyIk(*data_, &data_->closed_form, &data_->closed_form_info,
                                          &data_->redundant_info, &data_->ik_reason);
    return data_;
  }

 private:
  const std::string& source() const { return data_->source; }

  urdf::LinkConstSharedPtr Link(const std::string& name, const char* role) const {
    urdf::LinkConstSharedPtr link = urdf_.getLink(name);
    if (!link) {
      std::vector<urdf::LinkSharedPtr> links;
      urdf_.getLinks(links);
      std::vector<std::string> names;
      for (const auto& l : links) names.push_back(l->name);
      std::sort(names.begin(), names.end());
      throw Error(ErrorCode::kInvalidRobot, StrCat(source(), ": no link named '", name, "' (", role,
                                                   "); links: ", JoinNames(names)));
    }
    return link;
  }

  void SelectBaseAndTip() {
    data_->base_link = options_.base_link.empty() ? urdf_.getRoot()->name : options_.base_link;
    Link(data_->base_link, "base link");
    data_->tip_link = options_.tip_link.empty() ? DefaultTip(urdf_, data_->base_link, source())
                                                : options_.tip_link;
    Link(data_->tip_link, "tip link");
  }

  // The path base -> tip, as the URDF joints whose child links lie on it (base first).
  std::vector<urdf::JointConstSharedPtr> PathJoints() const {
    std::vector<urdf::JointConstSharedPtr> path;
    urdf::LinkConstSharedPtr link = urdf_.getLink(data_->tip_link);
    while (link && link->name != data_->base_link) {
      if (!link->parent_joint) {
        throw Error(
            ErrorCode::kInvalidRobot,
            StrCat(source(), ": no chain from base link '", data_->base_link, "' to tip link '",
                   data_->tip_link, "': '", data_->tip_link, "' is not below '", data_->base_link,
                   "' (the chain must run from a link down to one of its descendants)"));
      }
      path.push_back(link->parent_joint);
      link = link->getParent();
    }
    std::reverse(path.begin(), path.end());
    return path;
  }

  void BuildChain() {
    const std::vector<urdf::JointConstSharedPtr> path = PathJoints();
    LinkInfo base;
    base.name = data_->base_link;
    data_->links.push_back(base);
    data_->X_parent_link.push_back(Pose::Identity());
    int body = 0;
    for (const auto& joint : path) {
      const std::string where = StrCat(source(), ": joint '", joint->name, "'");
      if (joint->mimic) {
        throw Error(ErrorCode::kInvalidRobot,
                    StrCat(where, ": mimic joints are not supported on the chain"));
      }
      const KDL::Frame F_parent_joint = ToKdl(joint->parent_to_joint_origin_transform);
      int joint_index = -1;
      if (joint->type == urdf::Joint::FIXED) {
        data_->chain.addSegment(KDL::Segment(
            joint->child_link_name, KDL::Joint(joint->name, KDL::Joint::Fixed), F_parent_joint));
      } else {
        JointInfo info = MakeJointInfo(*joint, where);
        const KDL::Vector axis_parent =
            F_parent_joint.M * KDL::Vector(info.axis_J.x(), info.axis_J.y(), info.axis_J.z());
        const KDL::Joint::JointType kdl_type =
            info.type == JointType::kPrismatic ? KDL::Joint::TransAxis : KDL::Joint::RotAxis;
        data_->chain.addSegment(KDL::Segment(
            joint->child_link_name,
            KDL::Joint(joint->name, F_parent_joint.p, axis_parent, kdl_type), F_parent_joint));
        joint_index = static_cast<int>(data_->joints.size());
        data_->joints.push_back(std::move(info));
        ++body;
      }
      data_->segment_joint.push_back(joint_index);
      data_->fast_segments.push_back(MakeFastSegment(*joint, joint_index));
      LinkInfo link;
      link.name = joint->child_link_name;
      link.body = body;
      link.parent = static_cast<int>(data_->links.size()) - 1;
      data_->links.push_back(link);
      data_->X_parent_link.push_back(ToPose(joint->parent_to_joint_origin_transform));
    }
    if (data_->joints.empty()) {
      throw Error(ErrorCode::kInvalidRobot,
                  StrCat(source(), ": the chain from '", data_->base_link, "' to '",
                         data_->tip_link, "' has no movable joint"));
    }
    data_->tip_link_index = static_cast<int>(data_->links.size()) - 1;
    const int n = static_cast<int>(data_->joints.size());
    data_->lower.resize(n);
    data_->upper.resize(n);
    for (int i = 0; i < n; ++i) {
      data_->lower[i] = data_->joints[i].lower;
      data_->upper[i] = data_->joints[i].upper;
    }
  }

  // The segment for cfverify's own FK (ApplySegment), from the same URDF numbers as KDL's.
  internal::FastSegment MakeFastSegment(const urdf::Joint& joint, int joint_index) const {
    internal::FastSegment segment;
    const Pose X_pj = ToPose(joint.parent_to_joint_origin_transform);
    segment.R_pj = X_pj.linear();
    segment.p_pj = X_pj.translation();
    segment.identity_rotation = segment.R_pj == Eigen::Matrix3d::Identity();
    segment.joint = joint_index;
    if (joint_index < 0) return segment;
    const JointInfo& info = data_->joints[joint_index];
    segment.type = info.type == JointType::kPrismatic ? internal::FastSegment::kPrismatic
                                                      : internal::FastSegment::kRevolute;
    segment.axis_J = info.axis_J;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(info.axis_J[k]) == 1.0 && info.axis_J[(k + 1) % 3] == 0.0 &&
          info.axis_J[(k + 2) % 3] == 0.0) {
        segment.axis_index = k;
        segment.axis_sign = info.axis_J[k] > 0 ? 1.0 : -1.0;
      }
    }
    return segment;
  }

  JointInfo MakeJointInfo(const urdf::Joint& joint, const std::string& where) const {
    JointInfo info;
    info.name = joint.name;
    info.parent_link = joint.parent_link_name;
    info.child_link = joint.child_link_name;
    switch (joint.type) {
      case urdf::Joint::REVOLUTE:
        info.type = JointType::kRevolute;
        break;
      case urdf::Joint::CONTINUOUS:
        info.type = JointType::kContinuous;
        break;
      case urdf::Joint::PRISMATIC:
        info.type = JointType::kPrismatic;
        break;
      case urdf::Joint::FLOATING:
      case urdf::Joint::PLANAR:
      case urdf::Joint::UNKNOWN:
      case urdf::Joint::FIXED:
        throw Error(ErrorCode::kInvalidRobot,
                    StrCat(where, ": floating, planar and unknown joints are not supported"));
    }
    const Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
    if (!axis.allFinite() || axis.norm() < 1e-12) {
      throw Error(ErrorCode::kInvalidRobot,
                  StrCat(where, ": axis ", FormatVector(axis), " is not a direction"));
    }
    info.axis_J = axis.normalized();
    // The velocity limit (0 when the URDF gives none, or a value that is not > 0 and finite).
    if (joint.limits && std::isfinite(joint.limits->velocity) && joint.limits->velocity > 0.0) {
      info.max_velocity = joint.limits->velocity;
    }
    if (info.type == JointType::kContinuous) {
      info.lower = -kInf;
      info.upper = kInf;
      return info;
    }
    const std::string type_name(JointTypeName(info.type));
    if (!joint.limits || (joint.limits->lower == 0.0 && joint.limits->upper == 0.0)) {
      throw Error(ErrorCode::kInvalidRobot,
                  StrCat(where, " (", type_name,
                         ") has no position limits: give <limit lower=.. upper=..> (urdfdom reads "
                         "a <limit> without them as lower = upper = 0, which cfverify treats as "
                         "missing), or make it continuous"));
    }
    info.lower = joint.limits->lower;
    info.upper = joint.limits->upper;
    if (!std::isfinite(info.lower) || !std::isfinite(info.upper) || info.lower > info.upper) {
      throw Error(ErrorCode::kInvalidRobot, StrCat(where, ": limits [", info.lower, ", ",
                                                   info.upper, "] are not an interval"));
    }
    return info;
  }

  // Links hanging off a chain link (or off the tip) through fixed joints only ride with it.
  // Breadth-first: the loop also visits the links it appends, so whole fixed subtrees come in.
  void AttachFixedLinks() {
    std::set<std::string> taken;
    for (const LinkInfo& l : data_->links) taken.insert(l.name);
    for (size_t i = 0; i < data_->links.size(); ++i) {
      const urdf::LinkConstSharedPtr link = urdf_.getLink(data_->links[i].name);
      for (const auto& child : link->child_links) {
        if (taken.count(child->name) || child->parent_joint->type != urdf::Joint::FIXED) continue;
        LinkInfo info;
        info.name = child->name;
        info.body = data_->links[i].body;
        info.parent = static_cast<int>(i);
        info.on_chain = false;
        taken.insert(child->name);
        data_->links.push_back(info);
        data_->X_parent_link.push_back(
            ToPose(child->parent_joint->parent_to_joint_origin_transform));
      }
    }
  }

  void LoadCollisionShapes() {
    for (int i = 0; i < static_cast<int>(data_->links.size()); ++i) {
      const urdf::LinkConstSharedPtr link = urdf_.getLink(data_->links[i].name);
      std::vector<urdf::CollisionSharedPtr> collisions = link->collision_array;
      if (collisions.empty() && link->collision) collisions.push_back(link->collision);
      for (const auto& collision : collisions) {
        if (!collision || !collision->geometry) continue;
        AddShape(i, *collision);
      }
    }
  }

  void AddShape(int link_index, const urdf::Collision& collision) {
    const std::string& link = data_->links[link_index].name;
    CollisionShapeInfo info;
    info.link = link_index;
    info.X_link_shape = ToPose(collision.origin);
    internal::ShapeData shape;
    shape.link = link_index;
    shape.X_link_shape = info.X_link_shape;
    std::shared_ptr<fcl::CollisionGeometryd> geometry;
    const urdf::Geometry& g = *collision.geometry;
    switch (g.type) {
      case urdf::Geometry::BOX: {
        const auto& box = static_cast<const urdf::Box&>(g);
        CheckPositive(box.dim.x, "box size x", link, source());
        CheckPositive(box.dim.y, "box size y", link, source());
        CheckPositive(box.dim.z, "box size z", link, source());
        info.kind = ShapeKind::kBox;
        info.source = PrimitiveSource("box", {box.dim.x, box.dim.y, box.dim.z});
        geometry = std::make_shared<fcl::Boxd>(box.dim.x, box.dim.y, box.dim.z);
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& cylinder = static_cast<const urdf::Cylinder&>(g);
        CheckPositive(cylinder.radius, "cylinder radius", link, source());
        CheckPositive(cylinder.length, "cylinder length", link, source());
        info.kind = ShapeKind::kCylinder;
        info.source = PrimitiveSource("cylinder", {cylinder.radius, cylinder.length});
        geometry = std::make_shared<fcl::Cylinderd>(cylinder.radius, cylinder.length);
        break;
      }
      case urdf::Geometry::SPHERE: {
        const auto& sphere = static_cast<const urdf::Sphere&>(g);
        CheckPositive(sphere.radius, "sphere radius", link, source());
        info.kind = ShapeKind::kSphere;
        info.source = PrimitiveSource("sphere", {sphere.radius});
        geometry = std::make_shared<fcl::Sphered>(sphere.radius);
        break;
      }
      case urdf::Geometry::MESH: {
        const auto& mesh = static_cast<const urdf::Mesh&>(g);
        info.kind = ShapeKind::kMesh;
        geometry = LoadMesh(mesh, link, &info);
        break;
      }
    }
    SetLocalAabb(&shape, geometry.get());
    shape.geometry = geometry;
    data_->links[link_index].num_collision_shapes++;
    data_->shapes.push_back(std::move(shape));
    data_->shape_info.push_back(std::move(info));
  }

  std::shared_ptr<fcl::CollisionGeometryd> LoadMesh(const urdf::Mesh& mesh, const std::string& link,
                                                    CollisionShapeInfo* info) {
    const Eigen::Vector3d scale(mesh.scale.x, mesh.scale.y, mesh.scale.z);
    for (int k = 0; k < 3; ++k) CheckPositive(scale[k], "mesh scale", link, source());
    std::vector<fs::path> tried;
    const fs::path path =
        ResolveUrdfResource(mesh.filename, urdf_dir_, options_.package_paths, &tried);
    if (path.empty()) {
      std::string candidates;
      for (const fs::path& p : tried) candidates += (candidates.empty() ? "" : ", ") + p.string();
      throw Error(ErrorCode::kFileNotFound,
                  StrCat(source(), ": link '", link, "': collision mesh '", mesh.filename,
                         "' not found (tried: ", candidates, ")"));
    }
    info->source = path.string();
    const std::string key = StrCat(path.string(), " ", scale.x(), " ", scale.y(), " ", scale.z());
    auto cached = mesh_cache_.find(key);
    if (cached != mesh_cache_.end()) {
      info->num_triangles = cached->second.second;
      return cached->second.first;
    }
    geometry::TriangleMesh triangles;
    try {
      triangles = geometry::LoadTriangleMesh(path, 1.0);
    } catch (const Error& e) {
      throw Error(e.code(), StrCat(source(), ": link '", link, "': collision mesh: ", e.what()));
    }
    auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
    std::vector<fcl::Vector3d> vertices;
    vertices.reserve(triangles.vertices_P.size());
    for (const Eigen::Vector3d& v : triangles.vertices_P) vertices.push_back(v.cwiseProduct(scale));
    std::vector<fcl::Triangle> faces;
    faces.reserve(triangles.triangles.size());
    for (const auto& t : triangles.triangles) faces.emplace_back(t[0], t[1], t[2]);
    model->beginModel(static_cast<int>(faces.size()), static_cast<int>(vertices.size()));
    model->addSubModel(vertices, faces);
    model->endModel();
    info->num_triangles = static_cast<int>(faces.size());
    mesh_cache_[key] = {model, info->num_triangles};
    return model;
  }

  const urdf::ModelInterface& urdf_;
  fs::path urdf_dir_;
  const RobotLoadOptions& options_;
  std::shared_ptr<RobotModelData> data_ = std::make_shared<RobotModelData>();
  std::map<std::string, std::pair<std::shared_ptr<fcl::CollisionGeometryd>, int>> mesh_cache_;
};

}  // namespace

fs::path ResolveUrdfResource(const std::string& uri, const fs::path& urdf_dir,
                             const std::vector<fs::path>& package_paths,
                             std::vector<fs::path>* tried) {
  std::vector<fs::path> candidates;
  const std::string kPackage = "package://";
  const std::string kFile = "file://";
  if (uri.rfind(kPackage, 0) == 0) {
    const std::string rest = uri.substr(kPackage.size());
    const size_t slash = rest.find('/');
    const std::string package = rest.substr(0, slash);
    const std::string relative = slash == std::string::npos ? "" : rest.substr(slash + 1);
    auto add_root = [&](const fs::path& dir) {
      candidates.push_back(dir / package / relative);
      if (dir.filename() == package) candidates.push_back(dir / relative);
    };
    for (const fs::path& dir : package_paths) add_root(dir);
    add_root(urdf_dir);
    for (fs::path dir = urdf_dir; !dir.empty() && dir.has_relative_path();
         dir = dir.parent_path()) {
      if (dir.filename() == package) candidates.push_back(dir / relative);
      if (dir.parent_path() == dir) break;
    }
  } else {
    fs::path path = uri.rfind(kFile, 0) == 0 ? fs::path(uri.substr(kFile.size())) : fs::path(uri);
    candidates.push_back(path.is_absolute() ? path : urdf_dir / path);
  }
  if (tried) *tried = candidates;
  for (const fs::path& candidate : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec)) return candidate.lexically_normal();
  }
  return {};
}

RobotModel::RobotModel(std::shared_ptr<const RobotModelData> data) : data_(std::move(data)) {}

RobotModel RobotModel::FromUrdfFile(const fs::path& urdf_path, const RobotLoadOptions& options) {
  const std::string source = urdf_path.string();
  std::error_code ec;
  if (!fs::is_regular_file(urdf_path, ec)) {
    throw Error(ErrorCode::kFileNotFound, StrCat(source, ": no such URDF file"));
  }
  const std::string text = ReadFileWithLimit(urdf_path, "URDF file", options.max_urdf_bytes);
  fs::path dir = urdf_path.parent_path();
  if (dir.empty()) dir = ".";
  return FromUrdfString(text, dir, options, source);
}

RobotModel RobotModel::FromUrdfString(const std::string& urdf_xml, const fs::path& base_dir,
                                      const RobotLoadOptions& options,
                                      const std::string& source_name) {
  const urdf::ModelInterfaceSharedPtr urdf = ParseUrdf(urdf_xml, source_name);
  ModelBuilder builder(*urdf, base_dir, options, source_name);
  return RobotModel(builder.Build());
}

const std::string& RobotModel::name() const { return data_->name; }
const std::string& RobotModel::source() const { return data_->source; }
const std::string& RobotModel::base_link() const { return data_->base_link; }
const std::string& RobotModel::tip_link() const { return data_->tip_link; }
int RobotModel::num_joints() const { return static_cast<int>(data_->joints.size()); }
const std::vector<JointInfo>& RobotModel::joints() const { return data_->joints; }
const std::vector<LinkInfo>& RobotModel::links() const { return data_->links; }
int RobotModel::tip_link_index() const { return data_->tip_link_index; }
const std::vector<CollisionShapeInfo>& RobotModel::collision_shapes() const {
  return data_->shape_info;
}
const Eigen::VectorXd& RobotModel::lower_limits() const { return data_->lower; }
const Eigen::VectorXd& RobotModel::upper_limits() const { return data_->upper; }
IkKind RobotModel::ik_kind() const { return data_->ik_kind; }
const ClosedFormIkInfo& RobotModel::closed_form_info() const { return data_->closed_form_info; }
const RedundantIkInfo& RobotModel::redundant_info() const { return data_->redundant_info; }
const std::string& RobotModel::ik_reason() const { return data_->ik_reason; }

int RobotModel::FindLink(std::string_view name) const {
  for (size_t i = 0; i < data_->links.size(); ++i) {
    if (data_->links[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

void RobotModel::CheckJointVector(const Eigen::VectorXd& q, std::string_view where) const {
  const int n = num_joints();
  if (q.size() != n) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat(where, ": expected ", n, " joint values, got ", q.size()));
  }
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(q[i])) {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat(where, ": joint value ", i + 1, " (", data_->joints[i].name,
                         ") is not finite: ", q[i]));
    }
  }
}

bool RobotModel::IsWithinLimits(const Eigen::VectorXd& q, double tolerance) const {
  if (q.size() != num_joints()) return false;
  for (int i = 0; i < num_joints(); ++i) {
    if (!(q[i] >= data_->lower[i] - tolerance && q[i] <= data_->upper[i] + tolerance)) return false;
  }
  return true;
}

}  // namespace cfverify::robot
