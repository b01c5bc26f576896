#include "cfverify/viewer/viewer_data.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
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

  // Throws unless q is a joint vector of the robot (size, finite), naming `where`.
  void CheckJointVector(const Eigen::VectorXd& q, std::string_view where) const {
    scene_.robot->CheckJointVector(q, where);
  }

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

std::string_view ViewerConfigOriginName(ViewerConfigOrigin origin) {
  switch (origin) {
    case ViewerConfigOrigin::kOwn:
      return "own";
    case ViewerConfigOrigin::kSample:
      return "sample";
    case ViewerConfigOrigin::kLifted:
      return "lifted";
    case ViewerConfigOrigin::kArc:
      return "arc";
  }
  return "own";
}

std::string_view ViewerSegmentKindName(ViewerSegmentKind kind) {
  return kind == ViewerSegmentKind::kCompliant ? "compliant" : "free";
}

int MotionFrameLimit(const std::vector<int>& num_frames, int max_motion_frames,
                     int max_total_frames) {
  max_motion_frames = std::max(max_motion_frames, 2);
  if (max_total_frames <= 0) return max_motion_frames;
  auto kept = [&](int limit) {
    long long total = 0;
    for (int n : num_frames) total += std::min(std::max(n, 0), limit);
    return total;
  };
  if (kept(max_motion_frames) <= max_total_frames) return max_motion_frames;
  // kept() grows with the limit: the largest limit that fits, by bisection.
  int lo = 2, hi = max_motion_frames;  // kept(hi) > max_total_frames
  if (kept(lo) > max_total_frames) return lo;
  while (hi - lo > 1) {
    const int mid = lo + (hi - lo) / 2;
    (kept(mid) <= max_total_frames ? lo : hi) = mid;
  }
  return lo;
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

std::vector<int> SubsamplePlanFrames(const ViewerPlan& plan, int max_frames) {
  const int n = static_cast<int>(plan.frames.size());
  std::vector<int> kept;
  if (n == 0) return kept;
  std::vector<double> t(n);
  for (int k = 0; k < n; ++k) t[k] = plan.frames[k].t;
  // The segments' frame ranges (one over every frame when there are none).
  struct Range {
    int first, last, interior;
    double duration;
  };
  std::vector<Range> ranges;
  if (plan.segments.empty()) {
    ranges.push_back({0, n - 1, std::max(0, n - 2), t[n - 1] - t[0]});
  }
  for (const ViewerPlan::Segment& s : plan.segments) {
    const int first = std::clamp(s.first_frame, 0, n - 1);
    const int last = std::clamp(s.last_frame, first, n - 1);
    ranges.push_back({first, last, std::max(0, last - first - 1), t[last] - t[first]});
  }
  std::set<int> ends;
  long long interior = 0, timed_interior = 0;  // timed: in segments of positive duration
  for (const Range& r : ranges) {
    ends.insert(r.first);
    ends.insert(r.last);
    interior += r.interior;
    if (r.duration > 0.0) timed_interior += r.interior;
  }
  const long long room = static_cast<long long>(max_frames) - static_cast<long long>(ends.size());
  if (n <= max_frames || interior <= room) {
    for (int k = 0; k < n; ++k) kept.push_back(k);
    return kept;
  }
  // Interior frames of a range at `density` frames per second.
  auto count = [](const Range& r, double density) {
    if (r.duration <= 0.0) return 0;
    return static_cast<int>(std::min<double>(r.interior, std::floor(density * r.duration)));
  };
  auto total = [&](double density) {
    long long sum = 0;
    for (const Range& r : ranges) sum += count(r, density);
    return sum;
  };
  double density = std::numeric_limits<double>::infinity();
  if (room <= 0) {
    density = 0.0;
  } else if (timed_interior > room) {
    // total() grows with the density: the largest that fits, by bisection.
    double lo = 0.0, hi = 1.0;
    while (total(hi) <= room) hi *= 2.0;
    for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
      const double mid = 0.5 * (lo + hi);
      (total(mid) <= room ? lo : hi) = mid;
    }
    density = lo;
  }
  kept.assign(ends.begin(), ends.end());
  for (const Range& r : ranges) {
    const int c = density == std::numeric_limits<double>::infinity()
                      ? (r.duration > 0.0 ? r.interior : 0)
                      : count(r, density);
    // The frame nearest each of c times evenly spaced inside the range, strictly increasing
    // (room is left for the ones after it).
    int prev = r.first;
    for (int j = 1; j <= c; ++j) {
      const double target = t[r.first] + r.duration * j / (c + 1);
      const int lo = prev + 1, hi = r.last - 1 - (c - j);
      int k = static_cast<int>(std::lower_bound(t.begin() + lo, t.begin() + hi + 1, target) -
                               t.begin());
      if (k > hi || (k > lo && target - t[k - 1] <= t[k] - target)) --k;
      k = std::clamp(k, lo, hi);
      kept.push_back(k);
      prev = k;
    }
  }
  std::sort(kept.begin(), kept.end());
  kept.erase(std::unique(kept.begin(), kept.end()), kept.end());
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

// Throws unless `k`, when given, is a configuration of node `id` (`configurations`: their
// number per node).
json ConfigurationIndex(const std::optional<int>& k, int id,
                        const std::map<int, int>& configurations, const std::string& what) {
  if (!k) return nullptr;
  const auto it = configurations.find(id);
  const int count = it == configurations.end() ? 0 : it->second;
  if (*k < 0 || *k >= count) {
    throw Error(ErrorCode::kInvalidArgument, StrCat("viewer: ", what, " names configuration ", *k,
                                                    " of node ", id, ", which has ", count));
  }
  return *k;
}

// The graph's nodes and arcs; each arc names the index of the motion with the same ends, and
// every id a motion, an arc or the start names must be a node's, every configuration an arc
// names one of its state's (`configurations`: their number per node). Fills node_ids.
json GraphJson(const ViewerGraph& graph, const std::vector<ViewerMotion>& motions,
               const std::map<int, int>& configurations, std::set<int>& node_ids) {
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
                    {"motion", it == motion_of.end() ? json(nullptr) : json(it->second)},
                    {"start_configuration", ConfigurationIndex(a.start_configuration, a.from,
                                                               configurations, what + " start")},
                    {"end_configuration", ConfigurationIndex(a.end_configuration, a.to,
                                                             configurations, what + " end")}});
  }
  if (graph.start) check_node(*graph.start, "the start");
  return {{"nodes", std::move(nodes)},
          {"arcs", std::move(arcs)},
          {"start", graph.start ? json(*graph.start) : json(nullptr)}};
}

// A state's configurations, posed, each with where it comes from and whether it was reached.
json ConfigurationsJson(const ViewerState& s, Poser& posed) {
  json out = json::array();
  for (size_t k = 0; k < s.configurations.size(); ++k) {
    const ViewerConfiguration& c = s.configurations[k];
    const std::string where = StrCat("viewer: node ", s.node, " configuration ", k, " q");
    if (c.q.size() == 0) posed.CheckJointVector(c.q, where);  // throws: a configuration needs q
    json config = posed.State(c.q, std::nullopt, c.contacts, where);
    config["origin"] = ViewerConfigOriginName(c.origin);
    config["reached"] = c.reached;
    if (c.origin == ViewerConfigOrigin::kSample) config["sample"] = c.sample;
    if (c.origin == ViewerConfigOrigin::kLifted) config["source"] = c.source;
    if (c.origin == ViewerConfigOrigin::kArc) {
      config["arc"] = {{"from", c.arc_from}, {"to", c.arc_to}};
    }
    out.push_back(std::move(config));
  }
  return out;
}

// Frame k of motion m, posed: {"q", "bodies", "contacts", "step", "phase", "cf"}.
json FrameJson(const robot::RobotModel& model, const ViewerMotion& m, int k, Poser& posed) {
  const ViewerFrame& f = m.frames[k];
  const std::string where = StrCat("viewer: motion ", m.from, " -> ", m.to, " frame ", k, " q");
  if (f.q.size() == 0) model.CheckJointVector(f.q, where);  // throws: a frame needs q
  json frame = posed.State(f.q, std::nullopt, f.contacts, where);
  frame["step"] = k;
  frame["phase"] = f.phase;
  frame["cf"] = f.cf;
  return frame;
}

json MotionJson(const ViewerMotion& m, json frames) {
  return {{"from", m.from},
          {"to", m.to},
          {"num_steps", m.frames.size()},
          {"frames", std::move(frames)}};
}

// Each motion's kept frames (at most `limit`), posed; and the bytes the frames take in the
// document's text.
json MotionsAt(const robot::RobotModel& model, const std::vector<ViewerMotion>& motions, int limit,
               Poser& posed, long long& frame_bytes) {
  frame_bytes = 0;
  json motions_json = json::array();
  for (const ViewerMotion& m : motions) {
    json frames = json::array();
    for (int k : SubsampleFrames(static_cast<int>(m.frames.size()), limit)) {
      json frame = FrameJson(model, m, k, posed);
      frame_bytes += static_cast<long long>(frame.dump().size()) + 1;  // and a comma
      frames.push_back(std::move(frame));
    }
    motions_json.push_back(MotionJson(m, std::move(frames)));
  }
  return motions_json;
}

// The frame budget for `frame_room` bytes of frames at `mean` bytes a frame, within
// options.max_total_frames.
long long FramesThatFit(long long frame_room, double mean, const ViewerOptions& options) {
  long long fit = static_cast<long long>(static_cast<double>(std::max(0LL, frame_room)) / mean);
  if (options.max_total_frames > 0) fit = std::min<long long>(fit, options.max_total_frames);
  return std::clamp(fit, 1LL, static_cast<long long>(INT_MAX));  // 1: the ends only
}

// Each motion's frames, subsampled to options.max_motion_frames and, across motions, to the
// frame budget (options.max_total_frames and what options.max_data_bytes leaves beyond
// `fixed_bytes`, the document without its motions; MotionFrameLimit), posed. The size target
// first takes the mean size of the first, middle and last frame of every motion; when the
// frames kept then take more room than is left, they are chosen once more at their own mean.
json MotionsJson(const robot::RobotModel& model, const std::vector<ViewerMotion>& motions,
                 const ViewerOptions& options, long long fixed_bytes, Poser& posed) {
  std::vector<int> num_frames;
  for (const ViewerMotion& m : motions) num_frames.push_back(static_cast<int>(m.frames.size()));
  long long budget = options.max_total_frames > 0 ? options.max_total_frames : 0;
  long long frame_room = 0;  // bytes left for the frames (with max_data_bytes)
  const bool sized = options.max_data_bytes > 0 && !motions.empty();
  if (sized) {
    frame_room = options.max_data_bytes - fixed_bytes;
    long long sampled = 0, sampled_bytes = 0;
    for (const ViewerMotion& m : motions) {
      frame_room -= static_cast<long long>(MotionJson(m, json::array()).dump().size()) + 1;
      for (int k : SubsampleFrames(static_cast<int>(m.frames.size()), 3)) {
        sampled_bytes += static_cast<long long>(FrameJson(model, m, k, posed).dump().size()) + 1;
        ++sampled;
      }
    }
    if (sampled > 0) {
      budget = FramesThatFit(frame_room, static_cast<double>(sampled_bytes) / sampled, options);
    }
  }
  const int limit =
      MotionFrameLimit(num_frames, options.max_motion_frames, static_cast<int>(budget));
  long long frame_bytes = 0;
  json motions_json = MotionsAt(model, motions, limit, posed, frame_bytes);
  if (sized && frame_bytes > frame_room && limit > 2) {
    long long kept = 0;
    for (int n : num_frames) kept += std::min(n, limit);
    const int again = MotionFrameLimit(
        num_frames, options.max_motion_frames,
        static_cast<int>(FramesThatFit(
            frame_room, static_cast<double>(frame_bytes) / static_cast<double>(kept), options)));
    if (again < limit) motions_json = MotionsAt(model, motions, again, posed, frame_bytes);
  }
  return motions_json;
}

// Throws unless `plan` is valid (see BuildViewerData), naming what is wrong.
void CheckPlan(const ViewerPlan& plan, const robot::RobotModel& model,
               const std::set<int>& node_ids) {
  auto fail = [](const std::string& what) {
    throw Error(ErrorCode::kInvalidArgument, "viewer: the plan " + what);
  };
  const int n = static_cast<int>(plan.frames.size());
  const int num_segments = static_cast<int>(plan.segments.size());
  if (n == 0) fail("has no frames");
  if (num_segments == 0) fail("has no segments");
  for (int s = 0; s < num_segments; ++s) {
    const ViewerPlan::Segment& seg = plan.segments[s];
    const std::string what = StrCat("segment ", s);
    const int expected_first = s == 0 ? 0 : plan.segments[s - 1].last_frame;
    if (seg.first_frame != expected_first || seg.last_frame < seg.first_frame ||
        seg.last_frame >= n || (s == num_segments - 1 && seg.last_frame != n - 1)) {
      fail(StrCat("'s ", what, " runs from frame ", seg.first_frame, " to ", seg.last_frame,
                  ": segments must cover frames 0 to ", n - 1,
                  " end to end, each starting at the last frame of the one before"));
    }
    if (!std::isfinite(seg.t_start) || !std::isfinite(seg.t_end) || seg.t_end < seg.t_start) {
      fail(StrCat("'s ", what, " has times ", seg.t_start, " to ", seg.t_end));
    }
    if (seg.node != -1) CheckNode(node_ids, seg.node, StrCat("the plan's ", what));
    if (seg.arc_from != -1 || seg.arc_to != -1) {
      CheckNode(node_ids, seg.arc_from, StrCat("the plan's ", what, " arc"));
      CheckNode(node_ids, seg.arc_to, StrCat("the plan's ", what, " arc"));
    }
  }
  for (int k = 0; k < n; ++k) {
    const ViewerPlan::Frame& f = plan.frames[k];
    if (!std::isfinite(f.t) || (k > 0 && f.t < plan.frames[k - 1].t)) {
      fail(std::isfinite(f.t) ? StrCat("'s frame ", k, " has time ", f.t, ", before frame ", k - 1,
                                       "'s ", plan.frames[k - 1].t)
                              : StrCat("'s frame ", k, " has time ", f.t));
    }
    // Throws for a missing q too: a frame needs one.
    model.CheckJointVector(f.q, StrCat("viewer: plan frame ", k, " q"));
  }
  for (int id : plan.states) CheckNode(node_ids, id, "the plan's states");
  if (plan.goal != -1) CheckNode(node_ids, plan.goal, "the plan's goal");
}

// The plan's kept frames (SubsamplePlanFrames), posed, and its segments with their frame ranges
// among the kept frames.
json PlanJson(const ViewerPlan& plan, const ViewerOptions& options, Poser& posed) {
  const std::vector<int> kept =
      SubsamplePlanFrames(plan, options.max_plan_frames > 0 ? options.max_plan_frames : INT_MAX);
  // A frame's contacts are computed when a segment that holds it is compliant. Its segment is
  // the one run from it to the next frame (the last frame: the last segment).
  std::vector<bool> compliant(plan.frames.size(), false);
  std::vector<int> segment_of(plan.frames.size(), static_cast<int>(plan.segments.size()) - 1);
  for (int s = static_cast<int>(plan.segments.size()) - 1; s >= 0; --s) {
    const ViewerPlan::Segment& seg = plan.segments[s];
    for (int k = seg.first_frame; k < seg.last_frame; ++k) segment_of[k] = s;
    if (seg.kind != ViewerSegmentKind::kCompliant) continue;
    for (int k = seg.first_frame; k <= seg.last_frame; ++k) compliant[k] = true;
  }
  const std::optional<std::vector<ViewerContact>> none = std::vector<ViewerContact>{};
  json frames = json::array();
  for (int k : kept) {
    const ViewerPlan::Frame& f = plan.frames[k];
    const std::string where = StrCat("viewer: plan frame ", k, " q");
    json frame =
        posed.State(f.q, std::nullopt, (f.contacts || compliant[k]) ? f.contacts : none, where);
    frame["row"] = k;
    frame["t"] = Round(f.t, 1e9);
    frame["segment"] = segment_of[k];
    frames.push_back(std::move(frame));
  }
  auto kept_index = [&](int k) {
    return static_cast<int>(std::lower_bound(kept.begin(), kept.end(), k) - kept.begin());
  };
  json segments = json::array();
  for (const ViewerPlan::Segment& seg : plan.segments) {
    segments.push_back({{"kind", ViewerSegmentKindName(seg.kind)},
                        {"source", seg.source},
                        {"cf", seg.cf},
                        {"why", seg.why},
                        {"node", seg.node == -1 ? json(nullptr) : json(seg.node)},
                        {"arc", seg.arc_from == -1 && seg.arc_to == -1
                                    ? json(nullptr)
                                    : json{{"from", seg.arc_from}, {"to", seg.arc_to}}},
                        {"first_frame", kept_index(seg.first_frame)},
                        {"last_frame", kept_index(seg.last_frame)},
                        {"first_row", seg.first_frame},
                        {"last_row", seg.last_frame},
                        {"t_start", Round(seg.t_start, 1e9)},
                        {"t_end", Round(seg.t_end, 1e9)}});
  }
  return {{"num_rows", plan.frames.size()},
          {"duration", Round(plan.frames.back().t, 1e9)},
          {"states", plan.states},
          {"goal", plan.goal == -1 ? json(nullptr) : json(plan.goal)},
          {"segments", std::move(segments)},
          {"frames", std::move(frames)}};
}

}  // namespace

json BuildViewerData(const ViewerScene& scene, const ViewerGraph& graph,
                     const std::vector<ViewerState>& states,
                     const std::vector<ViewerMotion>& motions, const ViewerOptions& options) {
  return BuildViewerData(scene, graph, states, motions, nullptr, options);
}

json BuildViewerData(const ViewerScene& scene, const ViewerGraph& graph,
                     const std::vector<ViewerState>& states,
                     const std::vector<ViewerMotion>& motions, const ViewerPlan* plan,
                     const ViewerOptions& options) {
  if (scene.robot == nullptr) {
    throw Error(ErrorCode::kInvalidArgument, "viewer: the scene has no robot");
  }
  const robot::RobotModel& model = *scene.robot;
  const robot::ShapeMeshOptions mesh_options{.segments = options.shape_segments,
                                             .rings = std::max(2, options.shape_segments / 2)};
  json meshes = json::object();
  std::vector<int> link_bodies;
  json bodies = BodiesJson(scene, mesh_options, meshes, link_bodies);
  std::map<int, int> configurations;  // per node (the last state of a node counts)
  for (const ViewerState& s : states) {
    configurations[s.node] = static_cast<int>(s.configurations.size());
  }
  std::set<int> node_ids;
  json graph_json = GraphJson(graph, motions, configurations, node_ids);

  Poser posed(scene, link_bodies);
  json states_json = json::object();
  for (const ViewerState& s : states) {
    const std::string where = StrCat("viewer: node ", s.node, " q");
    CheckNode(node_ids, s.node, "a state");
    if (s.q.size() == 0 && !s.X_base_A) {
      // Nothing to pose but the configurations, if any: keep them for the page to offer.
      if (s.configurations.empty()) continue;
      states_json[std::to_string(s.node)] = {
          {"q", nullptr}, {"bodies", json::object()}, {"contacts", json::array()}};
    } else {
      states_json[std::to_string(s.node)] = posed.State(s.q, s.X_base_A, s.contacts, where);
    }
    states_json[std::to_string(s.node)]["configurations"] = ConfigurationsJson(s, posed);
  }

  json robot_json = {{"name", model.name()},
                     {"base_link", model.base_link()},
                     {"tip_link", model.tip_link()},
                     {"joints", json::array()}};
  for (const robot::JointInfo& j : model.joints()) robot_json["joints"].push_back(j.name);

  json data = {{"format", kViewerFormat},          {"title", scene.title},
               {"robot", std::move(robot_json)},   {"meshes", std::move(meshes)},
               {"bodies", std::move(bodies)},      {"graph", std::move(graph_json)},
               {"states", std::move(states_json)}, {"motions", json::array()}};
  if (plan != nullptr) {
    CheckPlan(*plan, model, node_ids);
    data["plan"] = PlanJson(*plan, options, posed);
  }
  const long long fixed_bytes =
      options.max_data_bytes > 0 ? static_cast<long long>(data.dump().size()) : 0;
  data["motions"] = MotionsJson(model, motions, options, fixed_bytes, posed);
  return data;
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
