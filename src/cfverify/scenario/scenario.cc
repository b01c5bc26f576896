#include "cfverify/scenario/scenario.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <variant>

#include <yaml-cpp/yaml.h>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/common/read_file.h"

namespace cfverify::scenario {

namespace {

namespace fs = std::filesystem;

// ---- The controller overrides: every ControllerParams field by its name ----

using ParamMember =
    std::variant<double control::ControllerParams::*, int control::ControllerParams::*,
                 bool control::ControllerParams::*>;

struct ParamField {
  std::string_view name;
  ParamMember member;
};

using P = control::ControllerParams;
// In the order of params.h (and of ParamsToJson).
const ParamField kParamFields[] = {
    {"contact_tolerance", &P::contact_tolerance},
    {"influence_distance", &P::influence_distance},
    {"relaxation_rest_length", &P::relaxation_rest_length},
    {"break_distance", &P::break_distance},
    {"goal_tolerance", &P::goal_tolerance},
    {"radius_of_gyration", &P::radius_of_gyration},
    {"max_step_fraction", &P::max_step_fraction},
    {"time_step", &P::time_step},
    {"goal_force", &P::goal_force},
    {"linear_damping", &P::linear_damping},
    {"angular_damping", &P::angular_damping},
    {"mass", &P::mass},
    {"constraining_stiffness", &P::constraining_stiffness},
    {"relaxation_stiffness", &P::relaxation_stiffness},
    {"unintended_stiffness", &P::unintended_stiffness},
    {"goal_stiffness", &P::goal_stiffness},
    {"arm_length", &P::arm_length},
    {"joint_limit_margin", &P::joint_limit_margin},
    {"joint_limit_stiffness", &P::joint_limit_stiffness},
    {"joint_goal_stiffness", &P::joint_goal_stiffness},
    {"dls_threshold", &P::dls_threshold},
    {"dls_max_damping", &P::dls_max_damping},
    {"null_space_gain", &P::null_space_gain},
    {"null_space_margin", &P::null_space_margin},
    {"singular_value_min", &P::singular_value_min},
    {"check_link_collisions", &P::check_link_collisions},
    {"unintended_refresh_steps", &P::unintended_refresh_steps},
    {"stall_window_steps", &P::stall_window_steps},
    {"stall_fraction", &P::stall_fraction},
    {"max_escape_attempts", &P::max_escape_attempts},
    {"escape_release_steps", &P::escape_release_steps},
    {"escape_force", &P::escape_force},
    {"escape_min_distance", &P::escape_min_distance},
    {"escape_max_distance", &P::escape_max_distance},
    {"max_steps", &P::max_steps},
    {"max_relaxation_steps", &P::max_relaxation_steps},
    {"relaxation_avoids_unintended", &P::relaxation_avoids_unintended},
    {"relaxation_second_try", &P::relaxation_second_try},
    {"adaptive_steps", &P::adaptive_steps},
    {"max_long_step", &P::max_long_step},
};

// ---- Reading values with their place in the document ----

// A value of the document, the key path that leads to it ("part_a.grasp.position[1]"; empty
// for the document itself) and the line messages give for it (1-based): its key's line for a
// map entry, its own line for a list element.
struct Value {
  YAML::Node node;
  std::string key;
  int line = 1;
};

// A map's entries in document order.
struct Map {
  Value self;
  std::vector<std::pair<std::string, Value>> entries;

  const Value* Find(std::string_view name) const {
    for (const auto& [key, value] : entries) {
      if (key == name) return &value;
    }
    return nullptr;
  }
};

int LineOf(const YAML::Node& node, int fallback) {
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? fallback : mark.line + 1;
}

// How a value reads in a message: a scalar's text (quoted if it was quoted), else what it is.
std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      return node.Tag() == "!" ? StrCat("\"", node.Scalar(), "\"") : node.Scalar();
    case YAML::NodeType::Sequence:
      return StrCat("a list of ", node.size(), node.size() == 1 ? " item" : " items");
    case YAML::NodeType::Map:
      return "a map";
    default:
      return "nothing";
  }
}

// A scalar that may be a number or a boolean: not quoted, not tagged as a string.
bool IsPlainScalar(const YAML::Node& node) {
  return node.IsScalar() && node.Tag() != "!" && node.Tag() != "tag:yaml.org,2002:str";
}

template <typename T>
bool ParseWhole(std::string_view text, T* value) {
  if (text.size() > 1 && text[0] == '+' && text[1] != '-') text.remove_prefix(1);
  if (text.empty()) return false;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), *value);
  return ec == std::errc() && end == text.data() + text.size();
}

std::string JoinNames(const std::vector<std::string_view>& names) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) out += StrCat(i ? ", " : "", names[i]);
  return out;
}

class Reader {
 public:
  Reader(std::string label, fs::path dir) : label_(std::move(label)), dir_(std::move(dir)) {}

  std::string Where(int line) const { return StrCat(label_, ":", line); }

  [[noreturn]] void Fail(const Value& v, const std::string& message,
                         ErrorCode code = ErrorCode::kInvalidScenario) const {
    throw Error(code, StrCat(Where(v.line), ": ", v.key.empty() ? "" : v.key + ": ", message));
  }
  [[noreturn]] void Expected(const Value& v, const std::string& what) const {
    Fail(v, StrCat("expected ", what, ", got ", Describe(v.node)));
  }

  static std::string ChildKey(const Value& parent, std::string_view name) {
    return parent.key.empty() ? std::string(name) : StrCat(parent.key, ".", name);
  }

  // A map whose keys are all in `allowed`, each given once.
  Map ReadMap(const Value& v, const std::vector<std::string_view>& allowed) const {
    if (!v.node.IsMap()) Expected(v, StrCat("a map with keys ", JoinNames(allowed)));
    Map map{v, {}};
    for (auto it = v.node.begin(); it != v.node.end(); ++it) {
      const Value key_value{it->first, v.key, LineOf(it->first, v.line)};
      if (!it->first.IsScalar()) Expected(key_value, "a key name");
      const std::string name = it->first.Scalar();
      if (const Value* first = map.Find(name)) {
        Fail(key_value,
             StrCat("duplicate key '", name, "' (first given at line ", first->line, ")"));
      }
      bool known = false;
      for (std::string_view a : allowed) known = known || a == name;
      if (!known) {
        Fail(key_value, StrCat("unknown key '", name, "' (expected ", JoinNames(allowed), ")"));
      }
      map.entries.emplace_back(name, Value{it->second, ChildKey(v, name), key_value.line});
    }
    return map;
  }

  const Value& Require(const Map& map, std::string_view name, std::string_view why = "") const {
    const Value* v = map.Find(name);
    if (!v) Fail(map.self, StrCat("missing required key '", name, "'", why));
    return *v;
  }

  std::vector<Value> ReadList(const Value& v, const std::string& what) const {
    if (!v.node.IsSequence()) Expected(v, StrCat("a list of ", what));
    std::vector<Value> items;
    for (size_t i = 0; i < v.node.size(); ++i) {
      const YAML::Node item = v.node[i];
      items.push_back({item, StrCat(v.key, "[", i, "]"), LineOf(item, v.line)});
    }
    return items;
  }

  std::string String(const Value& v) const {
    if (!v.node.IsScalar()) Expected(v, "a string");
    if (v.node.Scalar().empty()) Expected(v, "a non-empty string");
    return v.node.Scalar();
  }

  // A finite number (.inf and .nan are not); `what` names the domain in messages.
  double Number(const Value& v, const std::string& what = "a number") const {
    double x = 0.0;
    if (!IsPlainScalar(v.node) || !ParseWhole(v.node.Scalar(), &x) || !std::isfinite(x)) {
      Expected(v, what);
    }
    return x;
  }

  double PositiveNumber(const Value& v) const {
    const double x = Number(v, "a number > 0");
    if (x <= 0.0) Expected(v, "a number > 0");
    return x;
  }

  // An integer in [min, max]; integral numbers in other notations (2e5) are accepted too.
  long long Integer(const Value& v, long long min, long long max) const {
    const std::string what = min == std::numeric_limits<int>::min() ? std::string("an integer")
                                                                    : StrCat("an integer >= ", min);
    long long i = 0;
    double x = 0.0;
    if (!IsPlainScalar(v.node)) Expected(v, what);
    if (!ParseWhole(v.node.Scalar(), &i)) {
      if (!ParseWhole(v.node.Scalar(), &x) || !std::isfinite(x) || x != std::floor(x) ||
          std::abs(x) > 9e18) {
        Expected(v, what);
      }
      i = static_cast<long long>(x);
    }
    if (i < min) Expected(v, what);
    if (i > max) Expected(v, StrCat("an integer <= ", max));
    return i;
  }

  int Int(const Value& v, int min = std::numeric_limits<int>::min()) const {
    return static_cast<int>(Integer(v, min, std::numeric_limits<int>::max()));
  }

  std::uint64_t Uint64(const Value& v) const {
    constexpr std::string_view kWhat = "an integer >= 0";
    if (!IsPlainScalar(v.node)) Expected(v, std::string(kWhat));
    const std::string& text = v.node.Scalar();
    std::uint64_t u = 0;
    if (!text.empty() && text[0] != '-' && ParseWhole(text, &u)) return u;
    double x = 0.0;
    if (!ParseWhole(text, &x) || !std::isfinite(x) || x != std::floor(x) || x < 0.0) {
      Expected(v, std::string(kWhat));
    }
    if (x >= 18446744073709551616.0) {
      Expected(v, StrCat(kWhat, " that fits in 64 bits (<= ",
                         std::numeric_limits<std::uint64_t>::max(), ")"));
    }
    return static_cast<std::uint64_t>(x);
  }

  bool Bool(const Value& v) const {
    if (IsPlainScalar(v.node)) {
      const std::string& s = v.node.Scalar();
      if (s == "true" || s == "True" || s == "TRUE") return true;
      if (s == "false" || s == "False" || s == "FALSE") return false;
    }
    Expected(v, "true or false");
  }

  template <int N>
  Eigen::Matrix<double, N, 1> Numbers(const Value& v) const {
    const std::string what = StrCat("a list of ", N, " numbers");
    if (!v.node.IsSequence() || v.node.size() != static_cast<size_t>(N)) Expected(v, what);
    const std::vector<Value> items = ReadList(v, "numbers");
    Eigen::Matrix<double, N, 1> out;
    for (int i = 0; i < N; ++i) out[i] = Number(items[i]);
    return out;
  }

  // A path relative to the scenario's folder, made absolute.
  fs::path Path(const Value& v) const {
    fs::path p(String(v));
    if (p.is_relative()) p = dir_ / p;
    return p.lexically_normal();
  }

  fs::path File(const Value& v) const {
    const fs::path p = Path(v);
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      Fail(v,
           StrCat("'", v.node.Scalar(), "' is a folder, expected a file (resolved to ", p.string(),
                  ")"),
           ErrorCode::kFileNotFound);
    }
    if (!fs::is_regular_file(p, ec)) {
      Fail(v, StrCat("no such file '", v.node.Scalar(), "' (resolved to ", p.string(), ")"),
           ErrorCode::kFileNotFound);
    }
    return p;
  }

  fs::path Folder(const Value& v) const {
    const fs::path p = Path(v);
    std::error_code ec;
    if (!fs::is_directory(p, ec)) {
      Fail(v, StrCat("no such folder '", v.node.Scalar(), "' (resolved to ", p.string(), ")"),
           ErrorCode::kFileNotFound);
    }
    return p;
  }

  // {position: [x, y, z], quaternion_wxyz: [w, x, y, z]}; MakePose's rule for the quaternion.
  Pose ReadPose(const Value& v) const {
    const Map map = ReadMap(v, {"position", "quaternion_wxyz"});
    const Eigen::Vector3d p = Numbers<3>(Require(map, "position"));
    const Value& qv = Require(map, "quaternion_wxyz");
    const Eigen::Vector4d q = Numbers<4>(qv);
    try {
      return MakePose(p, q, StrCat(Where(qv.line), ": ", v.key));
    } catch (const Error& e) {
      throw Error(ErrorCode::kInvalidScenario, e.what());
    }
  }

  // The shape keys of a part or obstacle map: mesh (+ scale) or box (+ scale).
  ShapeSpec ReadShape(const Map& map) const {
    const Value* mesh = map.Find("mesh");
    const Value* box = map.Find("box");
    if (mesh && box) {
      Fail({map.self.node, map.self.key, std::max(mesh->line, box->line)},
           "give mesh or box, not both");
    }
    if (!mesh && !box) Fail(map.self, "missing required key 'mesh' or 'box'");
    ShapeSpec shape;
    if (const Value* scale = map.Find("scale")) shape.scale = PositiveNumber(*scale);
    if (mesh) {
      shape.mesh = File(*mesh);
      shape.where = Where(mesh->line);
    } else {
      if (!box->node.IsSequence() || box->node.size() != 3) {
        Expected(*box, "a list of 3 side lengths");
      }
      const std::vector<Value> sides = ReadList(*box, "side lengths");
      Eigen::Vector3d size;
      for (int i = 0; i < 3; ++i) size[i] = PositiveNumber(sides[i]);
      shape.box = size;
      shape.where = Where(box->line);
    }
    return shape;
  }

 private:
  std::string label_;  // the scenario file as named by the caller
  fs::path dir_;       // its folder (absolute)
};

// ---- The sections ----

RobotSpec ReadRobot(const Reader& r, const Value& v) {
  const Map map = r.ReadMap(v, {"urdf", "base_link", "tip_link", "package_path"});
  RobotSpec robot;
  const Value& urdf = r.Require(map, "urdf");
  robot.urdf = r.File(urdf);
  robot.where = r.Where(urdf.line);
  if (const Value* base = map.Find("base_link")) robot.base_link = r.String(*base);
  if (const Value* tip = map.Find("tip_link")) robot.tip_link = r.String(*tip);
  if (const Value* packages = map.Find("package_path")) {
    if (packages->node.IsScalar()) {
      robot.package_path.push_back(r.Folder(*packages));  // one folder
    } else {
      for (const Value& dir : r.ReadList(*packages, "folders")) {
        robot.package_path.push_back(r.Folder(dir));
      }
    }
  }
  return robot;
}

std::vector<ObstacleSpec> ReadObstacles(const Reader& r, const Value& v) {
  std::vector<ObstacleSpec> obstacles;
  std::vector<int> name_lines;
  for (const Value& item : r.ReadList(v, "obstacles")) {
    const Map map = r.ReadMap(item, {"name", "mesh", "scale", "box", "pose", "moves_with_b"});
    const Value& name = r.Require(map, "name");
    ObstacleSpec o;
    o.name = r.String(name);
    o.where = r.Where(name.line);
    if (o.name == "A" || o.name == "B") {
      r.Fail(name, StrCat("the name '", o.name, "' is reserved for part ", o.name));
    }
    for (size_t i = 0; i < obstacles.size(); ++i) {
      if (obstacles[i].name == o.name) {
        r.Fail(name, StrCat("duplicate obstacle name '", o.name, "' (first at line ", name_lines[i],
                            ")"));
      }
    }
    o.shape = r.ReadShape(map);
    if (const Value* pose = map.Find("pose")) o.X_base_O = r.ReadPose(*pose);
    if (const Value* moves = map.Find("moves_with_b")) o.moves_with_b = r.Bool(*moves);
    obstacles.push_back(std::move(o));
    name_lines.push_back(name.line);
  }
  return obstacles;
}

GraphSpec ReadGraph(const Reader& r, const Value& v) {
  const Map map = r.ReadMap(v, {"file", "generate"});
  const Value* file = map.Find("file");
  const Value* generate = map.Find("generate");
  if (file && generate) {
    r.Fail({v.node, v.key, std::max(file->line, generate->line)},
           "give file or generate, not both");
  }
  if (!file && !generate) r.Fail(v, "missing required key 'file' or 'generate'");
  GraphSpec graph;
  if (file) {
    graph.file = r.File(*file);
    return graph;
  }
  const Map gen = r.ReadMap(*generate, {"seeds", "auto_seeds"});
  GenerateSpec spec;
  if (const Value* seeds = gen.Find("seeds")) {
    for (const Value& seed : r.ReadList(*seeds, "poses")) {
      spec.seeds_X_BA.push_back(r.ReadPose(seed));
    }
  }
  if (const Value* n = gen.Find("auto_seeds")) spec.auto_seeds = r.Int(*n, 0);
  if (spec.seeds_X_BA.empty() && spec.auto_seeds == 0) {
    r.Fail(*generate, "expected at least one of seeds (a non-empty list) and auto_seeds > 0");
  }
  graph.generate = std::move(spec);
  return graph;
}

VerifySpec ReadVerify(const Reader& r, const Value& v) {
  const Map map = r.ReadMap(v, {"start", "samples", "seed", "threads", "mode", "arc_check",
                                "configurations", "arc_attempts", "free_clearance"});
  VerifySpec verify;
  if (const Value* start = map.Find("start")) verify.start = r.Int(*start, 0);
  if (const Value* samples = map.Find("samples")) verify.samples = r.Int(*samples, 0);
  if (const Value* seed = map.Find("seed")) verify.seed = r.Uint64(*seed);
  if (const Value* threads = map.Find("threads")) verify.threads = r.Int(*threads, 0);
  if (const Value* mode = map.Find("mode")) {
    verify.mode = r.String(*mode);
    if (verify.mode != "traversal" && verify.mode != "parallel") {
      r.Expected(*mode, "traversal or parallel");
    }
  }
  if (const Value* check = map.Find("arc_check")) {
    verify.arc_check = r.String(*check);
    if (verify.arc_check != "relaxation" && verify.arc_check != "strict") {
      r.Expected(*check, "relaxation or strict");
    }
  }
  if (const Value* n = map.Find("configurations")) verify.configurations = r.Int(*n, 1);
  if (const Value* n = map.Find("arc_attempts")) verify.arc_attempts = r.Int(*n, 1);
  if (const Value* c = map.Find("free_clearance")) {
    verify.free_clearance = r.Number(*c, "a number >= 0");
    if (verify.free_clearance < 0) r.Expected(*c, "a number >= 0");
  }
  return verify;
}

// A list of numbers, or one number (given as a list of one).
std::vector<double> ReadNumbers(const Reader& r, const Value& v, bool positive) {
  if (!v.node.IsSequence()) return {positive ? r.PositiveNumber(v) : r.Number(v)};
  std::vector<double> out;
  for (const Value& item : r.ReadList(v, "numbers")) {
    out.push_back(positive ? r.PositiveNumber(item) : r.Number(item));
  }
  if (out.empty()) r.Expected(v, "a number or a non-empty list of numbers");
  return out;
}

double ReadScaling(const Reader& r, const Value& v) {
  const double x = r.Number(v, "a number in (0, 1]");
  if (!(x > 0.0 && x <= 1.0)) r.Expected(v, "a number in (0, 1]");
  return x;
}

PlanSpec ReadPlan(const Reader& r, const Value& v) {
  const Map map = r.ReadMap(
      v, {"home", "goal", "velocity_scaling", "acceleration_scaling", "max_acceleration",
          "max_velocity", "compliant_speed", "clearance", "seed", "max_iterations", "resolution"});
  PlanSpec plan;
  plan.where = r.Where(v.line);
  if (const Value* home = map.Find("home")) {
    const std::vector<double> q = ReadNumbers(r, *home, false);
    plan.home = Eigen::Map<const Eigen::VectorXd>(q.data(), static_cast<Eigen::Index>(q.size()));
    plan.home_where = r.Where(home->line);
  }
  if (const Value* goal = map.Find("goal")) {
    plan.goal_where = r.Where(goal->line);
    if (IsPlainScalar(goal->node) && !goal->node.Scalar().empty() &&
        goal->node.Scalar().find_first_not_of("0123456789") == std::string::npos) {
      plan.goal_id = r.Int(*goal, 0);
    } else if (goal->node.IsSequence()) {
      // The CF as the graph file writes it: a list of {type, a, b}.
      contact::ContactFormation cf;
      for (const Value& item : r.ReadList(*goal, "principal contacts {type, a, b}")) {
        const Map pc = r.ReadMap(item, {"type", "a", "b"});
        const std::string text =
            StrCat(r.String(r.Require(pc, "type")), "(", r.String(r.Require(pc, "a")), ",",
                   r.String(r.Require(pc, "b")), ")");
        try {
          cf.pcs.push_back(contact::ParseContactFormation(text).pcs.at(0));
        } catch (const Error& e) {
          r.Fail(item, e.what());
        }
      }
      cf.Canonicalize();
      plan.goal_cf = cf;
    } else {
      try {
        plan.goal_cf = contact::ParseContactFormation(r.String(*goal));
      } catch (const Error& e) {
        r.Fail(*goal, StrCat("expected a node id or a contact formation: ", e.what()));
      }
    }
  }
  if (const Value* x = map.Find("velocity_scaling")) plan.velocity_scaling = ReadScaling(r, *x);
  if (const Value* x = map.Find("acceleration_scaling")) {
    plan.acceleration_scaling = ReadScaling(r, *x);
  }
  if (const Value* x = map.Find("max_acceleration")) {
    plan.max_acceleration = ReadNumbers(r, *x, true);
  }
  if (const Value* x = map.Find("max_velocity")) plan.max_velocity = ReadNumbers(r, *x, true);
  if (const Value* x = map.Find("compliant_speed")) plan.compliant_speed = r.PositiveNumber(*x);
  if (const Value* x = map.Find("clearance")) plan.clearance = r.PositiveNumber(*x);
  if (const Value* x = map.Find("seed")) plan.seed = r.Uint64(*x);
  if (const Value* x = map.Find("max_iterations")) plan.max_iterations = r.Int(*x, 1);
  if (const Value* x = map.Find("resolution")) plan.resolution = r.PositiveNumber(*x);
  return plan;
}

void ReadController(const Reader& r, const Value& v, Scenario& s) {
  std::vector<std::string_view> names;
  for (const ParamField& f : kParamFields) names.push_back(f.name);
  const Map map = r.ReadMap(v, names);
  for (const auto& entry : map.entries) {
    // Named, not a structured binding: lambdas cannot capture those before Clang 16.
    const auto& name = entry.first;
    const auto& value = entry.second;
    for (const ParamField& f : kParamFields) {
      if (f.name != name) continue;
      std::visit(
          [&](auto member) {
            using T = std::remove_reference_t<decltype(s.controller.*member)>;
            if constexpr (std::is_same_v<T, bool>) {
              s.controller.*member = r.Bool(value);
            } else if constexpr (std::is_same_v<T, int>) {
              s.controller.*member = r.Int(value);
            } else {
              s.controller.*member = r.Number(value);
            }
          },
          f.member);
    }
    s.controller_keys[name] = r.Where(value.line);
  }
}

// An optional section; an empty one (`verify:` with nothing after it) is as good as none.
const Value* Optional(const Map& map, std::string_view name) {
  const Value* v = map.Find(name);
  return v && v->node.IsNull() ? nullptr : v;
}

Scenario ReadScenario(const Reader& r, const YAML::Node& root) {
  const Value doc{root, "", LineOf(root, 1)};
  const std::vector<std::string_view> kTop = {"robot", "part_a", "part_b", "obstacles",
                                              "graph", "verify", "plan",   "controller"};
  if (root.IsNull()) r.Expected(doc, StrCat("a map with keys ", JoinNames(kTop)));
  const Map top = r.ReadMap(doc, kTop);
  const Map top_at_1{{root, "", 1}, top.entries};  // missing top-level keys: line 1

  Scenario s;
  if (const Value* robot = top.Find("robot")) s.robot = ReadRobot(r, *robot);

  const Map a = r.ReadMap(r.Require(top_at_1, "part_a"), {"mesh", "scale", "box", "grasp"});
  s.part_a = r.ReadShape(a);
  if (const Value* grasp = a.Find("grasp")) {
    s.X_tip_A = r.ReadPose(*grasp);
  } else if (s.robot) {
    r.Require(a, "grasp", " (X_tip_A: required with a robot)");
  }

  const Map b = r.ReadMap(r.Require(top_at_1, "part_b"), {"mesh", "scale", "box", "pose"});
  s.part_b = r.ReadShape(b);
  if (const Value* pose = b.Find("pose")) s.X_base_B = r.ReadPose(*pose);

  if (const Value* obstacles = Optional(top, "obstacles")) {
    s.obstacles = ReadObstacles(r, *obstacles);
  }
  s.graph = ReadGraph(r, r.Require(top_at_1, "graph"));
  if (const Value* verify = Optional(top, "verify")) s.verify = ReadVerify(r, *verify);
  if (const Value* plan = Optional(top, "plan")) s.plan = ReadPlan(r, *plan);
  if (const Value* controller = Optional(top, "controller")) {
    ReadController(r, *controller, s);
    s.controller_where = r.Where(controller->line);
  }
  return s;
}

}  // namespace

Scenario ParseScenario(const std::string& yaml_text, const std::filesystem::path& file) {
  const std::string label = file.string();
  const fs::path absolute = fs::absolute(file).lexically_normal();
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw Error(ErrorCode::kParseError, StrCat(label, ":", e.mark.line + 1, ":", e.mark.column + 1,
                                               ": malformed YAML: ", e.msg));
  } catch (const YAML::Exception& e) {
    throw Error(ErrorCode::kParseError, StrCat(label, ": malformed YAML: ", e.what()));
  }
  const Reader reader(label, absolute.parent_path());
  Scenario s = ReadScenario(reader, root);
  s.file = absolute;
  if (s.controller_where.empty()) s.controller_where = label;
  return s;
}

Scenario LoadScenario(const std::filesystem::path& path, std::uintmax_t max_bytes) {
  const fs::path absolute = fs::absolute(path).lexically_normal();
  std::error_code ec;
  if (!fs::is_regular_file(absolute, ec)) {
    throw Error(
        ErrorCode::kFileNotFound,
        StrCat(path.string(), ": no such scenario file (resolved to ", absolute.string(), ")"));
  }
  return ParseScenario(ReadFileWithLimit(absolute, "scenario file", max_bytes), path);
}

}  // namespace cfverify::scenario
