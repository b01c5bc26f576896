#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace cfverify::geometry {

// A triangle soup or indexed triangle mesh as read from a file, in the part's own frame P
// (metres after scaling). Triangles index `vertices_P`, counter-clockwise seen from outside.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices_P;
  std::vector<std::array<int, 3>> triangles;
  std::string source;  // file name or "box", for messages
};

// Reads STL (ASCII or binary), OBJ, PLY or OFF through assimp and multiplies every coordinate
// by `scale` (0.001 for millimetre files). No welding or repair happens here.
// Throws Error: kInvalidArgument (scale not finite and > 0), kFileNotFound, kUnknownFormat
// (extension not supported), kParseError (assimp could not read it), kEmptyMesh (no
// triangles), kInvalidMesh (non-finite coordinates, naming the vertex, or line/point
// primitives), kLimitExceeded (a file or mesh beyond `limits`).
struct MeshLimits {
  std::uintmax_t max_file_bytes = 1024 * (std::uintmax_t{1} << 20);  // 1 GiB
  int max_triangles = 20'000'000;  // after triangulation; about 1 GiB of binary STL
};
TriangleMesh LoadTriangleMesh(const std::filesystem::path& path, double scale = 1.0,
                              const MeshLimits& limits = {});

// The file extensions LoadTriangleMesh accepts, lower case without the dot.
const std::vector<std::string>& SupportedMeshExtensions();

// A box with full side lengths `size` (metres), centred on its frame, 12 triangles.
// Throws Error(kInvalidArgument) unless every side is finite and > 0.
TriangleMesh MakeBoxMesh(const Eigen::Vector3d& size);

// A sphere of radius r (metres) centred on its frame: the icosahedron subdivided `levels`
// times, 20 * 4^levels triangles, vertices on the sphere. Throws Error(kInvalidArgument) unless
// r is finite and > 0 and levels is in [0, 10].
TriangleMesh MakeIcosphereMesh(double r, int levels);

}  // namespace cfverify::geometry
