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

// What makes an arc feasible (docs/verification.md, "Arc check").
enum class ArcCheck : std::uint8_t {
  // The held A performs the relaxation (phases 1 and 2) from some configuration of CF_i to some
  // feasible CF_j-compliant configuration; several start and target configurations are tried.
  kRelaxation,
  // The paper's: the three phases from CF_i's chosen configuration to CF_j's.
  kStrict,
};
std::string_view ArcCheckName(ArcCheck check);  // "relaxation", "strict"
// Throws Error(kInvalidArgument) for anything but "relaxation" or "strict".
ArcCheck ParseArcCheck(std::string_view name);

struct NodeResult;
struct ArcResult;

// What a verification computes: every field but `threads` may change the result, and the
// checkpoint's fingerprint (InputFingerprint) binds them all, by a structured binding that stops
// compiling when a field is added and not fingerprinted.
struct VerifyRequest {
  Mode mode = Mode::kTraversal;
  ArcCheck arc_check = ArcCheck::kRelaxation;
  // Start node id. Default: the node with no contact if the graph has one and it is feasible,
  // else the lowest-id feasible node.
  std::optional<int> start;
  // Sampling motions tried per node: to find a usable configuration when the node's own has
  // none, and (relaxation arc check) to spread further configurations over the CF (0: none).
  int samples = 20;
  // Relaxation arc check: the configurations a feasible state keeps from its node check (its
  // own or first usable sample included; for the free state the lifted ones count too).
  int configurations = 4;
  // Relaxation arc check: (start, target) configuration pairs tried per arc, nearest first,
  // and the step budget of each attempt's phase 1.
  int arc_attempts = 6;
  int arc_max_steps = 20000;
  // The free state's lifted configurations hold A's lowest point this far above B's highest
  // one, along the base frame's z axis (m; 0: a quarter of A's bounding-box diagonal).
  double free_clearance = 0.0;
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
  int sample_max_steps = 20000;  // step budget of one sampling motion (a usable configuration)
  int spread_max_steps = 5000;   // step budget of one sampling motion (a further configuration)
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

// Where a configuration of a state comes from.
enum class ConfigOrigin : std::uint8_t {
  kOwn,     // the graph's configuration of the node
  kSample,  // a sampled CF-compliant configuration (StateConfiguration::sample)
  kLifted,  // the free state: A lifted above B (StateConfiguration::source: whose orientation)
  kArc,     // where the witness of an arc into the state ends
};
std::string_view ConfigOriginName(ConfigOrigin origin);  // "own", "sample", "lifted", "arc"

// A further feasible configuration of a state (node check), beyond its chosen one.
struct StateConfiguration {
  ConfigOrigin origin = ConfigOrigin::kSample;
  int sample = 0;   // kSample: the sample's number
  int source = -1;  // kLifted: the node whose graph orientation A keeps (-1: none)
  Pose X_BA = Pose::Identity();
  std::vector<Eigen::VectorXd> candidates;  // every usable joint vector, in IK order
  Eigen::VectorXd q;                        // the chosen one (nearest the reference)
};

struct NodeResult {
  int id = -1;
  contact::ContactFormation cf;
  bool feasible = false;
  NodeReason reason = NodeReason::kNone;  // of the node's own configuration when infeasible
  std::string message;                    // what was tried and what failed, with names
  Eigen::VectorXd q;                      // the chosen joint vector (feasible nodes)
  Pose X_BA = Pose::Identity();           // the configuration used (the node's own or a sample)
  int sample = 0;                         // 0: the node's own configuration; k: the k-th sample
  // >= 0: the configuration used is the free state's lifted one in that node's orientation
  // (its own had no usable joint vector).
  int lifted_source = -1;
  int samples_tried = 0;  // sampling motions run
  // The node's CF holds at its own configuration only with its contacts open: closing their
  // gaps (contact::CloseContacts) gives closed_cf, penetrating B when closed_penetrating
  // (docs/verification.md, "States that hold only within the tolerance"). The verdict is the
  // node check's as always; this says what it rests on.
  bool tolerance_only = false;
  contact::ContactFormation closed_cf;
  bool closed_penetrating = false;
  int ik_solutions = 0;  // IK solutions of the configuration used (or the own)
  // Every usable joint vector of the configuration used, in IK order (the chosen one among
  // them). Not written to result.json.
  std::vector<Eigen::VectorXd> candidates;
  // Relaxation arc check: further feasible configurations (configuration k >= 1 of the state
  // is further[k - 1]; configuration 0 is the chosen one above). For the free state the lifted
  // ones come first.
  std::vector<StateConfiguration> further;
  double seconds = 0.0;  // wall time of the check (not in result.json)
};

// The node check's configurations of a feasible node: 0 (X_BA, q) and further[k - 1].
int NumConfigurations(const NodeResult& node);
const Pose& ConfigurationPose(const NodeResult& node, int k);
const Eigen::VectorXd& ConfigurationQ(const NodeResult& node, int k);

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
  // Feasible: the witness's phase 2 ran with unintended springs, its second try (the paper's
  // instantaneous relaxation alone stopped in an unwanted contact; docs/control.md).
  bool phase2_unintended_springs = false;
  // The configurations of the feasible attempt (or of the first one): where it starts in the
  // from-state, the to-state's configuration whose ECs guided phase 1 (node check indices).
  int start_configuration = 0;
  int target_configuration = 0;
  int attempts = 0;  // motions run
  // Feasible arcs: the configuration of the to-state its witness ends at, as the reachability
  // search numbers them (ConfigRef; strict: 0). Set by Verify, -1 otherwise.
  int end_configuration = -1;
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

// The arc check between two feasible nodes (request.arc_check). Strict: the held relaxation
// from `from`'s chosen joint vector to `to`'s, with a generator seeded by
// MixSeed(seed, from id, to id). Relaxation: phases 1 and 2 from a configuration of `from`
// toward the ECs of a configuration of `to`, for up to request.arc_attempts (start, target)
// pairs nearest first (attempt t > 0 seeded by MixSeed(MixSeed(seed, from, to), t)); the first
// that succeeds is the witness. `ws` must be a workspace of problem.held.
ArcResult CheckArc(const Problem& problem, control::ControllerWorkspace& ws, const NodeResult& from,
                   const NodeResult& to, const VerifyRequest& request);

// ---- Chained reachability (docs/verification.md, "Reachability") ----

// A configuration of a state as the reachability search numbers them: the node check's
// (0 .. NumConfigurations - 1), then one per feasible arc into the state (its witness's end), in
// graph order.
struct ConfigRef {
  int node = -1;    // node index (graph order)
  int config = -1;  // configuration index within the node
  friend auto operator<=>(const ConfigRef&, const ConfigRef&) = default;
};

// A CF-compliant motion inside one state that joins a configuration to a reached one. Its
// trajectory runs from `from` (reached) to `to`; the free state's are straight Cartesian paths
// through lifted waypoints, the others compliant motions of the controller; on a redundant arm
// either may begin with a self-motion (control/self_motion.h) at `from`'s pose.
struct JoinMotion {
  int node = -1;  // node index
  int from = -1, to = -1;
  int steps = 0;              // every step, the self-motion's included
  int self_motion_steps = 0;  // the self-motion's (0: none)
  std::vector<control::TrajectoryPoint> trajectory;
};

// How a configuration was reached: the start, a join inside its state, or an arc's witness
// (forward: from its from-state's configuration to its end; reversed: from its end back to its
// start, the relaxation run backwards).
struct ReachedConfig {
  enum class Via : std::uint8_t { kStart, kJoin, kArcForward, kArcReversed };
  ConfigRef config;
  Via via = Via::kStart;
  int index = -1;   // kJoin: into VerifyResult::joins; kArc*: the arc index
  int parent = -1;  // the reached configuration it continues (index into VerifyResult::reached)
};

// ---- The whole verification ----

struct VerifyResult {
  Mode mode = Mode::kTraversal;
  ArcCheck arc_check = ArcCheck::kRelaxation;
  std::uint64_t seed = 1;
  int samples = 0;
  std::vector<std::string> joint_names;
  Pose X_WB = Pose::Identity();   // B in the robot's base frame (configurations are X_BA)
  std::vector<NodeResult> nodes;  // in graph order
  std::vector<ArcResult> arcs;    // in graph order
  std::optional<int> start;
  std::vector<int> reachable_nodes;  // sorted ids, start included
  // Feasible arcs between reachable states whose witness starts at a reached configuration
  // (from, to), sorted.
  std::vector<std::pair<int, int>> reachable_arcs;
  // Every reached configuration in the order reached (the start configuration first), and the
  // join motions the chains use. The chain of a reachable state: follow `parent` from its first
  // reached configuration back to the start.
  std::vector<ReachedConfig> reached;
  std::vector<JoinMotion> joins;
  double seconds = 0.0;                          // wall time (not in result.json)
  double node_seconds = 0.0, arc_seconds = 0.0;  // wall time of the two stages
  int nodes_restored = 0, arcs_restored = 0;     // taken from VerifyOptions::restored_*
};

// Node checks, then the traversal or the parallel arc checks, then the reachable subgraph.
VerifyResult Verify(const Problem& problem, const VerifyOptions& options);

// One segment of the chain of motions that reaches a state.
struct ChainSegment {
  enum class Kind : std::uint8_t { kJoin, kArc };
  Kind kind = Kind::kArc;
  int index = -1;         // into VerifyResult::joins or ::arcs
  bool reversed = false;  // kArc: the witness run backwards (from its end to its start)
};
// The chain from the start configuration to the node's first reached configuration (node index;
// empty for the start node and for a node not reached).
std::vector<ChainSegment> ChainTo(const VerifyResult& result, int node_index);
// The recorded motion of one chain segment (a join's or an arc's witness), as recorded: a
// reversed segment runs it backwards.
const std::vector<control::TrajectoryPoint>& SegmentTrajectory(const VerifyResult& result,
                                                               const ChainSegment& segment);
// The joint motion of a chain: the segments' trajectories in order (reversed ones backwards),
// each segment's first state dropped where it repeats the previous one's last.
std::vector<control::TrajectoryPoint> ChainTrajectory(const VerifyResult& result,
                                                      const std::vector<ChainSegment>& chain);
// "start", "join", "arc", "arc_reversed".
std::string_view ViaName(ReachedConfig::Via via);

// A configuration of a state as the reachability search numbers them (ConfigRef::config): the
// node check's (0 .. NumConfigurations - 1), then the witness end of each feasible arc into the
// state, in graph order (relaxation arc check).
struct ListedConfiguration {
  ConfigOrigin origin = ConfigOrigin::kOwn;
  int sample = 0;   // kSample: the sample's number
  int source = -1;  // kLifted: the node whose orientation A keeps
  int arc = -1;     // kArc: the arc index
  Pose X_BA = Pose::Identity();
  Eigen::VectorXd q;
  bool reached = false;
};
// Every node's configurations (by node index), what result.json and the viewer list.
std::vector<std::vector<ListedConfiguration>> ListConfigurations(const VerifyResult& result);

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
// "joins/join_<node id>_<from configuration>_<to configuration>.csv".
std::string JoinCsvName(int node_id, int from, int to);

// The drawing like the paper's Fig. 2: feasible arcs solid, infeasible dashed, unchecked
// dotted gray, the reachable subgraph bold; infeasible nodes dashed with their reason.
std::string ResultToDot(const graph::ContactStateGraph& graph, const VerifyResult& result);

// The name of WriteResultDirectory's staging folders, ".tmp-<pid>-<number>", and whether a
// name is one (what a later run may remove once it holds the folder's lock).
std::string StagingFolderName(long pid, std::uint32_t number);
bool IsStagingFolderName(std::string_view name);
// Creates out_dir (if missing) and a fresh staging folder inside it (same file system, so that
// moving files into place is a rename); returns the staging folder. Throws Error(kIoError).
std::filesystem::path CreateStagingFolder(const std::filesystem::path& out_dir);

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
