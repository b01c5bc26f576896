// BuildScenarioModels: the meshes, the robot and the controller models a scenario describes.

#include <string>
#include <string_view>
#include <utility>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/geometry/polyhedron.h"
#include "cfverify/geometry/triangle_mesh.h"
#include "cfverify/scenario/scenario.h"

namespace cfverify::scenario {

namespace {

// "FILE:LINE: key: " (or "key: " when the place is unknown, e.g. a Scenario built by hand).
std::string Prefix(const std::string& where, std::string_view key) {
  return where.empty() ? StrCat(key, ": ") : StrCat(where, ": ", key, ": ");
}

// Runs `build`, prefixing any cfverify::Error with `prefix` and keeping its code.
template <typename F>
auto Prefixed(const std::string& prefix, F&& build) {
  try {
    return build();
  } catch (const Error& e) {
    throw Error(e.code(), prefix + e.what());
  }
}

std::string ShapeKey(const ShapeSpec& shape, std::string_view owner) {
  return StrCat(owner, shape.box ? ".box" : ".mesh");
}

std::shared_ptr<const contact::ContactGeometry> LoadPart(const ShapeSpec& shape,
                                                         std::string_view owner) {
  return Prefixed(Prefix(shape.where, ShapeKey(shape, owner)), [&] {
    const geometry::TriangleMesh mesh = shape.box
                                            ? geometry::MakeBoxMesh(*shape.box * shape.scale)
                                            : geometry::LoadTriangleMesh(shape.mesh, shape.scale);
    return std::make_shared<const contact::ContactGeometry>(geometry::Polyhedron::FromMesh(mesh));
  });
}

// Obstacles only need a triangle surface for FCL: no B-rep is built (nor required).
robot::EnvironmentObject LoadObstacle(const ObstacleSpec& o, int index) {
  return Prefixed(Prefix(o.shape.where, ShapeKey(o.shape, StrCat("obstacles[", index, "]"))), [&] {
    robot::ObjectShape shape =
        o.shape.box
            ? robot::ObjectShape::Box(*o.shape.box * o.shape.scale)
            : robot::ObjectShape::Mesh(geometry::LoadTriangleMesh(o.shape.mesh, o.shape.scale));
    return robot::EnvironmentObject{o.name, std::move(shape), o.X_base_O};
  });
}

// Builds a controller model; a parameter error (ResolveParams: "ControllerParams.FIELD: ...")
// is reported at the controller key that set FIELD, or at `controller` when FIELD kept its
// default and the overrides made that default invalid. Keeps the error's code.
template <typename F>
std::shared_ptr<const control::ControllerModel> BuildController(const Scenario& s,
                                                                std::string_view model, F&& build) {
  try {
    return build();
  } catch (const Error& e) {
    const std::string_view message = e.what();
    constexpr std::string_view kField = "ControllerParams.";
    const size_t colon = message.find(':');
    std::string text;
    if (message.rfind(kField, 0) == 0 && colon != std::string_view::npos) {
      const std::string field(message.substr(kField.size(), colon - kField.size()));
      std::string_view rest = message.substr(colon + 1);
      if (!rest.empty() && rest[0] == ' ') rest.remove_prefix(1);
      const auto given = s.controller_keys.find(field);
      if (given != s.controller_keys.end()) {
        text = StrCat(given->second, ": controller.", field, ": ", rest);
      } else {
        text = StrCat(s.controller_where, ": controller: ", field,
                      " (not given; its default does not fit the values given): ", rest);
      }
    } else {
      text = StrCat(s.controller_where, ": controller (", model, " model): ", message);
    }
    throw Error(e.code(), text);
  }
}

}  // namespace

ScenarioModels BuildScenarioModels(const Scenario& scenario, bool with_robot) {
  ScenarioModels m;
  m.a = LoadPart(scenario.part_a, "part_a");
  m.b = LoadPart(scenario.part_b, "part_b");
  // The free A (generation): W = B's frame, so poses are X_BA.
  m.free = BuildController(scenario, "free", [&] {
    return std::make_shared<const control::ControllerModel>(m.a, m.b, Pose::Identity(),
                                                            scenario.controller);
  });
  if (!with_robot || !scenario.robot) return m;

  const RobotSpec& spec = *scenario.robot;
  m.robot = Prefixed(Prefix(spec.where, "robot"), [&] {
    robot::RobotLoadOptions options;
    options.base_link = spec.base_link;
    options.tip_link = spec.tip_link;
    options.package_paths = spec.package_path;
    return robot::RobotModel::FromUrdfFile(spec.urdf, options);
  });

  for (size_t i = 0; i < scenario.obstacles.size(); ++i) {
    const ObstacleSpec& o = scenario.obstacles[i];
    if (m.robot->FindLink(o.name) >= 0) {
      throw Error(ErrorCode::kInvalidScenario,
                  StrCat(Prefix(o.where, StrCat("obstacles[", i, "].name")), "'", o.name,
                         "' is also the name of a link of the robot (", spec.urdf.string(), ")"));
    }
    m.obstacles.push_back(LoadObstacle(o, static_cast<int>(i)));
  }

  // The held A: W = the robot's base frame; B and the obstacles in the collision scene.
  robot::CollisionScene scene = Prefixed(Prefix(scenario.file.string(), "obstacles"), [&] {
    return control::MakeHeldScene(*m.robot, *m.a, *m.b, scenario.X_tip_A, scenario.X_base_B,
                                  m.obstacles);
  });
  m.held = BuildController(scenario, "held", [&] {
    return std::make_shared<const control::ControllerModel>(
        m.a, m.b, scenario.X_base_B, control::HeldSetup{std::move(scene), scenario.X_tip_A},
        scenario.controller);
  });
  return m;
}

}  // namespace cfverify::scenario
