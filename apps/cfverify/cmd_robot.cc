// `cfverify fk`, `cfverify ik` and `cfverify robot`: the robot layer on the command line
// (docs/robot.md). Output contracts (docs/design.md section 5):
//   fk --json  -> {"pose": POSE}
//   ik --json  -> {"solutions": [[q1..qn], ...]}   (every one within the URDF limits)

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/common/parse.h"
#include "cfverify/common/pose.h"
#include "cfverify/robot/ik.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/robot/robot_model.h"
#include "cli.h"

namespace cfverify::cli {

void RegisterRobotCommands(CLI::App& app, CliContext& ctx);

namespace {

using robot::RobotModel;

// Options every robot command shares.
struct RobotArgs {
  std::string urdf;
  std::string base;
  std::string tip;
  std::vector<std::string> package_paths;
};

void AddRobotOptions(CLI::App& command, RobotArgs& args, bool with_chain) {
  command.add_option("--urdf", args.urdf, "URDF file of the robot")->required();
  if (with_chain) {
    command.add_option("--base", args.base, "Base link of the chain (default: the URDF's root)");
    command.add_option("--tip", args.tip,
                       "Tip link of the chain (default: the single leaf reached through a "
                       "movable joint)");
  }
  command.add_option("--package-path", args.package_paths,
                     "Folder searched for package://NAME/... (repeatable; the URDF's own folder "
                     "is always searched)");
}

RobotModel LoadRobot(const RobotArgs& args, bool load_collision) {
  robot::RobotLoadOptions options;
  options.base_link = args.base;
  options.tip_link = args.tip;
  options.load_collision = load_collision;
  for (const std::string& p : args.package_paths) options.package_paths.emplace_back(p);
  return RobotModel::FromUrdfFile(args.urdf, options);
}

// "q1 q2 ... qn" (spaces or commas) into numbers; the count and finiteness are checked by the
// model against its joints.
Eigen::VectorXd ParseJointValues(const std::string& text, const std::string& where) {
  const std::vector<double> values = ParseNumbers(text, where);
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

nlohmann::json VectorJson(const Eigen::VectorXd& q) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index i = 0; i < q.size(); ++i) out.push_back(q[i]);
  return out;
}

// JSON has no infinity: unbounded limits (continuous joints) become null.
nlohmann::json LimitJson(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

std::string FormatValues(const Eigen::VectorXd& q) {
  std::ostringstream out;
  out.precision(17);
  for (Eigen::Index i = 0; i < q.size(); ++i) out << (i ? " " : "") << q[i];
  return out.str();
}

// --- fk ---------------------------------------------------------------------------------------

struct FkArgs {
  RobotArgs robot;
  std::string q;
};

void RunFk(const FkArgs& args, CliContext& ctx) {
  const RobotModel model = LoadRobot(args.robot, /*load_collision=*/false);
  const Eigen::VectorXd q = ParseJointValues(args.q, "--q");
  model.CheckJointVector(q, "--q");
  robot::RobotWorkspace ws(model);
  const Pose X_base_tip = robot::ForwardKinematics(model, ws, q);
  if (ctx.json) {
    PrintJson({{"pose", PoseToJson(X_base_tip)}});
    return;
  }
  std::cout << "X_" << model.base_link() << "_" << model.tip_link()
            << " (x y z qw qx qy qz): " << FormatPose(X_base_tip) << "\n";
  if (!model.IsWithinLimits(q)) std::cout << "note: q is outside the joint limits\n";
}

// --- ik ---------------------------------------------------------------------------------------

struct IkArgs {
  RobotArgs robot;
  std::string pose;
  bool all = false;
};

void RunIk(const IkArgs& args, CliContext& ctx) {
  const RobotModel model = LoadRobot(args.robot, /*load_collision=*/false);
  const Pose X_goal = ParsePose(args.pose, "--pose");
  robot::RobotWorkspace ws(model);
  std::mt19937_64 rng(0);  // fixed: the numerical fallback's answer is reproducible
  const robot::IkResult result = robot::SolveIk(model, ws, X_goal, rng);
  std::vector<Eigen::VectorXd> solutions = result.solutions;
  if (!args.all && !solutions.empty()) {
    // Without --all: the one solution nearest the zero configuration.
    const int best = robot::NearestSolution(solutions, Eigen::VectorXd::Zero(model.num_joints()));
    solutions = {solutions[best]};
  }
  if (ctx.json) {
    nlohmann::json list = nlohmann::json::array();
    for (const Eigen::VectorXd& s : solutions) list.push_back(VectorJson(s));
    // "complete" and "method" were added beside "solutions"; readers of the old form are
    // unaffected.
    nlohmann::json doc = {{"solutions", list},
                          {"method", robot::IkMethodName(result.method)},
                          {"complete", result.complete && args.all}};
    if (result.method == robot::IkMethod::kSampledRedundancy) {
      doc["sampled_joint"] = model.joints()[result.sampled_joint].name;
      doc["redundancy_samples"] = result.redundancy_samples;
    }
    PrintJson(doc);
    return;
  }
  const char* method = result.method == robot::IkMethod::kClosedForm          ? "closed form"
                       : result.method == robot::IkMethod::kSampledRedundancy ? "sampled redundancy"
                                                                              : "numerical";
  std::cout << "# " << result.solutions.size() << " solution(s) within limits (" << method << ", "
            << robot::IkStatusName(result.status) << ")";
  if (result.method == robot::IkMethod::kSampledRedundancy) {
    std::cout << "; a sampled set, not every solution: points along the self-motion curves "
                 "found with joint "
              << result.sampled_joint + 1 << " (" << model.joints()[result.sampled_joint].name
              << ") fixed at " << result.redundancy_samples << " values";
  } else if (!result.complete) {
    std::cout << "; the solutions found, not necessarily all";
  }
  if (!args.all && result.solutions.size() > 1) std::cout << "; showing the nearest to q = 0";
  std::cout << "\n";
  for (const Eigen::VectorXd& s : solutions) std::cout << FormatValues(s) << "\n";
}

// --- robot ------------------------------------------------------------------------------------

void RunRobot(const RobotArgs& args, CliContext& ctx) {
  const RobotModel model = LoadRobot(args, /*load_collision=*/true);
  nlohmann::json joints = nlohmann::json::array();
  for (const robot::JointInfo& j : model.joints()) {
    joints.push_back({{"name", j.name},
                      {"type", robot::JointTypeName(j.type)},
                      {"lower", LimitJson(j.lower)},
                      {"upper", LimitJson(j.upper)},
                      {"axis", {j.axis_J.x(), j.axis_J.y(), j.axis_J.z()}},
                      {"parent", j.parent_link},
                      {"child", j.child_link}});
  }
  nlohmann::json links = nlohmann::json::array();
  for (size_t i = 0; i < model.links().size(); ++i) {
    const robot::LinkInfo& l = model.links()[i];
    nlohmann::json shapes = nlohmann::json::array();
    for (const robot::CollisionShapeInfo& s : model.collision_shapes()) {
      if (s.link != static_cast<int>(i)) continue;
      static const char* kKinds[] = {"mesh", "box", "cylinder", "sphere"};
      nlohmann::json shape = {{"kind", kKinds[static_cast<int>(s.kind)]},
                              {"source", s.source},
                              {"origin", PoseToJson(s.X_link_shape)}};
      if (s.kind == robot::ShapeKind::kMesh) shape["triangles"] = s.num_triangles;
      shapes.push_back(shape);
    }
    links.push_back(
        {{"name", l.name}, {"body", l.body}, {"on_chain", l.on_chain}, {"collision", shapes}});
  }
  nlohmann::json ik = {{"kind", robot::IkKindName(model.ik_kind())}, {"reason", model.ik_reason()}};
  if (model.ik_kind() == robot::IkKind::kRedundant) {
    ik["complete"] = false;
    ik["sampled_joint"] = model.joints()[model.redundant_info().default_sampled_joint].name;
    ik["redundancy_samples"] = robot::IkOptions{}.redundancy_samples;
  }
  if (model.ik_kind() == robot::IkKind::kClosedForm) {
    const robot::ClosedFormIkInfo& info = model.closed_form_info();
    ik["family"] = robot::ClosedFormFamilyName(info.family);
    ik["complete"] = true;
    ik["wrist_offset"] = info.wrist_offset;
    const Eigen::Vector3d& w = info.wrist_centre_base;
    ik["wrist_centre_at_zero"] = {w.x(), w.y(), w.z()};
    ik["shoulder_axes_perpendicular"] = info.shoulder_axes_perpendicular;
    ik["shoulder_offset"] = info.shoulder_offset;
    ik["upper_arm"] = info.upper_arm;
    ik["forearm"] = info.forearm;
    ik["elbow_offset"] = info.elbow_offset;
    ik["lateral_offset"] = info.lateral_offset;
    ik["max_branches"] = 8;
  }
  const nlohmann::json doc = {{"name", model.name()},
                              {"source", model.source()},
                              {"base", model.base_link()},
                              {"tip", model.tip_link()},
                              {"num_joints", model.num_joints()},
                              {"joints", joints},
                              {"links", links},
                              {"ik", ik}};
  if (ctx.json) {
    PrintJson(doc);
    return;
  }
  std::cout << "robot " << model.name() << " (" << model.source() << ")\n"
            << "chain " << model.base_link() << " -> " << model.tip_link() << ", "
            << model.num_joints() << " joints\n";
  for (const robot::JointInfo& j : model.joints()) {
    std::cout << "  joint " << j.name << " " << robot::JointTypeName(j.type) << " [" << j.lower
              << ", " << j.upper << "] axis " << FormatVector(j.axis_J) << "  " << j.parent_link
              << " -> " << j.child_link << "\n";
  }
  for (size_t i = 0; i < model.links().size(); ++i) {
    const robot::LinkInfo& l = model.links()[i];
    std::cout << "  link " << l.name << " body " << l.body << (l.on_chain ? "" : " (fixed to it)")
              << ", " << l.num_collision_shapes << " collision shape(s)\n";
  }
  std::cout << "ik: " << model.ik_reason() << "\n";
  if (model.ik_kind() == robot::IkKind::kClosedForm) {
    const robot::ClosedFormIkInfo& info = model.closed_form_info();
    std::cout << "  "
              << (info.family == robot::ClosedFormFamily::kSphericalWrist ? "wrist centre"
                                                                          : "axes 5 and 6 meet")
              << " at q = 0: " << FormatVector(info.wrist_centre_base) << "\n  shoulder offset "
              << info.shoulder_offset << ", upper arm " << info.upper_arm << ", forearm "
              << info.forearm << ", elbow offset " << info.elbow_offset << ", lateral offset "
              << info.lateral_offset;
    if (info.family == robot::ClosedFormFamily::kParallelMiddleAxes) {
      std::cout << ", wrist offset " << info.wrist_offset;
    }
    std::cout << " (m); up to 8 branches\n";
  }
  if (model.ik_kind() == robot::IkKind::kRedundant) {
    const robot::IkOptions defaults;
    std::cout << "  sampled set, not complete: self-motion curves found from "
              << defaults.redundancy_samples << " values of "
              << model.joints()[model.redundant_info().default_sampled_joint].name
              << ", points at most " << defaults.redundancy_max_gap << " rad apart\n";
  }
}

}  // namespace

void RegisterRobotCommands(CLI::App& app, CliContext& ctx) {
  auto fk_args = std::make_shared<FkArgs>();
  CLI::App* fk = app.add_subcommand("fk", "Forward kinematics: the tip pose in the base frame");
  AddRobotOptions(*fk, fk_args->robot, /*with_chain=*/true);
  fk->add_option("--q", fk_args->q, "Joint values \"q1 ... qn\" (rad, m)")->required();
  AddJsonFlag(*fk, ctx);
  fk->callback([fk_args, &ctx] { RunFk(*fk_args, ctx); });

  auto ik_args = std::make_shared<IkArgs>();
  CLI::App* ik = app.add_subcommand(
      "ik", "Inverse kinematics: joint vectors within the limits that put the tip at a pose");
  AddRobotOptions(*ik, ik_args->robot, /*with_chain=*/true);
  ik->add_option("--pose", ik_args->pose, "Tip pose \"x y z qw qx qy qz\" in the base frame")
      ->required();
  ik->add_flag("--all", ik_args->all,
               "Every solution (default: the one nearest the zero configuration)");
  AddJsonFlag(*ik, ctx);
  ik->callback([ik_args, &ctx] { RunIk(*ik_args, ctx); });

  auto robot_args = std::make_shared<RobotArgs>();
  CLI::App* robot_command = app.add_subcommand(
      "robot", "Describe a URDF robot: joints, limits, links, collision shapes, which IK applies");
  AddRobotOptions(*robot_command, *robot_args, /*with_chain=*/true);
  AddJsonFlag(*robot_command, ctx);
  robot_command->callback([robot_args, &ctx] { RunRobot(*robot_args, ctx); });
}

}  // namespace cfverify::cli
