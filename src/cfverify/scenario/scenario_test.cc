#include "cfverify/scenario/scenario.h"

#include <cmath>
#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cfverify/common/data_dir.h"
#include "cfverify/common/testing.h"
#include "cfverify/robot/kinematics.h"

namespace cfverify::scenario {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

fs::path DataDir() { return RepositoryDataDir(); }
fs::path TestDir() { return DataDir() / "scenarios" / "test"; }
// Inline documents are named as if they lived next to the fixtures, so that their relative
// paths reach the repository's data.
fs::path Inline() { return TestDir() / "inline.yaml"; }
Scenario Parse(const std::string& text) { return ParseScenario(text, Inline()); }

// The smallest valid scenario (no robot) is kMinimal, 6 lines; tests append lines or assemble
// their own from these pieces.
const std::string kPartA = "part_a:\n  box: [0.1, 0.1, 0.1]\n";  // lines 1-2
const std::string kPartB = "part_b:\n  box: [1, 1, 0.1]\n";      // lines 3-4
const std::string kParts = kPartA + kPartB;
const std::string kGenerate = "graph:\n  generate: {auto_seeds: 2}\n";  // lines 5-6
const std::string kMinimal = kParts + kGenerate;
// part_a, graph and a part_b whose pose the test appends: "part_b:" at line 5, "box:" at 6.
const std::string kBeforePoseB = kPartA + kGenerate + "part_b:\n  box: [1, 1, 1]\n";
const std::string kRobot = "robot: {urdf: ../../robots/kuka361/kuka361.urdf}\n";

Eigen::Matrix3d RotZ(double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// ---- Parsing: values ----

TEST(Scenario, FullFileParsesIntoItsValues) {
  const Scenario s = LoadScenario(TestDir() / "full.yaml");
  EXPECT_EQ(s.file, (TestDir() / "full.yaml").lexically_normal());
  ASSERT_TRUE(s.robot.has_value());
  EXPECT_EQ(s.robot->urdf, (DataDir() / "robots/kuka361/kuka361.urdf").lexically_normal());
  EXPECT_TRUE(s.robot->urdf.is_absolute());
  EXPECT_EQ(s.robot->base_link, "base_link");
  EXPECT_EQ(s.robot->tip_link, "tool0");
  ASSERT_EQ(s.robot->package_path.size(), 1u);
  EXPECT_EQ(s.robot->package_path[0], (DataDir() / "robots").lexically_normal());
  EXPECT_THAT(s.robot->where, HasSubstr("full.yaml:4"));

  EXPECT_EQ(s.part_a.mesh, (DataDir() / "parts/agh_peg_hole/4gon_peg.stl").lexically_normal());
  EXPECT_DOUBLE_EQ(s.part_a.scale, 0.001);
  EXPECT_FALSE(s.part_a.box.has_value());
  EXPECT_THAT(s.part_a.where, HasSubstr("full.yaml:9"));
  EXPECT_TRUE(s.X_tip_A.translation().isApprox(Eigen::Vector3d(0, 0, 0.2)));
  EXPECT_TRUE(s.X_tip_A.linear().isApprox(Eigen::Matrix3d::Identity()));

  EXPECT_EQ(s.part_b.mesh, (DataDir() / "parts/agh_peg_hole/4gon_box_t5mm.stl").lexically_normal());
  EXPECT_DOUBLE_EQ(s.part_b.scale, 0.001);
  EXPECT_TRUE(s.X_base_B.translation().isApprox(Eigen::Vector3d(0.9, 0.2, 0.35)));
  EXPECT_TRUE(s.X_base_B.linear().isApprox(RotZ(M_PI)));  // quaternion (0, 0, 0, 1)

  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_EQ(s.obstacles[0].name, "table");
  ASSERT_TRUE(s.obstacles[0].shape.box.has_value());
  EXPECT_TRUE(s.obstacles[0].shape.box->isApprox(Eigen::Vector3d(1.0, 1.0, 0.05)));
  EXPECT_TRUE(s.obstacles[0].shape.mesh.empty());
  EXPECT_TRUE(s.obstacles[0].X_base_O.translation().isApprox(Eigen::Vector3d(0.9, 0.2, 0.325)));
  EXPECT_THAT(s.obstacles[0].where, HasSubstr("full.yaml:17"));

  EXPECT_FALSE(s.graph.file.has_value());
  ASSERT_TRUE(s.graph.generate.has_value());
  ASSERT_EQ(s.graph.generate->seeds_X_BA.size(), 1u);
  EXPECT_TRUE(s.graph.generate->seeds_X_BA[0].translation().isApprox(Eigen::Vector3d(0, 0, 0.03)));
  EXPECT_EQ(s.graph.generate->auto_seeds, 4);

  EXPECT_EQ(s.verify.start, 0);
  EXPECT_EQ(s.verify.samples, 5);
  EXPECT_EQ(s.verify.seed, 42u);
  EXPECT_EQ(s.verify.threads, 2);
  EXPECT_EQ(s.verify.mode, "parallel");

  EXPECT_DOUBLE_EQ(s.controller.contact_tolerance, 2e-5);
  EXPECT_EQ(s.controller.max_steps, 1000);
  EXPECT_FALSE(s.controller.check_link_collisions);
  EXPECT_EQ(s.controller.influence_distance, 0.0);  // not given: scaled default
  EXPECT_THAT(s.controller_where, HasSubstr("full.yaml:28"));
  EXPECT_THAT(s.controller_keys.at("max_steps"), HasSubstr("full.yaml:30"));
  EXPECT_EQ(s.controller_keys.size(), 3u);
}

TEST(Scenario, DefaultsOfAMinimalScenario) {
  const Scenario s = Parse(kMinimal);
  EXPECT_FALSE(s.robot.has_value());
  ASSERT_TRUE(s.part_a.box.has_value());
  EXPECT_TRUE(s.part_a.box->isApprox(Eigen::Vector3d(0.1, 0.1, 0.1)));
  EXPECT_TRUE(s.part_a.mesh.empty());
  EXPECT_EQ(s.part_a.scale, 1.0);
  EXPECT_TRUE(s.X_tip_A.isApprox(Pose::Identity()));
  EXPECT_TRUE(s.X_base_B.isApprox(Pose::Identity()));
  EXPECT_TRUE(s.obstacles.empty());
  ASSERT_TRUE(s.graph.generate.has_value());
  EXPECT_TRUE(s.graph.generate->seeds_X_BA.empty());
  EXPECT_EQ(s.graph.generate->auto_seeds, 2);
  EXPECT_FALSE(s.verify.start.has_value());
  EXPECT_EQ(s.verify.samples, 20);
  EXPECT_EQ(s.verify.seed, 1u);
  EXPECT_EQ(s.verify.threads, 0);
  EXPECT_EQ(s.verify.mode, "traversal");
  EXPECT_EQ(s.verify.arc_check, "relaxation");
  EXPECT_EQ(s.verify.configurations, 4);
  // The library's defaults, except that a scenario's motions take adaptive steps.
  control::ControllerParams expected;
  expected.adaptive_steps = true;
  EXPECT_EQ(control::ParamsToJson(s.controller), control::ParamsToJson(expected));
  EXPECT_TRUE(s.controller_keys.empty());
  EXPECT_EQ(s.controller_where, Inline().string());  // no controller key: the file alone
}

TEST(Scenario, EmptyOptionalSectionsAreAbsent) {
  const Scenario s = Parse(kMinimal + "obstacles:\nverify:\ncontroller: # all commented out\n");
  EXPECT_TRUE(s.obstacles.empty());
  EXPECT_EQ(s.verify.samples, 20);
  EXPECT_TRUE(s.controller_keys.empty());
  EXPECT_EQ(s.controller_where, Inline().string());
  // A required section may not be empty.
  EXPECT_CFV_ERROR(Parse(kParts + "graph:\n"), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:5: graph: expected a map with keys file, generate, got "
                             "nothing"));
}

TEST(Scenario, GraphFileResolvesAgainstTheScenarioFolder) {
  const Scenario s = Parse(kParts + "graph: {file: graph.json}\n");
  ASSERT_TRUE(s.graph.file.has_value());
  EXPECT_EQ(*s.graph.file, TestDir() / "graph.json");
  EXPECT_FALSE(s.graph.generate.has_value());
  // An absolute path stays as it is.
  const Scenario t =
      Parse(kParts + "graph: {file: '" + (TestDir() / "graph.json").string() + "'}\n");
  EXPECT_EQ(*t.graph.file, TestDir() / "graph.json");
}

TEST(Scenario, NearlyUnitQuaternionIsNormalised) {
  const Scenario s =
      Parse(kBeforePoseB + "  pose: {position: [1, 2, 3], quaternion_wxyz: [1.0005, 0, 0, 0]}\n");
  EXPECT_TRUE(s.X_base_B.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
}

TEST(Scenario, SeedsAndIntegersInOtherNotations) {
  const Scenario s = Parse(kMinimal +
                           "verify: {seed: 18446744073709551615, samples: 2e3, threads: +3}\n"
                           "controller: {max_steps: 1e5}\n");
  EXPECT_EQ(s.verify.seed, 18446744073709551615u);
  EXPECT_EQ(s.verify.samples, 2000);
  EXPECT_EQ(s.verify.threads, 3);
  EXPECT_EQ(s.controller.max_steps, 100000);
}

TEST(Scenario, PackagePathMayBeOneFolder) {
  const Scenario s = Parse(
      "robot: {urdf: ../../robots/kuka361/kuka361.urdf, package_path: ../../robots}\n"
      "part_a: {box: [1, 1, 1], grasp: {position: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}}\n" +
      kPartB + kGenerate);
  ASSERT_EQ(s.robot->package_path.size(), 1u);
  EXPECT_EQ(s.robot->package_path[0], DataDir() / "robots");
}

// Every ControllerParams field is accepted by its name, with its type, and lands in its member.
TEST(Scenario, EveryControllerFieldByName) {
  nlohmann::json expected = control::ParamsToJson({});
  std::string yaml = kMinimal + "controller:\n";
  int k = 0;
  for (auto& [name, value] : expected.items()) {
    ++k;
    if (value.is_boolean()) {
      value = !value.get<bool>();
    } else if (value.is_number_integer()) {
      value = value.get<int>() + 10 + k;
    } else {
      value = 1.5 + 0.25 * k;
    }
    yaml += "  " + name + ": " + value.dump() + "\n";
  }
  const Scenario s = Parse(yaml);
  EXPECT_EQ(control::ParamsToJson(s.controller), expected);
  EXPECT_EQ(s.controller_keys.size(), expected.size());
}

// ---- Parsing: errors ----

TEST(ScenarioErrors, UnknownKeys) {
  EXPECT_CFV_ERROR(Parse(kMinimal + "robt: {}\n"), ErrorCode::kInvalidScenario,
                   AllOf(HasSubstr("inline.yaml:7: unknown key 'robt' (expected robot, part_a, "
                                   "part_b, obstacles, graph, verify, plan, controller)")));
  EXPECT_CFV_ERROR(Parse("part_a:\n  box: [1, 1, 1]\n  grsp: {}\n" + kPartB + kGenerate),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:3: part_a: unknown key 'grsp' (expected mesh, scale, "
                             "box, grasp)"));
  EXPECT_CFV_ERROR(Parse(kMinimal + "verify: {sample: 3}\n"), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:7: verify: unknown key 'sample'"));
  EXPECT_CFV_ERROR(Parse(kParts + "graph:\n  generate:\n    auto_seed: 3\n"),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:7: graph.generate: unknown key 'auto_seed'"));
  EXPECT_CFV_ERROR(Parse(kBeforePoseB + "  pose: {position: [0, 0, 0], "
                                        "quaternion: [1, 0, 0, 0]}\n"),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:7: part_b.pose: unknown key 'quaternion' (expected "
                             "position, quaternion_wxyz)"));
}

TEST(ScenarioErrors, DuplicateKeys) {
  EXPECT_CFV_ERROR(Parse("part_a:\n  box: [1, 1, 1]\n  box: [2, 2, 2]\n" + kPartB + kGenerate),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:3: part_a: duplicate key 'box' (first given at line 2)"));
  EXPECT_CFV_ERROR(Parse(kMinimal + "graph: {file: graph.json}\n"), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:7: duplicate key 'graph' (first given at line 5)"));
}

TEST(ScenarioErrors, WrongTypes) {
  EXPECT_CFV_ERROR(Parse("part_a: 5\n" + kPartB + kGenerate), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:1: part_a: expected a map with keys mesh, scale, box, "
                             "grasp, got 5"));
  EXPECT_CFV_ERROR(Parse("part_a:\n  box: [1, 1, 1]\n  scale: abc\n" + kPartB + kGenerate),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:3: part_a.scale: expected a number > 0, got abc"));
  // A quoted number is a string.
  EXPECT_CFV_ERROR(Parse("part_a:\n  box: [1, 1, 1]\n  scale: '0.5'\n" + kPartB + kGenerate),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:3: part_a.scale: expected a number > 0, got \"0.5\""));
  EXPECT_CFV_ERROR(Parse("part_a:\n  box: [1, 1]\n" + kPartB + kGenerate),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:2: part_a.box: expected a list of 3 side lengths, got "
                             "a list of 2 items"));
  EXPECT_CFV_ERROR(Parse("part_a:\n  box: [1, 0, 1]\n" + kPartB + kGenerate),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:2: part_a.box[1]: expected a number > 0, got 0"));
  EXPECT_CFV_ERROR(Parse(kMinimal + "verify: {samples: 2.5}\n"), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:7: verify.samples: expected an integer >= 0, got 2.5"));
  EXPECT_CFV_ERROR(Parse(kMinimal + "verify: {mode: depth_first}\n"), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:7: verify.mode: expected traversal or parallel, got "
                             "depth_first"));
  EXPECT_CFV_ERROR(Parse(kMinimal + "verify: {arc_check: loose}\n"), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:7: verify.arc_check: expected relaxation or strict, got "
                             "loose"));
  EXPECT_CFV_ERROR(Parse(kMinimal + "verify: {configurations: 0}\n"), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:7: verify.configurations: expected an integer >= 1, "
                             "got 0"));
  EXPECT_CFV_ERROR(Parse(kMinimal + "verify: {free_clearance: -0.1}\n"),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:7: verify.free_clearance: expected a number >= 0, got "
                             "-0.1"));
  EXPECT_CFV_ERROR(Parse(kMinimal + "obstacles: {name: table}\n"), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:7: obstacles: expected a list of obstacles, got a map"));
  EXPECT_CFV_ERROR(Parse(kBeforePoseB + "  pose:\n    position: [0, x, 0]\n"
                                        "    quaternion_wxyz: [1, 0, 0, 0]\n"),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:8: part_b.pose.position[1]: expected a number, got x"));
  EXPECT_CFV_ERROR(
      Parse(kBeforePoseB + "  pose: {position: [0, 0], quaternion_wxyz: [1, 0, 0, 0]}\n"),
      ErrorCode::kInvalidScenario,
      HasSubstr("inline.yaml:7: part_b.pose.position: expected a list of 3 numbers, "
                "got a list of 2 items"));
  EXPECT_CFV_ERROR(
      Parse(kBeforePoseB + "  pose: {position: [0, 0, .inf], "
                           "quaternion_wxyz: [1, 0, 0, 0]}\n"),
      ErrorCode::kInvalidScenario,
      HasSubstr("inline.yaml:7: part_b.pose.position[2]: expected a number, got .inf"));
}

TEST(ScenarioErrors, MissingRequiredKeys) {
  EXPECT_CFV_ERROR(Parse(kParts), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:1: missing required key 'graph'"));
  EXPECT_CFV_ERROR(Parse(kPartB + kGenerate), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:1: missing required key 'part_a'"));
  EXPECT_CFV_ERROR(Parse("part_a:\n  scale: 2\n" + kPartB + kGenerate), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:1: part_a: missing required key 'mesh' or 'box'"));
  // The grasp is required with a robot only.
  EXPECT_CFV_ERROR(Parse(kRobot + kMinimal), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:2: part_a: missing required key 'grasp'"));
  EXPECT_CFV_ERROR(Parse("robot: {tip_link: tool0}\n" + kMinimal), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:1: robot: missing required key 'urdf'"));
  EXPECT_CFV_ERROR(Parse(kMinimal + "obstacles:\n  - box: [1, 1, 1]\n"),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:8: obstacles[0]: missing required key 'name'"));
  EXPECT_CFV_ERROR(Parse(kParts + "graph: {}\n"), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:5: graph: missing required key 'file' or 'generate'"));
  EXPECT_CFV_ERROR(Parse(kParts + "graph: {generate: {seeds: []}}\n"), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:5: graph.generate: expected at least one of seeds"));
  EXPECT_CFV_ERROR(Parse(kBeforePoseB + "  pose: {position: [0, 0, 0]}\n"),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:7: part_b.pose: missing required key 'quaternion_wxyz'"));
}

TEST(ScenarioErrors, EmptyOrNonMapDocument) {
  EXPECT_CFV_ERROR(Parse(""), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:1: expected a map with keys robot, part_a"));
  EXPECT_CFV_ERROR(Parse("# nothing\n"), ErrorCode::kInvalidScenario, HasSubstr("got nothing"));
  EXPECT_CFV_ERROR(Parse("- 1\n- 2\n"), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:1: expected a map with keys robot"));
}

TEST(ScenarioErrors, MissingFiles) {
  const std::string resolved = (TestDir() / "arm.urdf").string();
  EXPECT_CFV_ERROR(Parse("robot:\n  urdf: arm.urdf\n" + kMinimal), ErrorCode::kFileNotFound,
                   HasSubstr("inline.yaml:2: robot.urdf: no such file 'arm.urdf' (resolved to " +
                             resolved + ")"));
  EXPECT_CFV_ERROR(Parse("part_a:\n  mesh: nope.stl\n" + kPartB + kGenerate),
                   ErrorCode::kFileNotFound,
                   HasSubstr("inline.yaml:2: part_a.mesh: no such file 'nope.stl'"));
  EXPECT_CFV_ERROR(Parse(kParts + "graph: {file: missing.json}\n"), ErrorCode::kFileNotFound,
                   HasSubstr("inline.yaml:5: graph.file: no such file 'missing.json'"));
  EXPECT_CFV_ERROR(Parse(kParts + "graph: {file: ../test}\n"), ErrorCode::kFileNotFound,
                   HasSubstr("inline.yaml:5: graph.file: '../test' is a folder"));
  EXPECT_CFV_ERROR(Parse("robot: {urdf: ../../robots/kuka361/kuka361.urdf, package_path: "
                         "[nowhere]}\n" +
                         kMinimal),
                   ErrorCode::kFileNotFound,
                   HasSubstr("inline.yaml:1: robot.package_path[0]: no such folder 'nowhere'"));
  EXPECT_CFV_ERROR(LoadScenario(TestDir() / "no_such_scenario.yaml"), ErrorCode::kFileNotFound,
                   HasSubstr("no_such_scenario.yaml: no such scenario file"));
}

TEST(ScenarioErrors, MalformedYamlGivesLineAndColumn) {
  EXPECT_CFV_ERROR(Parse("part_a:\n  box: [1, 1, 1\npart_b: {}\n"), ErrorCode::kParseError,
                   AllOf(HasSubstr("inline.yaml:3:"), HasSubstr("malformed YAML")));
  EXPECT_CFV_ERROR(Parse("part_a: box: [1, 1, 1]\n"), ErrorCode::kParseError,
                   HasSubstr("inline.yaml:1:12: malformed YAML: illegal map value"));
}

TEST(ScenarioErrors, BadQuaternion) {
  EXPECT_CFV_ERROR(Parse(kBeforePoseB + "  pose:\n    position: [0, 0, 0]\n"
                                        "    quaternion_wxyz: [1, 1, 0, 0]\n"),
                   ErrorCode::kInvalidScenario,
                   AllOf(HasSubstr("inline.yaml:9: part_b.pose: quaternion_wxyz (1, 1, 0, 0)"),
                         HasSubstr("expected a unit quaternion")));
}

TEST(ScenarioErrors, MutuallyExclusiveKeys) {
  EXPECT_CFV_ERROR(
      Parse("part_a:\n  box: [1, 1, 1]\n  mesh: ../../meshes/cube.stl\n" + kPartB + kGenerate),
      ErrorCode::kInvalidScenario, HasSubstr("inline.yaml:3: part_a: give mesh or box, not both"));
  EXPECT_CFV_ERROR(Parse(kParts + "graph:\n  file: graph.json\n  generate: {auto_seeds: 1}\n"),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:7: graph: give file or generate, not both"));
}

TEST(ScenarioErrors, IntegerDomains) {
  EXPECT_CFV_ERROR(Parse(kMinimal + "verify: {samples: -3}\n"), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:7: verify.samples: expected an integer >= 0, got -3"));
  EXPECT_CFV_ERROR(Parse(kMinimal + "verify: {threads: -1}\n"), ErrorCode::kInvalidScenario,
                   HasSubstr("verify.threads: expected an integer >= 0, got -1"));
  EXPECT_CFV_ERROR(Parse(kMinimal + "verify: {seed: -1}\n"), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:7: verify.seed: expected an integer >= 0, got -1"));
  EXPECT_CFV_ERROR(Parse(kMinimal + "verify: {seed: 18446744073709551616}\n"),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("verify.seed: expected an integer >= 0 that fits in 64 bits"));
  EXPECT_CFV_ERROR(Parse(kMinimal + "verify: {samples: 3000000000}\n"), ErrorCode::kInvalidScenario,
                   HasSubstr("verify.samples: expected an integer <= 2147483647"));
  EXPECT_CFV_ERROR(Parse(kParts + "graph: {generate: {auto_seeds: -2}}\n"),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:5: graph.generate.auto_seeds: expected an integer >= 0"));
}

TEST(ScenarioErrors, ObstacleNames) {
  EXPECT_CFV_ERROR(Parse(kMinimal + "obstacles:\n  - {name: B, box: [1, 1, 1]}\n"),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:8: obstacles[0].name: the name 'B' is reserved"));
  EXPECT_CFV_ERROR(Parse(kMinimal + "obstacles:\n  - {name: t, box: [1, 1, 1]}\n"
                                    "  - {name: t, box: [1, 1, 1]}\n"),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:9: obstacles[1].name: duplicate obstacle name 't' "
                             "(first at line 8)"));
}

// moves_with_b: false unless given; a bool, named at its key otherwise.
TEST(Scenario, ObstacleMovesWithB) {
  const Scenario s = Parse(kMinimal +
                           "obstacles:\n  - {name: table, box: [1, 1, 1], "
                           "moves_with_b: true}\n  - {name: wall, box: [1, 1, 1]}\n");
  ASSERT_EQ(s.obstacles.size(), 2u);
  EXPECT_TRUE(s.obstacles[0].moves_with_b);
  EXPECT_FALSE(s.obstacles[1].moves_with_b);
  EXPECT_CFV_ERROR(Parse(kMinimal + "obstacles:\n  - {name: t, box: [1, 1, 1], moves_with_b: 3}\n"),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:8: obstacles[0].moves_with_b: expected"));
}

TEST(ScenarioErrors, ControllerKeys) {
  EXPECT_CFV_ERROR(
      Parse(kMinimal + "controller:\n  contact_tol: 1e-5\n"), ErrorCode::kInvalidScenario,
      AllOf(HasSubstr("inline.yaml:8: controller: unknown key 'contact_tol' "
                      "(expected contact_tolerance, influence_distance"),
            HasSubstr("relaxation_avoids_unintended, relaxation_second_try, adaptive_steps, "
                      "max_long_step)")));
  EXPECT_CFV_ERROR(Parse(kMinimal + "controller:\n  max_steps: 1.5\n"), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:8: controller.max_steps: expected an integer, got 1.5"));
  EXPECT_CFV_ERROR(Parse(kMinimal + "controller:\n  check_link_collisions: 1\n"),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:8: controller.check_link_collisions: expected true or "
                             "false, got 1"));
  EXPECT_CFV_ERROR(Parse(kMinimal + "controller:\n  goal_force: [1]\n"),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:8: controller.goal_force: expected a number, got a list "
                             "of 1 item"));
}

// ---- Models ----

// ---- The plan section ----

TEST(ScenarioPlan, ValuesAndDefaults) {
  const Scenario s = Parse(kMinimal +
                           "plan:\n"
                           "  home: [0, 0.5, 1, 0, -0.5, 2]\n"  // line 8
                           "  goal: 3\n"
                           "  max_acceleration: 2\n"
                           "  velocity_scaling: 0.25\n");
  ASSERT_TRUE(s.plan);
  ASSERT_TRUE(s.plan->home);
  EXPECT_EQ(s.plan->home->size(), 6);
  EXPECT_EQ((*s.plan->home)[5], 2.0);
  EXPECT_EQ(s.plan->home_where, Inline().string() + ":8");
  EXPECT_EQ(s.plan->goal_id, 3);
  EXPECT_FALSE(s.plan->goal_cf);
  EXPECT_EQ(s.plan->max_acceleration, std::vector<double>{2.0});
  EXPECT_EQ(s.plan->velocity_scaling, 0.25);
  EXPECT_EQ(s.plan->acceleration_scaling, 1.0);
  EXPECT_EQ(s.plan->clearance, 0.01);
  EXPECT_EQ(s.plan->compliant_speed, 0.01);
  EXPECT_FALSE(Parse(kMinimal).plan);
}

TEST(ScenarioPlan, GoalAsCfTextOrAsTheGraphFileWritesIt) {
  const Scenario text = Parse(kMinimal + "plan:\n  goal: '{face-face(f5,f8) edge-face(e2,f3)}'\n");
  const Scenario list = Parse(kMinimal +
                              "plan:\n  goal:\n    - {type: edge-face, a: e2, b: f3}\n"
                              "    - {type: face-face, a: f5, b: f8}\n");
  ASSERT_TRUE(text.plan->goal_cf);
  ASSERT_TRUE(list.plan->goal_cf);
  EXPECT_EQ(*text.plan->goal_cf, *list.plan->goal_cf);
  EXPECT_EQ(text.plan->goal_cf->ToString(), "{edge-face(e2,f3) face-face(f5,f8)}");
}

TEST(ScenarioPlanErrors, NameTheKey) {
  EXPECT_CFV_ERROR(Parse(kMinimal + "plan:\n  velocity_scaling: 1.5\n"),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:8: plan.velocity_scaling: expected a number in (0, 1], "
                             "got 1.5"));
  EXPECT_CFV_ERROR(Parse(kMinimal + "plan:\n  goal: '{face-face(e5,f8)}'\n"),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:8: plan.goal: expected a node id or a contact "
                             "formation: contact formation '{face-face(e5,f8)}': "
                             "'face-face(e5,f8)': a face-face contact cannot join e5 and f8"));
  EXPECT_CFV_ERROR(Parse(kMinimal + "plan:\n  max_acceleration: [1, -2]\n"),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:8: plan.max_acceleration[1]: expected a number > 0"));
  EXPECT_CFV_ERROR(Parse(kMinimal + "plan:\n  speed: 1\n"), ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:8: plan: unknown key 'speed'"));
}

TEST(ScenarioModels, HeldModelPlacesAByForwardKinematicsAndTheGrasp) {
  const Scenario s = LoadScenario(TestDir() / "full.yaml");
  const ScenarioModels m = BuildScenarioModels(s);
  ASSERT_TRUE(m.robot.has_value());
  EXPECT_EQ(m.robot->num_joints(), 6);
  EXPECT_EQ(m.robot->tip_link(), "tool0");
  ASSERT_TRUE(m.free && m.held);
  EXPECT_FALSE(m.free->held());
  EXPECT_TRUE(m.held->held());
  EXPECT_TRUE(m.free->X_WB().isApprox(Pose::Identity()));
  EXPECT_TRUE(m.held->X_WB().isApprox(s.X_base_B));
  EXPECT_TRUE(m.held->held()->X_tip_A().isApprox(s.X_tip_A));

  robot::RobotWorkspace ws(*m.robot);
  Eigen::MatrixXd qs(3, 6);
  qs << 0, 0, 0, 0, 0, 0,             //
      0.3, 0.4, 1.4, -0.2, 1.3, 0.5,  //
      -1.0, -0.3, 0.8, 2.0, -0.7, -1.5;
  for (int i = 0; i < qs.rows(); ++i) {
    const Eigen::VectorXd q = qs.row(i).transpose();
    const Pose X_base_tip = robot::ForwardKinematics(*m.robot, ws, q);
    const Pose expected = X_base_tip * s.X_tip_A;
    const Pose X_base_A = m.held->held()->PoseOfA(ws, q);
    EXPECT_TRUE(X_base_A.isApprox(expected, 1e-12)) << "q = " << q.transpose();
    // The grasp is 0.2 m along the tool axis.
    EXPECT_NEAR((X_base_A.translation() - X_base_tip.translation()).norm(), 0.2, 1e-12);
  }

  // Overrides reach both models; the rest are scaled defaults.
  for (const auto* model : {m.free.get(), m.held.get()}) {
    EXPECT_DOUBLE_EQ(model->params().contact_tolerance, 2e-5);
    EXPECT_DOUBLE_EQ(model->params().influence_distance, 10 * 2e-5);
    EXPECT_EQ(model->params().max_steps, 1000);
    EXPECT_FALSE(model->params().check_link_collisions);
  }

  // The mesh parts at scale 0.001: the peg is a few centimetres, not metres.
  const Eigen::AlignedBox3d box_a = m.a->poly().bounds_P();
  EXPECT_LT(box_a.diagonal().norm(), 0.5);
  EXPECT_GT(box_a.diagonal().norm(), 0.01);

  ASSERT_EQ(m.obstacles.size(), 1u);
  EXPECT_EQ(m.obstacles[0].name, "table");
  EXPECT_EQ(m.obstacles[0].shape.kind, robot::ShapeKind::kBox);
  EXPECT_TRUE(m.obstacles[0].shape.box_size.isApprox(Eigen::Vector3d(1.0, 1.0, 0.05)));
  EXPECT_TRUE(m.obstacles[0].X_base_object.isApprox(s.obstacles[0].X_base_O));
  // B, the table and the held A are bodies of the scene.
  bool has_b = false, has_table = false, has_a = false;
  for (int i = 0; i < m.held->held()->scene().num_bodies(); ++i) {
    has_b = has_b || m.held->held()->scene().body_name(i) == "B";
    has_table = has_table || m.held->held()->scene().body_name(i) == "table";
    has_a = has_a || m.held->held()->scene().body_name(i) == "A";
  }
  EXPECT_TRUE(has_b && has_table && has_a);
}

TEST(ScenarioModels, WithoutRobotOnlyTheFreeModel) {
  const ScenarioModels m = BuildScenarioModels(LoadScenario(TestDir() / "full.yaml"), false);
  EXPECT_FALSE(m.robot.has_value());
  EXPECT_FALSE(m.held);
  EXPECT_TRUE(m.obstacles.empty());
  ASSERT_TRUE(m.free);
  EXPECT_DOUBLE_EQ(m.free->params().contact_tolerance, 2e-5);
}

TEST(ScenarioModels, BoxPartIsScaledAndCentred) {
  const Scenario s = Parse(
      "part_a:\n  box: [0.02, 0.04, 0.06]\n  scale: 0.5\n"
      "part_b:\n  mesh: ../../parts/agh_peg_hole/4gon_box_t5mm.stl\n  scale: 0.001\n" +
      kGenerate + "controller: {contact_tolerance: 2e-5}\n");
  const ScenarioModels m = BuildScenarioModels(s);
  EXPECT_FALSE(m.held);
  EXPECT_EQ(m.a->poly().faces().size(), 6u);
  const Eigen::AlignedBox3d box = m.a->poly().bounds_P();
  EXPECT_TRUE(box.min().isApprox(Eigen::Vector3d(-0.005, -0.01, -0.015)));
  EXPECT_TRUE(box.max().isApprox(Eigen::Vector3d(0.005, 0.01, 0.015)));
  EXPECT_DOUBLE_EQ(m.free->params().contact_tolerance, 2e-5);
}

TEST(ScenarioModelsErrors, LowerLayerErrorsNameTheScenarioKey) {
  // A mesh that is not a closed solid: the mesh layer's code, prefixed with the key.
  EXPECT_CFV_ERROR(BuildScenarioModels(Parse("part_a:\n  mesh: ../../meshes/bad/cube_open.stl\n" +
                                             kPartB + kGenerate)),
                   ErrorCode::kInvalidMesh, HasSubstr("inline.yaml:2: part_a.mesh: "));
  // A tip link the URDF does not have.
  EXPECT_CFV_ERROR(BuildScenarioModels(
                       Parse("robot:\n  urdf: ../../robots/kuka361/kuka361.urdf\n  tip_link: hand\n"
                             "part_a:\n  box: [0.1, 0.1, 0.1]\n  grasp: {position: [0, 0, 0.2], "
                             "quaternion_wxyz: [1, 0, 0, 0]}\n" +
                             kPartB + kGenerate)),
                   ErrorCode::kInvalidRobot, HasSubstr("inline.yaml:2: robot: "));
  // An obstacle named like a link.
  EXPECT_CFV_ERROR(BuildScenarioModels(Parse(
                       kRobot +
                       "part_a:\n  box: [0.1, 0.1, 0.1]\n  grasp: {position: [0, 0, 0.2], "
                       "quaternion_wxyz: [1, 0, 0, 0]}\n" +
                       kPartB + kGenerate + "obstacles:\n  - {name: link_3, box: [1, 1, 1]}\n")),
                   ErrorCode::kInvalidScenario,
                   HasSubstr("inline.yaml:10: obstacles[0].name: 'link_3' is also the name of a "
                             "link of the robot"));
}

TEST(ScenarioModelsErrors, ControllerValuesAreCheckedAtTheirKey) {
  // Given explicitly and out of its domain.
  EXPECT_CFV_ERROR(BuildScenarioModels(Parse(kMinimal + "controller:\n  contact_tolerance: 1e-5\n"
                                                        "  influence_distance: 5e-6\n")),
                   ErrorCode::kInvalidArgument,
                   HasSubstr("inline.yaml:9: controller.influence_distance: expected a value > "
                             "contact_tolerance"));
  // Not given, but its default no longer fits the values given.
  EXPECT_CFV_ERROR(BuildScenarioModels(Parse(kMinimal + "controller:\n  contact_tolerance: 1e-5\n"
                                                        "  relaxation_rest_length: 2e-5\n")),
                   ErrorCode::kInvalidArgument,
                   HasSubstr("inline.yaml:7: controller: break_distance (not given"));
  // The redundant arm's null-space gain: 0 is off, below 0 an error.
  EXPECT_CFV_ERROR(BuildScenarioModels(Parse(kMinimal + "controller:\n  null_space_gain: -1\n")),
                   ErrorCode::kInvalidArgument,
                   HasSubstr("inline.yaml:8: controller.null_space_gain: expected a finite value "
                             ">= 0, got -1"));
  const ScenarioModels off =
      BuildScenarioModels(Parse(kMinimal + "controller:\n  null_space_gain: 0\n"));
  EXPECT_EQ(off.free->params().null_space_gain, 0.0);
}

}  // namespace
}  // namespace cfverify::scenario
