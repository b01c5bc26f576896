#pragma once

// From the revised graph to an executable assembly plan (docs/plan.md): the cheapest chain of
// verified motions from the free state's start configuration to a configuration of the goal
// state, the approach from the robot's home posture (OMPL), the segments the controller runs
// (free motion, or compliant motion with the CF it keeps, its contacts and its constrained and
// free directions), and one time-parameterized joint trajectory.
//
// Assembly runs the verification's relaxations backwards: a relaxation witness from CF_i to
// CF_j, run from its end to its start, is a motion that makes CF_i's contacts from CF_j. That
// the robot's force controller can follow it is the assumption docs/plan.md states.
//
// Frames: W is the robot's base frame; contact points and normals are given in the tool frame
// T (the tip link's frame), wrenches [f; m about T's origin] and twists [v of T's origin; w],
// both expressed in T.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "cfverify/contact/contact_types.h"
#include "cfverify/graph/contact_state_graph.h"
#include "cfverify/plan/approach.h"
#include "cfverify/robot/collision.h"
#include "cfverify/scenario/scenario.h"
#include "cfverify/verify/verify.h"

namespace cfverify::plan {

struct PlanRequest {
  Eigen::VectorXd q_home;
  int goal = -1;  // the goal state's node id
  // Joint limits before scaling (rad/s, rad/s^2; m for prismatic joints), > 0.
  Eigen::VectorXd max_velocity;
  Eigen::VectorXd max_acceleration;
  double velocity_scaling = 1.0;      // (0, 1]
  double acceleration_scaling = 1.0;  // (0, 1]
  double compliant_speed = 0.01;      // m/s, > 0
  double clearance = 0.01;            // m, > 0
  std::uint64_t seed = 1;
  int max_iterations = 20000;
  double resolution = 0.01;  // rad
  // Where the home and the goal come from, for messages ("plan.home (scene.yaml:31)").
  std::string home_where = "home";
  std::string goal_where = "goal";
};

// The request a scenario's plan section describes (docs/plan.md): velocity limits from the URDF
// (plan.max_velocity for joints without one), the goal by id or by CF. Throws
// Error(kInvalidScenario) naming the key (spec's "FILE:LINE") for a missing home, goal or
// max_acceleration, a list whose length is neither 1 nor the number of joints, a joint without a
// velocity limit, a goal CF that no state of the graph has, or a goal id that names none.
PlanRequest MakePlanRequest(const scenario::PlanSpec& spec, const robot::RobotModel& robot,
                            const graph::ContactStateGraph& graph);

// The cost of a motion of the chain: its joint travel (the sum of the joint-space steps' norms,
// rad) plus kStepCost per controller step.
inline constexpr double kStepCost = 1e-3;

// A verified motion the chain uses, in the direction the plan runs it.
struct ChainMotion {
  verify::ChainSegment segment;  // a join, or an arc's witness (reversed or not)
  double travel = 0.0;           // rad
  int steps = 0;
  double cost = 0.0;  // travel + kStepCost * steps
};

// The cheapest chain from the start configuration to the goal state (Dijkstra over the
// configurations the verification reached, its joins and feasible arcs, each usable in both
// directions). It ends at the goal's configuration 0 when that is reachable, else at the goal
// configuration of least cost.
struct PlanChain {
  std::vector<ChainMotion> motions;
  verify::ConfigRef goal_config;
  double cost = 0.0;
};
// nullopt when no configuration of the goal state (node index) is connected to the start.
std::optional<PlanChain> FindCheapestChain(const verify::VerifyResult& result, int goal_index);

enum class SegmentKind : std::uint8_t {
  kFree,       // every checked pair at least the clearance apart: fast, position control
  kCompliant,  // within the clearance of B, or in contact: at the compliant speed
};
std::string_view SegmentKindName(SegmentKind kind);  // "free", "compliant"

// An elementary contact of a compliant segment's CF, in the tool frame.
struct ToolContact {
  contact::EcType type = contact::EcType::kVertexFace;
  contact::ElementRef a, b;
  Eigen::Vector3d p_T = Eigen::Vector3d::Zero();   // the contact point
  Eigen::Vector3d n_T = Eigen::Vector3d::UnitZ();  // unit normal from B into A
};

struct PlanSegment {
  SegmentKind kind = SegmentKind::kFree;
  // Where its motion comes from: "approach", "join", "arc" or "arc_reversed", and which.
  std::string source;
  int arc = -1;   // arc index (source arc, arc_reversed)
  int join = -1;  // join index (source join)
  int node = -1;  // the node index of the state the motion is in (join) or ends in (arc)
  // The CF the robot keeps from the segment's second row to its last (compliant; empty: none,
  // A within the clearance of B without touching it).
  contact::ContactFormation cf;
  // Compliant: CFs held for one controller step only on the way (a segment of their own would
  // stop the robot for one step), in order; rows in them are rows of this segment too.
  std::vector<contact::ContactFormation> transient;
  std::string why;                  // one line: why this kind
  int first_row = 0, last_row = 0;  // into Plan::rows (a segment's first row is the last of the
                                    // segment before it)
  double t_start = 0.0, t_end = 0.0;
  double travel = 0.0;  // joint travel, rad
  // Compliant: the contacts at its first and last rows, and at the last row the directions the
  // contacts constrain (unit wrenches [f; m], orthonormal) and leave free (unit twists [v; w],
  // orthonormal, the null space of the constraints), both in the tool frame.
  std::vector<ToolContact> contacts_start, contacts_end;
  std::vector<Eigen::Matrix<double, 6, 1>> constrained, free;
};

// One row of the timed trajectory.
struct PlanRow {
  double t = 0.0;
  Eigen::VectorXd q, qd, qdd;
  int segment = 0;  // the segment the robot runs from this row to the next
};

struct Plan {
  std::vector<std::string> joint_names;
  int goal = -1;  // node index
  verify::ConfigRef goal_config;
  int start = -1;           // the free state's node index
  std::vector<int> states;  // node indices passed, in order (the start first, the goal last)
  PlanChain chain;
  ApproachResult approach;  // its path (joint space, home to the start configuration)
  std::vector<PlanSegment> segments;
  std::vector<PlanRow> rows;
  double duration = 0.0;  // s
  // The limits used (scaled).
  Eigen::VectorXd max_velocity, max_acceleration;
  double compliant_speed = 0.0, clearance = 0.0;
  // Wall time of the three stages (not in plan.json).
  double search_seconds = 0.0, approach_seconds = 0.0, timing_seconds = 0.0;
};

// The collision scene of free motion: the robot, B (named "B") and the obstacles, and A held
// with the grasp of `held`, checked against the links, B and the obstacles.
robot::CollisionScene MakePlanningScene(const control::ControllerModel& held,
                                        const std::vector<robot::EnvironmentObject>& obstacles);

// Plans from request.q_home to the goal state. `problem` and `result` are a verification's
// (relaxation or strict); `scene` is MakePlanningScene's. Throws Error(kNoPlan) when the goal is
// infeasible or not connected to the start (naming the goal, the reachable states nearest to it
// and why the arcs toward it failed), when the home is invalid (out of the limits, in collision,
// nearer than the clearance), or when no approach is found; Error(kInvalidArgument) for a
// request that does not fit the robot (sizes, limits not > 0, a goal id that names no node).
Plan MakePlan(const verify::Problem& problem, const verify::VerifyResult& result,
              const robot::CollisionScene& scene, const PlanRequest& request);

// ---- Output (docs/plan.md) ----

// plan.json: {"format": "cfverify.plan/1", joints, home, goal, states, cost, approach, limits,
// segments, duration, rows}. Deterministic: no wall times.
nlohmann::json PlanToJson(const Plan& plan, const verify::VerifyResult& result);
// trajectory.csv: `time,segment,q_<joint>...,qd_<joint>...,qdd_<joint>...`, one row per PlanRow.
std::string PlanTrajectoryCsv(const Plan& plan);
// joint_trajectory.yaml: ROS 2 trajectory_msgs/JointTrajectory (header, joint_names, points
// with positions, velocities, accelerations, effort, time_from_start {sec, nanosec}).
std::string PlanJointTrajectoryYaml(const Plan& plan);

// Writes plan.json, trajectory.csv, joint_trajectory.yaml and `extra_files` (name, content) into
// out_dir, atomically (a staging folder moved into place; a failure leaves out_dir as it was).
// Throws Error(kIoError).
void WritePlanDirectory(const std::filesystem::path& out_dir, const Plan& plan,
                        const verify::VerifyResult& result,
                        const std::vector<std::pair<std::string, std::string>>& extra_files = {});

// A human-readable summary: states passed, segments, duration, approach.
std::string PlanSummary(const Plan& plan, const verify::VerifyResult& result);

}  // namespace cfverify::plan
