#pragma once

// The result viewer (docs/viewer.md): one self-contained page, viewer.html, that shows the
// revised contact state graph beside a 3-D view of the robot, A, B and the obstacles. The
// C++ side computes everything the page draws (link poses by forward kinematics, contacts) and
// writes it as a JSON document of format "cfverify.viewer/1"; the page only poses meshes.
//
// Inputs are plain structs, independent of the verification layer, so that a command fills
// them from whatever it has: the graph's labels, one joint vector per state, the joint vectors
// of each witness motion. Units: metres, radians; every pose is in the robot's base frame.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "cfverify/common/pose.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/geometry/triangle_mesh.h"
#include "cfverify/robot/collision.h"
#include "cfverify/robot/robot_model.h"

namespace cfverify::viewer {

inline constexpr std::string_view kViewerFormat = "cfverify.viewer/1";

// An elementary contact as drawn: a point and the unit normal from B into A (base frame).
struct ViewerContact {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

// What is in the scene. The robot's links are drawn from its collision geometry; A rides on
// the tip at X_tip_A; B and the obstacles are fixed.
struct ViewerScene {
  std::string title;                         // shown on the page ("" : "cfverify")
  const robot::RobotModel* robot = nullptr;  // required
  geometry::TriangleMesh mesh_A;             // in A's frame
  Pose X_tip_A = Pose::Identity();           // the grasp
  geometry::TriangleMesh mesh_B;             // in B's frame
  Pose X_base_B = Pose::Identity();
  std::vector<robot::EnvironmentObject> obstacles;  // names must differ from "A", "B", links
  // When both are set, contacts not given by a state or frame are computed from A's pose
  // (contact::DetectContacts with `contact_options`). Otherwise such contacts are empty.
  const contact::ContactGeometry* contact_A = nullptr;
  const contact::ContactGeometry* contact_B = nullptr;
  contact::ContactOptions contact_options;
};

struct ViewerNode {
  int id = -1;
  std::string cf;          // the CF as text, e.g. "{face-face(f3,f0)}"; "" for no contact
  std::optional<int> dof;  // degrees of freedom (the graph's layer); nullopt: unknown
  bool feasible = false;
  bool reachable = false;  // in the reachable subgraph
  std::string reason;      // why infeasible ("" when feasible)
  std::string message;
};

enum class ViewerArcStatus { kUnchecked, kFeasible, kInfeasible };
std::string_view ViewerArcStatusName(ViewerArcStatus status);  // "unchecked", ...

struct ViewerArc {
  int from = -1;  // the more constrained end
  int to = -1;
  ViewerArcStatus status = ViewerArcStatus::kUnchecked;
  bool reachable = false;
  std::string reason;
  std::string message;
  // Feasible arcs: the configuration of `from`'s state the witness starts at and the one of
  // `to`'s state it ends at (indices into ViewerState::configurations; nullopt: not known).
  std::optional<int> start_configuration;
  std::optional<int> end_configuration;
};

struct ViewerGraph {
  std::vector<ViewerNode> nodes;
  std::vector<ViewerArc> arcs;
  std::optional<int> start;
};

// Where a configuration of a state comes from (the verification's ConfigOrigin).
enum class ViewerConfigOrigin { kOwn, kSample, kLifted, kArc };
std::string_view ViewerConfigOriginName(ViewerConfigOrigin origin);  // "own", "sample", ...

// One configuration of a state: a joint vector that puts A in the state's CF, posed by forward
// kinematics like a state's.
struct ViewerConfiguration {
  ViewerConfigOrigin origin = ViewerConfigOrigin::kOwn;
  int sample = 0;                  // kSample: the sample's number
  int source = -1;                 // kLifted: the node whose orientation A keeps (-1: none)
  int arc_from = -1, arc_to = -1;  // kArc: the arc whose witness ends here
  Eigen::VectorXd q;               // required (num_joints values)
  bool reached = false;            // a chain of motions from the start reaches it
  std::optional<std::vector<ViewerContact>> contacts;  // nullopt: computed (see ViewerScene)
};

// The robot in a node's state. With q (num_joints values), links and A are posed by forward
// kinematics; without q but with X_base_A (an infeasible node: no joint vector), only A is
// shown, at X_base_A. X_base_A, when given with q, overrides A's pose from FK.
struct ViewerState {
  int node = -1;
  Eigen::VectorXd q;  // size 0: none
  std::optional<Pose> X_base_A;
  std::optional<std::vector<ViewerContact>> contacts;  // nullopt: computed (see ViewerScene)
  // Every configuration of the state, numbered from 0 as the verification numbers them: the
  // node check's (0: the chosen one, q above), then one per feasible arc whose witness ends in
  // the state. May be empty.
  std::vector<ViewerConfiguration> configurations;
};

// One state of a witness motion.
struct ViewerFrame {
  int phase = 0;   // 1, 2, 3: the phase of the compliant relaxation motion
  std::string cf;  // the CF at this state, as text
  Eigen::VectorXd q;
  std::optional<std::vector<ViewerContact>> contacts;  // nullopt: computed (see ViewerScene)
};

// The witness motion of the arc (from, to); arcs find their motion by (from, to).
struct ViewerMotion {
  int from = -1;
  int to = -1;
  std::vector<ViewerFrame> frames;  // every step; subsampled when written
};

// An assembly plan (docs/plan.md) as the page plays it: one timed joint trajectory cut into
// segments, free or compliant. Segments share their boundary frames: segment k + 1's first
// frame is segment k's last, the first segment starts at frame 0 and the last ends at the last
// frame. Frames are posed by forward kinematics like a motion's; the contacts of the frames of
// compliant segments (a boundary frame counts when either of its segments is compliant) are
// computed from A's pose when not given, those of free segments are empty.
enum class ViewerSegmentKind { kFree, kCompliant };
std::string_view ViewerSegmentKindName(ViewerSegmentKind kind);  // "free", "compliant"

struct ViewerPlan {
  struct Segment {
    ViewerSegmentKind kind = ViewerSegmentKind::kFree;
    std::string source;  // where its motion comes from: "approach", "join", "arc", "arc_reversed"
    std::string cf;      // the CF it keeps or makes, as text ("" : none)
    std::string why;     // one line: why this kind
    int node = -1;       // the node id of the state it is in or ends in (-1: none)
    int arc_from = -1, arc_to = -1;       // the arc whose witness it runs (-1: none)
    int first_frame = 0, last_frame = 0;  // into `frames`, inclusive
    double t_start = 0.0, t_end = 0.0;    // s
  };
  struct Frame {
    double t = 0.0;  // s, non-decreasing
    Eigen::VectorXd q;
    std::optional<std::vector<ViewerContact>> contacts;  // nullopt: see above
  };
  std::vector<Segment> segments;
  std::vector<Frame> frames;  // every row of the trajectory; subsampled when written
  std::vector<int> states;    // the node ids of the states passed, in order
  int goal = -1;              // the goal state's node id (-1: none)
};

struct ViewerOptions {
  int max_motion_frames = 300;  // longer motions are subsampled (first and last always kept)
  // Large graphs: a target for the size of the data document (its JSON text, bytes; the page
  // adds about 0.6 MB of script). The meshes, the graph and the states are written whole; the
  // motions' frames share the rest: as many frames as fit at their mean size (estimated from
  // the first, middle and last frame of every motion, and once more from the frames kept when
  // those take more room) form the frame budget. A frame of a 6-joint robot takes 0.65 to
  // 1.7 kB. <= 0: no size target.
  long long max_data_bytes = 24'000'000;
  // A frame budget of its own (the smaller one counts; <= 0: none). Within the budget every
  // motion is cut to the same limit, the largest that fits (MotionFrameLimit: motions shorter
  // than it keep all their frames); a motion keeps at least its first and last frame, so the
  // budget is exceeded when it is below two per motion.
  int max_total_frames = 0;
  int shape_segments = 32;  // tessellation of cylinders and spheres (robot::ShapeMeshOptions)
  // A plan's frames are subsampled to at most this many (SubsamplePlanFrames; every segment's
  // first and last frame is kept, so a plan of more segments goes over it; <= 0: no limit). The
  // plan is always written whole: the motions share what max_data_bytes leaves after it.
  int max_plan_frames = 1500;
};

// The frame indices kept when `num_frames` frames are cut down to at most `max_frames`
// (>= 2): evenly spaced, strictly increasing, always 0 and num_frames - 1 (all of them when
// num_frames <= max_frames).
std::vector<int> SubsampleFrames(int num_frames, int max_frames);

// The per-motion frame limit for motions of `num_frames` frames each (ViewerOptions): the
// largest limit L in [2, max_motion_frames] with sum min(n, L) <= max_total_frames, or 2 when
// none fits; max_motion_frames when max_total_frames <= 0 or every motion fits whole.
int MotionFrameLimit(const std::vector<int>& num_frames, int max_motion_frames,
                     int max_total_frames);

// The frame indices of `plan` kept within `max_frames`: every segment's first and last frame,
// and within each segment frames evenly spaced in time (the nearest ones), at one density
// (frames per second) for every segment, the largest that fits; a segment with fewer frames
// keeps them all. Strictly increasing; every frame when the plan has at most max_frames. The
// plan must be valid (BuildViewerData's checks).
std::vector<int> SubsamplePlanFrames(const ViewerPlan& plan, int max_frames);

// The data document (docs/viewer.md). Throws Error(kInvalidArgument) on a missing robot, a
// joint vector of the wrong size or not finite (naming the node, configuration, or motion and
// frame), duplicate body names, a state or motion naming no node, an arc whose ends are not
// nodes, or an arc's start or end configuration that its state does not have.
nlohmann::json BuildViewerData(const ViewerScene& scene, const ViewerGraph& graph,
                               const std::vector<ViewerState>& states,
                               const std::vector<ViewerMotion>& motions,
                               const ViewerOptions& options = {});

// The same with an assembly plan to play (nullptr: none): the document's "plan". Also throws
// Error(kInvalidArgument) on a plan without frames or segments, segments that do not cover its
// frames end to end (sharing their boundary frames), segment or frame times that are not
// finite or go back, a frame's joint vector of the wrong size or not finite (naming the frame),
// or a state, goal, segment node or arc that names no node.
nlohmann::json BuildViewerData(const ViewerScene& scene, const ViewerGraph& graph,
                               const std::vector<ViewerState>& states,
                               const std::vector<ViewerMotion>& motions, const ViewerPlan* plan,
                               const ViewerOptions& options = {});

// The whole page: the HTML template with the bundled script (three.js and the viewer's code)
// and `data` inlined; no other file or network access is needed to show it. The JSON is
// escaped so that nothing in it can close the <script> element that holds it.
std::string ViewerHtml(const nlohmann::json& data);

// Writes ViewerHtml(data) to `path` atomically (io::WriteFileAtomically). Throws
// Error(kInvalidArgument) when `data` is not a cfverify.viewer/1 document, Error(kIoError).
void WriteViewerHtml(const std::filesystem::path& path, const nlohmann::json& data);

}  // namespace cfverify::viewer
