#pragma once

#include <string>
#include <string_view>

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

namespace cfverify {

// A rigid transform. Named with monogram notation: X_WA is the pose of frame A in frame W, so
// p_W = X_WA * p_A.
using Pose = Eigen::Isometry3d;

// A quaternion whose norm differs from 1 by more than this is rejected as a user error; closer
// ones are normalised (text and JSON carry about 6-17 digits).
inline constexpr double kQuaternionNormTolerance = 1e-3;

// Builds a pose from a position and a quaternion given in w, x, y, z order. Throws
// Error(kInvalidArgument) on a non-finite value or a quaternion whose norm is off by more than
// kQuaternionNormTolerance; `where` prefixes the message ("--pose-a", "node 3 config", ...).
Pose MakePose(const Eigen::Vector3d& position, const Eigen::Vector4d& quaternion_wxyz,
              std::string_view where);

// Parses the command-line form "x y z qw qx qy qz" (metres, unit quaternion).
Pose ParsePose(std::string_view text, std::string_view where);

// The JSON/YAML form {"position": [x, y, z], "quaternion_wxyz": [w, x, y, z]}.
nlohmann::json PoseToJson(const Pose& X);
Pose PoseFromJson(const nlohmann::json& j, std::string_view where);

// "x y z qw qx qy qz" with full precision (round-trips through ParsePose).
std::string FormatPose(const Pose& X);

}  // namespace cfverify
