#include "cfverify/robot/robot_model.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cfverify/common/error.h"
#include "cfverify/robot/test_util.h"

namespace cfverify::robot {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::Kr16;
using testing::Kr16Urdf;
using testing::Kuka361;
using testing::ReadFile;
using testing::ReplaceOnce;

// Runs `f`, expects a cfverify::Error with `code` whose message contains every substring.
template <typename F>
void ExpectError(F&& f, ErrorCode code, std::initializer_list<std::string> substrings) {
  try {
    f();
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(ErrorCodeName(e.code()), ErrorCodeName(code)) << e.what();
    for (const std::string& s : substrings) EXPECT_THAT(e.what(), HasSubstr(s));
  }
}

// A minimal two-joint URDF; `joint2` is spliced in as the second joint's XML.
std::string TwoJointUrdf(const std::string& joint2_type, const std::string& joint2_limit) {
  return R"(<robot name="two">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type=")" +
         joint2_type + R"("><parent link="b"/><child link="c"/>
    <origin xyz="1 0 0"/><axis xyz="0 1 0"/>)" +
         joint2_limit + R"(</joint>
</robot>)";
}

TEST(RobotModel, LoadsKr16WithItsUrdfNumbers) {
  const RobotModel& m = Kr16();
  EXPECT_EQ(m.name(), "kuka_kr16_2");
  EXPECT_EQ(m.base_link(), "base_link");
  EXPECT_EQ(m.tip_link(), "tool0");  // the other leaf, `base`, hangs off through a fixed joint
  ASSERT_EQ(m.num_joints(), 6);
  EXPECT_EQ(m.joints()[0].name, "joint_a1");
  EXPECT_EQ(m.joints()[5].name, "joint_a6");
  EXPECT_TRUE(m.joints()[0].axis_J.isApprox(Eigen::Vector3d(0, 0, -1)));
  EXPECT_TRUE(m.joints()[3].axis_J.isApprox(Eigen::Vector3d(-1, 0, 0)));
  EXPECT_DOUBLE_EQ(m.lower_limits()[1], -2.70526034059);
  EXPECT_DOUBLE_EQ(m.upper_limits()[1], 0.610865238198);
  EXPECT_DOUBLE_EQ(m.upper_limits()[5], 6.10865238198);
  for (const JointInfo& j : m.joints()) EXPECT_EQ(j.type, JointType::kRevolute);
}

TEST(RobotModel, Kr16CollisionMeshesResolveThroughPackageUrlAndVisualsAreIgnored) {
  const RobotModel& m = Kr16();
  // base_link + link_1..6 each have one collision STL; tool0 and base have none. The visual
  // .dae files do not exist in the repository, which must not matter.
  ASSERT_EQ(m.collision_shapes().size(), 7u);
  for (const CollisionShapeInfo& s : m.collision_shapes()) {
    EXPECT_EQ(s.kind, ShapeKind::kMesh);
    EXPECT_GT(s.num_triangles, 300);
    EXPECT_TRUE(fs::exists(s.source)) << s.source;
    EXPECT_THAT(s.source, HasSubstr("kuka_kr16_support/meshes/kr16_2/collision/"));
  }
  const int base = m.FindLink("base");
  ASSERT_GE(base, 0);
  EXPECT_EQ(m.links()[base].body, 0);
  EXPECT_FALSE(m.links()[base].on_chain);
  EXPECT_EQ(m.links()[m.tip_link_index()].name, "tool0");
  EXPECT_EQ(m.links()[m.tip_link_index()].body, 6);
}

TEST(RobotModel, LoadsKuka361) {
  const RobotModel& m = Kuka361();
  EXPECT_EQ(m.base_link(), "base_link");
  EXPECT_EQ(m.tip_link(), "tool0");
  ASSERT_EQ(m.num_joints(), 6);
  EXPECT_NEAR(m.upper_limits()[0], 191.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(m.upper_limits()[4], 120.0 * M_PI / 180.0, 1e-12);
  EXPECT_EQ(m.collision_shapes().size(), 9u);
}

// The UR5e's and the Panda's URDFs reference visual .dae meshes that are not in the repository;
// visuals are never read, so both load with their collision meshes only.
TEST(RobotModel, LoadsUr5eAndPandaWithoutTheirVisualMeshes) {
  const RobotModel& ur = testing::Ur5e();
  EXPECT_EQ(ur.base_link(), "base_link");
  EXPECT_EQ(ur.tip_link(), "tool0");
  EXPECT_EQ(ur.collision_shapes().size(), 7u);
  const RobotModel& panda = testing::Panda();
  EXPECT_EQ(panda.base_link(), "panda_link0");
  EXPECT_EQ(panda.tip_link(), "panda_link8");
  EXPECT_EQ(panda.collision_shapes().size(), 8u);
  for (const RobotModel* m : {&ur, &panda}) {
    for (const CollisionShapeInfo& shape : m->collision_shapes()) {
      EXPECT_EQ(shape.kind, ShapeKind::kMesh);
      EXPECT_TRUE(fs::is_regular_file(shape.source)) << shape.source;
    }
    const std::string urdf = ReadFile(m->source());
    EXPECT_NE(urdf.find("/visual/"), std::string::npos);  // referenced, and absent:
  }
  EXPECT_FALSE(fs::exists(testing::Ur5eUrdf().parent_path() / "ur_description/meshes/ur5e/visual"));
  EXPECT_FALSE(fs::exists(testing::PandaUrdf().parent_path() / "franka_description/meshes/visual"));
}

TEST(RobotModel, DetectsClosedFormGeometryOfKr16) {
  const RobotModel& m = Kr16();
  ASSERT_EQ(m.ik_kind(), IkKind::kClosedForm) << m.ik_reason();
  const ClosedFormIkInfo& info = m.closed_form_info();
  EXPECT_TRUE(info.shoulder_axes_perpendicular);
  EXPECT_NEAR(info.shoulder_offset, 0.26, 1e-12);
  EXPECT_NEAR(info.upper_arm, 0.68, 1e-12);
  EXPECT_NEAR(info.forearm, std::hypot(0.67, 0.035), 1e-12);
  EXPECT_NEAR(info.elbow_offset, 0.035, 1e-12);
  EXPECT_NEAR(info.lateral_offset, 0.0, 1e-12);
  EXPECT_TRUE(info.wrist_centre_base.isApprox(Eigen::Vector3d(1.61, 0, 0.64), 1e-12));
}

TEST(RobotModel, DetectsClosedFormGeometryOfKuka361) {
  const RobotModel& m = Kuka361();
  ASSERT_EQ(m.ik_kind(), IkKind::kClosedForm) << m.ik_reason();
  const ClosedFormIkInfo& info = m.closed_form_info();
  EXPECT_TRUE(info.shoulder_axes_perpendicular);
  EXPECT_NEAR(info.shoulder_offset, 0.0, 1e-12);
  EXPECT_NEAR(info.upper_arm, 0.48, 1e-12);
  EXPECT_NEAR(info.forearm, 0.645, 1e-12);
  EXPECT_NEAR(info.elbow_offset, 0.0, 1e-12);
  EXPECT_TRUE(info.wrist_centre_base.isApprox(Eigen::Vector3d(0, 0, 2.145), 1e-12));
}

TEST(RobotModel, NonSphericalWristFallsBackToNumerical) {
  // Shift joint 5 sideways: axes 4 and 5 no longer meet.
  const std::string urdf =
      ReplaceOnce(ReadFile(testing::Kuka361Urdf()), R"(<origin xyz="0 0 0.345" rpy="0 0 0"/>)",
                  R"(<origin xyz="0 0.05 0.345" rpy="0 0 0"/>)");
  RobotLoadOptions options;
  options.load_collision = false;
  const RobotModel m = RobotModel::FromUrdfString(urdf, testing::DataDir(), options);
  EXPECT_EQ(m.ik_kind(), IkKind::kNumerical);
  EXPECT_THAT(m.ik_reason(), HasSubstr("do not meet"));
}

TEST(RobotModel, FiveJointChainFallsBackToNumerical) {
  RobotLoadOptions options;
  options.tip_link = "link_5";
  const RobotModel m = RobotModel::FromUrdfFile(testing::Kuka361Urdf(), options);
  EXPECT_EQ(m.num_joints(), 5);
  EXPECT_EQ(m.ik_kind(), IkKind::kNumerical);
  EXPECT_THAT(m.ik_reason(), HasSubstr("6 revolute joints"));
}

TEST(RobotModel, ChainCanStartAboveTheRoot) {
  RobotLoadOptions options;
  options.base_link = "link_2";
  options.tip_link = "link_5";
  const RobotModel m = RobotModel::FromUrdfFile(Kr16Urdf(), options);
  EXPECT_EQ(m.num_joints(), 3);
  EXPECT_EQ(m.joints()[0].name, "joint_a3");
  EXPECT_EQ(m.links()[0].name, "link_2");
}

TEST(RobotModel, ContinuousJointHasInfiniteLimits) {
  const RobotModel m =
      RobotModel::FromUrdfString(TwoJointUrdf("continuous", ""), fs::temp_directory_path());
  ASSERT_EQ(m.num_joints(), 2);
  EXPECT_EQ(m.joints()[1].type, JointType::kContinuous);
  EXPECT_EQ(m.lower_limits()[1], -std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.upper_limits()[1], std::numeric_limits<double>::infinity());
  EXPECT_TRUE(m.IsWithinLimits(Eigen::Vector2d(0.5, 100.0)));
  EXPECT_FALSE(m.IsWithinLimits(Eigen::Vector2d(1.5, 0.0)));
}

TEST(RobotModel, PrismaticJointIsLoaded) {
  const RobotModel m = RobotModel::FromUrdfString(
      TwoJointUrdf("prismatic", R"(<limit lower="0" upper="0.5" effort="1" velocity="1"/>)"),
      fs::temp_directory_path());
  EXPECT_EQ(m.joints()[1].type, JointType::kPrismatic);
  EXPECT_EQ(m.upper_limits()[1], 0.5);
  EXPECT_EQ(m.ik_kind(), IkKind::kNumerical);
}

TEST(ResolveUrdfResource, PackageUrlSearchesOptionThenUrdfFolder) {
  const fs::path kr16_dir = Kr16Urdf().parent_path();
  const std::string uri = "package://kuka_kr16_support/meshes/kr16_2/collision/link_1.stl";
  // From the URDF's own folder.
  EXPECT_FALSE(ResolveUrdfResource(uri, kr16_dir, {}).empty());
  // Not from an unrelated folder...
  std::vector<fs::path> tried;
  EXPECT_TRUE(ResolveUrdfResource(uri, fs::temp_directory_path(), {}, &tried).empty());
  EXPECT_FALSE(tried.empty());
  // ...unless the package path option names the folder holding the package, or the package.
  EXPECT_FALSE(ResolveUrdfResource(uri, fs::temp_directory_path(), {kr16_dir}).empty());
  EXPECT_FALSE(ResolveUrdfResource(uri, fs::temp_directory_path(), {kr16_dir / "kuka_kr16_support"})
                   .empty());
}

TEST(ResolveUrdfResource, RelativeAndFileUrls) {
  const fs::path kr16_dir = Kr16Urdf().parent_path();
  EXPECT_FALSE(ResolveUrdfResource("kr16_2.urdf", kr16_dir, {}).empty());
  EXPECT_FALSE(ResolveUrdfResource("file://" + Kr16Urdf().string(), "/", {}).empty());
  EXPECT_TRUE(ResolveUrdfResource("nope.stl", kr16_dir, {}).empty());
}

TEST(RobotModel, PackagePathOptionIsUsedForUrdfOutsideItsFolder) {
  // The KR16 URDF text loaded as if it lived elsewhere: only the option finds its meshes.
  const std::string urdf = ReadFile(Kr16Urdf());
  EXPECT_THROW(RobotModel::FromUrdfString(urdf, fs::temp_directory_path()), Error);
  RobotLoadOptions options;
  options.package_paths = {Kr16Urdf().parent_path()};
  const RobotModel m = RobotModel::FromUrdfString(urdf, fs::temp_directory_path(), options);
  EXPECT_EQ(m.collision_shapes().size(), 7u);
}

// --- Bad input ------------------------------------------------------------------------------

TEST(RobotModelErrors, MissingUrdfFile) {
  ExpectError([] { RobotModel::FromUrdfFile("/nonexistent/robot.urdf"); }, ErrorCode::kFileNotFound,
              {"/nonexistent/robot.urdf", "no such URDF file"});
}

TEST(RobotModelErrors, MalformedXml) {
  ExpectError([] { RobotModel::FromUrdfString("<robot name='x'><link name='a'>", "."); },
              ErrorCode::kParseError, {"malformed URDF"});
  ExpectError([] { RobotModel::FromUrdfString("this is not xml", ".", {}, "junk.urdf"); },
              ErrorCode::kParseError, {"junk.urdf", "malformed URDF"});
}

TEST(RobotModelErrors, UrdfWithUnknownParentLink) {
  const std::string urdf = R"(<robot name="x"><link name="a"/><link name="b"/>
    <joint name="j" type="fixed"><parent link="zz"/><child link="b"/></joint></robot>)";
  ExpectError([&] { RobotModel::FromUrdfString(urdf, "."); }, ErrorCode::kParseError,
              {"malformed URDF", "zz"});
}

TEST(RobotModelErrors, MissingMeshNamesLinkAndPath) {
  const std::string urdf =
      ReplaceOnce(ReadFile(Kr16Urdf()), "collision/link_3.stl", "collision/link_3_missing.stl");
  ExpectError(
      [&] { RobotModel::FromUrdfString(urdf, Kr16Urdf().parent_path()); }, ErrorCode::kFileNotFound,
      {"link 'link_3'", "package://kuka_kr16_support/meshes/kr16_2/collision/link_3_missing.stl",
       "not found", "tried:"});
}

TEST(RobotModelErrors, NoChainBetweenLinks) {
  RobotLoadOptions options;
  options.base_link = "link_3";
  options.tip_link = "link_1";
  ExpectError([&] { RobotModel::FromUrdfFile(Kr16Urdf(), options); }, ErrorCode::kInvalidRobot,
              {"no chain from base link 'link_3' to tip link 'link_1'"});
}

TEST(RobotModelErrors, UnknownLinkName) {
  RobotLoadOptions options;
  options.tip_link = "flange";
  ExpectError([&] { RobotModel::FromUrdfFile(Kr16Urdf(), options); }, ErrorCode::kInvalidRobot,
              {"no link named 'flange'", "tip link", "'tool0'"});
}

TEST(RobotModelErrors, SeveralLeavesWithoutTipChoice) {
  const std::string urdf = R"(<robot name="fork"><link name="a"/><link name="b"/><link name="c"/>
    <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    <joint name="j2" type="revolute"><parent link="a"/><child link="c"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>)";
  ExpectError([&] { RobotModel::FromUrdfString(urdf, "."); }, ErrorCode::kInvalidRobot,
              {"several leaf links", "'b'", "'c'", "--tip"});
}

TEST(RobotModelErrors, RevoluteJointWithoutLimitElement) {
  // urdfdom itself rejects it; its message is quoted.
  ExpectError([] { RobotModel::FromUrdfString(TwoJointUrdf("revolute", ""), "."); },
              ErrorCode::kParseError, {"malformed URDF", "j2", "does not specify limits"});
}

TEST(RobotModelErrors, RevoluteJointWithLimitElementButNoBounds) {
  // urdfdom reads <limit effort velocity/> as lower = upper = 0: treated as missing.
  ExpectError(
      [] {
        RobotModel::FromUrdfString(TwoJointUrdf("revolute", R"(<limit effort="1" velocity="1"/>)"),
                                   ".");
      },
      ErrorCode::kInvalidRobot, {"joint 'j2'", "revolute", "no position limits"});
}

TEST(RobotModelErrors, InvertedLimits) {
  ExpectError(
      [] {
        RobotModel::FromUrdfString(
            TwoJointUrdf("revolute", R"(<limit lower="1" upper="-1" effort="1" velocity="1"/>)"),
            ".");
      },
      ErrorCode::kInvalidRobot, {"joint 'j2'", "not an interval"});
}

TEST(RobotModelErrors, NonPositivePrimitiveSize) {
  const std::string urdf = ReplaceOnce(ReadFile(testing::Kuka361Urdf()),
                                       R"(<sphere radius="0.075"/>)", R"(<sphere radius="0"/>)");
  ExpectError([&] { RobotModel::FromUrdfString(urdf, "."); }, ErrorCode::kInvalidRobot,
              {"link 'link_5'", "sphere radius"});
}

TEST(RobotModelErrors, WrongNumberOfJointValues) {
  ExpectError([] { Kr16().CheckJointVector(Eigen::VectorXd::Zero(5)); },
              ErrorCode::kInvalidArgument, {"expected 6 joint values, got 5"});
}

TEST(RobotModelErrors, NaNJointValue) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q[2] = std::nan("");
  ExpectError([&] { Kr16().CheckJointVector(q, "--q"); }, ErrorCode::kInvalidArgument,
              {"--q", "joint value 3 (joint_a3) is not finite"});
}

}  // namespace
}  // namespace cfverify::robot
