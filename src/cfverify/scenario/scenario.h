#pragma once

// Scenario files (YAML; docs/scenario.md lists every key and default): the robot, the held part
// A and its grasp, the fixed part B and its placement, the obstacles, the contact state graph
// (a file, or how to generate it), the verification settings and controller overrides.
//
//   robot: {urdf: PATH, base_link: NAME, tip_link: NAME, package_path: [DIR]}
//   part_a: {mesh: PATH, scale: 1.0, grasp: POSE}     # or box: [sx, sy, sz]; grasp = X_tip_A
//   part_b: {mesh: PATH, scale: 1.0, pose: POSE}      # pose = X_base_B
//   obstacles: [{name: table, box: [2, 2, 0.05], pose: POSE}]
//   graph: {file: PATH}                 # or {generate: {seeds: [POSE], auto_seeds: N}}
//   verify: {start: ID, samples: N, seed: S, threads: T, mode: traversal, arc_check: relaxation,
//            configurations: N, arc_attempts: N, free_clearance: M}
//   plan: {home: [q1, ...], goal: ID or CF, max_acceleration: A or [A1, ...], ...}
//   controller: {contact_tolerance: 1e-5, ...}        # any ControllerParams field
//
// POSE is {position: [x, y, z], quaternion_wxyz: [w, x, y, z]}. Paths are relative to the
// scenario file's folder. Loading checks the document only (keys, types, values, that files
// exist); BuildScenarioModels reads the meshes and the URDF.

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cfverify/common/pose.h"
#include "cfverify/common/read_file.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/control/controller.h"
#include "cfverify/control/params.h"
#include "cfverify/robot/collision.h"
#include "cfverify/robot/robot_model.h"

namespace cfverify::scenario {

// A part or obstacle shape: a mesh file (with its scale) or a box (full side lengths, centred
// on its frame, as in URDF).
struct ShapeSpec {
  std::filesystem::path mesh;  // absolute (resolved against the scenario's folder); empty: box
  double scale = 1.0;
  std::optional<Eigen::Vector3d> box;
  std::string where;  // "FILE:LINE" of the shape's key, for messages
};

struct RobotSpec {
  std::filesystem::path urdf;                       // absolute
  std::string base_link;                            // empty: the URDF's root link
  std::string tip_link;                             // empty: the URDF's single leaf
  std::vector<std::filesystem::path> package_path;  // absolute
  std::string where;                                // "FILE:LINE" of robot.urdf, for messages
};

struct ObstacleSpec {
  std::string name;  // unique, not "A" or "B", not a link name (checked when the robot loads)
  ShapeSpec shape;
  Pose X_base_O = Pose::Identity();
  // It carries B (a table under the block): a placement study that moves B moves it too,
  // rigidly with B. Verification itself does not use it.
  bool moves_with_b = false;
  std::string where;  // "FILE:LINE" of its name, for messages
};

struct GenerateSpec {
  std::vector<Pose> seeds_X_BA;
  int auto_seeds = 0;
};

struct GraphSpec {
  std::optional<std::filesystem::path> file;  // absolute
  std::optional<GenerateSpec> generate;       // exactly one of file and generate is set
};

struct VerifySpec {
  std::optional<int> start;  // node id; default documented in docs/verification.md
  int samples = 20;          // sampling motions per node (docs/verification.md)
  std::uint64_t seed = 1;
  // "relaxation" (an arc is feasible when the held A performs the relaxation to some feasible
  // configuration of the less constrained state) or "strict" (the paper's three phases between
  // the two states' chosen configurations).
  std::string arc_check = "relaxation";
  int configurations = 4;       // configurations a state keeps from its node check
  int arc_attempts = 6;         // (start, target) configuration pairs tried per arc
  double free_clearance = 0.0;  // m; 0: a quarter of A's bounding-box diagonal
  int threads = 0;              // 0: every core
  // "traversal" (the paper's Feasibility-Check from the start node) or "parallel" (every arc
  // between feasible nodes, then the reachable subgraph).
  std::string mode = "traversal";
};

// What `cfverify plan` plans (docs/plan.md): from the robot's home posture to a goal state.
struct PlanSpec {
  std::optional<Eigen::VectorXd> home;  // joint vector (rad, m), in chain order
  // The goal state: a node id, or a CF (the node of the graph with that CF).
  std::optional<int> goal_id;
  std::optional<contact::ContactFormation> goal_cf;
  double velocity_scaling = 1.0;      // (0, 1], of the URDF's velocity limits
  double acceleration_scaling = 1.0;  // (0, 1], of max_acceleration
  // Joint acceleration limits (rad/s^2, m/s^2): one for every joint, or one per joint.
  // Required to plan: a URDF has none.
  std::vector<double> max_acceleration;
  // Velocity limits for joints whose URDF gives none (one, or one per joint; empty: none).
  std::vector<double> max_velocity;
  double compliant_speed = 0.01;  // m/s: no point of A moves faster within `clearance` of B
  double clearance = 0.01;        // m: free motion keeps every checked pair this far apart
  std::uint64_t seed = 1;         // the approach planner's generator
  int max_iterations = 20000;     // the approach planner's budget
  double resolution = 0.01;       // rad: joint-space spacing of the approach's checked states
  // "FILE:LINE" of the section and of the keys messages name (home, goal, max_acceleration).
  std::string where, home_where, goal_where;
};

struct Scenario {
  std::filesystem::path file;  // the scenario file itself (absolute)
  std::optional<RobotSpec> robot;
  ShapeSpec part_a;
  Pose X_tip_A = Pose::Identity();  // the grasp
  ShapeSpec part_b;
  Pose X_base_B = Pose::Identity();
  std::vector<ObstacleSpec> obstacles;
  GraphSpec graph;
  VerifySpec verify;
  std::optional<PlanSpec> plan;
  // Overrides; fields not given keep ControllerParams' defaults (0: scaled to the parts).
  // A scenario's motions take adaptive steps unless its `controller` section turns them off.
  control::ControllerParams controller = [] {
    control::ControllerParams p;
    p.adaptive_steps = true;
    return p;
  }();
  // For messages of BuildScenarioModels: "FILE:LINE" of the `controller` key ("FILE" when the
  // scenario has none), and of each field it sets, by field name.
  std::string controller_where;
  std::map<std::string, std::string> controller_keys;
};

// Reads and checks a scenario file. Throws Error(kFileNotFound) for a missing scenario or a
// missing file it names, Error(kParseError) for malformed YAML (with line and column), and
// Error(kInvalidScenario) for an unknown key, a value of the wrong type or out of its domain,
// or a missing required key, naming the file, line and key:
//   "scene.yaml:7: part_a.scale: expected a number > 0, got -1".
// Files larger than max_bytes are refused (Error(kLimitExceeded)).
Scenario LoadScenario(const std::filesystem::path& path,
                      std::uintmax_t max_bytes = kDefaultMaxScenarioBytes);
// Same from YAML text; `file` names it in messages and relative paths resolve against its
// folder (it need not exist).
Scenario ParseScenario(const std::string& yaml_text, const std::filesystem::path& file);

// The models a scenario describes, built once and shared (thread-safe, immutable).
struct ScenarioModels {
  std::shared_ptr<const contact::ContactGeometry> a, b;
  // Robot, environment (obstacles as robot::EnvironmentObject, B excluded) and the controller
  // models. `held` needs the robot; `free` has X_WB = identity (poses are X_BA).
  std::optional<robot::RobotModel> robot;
  std::vector<robot::EnvironmentObject> obstacles;
  std::shared_ptr<const control::ControllerModel> free;
  std::shared_ptr<const control::ControllerModel> held;  // W = the robot's base frame
};

// Loads the meshes (B-rep built and validated), the URDF (when the scenario has a robot and
// `with_robot`), and builds the controller models with the scenario's overrides. Errors of the
// mesh, URDF and parameter layers are prefixed with the scenario key they come from
// ("part_a.mesh: ...").
ScenarioModels BuildScenarioModels(const Scenario& scenario, bool with_robot = true);

}  // namespace cfverify::scenario
