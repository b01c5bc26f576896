#include "cfverify/geometry/triangle_mesh.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"

namespace cfverify::geometry {
namespace {

void CheckScale(double scale, const std::string& where) {
  if (!std::isfinite(scale) || scale <= 0.0) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat(where, ": scale must be a finite number > 0, got ", scale));
  }
}

// Appends the triangles of `node` and its children, in scene coordinates.
void CollectNode(const aiScene& scene, const aiNode& node, const aiMatrix4x4& X_parent,
                 double scale, TriangleMesh& mesh, const std::string& file) {
  const aiMatrix4x4 X = X_parent * node.mTransformation;
  for (unsigned k = 0; k < node.mNumMeshes; ++k) {
    const aiMesh& m = *scene.mMeshes[node.mMeshes[k]];
    if (m.mPrimitiveTypes & (aiPrimitiveType_POINT | aiPrimitiveType_LINE)) {
      throw Error(ErrorCode::kInvalidMesh,
                  StrCat(file, ": mesh '", m.mName.C_Str(),
                         "' has point or line primitives; expected a closed triangle surface"));
    }
    const int base = static_cast<int>(mesh.vertices_P.size());
    for (unsigned i = 0; i < m.mNumVertices; ++i) {
      const aiVector3D v = X * m.mVertices[i];
      const Eigen::Vector3d p(v.x, v.y, v.z);
      if (!p.allFinite()) {
        throw Error(ErrorCode::kInvalidMesh,
                    StrCat(file, ": vertex ", i, " of mesh '", m.mName.C_Str(),
                           "' has a non-finite coordinate ", FormatVector(p)));
      }
      mesh.vertices_P.push_back(p * scale);
    }
    for (unsigned f = 0; f < m.mNumFaces; ++f) {
      const aiFace& face = m.mFaces[f];
      if (face.mNumIndices != 3) continue;  // only after triangulation; points/lines rejected
      mesh.triangles.push_back({base + static_cast<int>(face.mIndices[0]),
                                base + static_cast<int>(face.mIndices[1]),
                                base + static_cast<int>(face.mIndices[2])});
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) {
    CollectNode(scene, *node.mChildren[c], X, scale, mesh, file);
  }
}

// assimp's PLY reader loops forever on some malformed headers (an unknown property type, found
// by fuzzing), so the header is checked here first: the grammar of the PLY format, line by
// line up to end_header. Throws Error(kParseError) naming the line.
void CheckPlyHeader(const std::filesystem::path& path, const std::string& file) {
  static const std::vector<std::string> kTypes = {
      "char", "uchar", "short", "ushort", "int",   "uint",   "float",   "double",
      "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
  auto is_type = [](const std::string& t) {
    return std::find(kTypes.begin(), kTypes.end(), t) != kTypes.end();
  };
  auto fail = [&](int line, const std::string& what) {
    throw Error(ErrorCode::kParseError, StrCat(file, ":", line, ": invalid PLY header: ", what));
  };
  std::ifstream in(path, std::ios::binary);
  std::string text;
  bool element_seen = false;
  for (int line = 1; std::getline(in, text); ++line) {
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (line > 10000) fail(line, "no end_header in the first 10000 lines");
    std::istringstream words(text);
    std::string keyword;
    words >> keyword;
    if (line == 1) {
      if (keyword != "ply") fail(line, "expected 'ply'");
      continue;
    }
    if (keyword == "end_header") return;
    if (keyword == "comment" || keyword == "obj_info") continue;
    std::vector<std::string> rest;
    for (std::string w; words >> w;) rest.push_back(w);
    if (keyword == "format") {
      const bool known =
          !rest.empty() && (rest[0] == "ascii" || rest[0] == "binary_little_endian" ||
                            rest[0] == "binary_big_endian");
      if (!known || rest.size() != 2) fail(line, StrCat("unknown format line '", text, "'"));
    } else if (keyword == "element") {
      const bool count_ok = rest.size() == 2 && !rest[1].empty() &&
                            std::all_of(rest[1].begin(), rest[1].end(),
                                        [](unsigned char c) { return std::isdigit(c) != 0; });
      if (!count_ok) fail(line, StrCat("expected 'element NAME COUNT', got '", text, "'"));
      element_seen = true;
    } else if (keyword == "property") {
      if (!element_seen) fail(line, "a property before any element");
      const bool ok =
          (rest.size() == 2 && is_type(rest[0])) ||
          (rest.size() == 4 && rest[0] == "list" && is_type(rest[1]) && is_type(rest[2]));
      if (!ok)
        fail(line, StrCat("expected 'property TYPE NAME' or 'property list TYPE TYPE NAME', "
                          "got '",
                          text, "'"));
    } else {
      fail(line, StrCat("unknown line '", text, "'"));
    }
  }
  fail(0, "no end_header");
}

}  // namespace

const std::vector<std::string>& SupportedMeshExtensions() {
  static const std::vector<std::string> kExtensions = {"stl", "obj", "ply", "off", "dae"};
  return kExtensions;
}

TriangleMesh LoadTriangleMesh(const std::filesystem::path& path, double scale) {
  const std::string file = path.string();
  CheckScale(scale, file);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw Error(ErrorCode::kFileNotFound, StrCat(file, ": no such file"));
  }
  if (!std::ifstream(path).good()) {
    throw Error(ErrorCode::kFileNotFound, StrCat(file, ": cannot be opened for reading"));
  }
  if (std::filesystem::file_size(path, ec) == 0) {
    throw Error(ErrorCode::kEmptyMesh, StrCat(file, ": the file is empty"));
  }
  std::string ext = path.extension().string();
  if (!ext.empty()) ext = ext.substr(1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  const auto& supported = SupportedMeshExtensions();
  if (std::find(supported.begin(), supported.end(), ext) == supported.end()) {
    throw Error(ErrorCode::kUnknownFormat, StrCat(file, ": unknown mesh format '.", ext,
                                                  "' (supported: stl, obj, ply, off, dae)"));
  }

  if (ext == "ply") CheckPlyHeader(path, file);

  Assimp::Importer importer;
  // Keep assimp's own welding off: the B-rep builder welds with a size-relative tolerance.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, 0);
  const aiScene* scene = importer.ReadFile(file, aiProcess_Triangulate | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw Error(ErrorCode::kParseError,
                StrCat(file, ": cannot be read as ", ext, ": ", importer.GetErrorString()));
  }
  TriangleMesh mesh;
  mesh.source = file;
  CollectNode(*scene, *scene->mRootNode, aiMatrix4x4(), scale, mesh, file);
  if (mesh.triangles.empty()) {
    throw Error(ErrorCode::kEmptyMesh, StrCat(file, ": the mesh has no triangles"));
  }
  return mesh;
}

TriangleMesh MakeBoxMesh(const Eigen::Vector3d& size) {
  if (!size.allFinite() || (size.array() <= 0.0).any()) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat("box: every side length must be finite and > 0, got ", FormatVector(size)));
  }
  TriangleMesh mesh;
  mesh.source = "box";
  const Eigen::Vector3d h = 0.5 * size;
  for (int i = 0; i < 8; ++i) {
    mesh.vertices_P.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                                 (i & 4) ? h.z() : -h.z());
  }
  // Two triangles per side, counter-clockwise seen from outside.
  mesh.triangles = {{0, 2, 3}, {0, 3, 1},   // -z
                    {4, 5, 7}, {4, 7, 6},   // +z
                    {0, 1, 5}, {0, 5, 4},   // -y
                    {2, 6, 7}, {2, 7, 3},   // +y
                    {0, 4, 6}, {0, 6, 2},   // -x
                    {1, 3, 7}, {1, 7, 5}};  // +x
  return mesh;
}

}  // namespace cfverify::geometry
