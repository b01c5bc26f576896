#include "cfverify/common/pose.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/parse.h"

namespace cfverify {
namespace {

using ::testing::HasSubstr;

TEST(ParsePose, QuaternionIsReadInWxyzOrder) {
  // 90 degrees about z: (w, x, y, z) = (cos 45, 0, 0, sin 45).
  const double s = std::sqrt(0.5);
  const Pose X = ParsePose("1 2 3 " + std::to_string(s) + " 0 0 " + std::to_string(s), "test");
  EXPECT_TRUE(X.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE((X.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-6));
}

TEST(ParsePose, NearUnitQuaternionIsNormalised) {
  const Pose X = ParsePose("0 0 0 1.0001 0 0 0", "test");
  EXPECT_NEAR((X.linear() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
}

TEST(ParsePose, RejectsFarFromUnitQuaternion) {
  try {
    ParsePose("0 0 0 2 0 0 0", "--pose-a");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    EXPECT_THAT(e.what(), HasSubstr("--pose-a"));
    EXPECT_THAT(e.what(), HasSubstr("norm 2"));
  }
}

TEST(ParsePose, RejectsNaNAndWrongCount) {
  EXPECT_THROW(ParsePose("nan 0 0 1 0 0 0", "p"), Error);
  EXPECT_THROW(ParsePose("0 0 0 1 0 0", "p"), Error);
  EXPECT_THROW(ParsePose("0 0 zero 1 0 0 0", "p"), Error);
}

TEST(ParseNumbers, AcceptsSpacesAndCommasAndNamesTheBadToken) {
  EXPECT_EQ(ParseNumbers("1, -2e-3 3", "q"), (std::vector<double>{1, -2e-3, 3}));
  EXPECT_TRUE(ParseNumbers("  ", "q").empty());
  try {
    ParseNumbers("1 2x 3", "--q");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("--q: '2x' is not a number"));
  }
}

TEST(PoseJson, RoundTrips) {
  const Pose X = MakePose({0.1, -0.2, 0.3}, Eigen::Vector4d(0.5, 0.5, -0.5, 0.5), "test");
  const Pose Y = PoseFromJson(PoseToJson(X), "test");
  EXPECT_TRUE(X.isApprox(Y, 1e-15));
  const Pose Z = ParsePose(FormatPose(X), "test");
  EXPECT_TRUE(X.isApprox(Z, 1e-15));
}

TEST(PoseJson, MissingKeyNamesIt) {
  const auto j = nlohmann::json::parse(R"({"position": [0, 0, 0]})");
  try {
    PoseFromJson(j, "node 3 config");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("node 3 config"));
    EXPECT_THAT(e.what(), HasSubstr("quaternion_wxyz"));
  }
}

}  // namespace
}  // namespace cfverify
