// The Python module cfverify._cfverify (docs/python.md): scenarios, their robot, contacts,
// generation, verification and plans, with results as Python objects (the documents the command
// line writes, as dicts) and NumPy arrays (poses, joint vectors, trajectories). Long calls
// release the GIL. cfverify::Error becomes cfverify.Error with the project's error code.
#include <algorithm>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/contact/contact_json.h"
#include "cfverify/geometry/polyhedron_json.h"
#include "cfverify/graph/contact_state_graph.h"
#include "cfverify/graph/generation.h"
#include "cfverify/plan/plan.h"
#include "cfverify/robot/ik.h"
#include "cfverify/robot/kinematics.h"
#include "cfverify/robot/robot_model.h"
#include "cfverify/scenario/scenario.h"
#include "cfverify/verify/scenario_problem.h"
#include "cfverify/verify/verify.h"

namespace py = pybind11;

namespace cfverify::python {
namespace {

using Matrix4 = Eigen::Matrix4d;
using Eigen::VectorXd;

// ---- Conversions ----

py::object ToPython(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
      return py::float_(j.get<double>());
    case nlohmann::json::value_t::string:
      return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list list;
      for (const auto& v : j) list.append(ToPython(v));
      return list;
    }
    case nlohmann::json::value_t::object: {
      py::dict dict;
      for (const auto& [k, v] : j.items()) dict[py::str(k)] = ToPython(v);
      return dict;
    }
    default:
      return py::none();
  }
}

// A 4 x 4 homogeneous matrix as a rigid transform; `what` names it in the error.
Pose ToPose(const Matrix4& X, const char* what) {
  if (!X.allFinite()) {
    throw Error(ErrorCode::kInvalidArgument, StrCat(what, ": expected finite values"));
  }
  const Eigen::Matrix3d R = X.topLeftCorner<3, 3>();
  const double orthogonality = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (orthogonality > 1e-6 || R.determinant() < 0.0 ||
      (X.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-12) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat(what,
                       ": expected a rigid transform (a rotation, a translation and the "
                       "row [0 0 0 1]); |R^T R - I| = ",
                       orthogonality, ", det R = ", R.determinant()));
  }
  Pose P = Pose::Identity();
  P.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  P.translation() = X.topRightCorner<3, 1>();
  return P;
}

Matrix4 ToMatrix(const Pose& X) { return X.matrix(); }

// Rows of joint vectors as an (N, n) array.
Eigen::MatrixXd Rows(const std::vector<VectorXd>& rows, int n) {
  Eigen::MatrixXd M(static_cast<Eigen::Index>(rows.size()), n);
  for (size_t i = 0; i < rows.size(); ++i) M.row(static_cast<Eigen::Index>(i)) = rows[i];
  return M;
}

// ---- Robot ----

// The immutable model and one workspace for it: the calls below hold the GIL, so one Python
// object's calls never overlap, and the workspace (KDL solvers, buffers) is built once, not per
// call.
struct Robot {
  explicit Robot(robot::RobotModel m)
      : model(std::make_shared<const robot::RobotModel>(std::move(m))),
        ws(std::make_shared<robot::RobotWorkspace>(*model)) {}

  std::shared_ptr<const robot::RobotModel> model;
  std::shared_ptr<robot::RobotWorkspace> ws;

  static Robot Load(const std::filesystem::path& urdf, const std::string& base,
                    const std::string& tip, const std::vector<std::filesystem::path>& packages) {
    robot::RobotLoadOptions o;
    o.base_link = base;
    o.tip_link = tip;
    o.package_paths = packages;
    return Robot(robot::RobotModel::FromUrdfFile(urdf, o));
  }
  std::vector<std::string> JointNames() const {
    std::vector<std::string> names;
    for (const auto& j : model->joints()) names.push_back(j.name);
    return names;
  }
  Matrix4 Fk(const VectorXd& q) const { return ToMatrix(robot::ForwardKinematics(*model, *ws, q)); }
  Eigen::MatrixXd Jacobian(const VectorXd& q) const {
    robot::Jacobian6Xd J;
    robot::ComputeJacobian(*model, *ws, q, Pose::Identity(), &J);
    return J;
  }
  py::tuple Ik(const Matrix4& X, bool all, std::uint64_t seed) const {
    std::mt19937_64 rng(seed);
    robot::IkResult r = robot::SolveIk(*model, *ws, ToPose(X, "pose"), rng);
    if (!all && !r.solutions.empty()) {
      const int k = robot::NearestSolution(r.solutions, VectorXd::Zero(model->num_joints()));
      r.solutions = {r.solutions[k]};
    }
    return py::make_tuple(Rows(r.solutions, model->num_joints()),
                          std::string(robot::IkStatusName(r.status)));
  }
};

// ---- Graph, verification, plan ----

struct Models {
  scenario::Scenario scenario;  // as the models were built from it
  scenario::ScenarioModels models;
};

struct Graph {
  graph::ContactStateGraph graph;

  py::list Nodes() const {
    py::list out;
    for (const auto& n : graph.nodes) {
      py::dict d;
      d["id"] = n.id;
      d["cf"] = n.cf.ToString();
      d["X_BA"] = ToMatrix(n.X_BA);
      out.append(d);
    }
    return out;
  }
  Eigen::Matrix<int, Eigen::Dynamic, 2> Arcs() const {
    Eigen::Matrix<int, Eigen::Dynamic, 2> a(static_cast<Eigen::Index>(graph.arcs.size()), 2);
    for (size_t i = 0; i < graph.arcs.size(); ++i) {
      a(static_cast<Eigen::Index>(i), 0) = graph.arcs[i].from;
      a(static_cast<Eigen::Index>(i), 1) = graph.arcs[i].to;
    }
    return a;
  }
};

struct Result {
  std::shared_ptr<const Models> models;
  std::shared_ptr<const Graph> graph;
  verify::VerifyResult result;
  std::shared_ptr<const nlohmann::json> json;  // result.json's document, made once

  const nlohmann::json& Json() {
    if (!json) json = std::make_shared<const nlohmann::json>(verify::ResultToJson(result));
    return *json;
  }

  verify::Problem Problem() const {
    return {models->models.held.get(), models->models.free.get(), &graph->graph};
  }
  // The joint motion of the chain that reaches node `id` from the start, (N, n), or None.
  py::object Chain(int id) const {
    const int index = graph->graph.IndexOfId(id);
    if (index < 0) {
      throw Error(ErrorCode::kInvalidArgument, StrCat("chain: no node with id ", id));
    }
    const bool reachable =
        std::binary_search(result.reachable_nodes.begin(), result.reachable_nodes.end(), id);
    if (!reachable) return py::none();
    std::vector<VectorXd> q;
    for (const auto& p : verify::ChainTrajectory(result, verify::ChainTo(result, index))) {
      q.push_back(p.q);
    }
    return py::cast(Rows(q, static_cast<int>(result.joint_names.size())));
  }
};

struct PlanResult {
  plan::Plan plan;
  nlohmann::json json;

  Eigen::VectorXd Times() const {
    VectorXd t(static_cast<Eigen::Index>(plan.rows.size()));
    for (size_t i = 0; i < plan.rows.size(); ++i) t[static_cast<Eigen::Index>(i)] = plan.rows[i].t;
    return t;
  }
  Eigen::MatrixXd Column(VectorXd plan::PlanRow::*field) const {
    std::vector<VectorXd> rows;
    for (const auto& r : plan.rows) rows.push_back(r.*field);
    return Rows(rows, static_cast<int>(plan.joint_names.size()));
  }
};

// ---- Scenario ----

class Scenario {
 public:
  explicit Scenario(scenario::Scenario s) : spec_(std::move(s)) {}

  static Scenario Load(const std::filesystem::path& path) {
    return Scenario(scenario::LoadScenario(path));
  }
  static Scenario FromYaml(const std::string& text, const std::filesystem::path& file) {
    return Scenario(scenario::ParseScenario(text, file));
  }

  const std::filesystem::path& File() const { return spec_.file; }
  bool HasPlan() const { return spec_.plan.has_value(); }
  Matrix4 PartBPose() const { return ToMatrix(spec_.X_base_B); }
  void SetPartBPose(const Matrix4& X) {
    Change([&] { spec_.X_base_B = ToPose(X, "part_b_pose"); });
  }
  Matrix4 Grasp() const { return ToMatrix(spec_.X_tip_A); }
  void SetGrasp(const Matrix4& X) {
    Change([&] { spec_.X_tip_A = ToPose(X, "grasp"); });
  }
  std::vector<std::string> ObstacleNames() const {
    std::vector<std::string> names;
    for (const auto& o : spec_.obstacles) names.push_back(o.name);
    return names;
  }
  Matrix4 ObstaclePose(const std::string& name) const {
    return ToMatrix(spec_.obstacles[ObstacleIndex(name)].X_base_O);
  }
  void SetObstaclePose(const std::string& name, const Matrix4& X) {
    const Pose P = ToPose(X, "obstacle pose");
    const size_t i = ObstacleIndex(name);
    Change([&] { spec_.obstacles[i].X_base_O = P; });
  }
  bool ObstacleMovesWithB(const std::string& name) const {
    return spec_.obstacles[ObstacleIndex(name)].moves_with_b;
  }
  // B at X_base_B, and every obstacle that carries it (moves_with_b) moved rigidly with it.
  void PlaceB(const Matrix4& X) {
    const Pose X_new = ToPose(X, "X_base_B");
    Change([&] {
      const Pose move = X_new * spec_.X_base_B.inverse();
      for (auto& o : spec_.obstacles) {
        if (o.moves_with_b) o.X_base_O = move * o.X_base_O;
      }
      spec_.X_base_B = X_new;
    });
  }
  void RemoveObstacle(const std::string& name) {
    const size_t i = ObstacleIndex(name);
    Change(
        [&] { spec_.obstacles.erase(spec_.obstacles.begin() + static_cast<std::ptrdiff_t>(i)); });
  }

  Robot GetRobot() {
    const auto m = Built();
    if (!m->models.robot) {
      throw Error(ErrorCode::kInvalidScenario,
                  StrCat(spec_.file.string(), ": the scenario has no 'robot' section"));
    }
    return Robot(*m->models.robot);
  }

  // The B-rep of part "a" or "b" as `cfverify mesh --json` prints it.
  py::object Brep(const std::string& part) {
    if (part != "a" && part != "b") {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat("brep: expected the part \"a\" or \"b\", got \"", part, "\""));
    }
    const auto m = Built();
    return ToPython(geometry::PolyhedronToJson((part == "a" ? m->models.a : m->models.b)->poly()));
  }

  py::object Contacts(const Matrix4& X_BA, std::optional<double> tolerance) {
    const auto m = Built();
    const double tol = tolerance ? *tolerance : m->models.free->params().contact_tolerance;
    const contact::ContactResult r = contact::DetectContacts(
        *m->models.a, *m->models.b, ToPose(X_BA, "X_BA"), Pose::Identity(), {tol, true});
    return ToPython(contact::ContactResultToJson(r));
  }

  // The scenario's graph: its file, or generated from its seeds.
  // A graph file is validated against the parts, as `cfverify verify` does.
  Graph GetGraph(int threads, std::optional<std::uint64_t> seed) {
    if (!spec_.graph.file) return Generate(threads, seed, std::nullopt);
    const auto m = Built();
    Graph g{graph::LoadGraphFile(*spec_.graph.file)};
    graph::GraphValidationOptions options;
    options.tolerance = m->models.free->params().contact_tolerance;
    graph::ValidateGraph(g.graph, *m->models.a, *m->models.b, options);
    return g;
  }

  Graph Generate(int threads, std::optional<std::uint64_t> seed, std::optional<int> auto_seeds) {
    const auto m = Built();
    scenario::Scenario s = m->scenario;
    if (!s.graph.generate) s.graph.generate.emplace();
    if (auto_seeds) s.graph.generate->auto_seeds = *auto_seeds;
    graph::GenerationOptions o = verify::GenerationOptionsOf(s);
    o.threads = threads;
    if (seed) o.seed = *seed;
    py::gil_scoped_release release;
    return {graph::GenerateGraph(*m->models.free, o)};
  }

  Result Verify(std::optional<Graph> given, int threads, std::optional<std::string> mode,
                std::optional<std::uint64_t> seed, std::optional<int> samples) {
    const auto m = Built();
    if (!m->models.held) {
      throw Error(ErrorCode::kInvalidScenario,
                  StrCat(spec_.file.string(), ": verification needs a robot"));
    }
    auto g = std::make_shared<Graph>(given ? std::move(*given) : GetGraph(threads, seed));
    verify::VerifyOptions o = verify::VerifyOptionsOf(m->scenario.verify);
    o.threads = threads;
    if (mode) o.mode = verify::ParseMode(*mode);
    if (seed) o.seed = *seed;
    if (samples) o.samples = *samples;
    Result r{m, g, {}, nullptr};
    {
      py::gil_scoped_release release;
      r.result = verify::Verify(r.Problem(), o);
    }
    return r;
  }

  PlanResult Plan(const Result& verified) {
    const Models& m = *verified.models;
    if (!m.scenario.plan) {
      throw Error(ErrorCode::kInvalidScenario,
                  StrCat(m.scenario.file.string(), ": planning needs a 'plan' section"));
    }
    const plan::PlanRequest request =
        plan::MakePlanRequest(*m.scenario.plan, *m.models.robot, verified.graph->graph);
    PlanResult out;
    {
      py::gil_scoped_release release;
      const robot::CollisionScene scene =
          plan::MakePlanningScene(*m.models.held, m.models.obstacles);
      out.plan = plan::MakePlan(verified.Problem(), verified.result, scene, request);
      out.json = plan::PlanToJson(out.plan, verified.result);
    }
    return out;
  }

 private:
  size_t ObstacleIndex(const std::string& name) const {
    for (size_t i = 0; i < spec_.obstacles.size(); ++i) {
      if (spec_.obstacles[i].name == name) return i;
    }
    throw Error(ErrorCode::kInvalidArgument,
                StrCat(spec_.file.string(), ": no obstacle named '", name, "'"));
  }
  template <typename F>
  void Change(F&& f) {
    f();
    built_.reset();
  }
  // The models, built on first use after a change.
  std::shared_ptr<const Models> Built() {
    if (!built_) {
      auto m = std::make_shared<Models>();
      m->scenario = spec_;
      m->models = scenario::BuildScenarioModels(spec_, spec_.robot.has_value());
      built_ = std::move(m);
    }
    return built_;
  }

  scenario::Scenario spec_;
  std::shared_ptr<const Models> built_;
};

}  // namespace
}  // namespace cfverify::python

PYBIND11_MODULE(_cfverify, m) {
  using namespace cfverify;
  using namespace cfverify::python;
  m.doc() =
      "cfverify: which contact states between a part A held by a manipulator and a fixed part B "
      "are reachable, and which transitions the manipulator can perform (docs/python.md).";

  static py::exception<Error> error_type(m, "Error");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      py::object err = py::reinterpret_borrow<py::object>(error_type.ptr())(e.what());
      err.attr("code") = std::string(ErrorCodeName(e.code()));
      err.attr("exit_code") = ErrorExitCode(e.code());
      err.attr("message") = std::string(e.what());
      PyErr_SetObject(error_type.ptr(), err.ptr());
    }
  });

  py::class_<Robot>(m, "Robot", "A serial chain read from a URDF (metres, radians).")
      .def_static("load", &Robot::Load, py::arg("urdf"), py::arg("base_link") = "",
                  py::arg("tip_link") = "",
                  py::arg("package_path") = std::vector<std::filesystem::path>{},
                  "Reads the chain from base_link to tip_link (empty: the root, the single "
                  "leaf). Raises cfverify.Error naming the file and element on bad input.")
      .def_property_readonly("name", [](const Robot& r) { return r.model->name(); })
      .def_property_readonly("joint_names", &Robot::JointNames)
      .def_property_readonly("num_joints", [](const Robot& r) { return r.model->num_joints(); })
      .def_property_readonly("lower_limits",
                             [](const Robot& r) { return VectorXd(r.model->lower_limits()); })
      .def_property_readonly("upper_limits",
                             [](const Robot& r) { return VectorXd(r.model->upper_limits()); })
      .def_property_readonly(
          "ik_kind",
          [](const Robot& r) { return std::string(robot::IkKindName(r.model->ik_kind())); },
          "'closed_form' (every branch), 'redundant' (a sampled, finite set: 7 joints) or "
          "'numerical'.")
      .def_property_readonly(
          "ik_reason", [](const Robot& r) { return r.model->ik_reason(); },
          "Which inverse kinematics applies, and why.")
      .def("fk", &Robot::Fk, py::arg("q"),
           "X_base_tip (4 x 4) at the joint vector q (n values, rad or m).")
      .def("jacobian", &Robot::Jacobian, py::arg("q"),
           "The 6 x n Jacobian of the tip at q: rows [v; w] in the base frame, reference point "
           "the tip's origin.")
      .def("ik", &Robot::Ik, py::arg("X_base_tip"), py::arg("all") = true, py::arg("seed") = 1,
           "Joint vectors within the limits that put the tip at X_base_tip (4 x 4): "
           "(solutions as an (N, n) array, status) with status 'solved', 'unreachable', "
           "'singular', 'outside_limits' or 'not_found'. all=False keeps the solution nearest "
           "the zero configuration; seed drives the numerical solver's restarts.");

  py::class_<Graph>(m, "Graph", "A contact state graph (docs/graph.md).")
      .def_property_readonly("nodes", &Graph::Nodes,
                             "[{'id', 'cf' (text), 'X_BA' (4 x 4)}] in graph order.")
      .def_property_readonly("arcs", &Graph::Arcs, "(M, 2) array of (from, to) node ids.")
      .def(
          "to_json", [](const Graph& g) { return ToPython(graph::GraphToJson(g.graph)); },
          "The graph file's document (cfverify.graph/1) as a dict.")
      .def("__len__", [](const Graph& g) { return g.graph.nodes.size(); });

  py::class_<Result>(m, "VerifyResult", "A verification's result (docs/verification.md).")
      .def(
          "to_json", [](Result& r) { return ToPython(r.Json()); },
          "result.json's document (cfverify.result/1) as a dict: counts, reasons, nodes, "
          "arcs, the reachable subgraph.")
      .def_property_readonly("counts", [](Result& r) { return ToPython(r.Json()["counts"]); })
      .def_property_readonly("reachable_nodes",
                             [](const Result& r) { return r.result.reachable_nodes; })
      .def_property_readonly("feasible_nodes",
                             [](const Result& r) {
                               std::vector<int> ids;
                               for (const auto& n : r.result.nodes) {
                                 if (n.feasible) ids.push_back(n.id);
                               }
                               return ids;
                             })
      .def_property_readonly("joint_names", [](const Result& r) { return r.result.joint_names; })
      .def("chain", &Result::Chain, py::arg("node_id"),
           "The joint motion (N, n) of the verified chain from the start to the node, or None "
           "when the node is not reachable.")
      .def_property_readonly("seconds", [](const Result& r) { return r.result.seconds; })
      .def(
          "write",
          [](const Result& r, const std::filesystem::path& out_dir) {
            return verify::WriteResultDirectory(out_dir, r.graph->graph, r.result);
          },
          py::arg("out_dir"),
          "Writes the result directory as `cfverify verify -o` does (result.json, graph.dot, "
          "graph.svg, arcs/*.csv; no viewer), atomically; returns the warnings.",
          py::call_guard<py::gil_scoped_release>());

  py::class_<PlanResult>(m, "Plan", "An assembly plan (docs/plan.md).")
      .def_property_readonly("t", &PlanResult::Times, "Row times (N,), seconds.")
      .def_property_readonly(
          "q", [](const PlanResult& p) { return p.Column(&plan::PlanRow::q); },
          "Joint positions (N, n).")
      .def_property_readonly(
          "qd", [](const PlanResult& p) { return p.Column(&plan::PlanRow::qd); },
          "Joint velocities (N, n).")
      .def_property_readonly(
          "qdd", [](const PlanResult& p) { return p.Column(&plan::PlanRow::qdd); },
          "Joint accelerations (N, n).")
      .def_property_readonly("joint_names", [](const PlanResult& p) { return p.plan.joint_names; })
      .def_property_readonly("duration", [](const PlanResult& p) { return p.plan.duration; })
      .def_property_readonly(
          "cost", [](const PlanResult& p) { return p.plan.chain.cost; },
          "The chain's cost: joint travel (rad) plus 0.001 per controller step (docs/plan.md).")
      .def(
          "to_json", [](const PlanResult& p) { return ToPython(p.json); },
          "plan.json's document (cfverify.plan/1) as a dict.");

  py::class_<Scenario>(m, "Scenario", "A scenario (docs/scenario.md), changeable before use.")
      .def_static("load", &Scenario::Load, py::arg("path"),
                  "Reads a scenario file. Raises cfverify.Error (code 'invalid_scenario', "
                  "'parse_error', 'file_not_found', ...) naming the file, line and key.")
      .def_static("from_yaml", &Scenario::FromYaml, py::arg("text"), py::arg("file"),
                  "Parses scenario text; `file` names it and anchors its relative paths.")
      .def_property_readonly("file", &Scenario::File)
      .def_property_readonly("has_plan", &Scenario::HasPlan,
                             "Whether the scenario has a 'plan' section (a goal to plan to).")
      .def_property("part_b_pose", &Scenario::PartBPose, &Scenario::SetPartBPose,
                    "X_base_B (4 x 4): part B in the robot's base frame.")
      .def_property("grasp", &Scenario::Grasp, &Scenario::SetGrasp, "X_tip_A (4 x 4).")
      .def_property_readonly("obstacle_names", &Scenario::ObstacleNames)
      .def("obstacle_pose", &Scenario::ObstaclePose, py::arg("name"))
      .def("set_obstacle_pose", &Scenario::SetObstaclePose, py::arg("name"), py::arg("X_base_O"))
      .def("remove_obstacle", &Scenario::RemoveObstacle, py::arg("name"))
      .def("obstacle_moves_with_b", &Scenario::ObstacleMovesWithB, py::arg("name"),
           "Whether the obstacle carries B (its scenario key moves_with_b).")
      .def("place_b", &Scenario::PlaceB, py::arg("X_base_B"),
           "Moves B to X_base_B (4 x 4), and with it, rigidly, every obstacle whose "
           "moves_with_b is true (the table under the block).")
      .def_property_readonly("robot", &Scenario::GetRobot)
      .def("brep", &Scenario::Brep, py::arg("part"),
           "The B-rep of part 'a' or 'b' (metres, in the part's frame) as `cfverify mesh "
           "--json` prints it: vertices, edges with their faces and convexity, faces with "
           "their loops, the repairs made.")
      .def("contacts", &Scenario::Contacts, py::arg("X_BA"), py::arg("tolerance") = py::none(),
           "The contacts of A at X_BA (4 x 4, in B's frame) as `cfverify contacts --json` "
           "reports them: {'cf', 'pcs', 'ecs', 'penetrating', 'distance', ...}. tolerance: "
           "the scenario's contact tolerance by default.")
      .def("graph", &Scenario::GetGraph, py::arg("threads") = 0, py::arg("seed") = py::none(),
           "The scenario's graph: its graph file, or generated from its seeds.")
      .def("generate", &Scenario::Generate, py::arg("threads") = 0, py::arg("seed") = py::none(),
           py::arg("auto_seeds") = py::none(),
           "Generates the contact state graph (docs/generation.md) on `threads` threads (0: "
           "every core). Releases the GIL.")
      .def("verify", &Scenario::Verify, py::arg("graph") = py::none(), py::arg("threads") = 0,
           py::arg("mode") = py::none(), py::arg("seed") = py::none(),
           py::arg("samples") = py::none(),
           "Verifies the graph (default: the scenario's) under the robot's constraints, as "
           "`cfverify verify` does; mode 'traversal' or 'parallel' (default: the scenario's). "
           "The result does not depend on `threads`. Releases the GIL.")
      .def("plan", &Scenario::Plan, py::arg("result"),
           "Plans from the scenario's home posture to its goal state (its 'plan' section) "
           "through a verification's result. Raises cfverify.Error (code 'no_plan') when "
           "there is none. Releases the GIL.");
}
