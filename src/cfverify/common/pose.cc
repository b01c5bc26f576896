#include "cfverify/common/pose.h"

#include <cmath>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/common/parse.h"

namespace cfverify {

Pose MakePose(const Eigen::Vector3d& position, const Eigen::Vector4d& quaternion_wxyz,
              std::string_view where) {
  if (!position.allFinite() || !quaternion_wxyz.allFinite()) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat(where, ": pose has a non-finite value (position ", FormatVector(position),
                       ", quaternion_wxyz ", FormatVector(quaternion_wxyz), ")"));
  }
  const double norm = quaternion_wxyz.norm();
  if (std::abs(norm - 1.0) > kQuaternionNormTolerance) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat(where, ": quaternion_wxyz ", FormatVector(quaternion_wxyz), " has norm ",
                       norm, "; expected a unit quaternion (w, x, y, z)"));
  }
  const Eigen::Quaterniond q(quaternion_wxyz[0], quaternion_wxyz[1], quaternion_wxyz[2],
                             quaternion_wxyz[3]);
  Pose X = Pose::Identity();
  X.linear() = q.normalized().toRotationMatrix();
  X.translation() = position;
  return X;
}

Pose ParsePose(std::string_view text, std::string_view where) {
  const std::vector<double> values = ParseNumbers(text, where);
  if (values.size() != 7) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat(where, ": expected 7 numbers \"x y z qw qx qy qz\", got ", values.size(),
                       " in \"", text, "\""));
  }
  return MakePose({values[0], values[1], values[2]}, {values[3], values[4], values[5], values[6]},
                  where);
}

nlohmann::json PoseToJson(const Pose& X) {
  const Eigen::Quaterniond q(X.linear());
  const Eigen::Vector3d p = X.translation();
  return {{"position", {p.x(), p.y(), p.z()}}, {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

namespace {

template <int N>
Eigen::Matrix<double, N, 1> ReadArray(const nlohmann::json& j, const char* key,
                                      std::string_view where) {
  if (!j.is_object() || !j.contains(key)) {
    throw Error(ErrorCode::kParseError, StrCat(where, ": pose has no '", key, "'"));
  }
  const nlohmann::json& a = j.at(key);
  if (!a.is_array() || a.size() != N) {
    throw Error(ErrorCode::kParseError,
                StrCat(where, ": '", key, "' must be an array of ", N, " numbers, got ", a.dump()));
  }
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) {
    if (!a[i].is_number()) {
      throw Error(ErrorCode::kParseError,
                  StrCat(where, ": '", key, "'[", i, "] is not a number: ", a[i].dump()));
    }
    v[i] = a[i].get<double>();
  }
  return v;
}

}  // namespace

Pose PoseFromJson(const nlohmann::json& j, std::string_view where) {
  return MakePose(ReadArray<3>(j, "position", where), ReadArray<4>(j, "quaternion_wxyz", where),
                  where);
}

std::string FormatPose(const Pose& X) {
  const Eigen::Quaterniond q(X.linear());
  const Eigen::Vector3d p = X.translation();
  return StrCat(p.x(), " ", p.y(), " ", p.z(), " ", q.w(), " ", q.x(), " ", q.y(), " ", q.z());
}

}  // namespace cfverify
