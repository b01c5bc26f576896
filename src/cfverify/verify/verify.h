#pragma once

// Verification of a contact state graph under manipulator constraints (paper, sections III and
// VII; docs/verification.md): the node check (is there a joint vector that puts the held A in
// the node's CF, within the limits, every link collision-free?), the arc check (can the held A
// perform the compliant relaxation motion between two feasible nodes?) and the
// Feasibility-Check traversal from a start node, or the parallel run that checks every arc
// between feasible nodes and then derives the reachable subgraph.
//
// Determinism: every node check depends only on the node, the models and a seed derived from
// (seed, node id); every arc check only on its two nodes' results and a seed derived from
// (seed, from id, to id) by a stable hash (MixSeed). The thread count therefore never changes a
// result, and both modes give the same labels on the arcs they both check.

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "cfverify/common/pose.h"
#include "cfverify/contact/contact_types.h"
#include "cfverify/control/controller.h"
#include "cfverify/control/relaxation.h"
#include "cfverify/graph/contact_state_graph.h"

namespace cfverify::verify {

enum class Mode : std::uint8_t {
  kTraversal,  // the paper's Feasibility-Check from the start node
  kParallel,   // every arc between feasible nodes, then the reachable subgraph
};
std::string_view ModeName(Mode mode);  // "traversal", "parallel"
// Throws Error(kInvalidArgument) for anything but "traversal" or "parallel".
Mode ParseMode(std::string_view name);

struct NodeResult;
struct ArcResult;

// What a verification computes: every field but `threads` may change the result, and the
// checkpoint's fingerprint (InputFingerprint) binds them all, by a structured binding that stops
// compiling when a field is added and not fingerprinted.
struct VerifyRequest {
  Mode mode = Mode::kTraversal;
  // Start node id. Default: the node with no contact if the graph has one and it is feasible,
  // else the lowest-id feasible node.
  std::optional<int> start;
  // Further CF-compliant configurations of A tried per node whose own configuration has no
  // usable joint vector (0: none).
  int samples = 20;
  std::uint64_t seed = 1;
  int threads = 0;  // 0: every core. Never changes a result.
  // Joint vector the IK branch of every node is chosen nearest to. Default: the start node's
  // chosen joint vector, itself the branch nearest the middle of the joint ranges.
  std::optional<Eigen::VectorXd> q_reference;

  // ---- Sampling of further CF-compliant configurations (free-A motions) ----
  // Each sample pulls A from the node's configuration toward a random pose: a translation
  // uniform in a ball of this radius (m; 0: half of A's bounding-box diagonal) and a rotation
  // about A's reference point by an angle uniform in [0, sample_rotation] (rad) about a uniform
  // random axis, with the CF's PCs constraining, until A is at rest.
  double sample_translation = 0.0;
  double sample_rotation = 0.35;
  int sample_max_steps = 20000;  // step budget of one sampling motion
};

// The request, and how a run reports and resumes: callbacks and restored results, none of which
// changes the result.
struct VerifyOptions : VerifyRequest {
  // Called after each node check and each arc check (from one thread at a time); may be empty.
  std::function<void(int nodes_done, int nodes_total, int arcs_done, int arcs_total)> progress;

  // ---- Checkpoints (docs/verification.md, "Checkpoints and --resume"; checkpoint.h) ----
  // Called with each result a check computed, one call at a time, in any order; not for
  // restored results. A node result as the node check returns it, before the branch choice
  // (`q` empty; `candidates` every usable joint vector); an arc result as Verify keeps it
  // (witness trajectories of feasible arcs only). May be empty; an exception thrown by one ends
  // the verification with that exception.
  std::function<void(const NodeResult&)> on_node_done;
  std::function<void(const ArcResult&)> on_arc_done;
  // Results of an earlier run with the same inputs (by node id; by (from, to)), used instead
  // of running those checks. A restored node result must be one the node check returned (its
  // `q` is ignored: the branch is chosen again from its candidates); an entry whose id or CF
  // does not match the graph's node is ignored. Null: none. The result never depends on which
  // results were restored.
  const std::map<int, NodeResult>* restored_nodes = nullptr;
  const std::map<std::pair<int, int>, ArcResult>* restored_arcs = nullptr;
};

// ---- Node check ----

// Why a node is infeasible (stable names, NodeReasonName).
enum class NodeReason : std::uint8_t {
  kNone,            // feasible
  kNotCfCompliant,  // the node's configuration does not give its CF (or penetrates)
  kUnreachable,     // no inverse kinematics solution (out of reach, or none found)
  kJointLimits,     // solutions exist, none within the joint limits
  kSingular,        // the pose is singular, or every branch's scaled Jacobian is near-singular
  kLinkCollision,   // every branch within the limits has a link (or A) in collision
};
std::string_view NodeReasonName(NodeReason reason);  // "", "unreachable", "link_collision", ...

struct NodeResult {
  int id = -1;
  contact::ContactFormation cf;
  bool feasible = false;
  NodeReason reason = NodeReason::kNone;  // of the node's own configuration when infeasible
  std::string message;                    // what was tried and what failed, with names
  Eigen::VectorXd q;                      // the chosen joint vector (feasible nodes)
  Pose X_BA = Pose::Identity();           // the configuration used (the node's own or a sample)
  int sample = 0;                         // 0: the node's own configuration; k: the k-th sample
  int samples_tried = 0;                  // sampling motions run
  int ik_solutions = 0;                   // IK solutions of the configuration used (or the own)
  // Every usable joint vector of the configuration used, in IK order (the chosen one among
  // them). Not written to result.json.
  std::vector<Eigen::VectorXd> candidates;
  double seconds = 0.0;  // wall time of the check (not in result.json)
};

// The immutable inputs of a verification. `held` is a held-A model (W = the robot's base);
// `free` a free-A model of the same parts (any X_WB), used to sample further configurations
// (null: no sampling).
struct Problem {
  const control::ControllerModel* held = nullptr;
  const control::ControllerModel* free = nullptr;
  const graph::ContactStateGraph* graph = nullptr;
};

// Checks every node of the graph (in parallel, options.threads) and chooses each feasible
// node's joint vector nearest the reference (see VerifyOptions::q_reference); also returns the
// start node (nullopt when no node is feasible or options.start is infeasible). Throws
// Error(kInvalidArgument) on a free `held` model, a missing graph, an options.start that names
// no node, or a q_reference of the wrong size.
std::vector<NodeResult> CheckNodes(const Problem& problem, const VerifyOptions& options,
                                   std::optional<int>* start);

// ---- Arc check ----

enum class ArcStatus : std::uint8_t { kUnchecked, kFeasible, kInfeasible };
std::string_view ArcStatusName(ArcStatus status);  // "unchecked", "feasible", "infeasible"

// Why an arc is infeasible.
enum class ArcReason : std::uint8_t {
  kNone,            // feasible or unchecked
  kInfeasibleNode,  // an end of the arc is infeasible
  kInvalidRequest,  // the relaxation rejected the request (the message says why)
  kMotionFailed,    // the held relaxation failed: ArcResult::motion says how
};

struct ArcResult {
  int from = -1, to = -1;
  ArcStatus status = ArcStatus::kUnchecked;
  ArcReason reason = ArcReason::kNone;
  control::MotionStatus motion = control::MotionStatus::kSuccess;  // with kMotionFailed
  std::string message;
  int failed_phase = 0;
  std::array<int, 3> phase_steps{};
  int steps = 0;  // all phases
  int escapes = 0;
  // The witness motion (feasible arcs): every evaluated state, from the from-node's joint
  // vector to (within the goal tolerance) the to-node's. CheckArc also keeps the states of a
  // failed motion (up to the failure); Verify keeps witnesses only.
  std::vector<control::TrajectoryPoint> trajectory;
  double seconds = 0.0;  // wall time (not in result.json)
};

// The stable name of why an arc is infeasible, as result.json writes it: "" (none),
// "infeasible_node", "invalid_request", or the failed motion's control::MotionStatusName
// ("link_collision", "singularity", ...).
std::string_view ArcReasonName(const ArcResult& arc);
// Sets arc.reason and arc.motion from such a name. Returns false for a name that is none.
bool ParseArcReason(std::string_view name, ArcResult& arc);

// The held relaxation from `from`'s joint vector to `to`'s (both must be feasible), with a
// generator seeded by MixSeed(seed, from id, to id). `ws` must be a workspace of problem.held.
ArcResult CheckArc(const Problem& problem, control::ControllerWorkspace& ws, const NodeResult& from,
                   const NodeResult& to, std::uint64_t seed);

// ---- The whole verification ----

struct VerifyResult {
  Mode mode = Mode::kTraversal;
  std::uint64_t seed = 1;
  int samples = 0;
  std::vector<std::string> joint_names;
  std::vector<NodeResult> nodes;  // in graph order
  std::vector<ArcResult> arcs;    // in graph order
  std::optional<int> start;
  std::vector<int> reachable_nodes;                 // sorted ids, start included
  std::vector<std::pair<int, int>> reachable_arcs;  // feasible arcs among them, sorted
  double seconds = 0.0;                             // wall time (not in result.json)
  double node_seconds = 0.0, arc_seconds = 0.0;     // wall time of the two stages
  int nodes_restored = 0, arcs_restored = 0;        // taken from VerifyOptions::restored_*
};

// Node checks, then the traversal or the parallel arc checks, then the reachable subgraph.
VerifyResult Verify(const Problem& problem, const VerifyOptions& options);

// ---- Output (docs/verification.md) ----

// result.json: {"format": "cfverify.result/1", "mode", "seed", "samples", "joints", "start",
// "nodes": [{id, cf, feasible, reason, message, q, config, sample}], "arcs": [{from, to,
// status, reason, message, trajectory, steps, phase_steps, escapes}], "reachable": {nodes,
// arcs}, "counts"}. Deterministic: no timings.
nlohmann::json ResultToJson(const VerifyResult& result);

// The CSV of a trajectory: header `step,phase,<joint names>,cf`, one row per state; the CF
// (which holds commas) in double quotes; numbers in shortest round-trip form.
std::string TrajectoryCsv(const std::vector<control::TrajectoryPoint>& trajectory,
                          const std::vector<std::string>& joint_names);

// "arcs/arc_<from>_<to>.csv".
std::string ArcCsvName(int from, int to);

// The drawing like the paper's Fig. 2: feasible arcs solid, infeasible dashed, unchecked
// dotted gray, the reachable subgraph bold; infeasible nodes dashed with their reason.
std::string ResultToDot(const graph::ContactStateGraph& graph, const VerifyResult& result);

// The name of WriteResultDirectory's staging folders, ".tmp-<pid>-<number>", and whether a
// name is one (what a later run may remove once it holds the folder's lock).
std::string StagingFolderName(long pid, std::uint32_t number);
bool IsStagingFolderName(std::string_view name);

// Writes result.json, graph.dot, graph.svg (when GraphViz's `dot` is available; otherwise a
// warning is returned) and one CSV per feasible arc into `out_dir` (created if missing). Files
// are written into a fresh staging folder inside out_dir and moved into place only when all of
// them are complete, result.json last; a failure leaves out_dir as it was. Returns warnings.
// Throws Error(kIoError).
std::vector<std::string> WriteResultDirectory(const std::filesystem::path& out_dir,
                                              const graph::ContactStateGraph& graph,
                                              const VerifyResult& result);

// A human-readable summary (counts, reasons histogram, start, reachable subgraph, time).
std::string Summary(const VerifyResult& result);

}  // namespace cfverify::verify
