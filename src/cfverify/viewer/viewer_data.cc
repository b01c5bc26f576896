#include "cfverify/viewer/viewer_data.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include <Eigen/Geometry>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/io/atomic_file.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/robot/shape_mesh.h"
#include "cfverify/viewer/viewer_assets.h"

namespace cfverify::viewer {

using nlohmann::json;

namespace {

// Coordinates to 0.1 um and quaternions to 1e-9: far below what a screen shows, and short
// numbers keep the page small. `per_unit` is 1e7 or 1e9 (exact doubles): the quotient is the
// double nearest the decimal, which JSON then prints in its short form.
double Round(double x, double per_unit) { return std::round(x * per_unit) / per_unit; }

json PoseArray(const Pose& X) {
  const Eigen::Vector3d p = X.translation();
  Eigen::Quaterniond quat(X.linear());
  quat.normalize();
  if (quat.w() < 0.0) quat.coeffs() = -quat.coeffs();
  return json::array({Round(p.x(), 1e7), Round(p.y(), 1e7), Round(p.z(), 1e7), Round(quat.w(), 1e9),
                      Round(quat.x(), 1e9), Round(quat.y(), 1e9), Round(quat.z(), 1e9)});
}

json VectorArray(const Eigen::VectorXd& v, double unit) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(Round(v[i], unit));
  return a;
}

json MeshJson(const geometry::TriangleMesh& mesh) {
  json vertices = json::array();
  for (const Eigen::Vector3d& v : mesh.vertices_P) {
    for (int k = 0; k < 3; ++k) vertices.push_back(Round(v[k], 1e7));
  }
  json triangles = json::array();
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) triangles.push_back(t[k]);
  }
  return {{"vertices", std::move(vertices)}, {"triangles", std::move(triangles)}};
}

json ContactsJson(const std::vector<ViewerContact>& contacts) {
  json a = json::array();
  for (const ViewerContact& c : contacts) {
    Eigen::Vector3d n = c.normal;
    if (n.norm() > 0.0) n.normalize();
    a.push_back({{"point", VectorArray(c.point, 1e7)}, {"normal", VectorArray(n, 1e9)}});
  }
  return a;
}

const char* KindName(int kind) {
  static const char* const kNames[] = {"link", "A", "B", "obstacle"};
  return kNames[kind];
}

// Poses bodies from joint vectors: FK of every link, A on the tip; contacts at A's pose.
class Poser {
 public:
  Poser(const ViewerScene& scene, std::vector<int> link_bodies)
      : scene_(scene), ws_(*scene.robot), link_bodies_(std::move(link_bodies)) {}

  // {"q", "bodies", "contacts"} at q (may be empty when X_base_A is given).
  json State(const Eigen::VectorXd& q, const std::optional<Pose>& X_base_A_given,
             const std::optional<std::vector<ViewerContact>>& contacts, std::string_view where) {
    const robot::RobotModel& model = *scene_.robot;
    json bodies = json::object();
    std::optional<Pose> X_base_A = X_base_A_given;
    json q_json = nullptr;
    if (q.size() > 0) {
      model.CheckJointVector(q, where);
      const std::vector<Pose>& X_base_link = robot::ComputeLinkPoses(model, ws_, q);
      for (int link : link_bodies_) {
        bodies[model.links()[link].name] = PoseArray(X_base_link[link]);
      }
      if (!X_base_A) X_base_A = X_base_link[model.tip_link_index()] * scene_.X_tip_A;
      q_json = VectorArray(q, 1e9);
    }
    if (X_base_A) bodies["A"] = PoseArray(*X_base_A);
    json contacts_json = json::array();
    if (contacts) {
      contacts_json = ContactsJson(*contacts);
    } else if (X_base_A && scene_.contact_A != nullptr && scene_.contact_B != nullptr) {
      contact::DetectContacts(*scene_.contact_A, *scene_.contact_B, *X_base_A, scene_.X_base_B,
                              scene_.contact_options, contact_ws_, contact_result_);
      std::vector<ViewerContact> found;
      for (const contact::ElementaryContact& ec : contact_result_.ecs) {
        found.push_back({ec.point_W(), ec.nhat_BA_W});
      }
      contacts_json = ContactsJson(found);
    }
    return {{"q", std::move(q_json)},
            {"bodies", std::move(bodies)},
            {"contacts", std::move(contacts_json)}};
  }

 private:
  const ViewerScene& scene_;
  robot::RobotWorkspace ws_;
  std::vector<int> link_bodies_;
  contact::ContactWorkspace contact_ws_;
  contact::ContactResult contact_result_;
};

// Throws unless `id` names a node of the graph (`what` names who asked).
void CheckNode(const std::set<int>& node_ids, int id, const std::string& what) {
  if (!node_ids.contains(id)) {
    throw Error(ErrorCode::kInvalidArgument, StrCat("viewer: ", what, " names no node ", id));
  }
}

}  // namespace

std::string_view ViewerArcStatusName(ViewerArcStatus status) {
  switch (status) {
    case ViewerArcStatus::kUnchecked:
      return "unchecked";
    case ViewerArcStatus::kFeasible:
      return "feasible";
    case ViewerArcStatus::kInfeasible:
      return "infeasible";
  }
  return "unchecked";
}

std::vector<int> SubsampleFrames(int num_frames, int max_frames) {
  std::vector<int> kept;
  if (num_frames <= 0) return kept;
  max_frames = std::max(max_frames, 2);
  if (num_frames <= max_frames) {
    for (int i = 0; i < num_frames; ++i) kept.push_back(i);
    return kept;
  }
  // Frame round(k (n - 1) / (m - 1)) for k = 0..m-1: distinct because n > m.
  for (int k = 0; k < max_frames; ++k) {
    const long long num = static_cast<long long>(k) * (num_frames - 1);
    kept.push_back(static_cast<int>((2 * num + (max_frames - 1)) / (2 * (max_frames - 1))));
  }
  return kept;
}

namespace {

// The scene's bodies (the links with collision geometry, A, B and the obstacles) at q = 0, each
// with its shapes, whose meshes go into `meshes` by name. Also returns the links that are bodies,
// in order (the Poser moves them).
json BodiesJson(const ViewerScene& scene, const robot::ShapeMeshOptions& mesh_options, json& meshes,
                std::vector<int>& link_bodies) {
  const robot::RobotModel& model = *scene.robot;
  json bodies = json::array();
  std::set<std::string> names;
  auto add_name = [&](const std::string& name) {
    if (name.empty() || !names.insert(name).second) {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat("viewer: body name '", name, "' is empty or used twice"));
    }
  };

  // One body per link with collision geometry, its shapes in the link frame.
  const std::vector<geometry::TriangleMesh> shape_meshes =
      robot::CollisionShapeMeshes(model, mesh_options);
  std::map<int, json> link_shapes;
  std::map<int, int> shapes_per_link;
  for (size_t k = 0; k < model.collision_shapes().size(); ++k) {
    const robot::CollisionShapeInfo& info = model.collision_shapes()[k];
    const std::string mesh_name =
        StrCat(model.links()[info.link].name, "/", shapes_per_link[info.link]++);
    meshes[mesh_name] = MeshJson(shape_meshes[k]);
    link_shapes[info.link].push_back({{"mesh", mesh_name}, {"pose", PoseArray(info.X_link_shape)}});
  }
  {
    robot::RobotWorkspace ws(model);
    const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(model.num_joints());
    const std::vector<Pose>& X_base_link = robot::ComputeLinkPoses(model, ws, q0);
    for (auto& [link, shapes] : link_shapes) {
      const std::string& name = model.links()[link].name;
      add_name(name);
      link_bodies.push_back(link);
      bodies.push_back({{"name", name},
                        {"kind", KindName(0)},
                        {"link", link},
                        {"shapes", std::move(shapes)},
                        {"pose", PoseArray(X_base_link[link])}});
    }
    add_name("A");
    meshes["A"] = MeshJson(scene.mesh_A);
    bodies.push_back(
        {{"name", "A"},
         {"kind", KindName(1)},
         {"shapes", json::array({{{"mesh", "A"}, {"pose", PoseArray(Pose::Identity())}}})},
         {"pose", PoseArray(X_base_link[model.tip_link_index()] * scene.X_tip_A)}});
  }
  add_name("B");
  meshes["B"] = MeshJson(scene.mesh_B);
  bodies.push_back(
      {{"name", "B"},
       {"kind", KindName(2)},
       {"shapes", json::array({{{"mesh", "B"}, {"pose", PoseArray(Pose::Identity())}}})},
       {"pose", PoseArray(scene.X_base_B)}});
  for (const robot::EnvironmentObject& object : scene.obstacles) {
    add_name(object.name);
    const std::string mesh_name = "obstacle/" + object.name;
    meshes[mesh_name] = MeshJson(robot::ObjectShapeMesh(object.shape, mesh_options));
    bodies.push_back(
        {{"name", object.name},
         {"kind", KindName(3)},
         {"shapes", json::array({{{"mesh", mesh_name}, {"pose", PoseArray(Pose::Identity())}}})},
         {"pose", PoseArray(object.X_base_object)}});
  }
  return bodies;
}

// The graph's nodes and arcs; each arc names the index of the motion with the same ends, and
// every id a motion, an arc or the start names must be a node's. Fills node_ids.
json GraphJson(const ViewerGraph& graph, const std::vector<ViewerMotion>& motions,
               std::set<int>& node_ids) {
  json nodes = json::array();
  for (const ViewerNode& n : graph.nodes) {
    if (!node_ids.insert(n.id).second) {
      throw Error(ErrorCode::kInvalidArgument, StrCat("viewer: node id ", n.id, " used twice"));
    }
    nodes.push_back({{"id", n.id},
                     {"cf", n.cf},
                     {"dof", n.dof ? json(*n.dof) : json(nullptr)},
                     {"feasible", n.feasible},
                     {"reachable", n.reachable},
                     {"reason", n.reason},
                     {"message", n.message}});
  }
  auto check_node = [&](int id, const std::string& what) { CheckNode(node_ids, id, what); };
  std::map<std::pair<int, int>, int> motion_of;
  for (size_t m = 0; m < motions.size(); ++m) {
    const std::string what = StrCat("motion ", motions[m].from, " -> ", motions[m].to);
    check_node(motions[m].from, what);
    check_node(motions[m].to, what);
    motion_of.emplace(std::pair{motions[m].from, motions[m].to}, static_cast<int>(m));
  }
  json arcs = json::array();
  for (const ViewerArc& a : graph.arcs) {
    const std::string what = StrCat("arc ", a.from, " -> ", a.to);
    check_node(a.from, what);
    check_node(a.to, what);
    auto it = motion_of.find({a.from, a.to});
    arcs.push_back({{"from", a.from},
                    {"to", a.to},
                    {"status", ViewerArcStatusName(a.status)},
                    {"reachable", a.reachable},
                    {"reason", a.reason},
                    {"message", a.message},
                    {"motion", it == motion_of.end() ? json(nullptr) : json(it->second)}});
  }
  if (graph.start) check_node(*graph.start, "the start");
  return {{"nodes", std::move(nodes)},
          {"arcs", std::move(arcs)},
          {"start", graph.start ? json(*graph.start) : json(nullptr)}};
}

// Each motion's frames, subsampled to options.max_motion_frames, posed.
json MotionsJson(const robot::RobotModel& model, const std::vector<ViewerMotion>& motions,
                 const ViewerOptions& options, Poser& posed) {
  json motions_json = json::array();
  for (const ViewerMotion& m : motions) {
    json frames = json::array();
    const std::vector<int> kept =
        SubsampleFrames(static_cast<int>(m.frames.size()), options.max_motion_frames);
    for (int k : kept) {
      const ViewerFrame& f = m.frames[k];
      const std::string where = StrCat("viewer: motion ", m.from, " -> ", m.to, " frame ", k, " q");
      if (f.q.size() == 0) model.CheckJointVector(f.q, where);  // throws: a frame needs q
      json frame = posed.State(f.q, std::nullopt, f.contacts, where);
      frame["step"] = k;
      frame["phase"] = f.phase;
      frame["cf"] = f.cf;
      frames.push_back(std::move(frame));
    }
    motions_json.push_back({{"from", m.from},
                            {"to", m.to},
                            {"num_steps", m.frames.size()},
                            {"frames", std::move(frames)}});
  }
  return motions_json;
}

}  // namespace

json BuildViewerData(const ViewerScene& scene, const ViewerGraph& graph,
                     const std::vector<ViewerState>& states,
                     const std::vector<ViewerMotion>& motions, const ViewerOptions& options) {
  if (scene.robot == nullptr) {
    throw Error(ErrorCode::kInvalidArgument, "viewer: the scene has no robot");
  }
  const robot::RobotModel& model = *scene.robot;
  const robot::ShapeMeshOptions mesh_options{.segments = options.shape_segments,
                                             .rings = std::max(2, options.shape_segments / 2)};
  json meshes = json::object();
  std::vector<int> link_bodies;
  json bodies = BodiesJson(scene, mesh_options, meshes, link_bodies);
  std::set<int> node_ids;
  json graph_json = GraphJson(graph, motions, node_ids);

  Poser posed(scene, link_bodies);
  json states_json = json::object();
  for (const ViewerState& s : states) {
    const std::string where = StrCat("viewer: node ", s.node, " q");
    CheckNode(node_ids, s.node, "a state");
    if (s.q.size() == 0 && !s.X_base_A) continue;
    states_json[std::to_string(s.node)] = posed.State(s.q, s.X_base_A, s.contacts, where);
  }

  json motions_json = MotionsJson(model, motions, options, posed);

  json robot_json = {{"name", model.name()},
                     {"base_link", model.base_link()},
                     {"tip_link", model.tip_link()},
                     {"joints", json::array()}};
  for (const robot::JointInfo& j : model.joints()) robot_json["joints"].push_back(j.name);

  return {{"format", kViewerFormat},          {"title", scene.title},
          {"robot", std::move(robot_json)},   {"meshes", std::move(meshes)},
          {"bodies", std::move(bodies)},      {"graph", std::move(graph_json)},
          {"states", std::move(states_json)}, {"motions", std::move(motions_json)}};
}

std::string ViewerHtml(const json& data) {
  if (!data.is_object() || !data.contains("format") || data["format"] != kViewerFormat) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat("viewer: the data is not a ", kViewerFormat, " document"));
  }
  // '<' occurs in JSON text only inside strings, where \u003c means the same: nothing in the
  // data can then close the <script> element or open an HTML comment in it.
  const std::string text = data.dump();
  std::string escaped;
  escaped.reserve(text.size() + 64);
  for (char c : text) {
    if (c == '<') {
      escaped += "\\u003c";
    } else {
      escaped += c;
    }
  }
  const std::string_view page = internal::ViewerTemplate();
  const std::string_view kData = "<!--CFVERIFY_DATA-->";
  const std::string_view kScript = "<!--CFVERIFY_SCRIPT-->";
  const size_t at_data = page.find(kData);
  const size_t at_script = page.find(kScript);
  if (at_data == std::string_view::npos || at_script == std::string_view::npos ||
      at_script < at_data) {
    throw Error(ErrorCode::kInternal, "viewer: the page template lacks its markers");
  }
  const std::string script = internal::ViewerScript();
  std::string html;
  html.reserve(page.size() + escaped.size() + script.size() + 128);
  html += page.substr(0, at_data);
  html += "<script type=\"application/json\" id=\"cfverify-data\">";
  html += escaped;
  html += "</script>";
  html += page.substr(at_data + kData.size(), at_script - at_data - kData.size());
  html += "<script>";
  html += script;
  html += "</script>";
  html += page.substr(at_script + kScript.size());
  return html;
}

void WriteViewerHtml(const std::filesystem::path& path, const json& data) {
  io::WriteFileAtomically(path, ViewerHtml(data));
}

}  // namespace cfverify::viewer
