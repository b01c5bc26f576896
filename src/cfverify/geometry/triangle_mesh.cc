#include "cfverify/geometry/triangle_mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include <assimp/scene.h>
#include <Eigen/Geometry>
#include <assimp/Importer.hpp>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/common/read_file.h"

namespace cfverify::geometry {
namespace {

void CheckScale(double scale, const std::string& where) {
  if (!std::isfinite(scale) || scale <= 0.0) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat(where, ": scale must be a finite number > 0, got ", scale));
  }
}

// Appends the triangles of a planar polygon (vertex indices into p, in order) by ear clipping
// in the polygon's plane (Newell's normal), so that non-convex faces of OBJ, PLY and OFF files
// are cut correctly. assimp's own triangulation is not used: on some malformed files an
// assertion in it aborts the process (found by fuzzing).
void TriangulatePolygon(const std::vector<Eigen::Vector3d>& p, std::vector<int> polygon,
                        std::vector<std::array<int, 3>>& triangles) {
  if (polygon.size() == 3) {
    triangles.push_back({polygon[0], polygon[1], polygon[2]});
    return;
  }
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < polygon.size(); ++i) {
    n += p[polygon[i]].cross(p[polygon[(i + 1) % polygon.size()]]);
  }
  auto convex = [&](int a, int b, int c) { return (p[b] - p[a]).cross(p[c] - p[b]).dot(n) > 0.0; };
  auto inside = [&](int q, int a, int b, int c) {
    return (p[b] - p[a]).cross(p[q] - p[a]).dot(n) >= 0.0 &&
           (p[c] - p[b]).cross(p[q] - p[b]).dot(n) >= 0.0 &&
           (p[a] - p[c]).cross(p[q] - p[c]).dot(n) >= 0.0;
  };
  while (polygon.size() > 3) {
    const size_t m = polygon.size();
    bool clipped = false;
    for (size_t i = 0; i < m && !clipped; ++i) {
      const int a = polygon[(i + m - 1) % m], b = polygon[i], c = polygon[(i + 1) % m];
      if (!convex(a, b, c)) continue;
      bool empty = true;
      for (int q : polygon) {
        if (q != a && q != b && q != c && p[q] != p[a] && p[q] != p[b] && p[q] != p[c] &&
            inside(q, a, b, c)) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      triangles.push_back({a, b, c});
      polygon.erase(polygon.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
    }
    // A degenerate polygon (collinear or repeated points) has no ear: fan the rest; the B-rep
    // builder drops the degenerate triangles or reports the defect.
    if (!clipped) {
      for (size_t i = 1; i + 1 < polygon.size(); ++i) {
        triangles.push_back({polygon[0], polygon[i], polygon[i + 1]});
      }
      return;
    }
  }
  triangles.push_back({polygon[0], polygon[1], polygon[2]});
}

// Appends the triangles of `node` and its children, in scene coordinates.
void CollectNode(const aiScene& scene, const aiNode& node, const aiMatrix4x4& X_parent,
                 double scale, TriangleMesh& mesh, const std::string& file) {
  const aiMatrix4x4 X = X_parent * node.mTransformation;
  std::vector<int> polygon;
  for (unsigned k = 0; k < node.mNumMeshes; ++k) {
    const aiMesh& m = *scene.mMeshes[node.mMeshes[k]];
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
      if (face.mNumIndices < 3) {
        throw Error(
            ErrorCode::kInvalidMesh,
            StrCat(file, ": face ", f, " of mesh '", m.mName.C_Str(), "' has ", face.mNumIndices,
                   " vertices (a point or line); expected a closed triangle surface"));
      }
      polygon.clear();
      for (unsigned k = 0; k < face.mNumIndices; ++k) {
        if (face.mIndices[k] >= m.mNumVertices) {
          throw Error(ErrorCode::kParseError,
                      StrCat(file, ": face ", f, " of mesh '", m.mName.C_Str(), "' names vertex ",
                             face.mIndices[k], " of ", m.mNumVertices));
        }
        polygon.push_back(base + static_cast<int>(face.mIndices[k]));
      }
      TriangulatePolygon(mesh.vertices_P, polygon, mesh.triangles);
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

// The same for OFF: assimp aborts the process (an assertion in its triangulation) on a face line
// whose indices are followed by garbage. The whole file is checked against the OFF grammar:
// "OFF", the counts, one line per vertex (x y z, optional colour), one per face (n, n indices
// below the vertex count, optional colour). Throws Error(kParseError) naming the line.
void CheckOffFile(const std::filesystem::path& path, const std::string& file) {
  auto fail = [&](int line, const std::string& what) {
    throw Error(ErrorCode::kParseError, StrCat(file, ":", line, ": invalid OFF file: ", what));
  };
  auto number = [](const std::string& w, double* value) {
    char* end = nullptr;
    *value = std::strtod(w.c_str(), &end);
    return !w.empty() && end == w.c_str() + w.size() && std::isfinite(*value);
  };
  std::ifstream in(path, std::ios::binary);
  std::string text;
  int line = 0;
  // The next line with content, split into words; false at the end of the file.
  std::vector<std::string> words;
  auto next = [&]() {
    while (std::getline(in, text)) {
      ++line;
      if (const auto hash = text.find('#'); hash != std::string::npos) text.resize(hash);
      std::istringstream split(text);
      words.clear();
      for (std::string w; split >> w;) words.push_back(w);
      if (!words.empty()) return true;
    }
    return false;
  };
  if (!next() || words[0] != "OFF") fail(line, "expected 'OFF' on the first line");
  words.erase(words.begin());
  if (words.empty() && !next()) fail(line, "no counts");
  double nv = 0, nf = 0, ne = 0;
  if (words.size() != 3 || !number(words[0], &nv) || !number(words[1], &nf) ||
      !number(words[2], &ne) || nv < 0 || nf < 0 || nv != std::floor(nv) || nf != std::floor(nf)) {
    fail(line, "expected 'VERTICES FACES EDGES' as three counts");
  }
  for (int v = 0; v < nv; ++v) {
    if (!next()) fail(line, StrCat("expected ", nv, " vertices, found ", v));
    double x = 0;
    if (words.size() < 3) fail(line, "a vertex needs three coordinates");
    for (const std::string& w : words) {
      if (!number(w, &x)) fail(line, StrCat("'", w, "' is not a number"));
    }
  }
  for (int f = 0; f < nf; ++f) {
    if (!next()) fail(line, StrCat("expected ", nf, " faces, found ", f));
    double n = 0, index = 0;
    if (!number(words[0], &n) || n < 1 || n != std::floor(n) || words.size() < 1 + n) {
      fail(line, "expected 'N' and N vertex indices");
    }
    for (size_t k = 1; k < words.size(); ++k) {
      if (!number(words[k], &index)) fail(line, StrCat("'", words[k], "' is not a number"));
      if (k <= n && (index < 0 || index >= nv || index != std::floor(index))) {
        fail(line, StrCat("vertex index ", words[k], " is not in [0, ", nv, ")"));
      }
    }
  }
}

}  // namespace

const std::vector<std::string>& SupportedMeshExtensions() {
  static const std::vector<std::string> kExtensions = {"stl", "obj", "ply", "off", "dae"};
  return kExtensions;
}

TriangleMesh LoadTriangleMesh(const std::filesystem::path& path, double scale,
                              const MeshLimits& limits) {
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

  CheckFileSize(path, "mesh file", limits.max_file_bytes);
  if (ext == "ply") CheckPlyHeader(path, file);
  if (ext == "off") CheckOffFile(path, file);

  Assimp::Importer importer;
  // Keep assimp's own welding off: the B-rep builder welds with a size-relative tolerance.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, 0);
  const aiScene* scene = importer.ReadFile(file, 0);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw Error(ErrorCode::kParseError,
                StrCat(file, ": cannot be read as ", ext, ": ", importer.GetErrorString()));
  }
  TriangleMesh mesh;
  mesh.source = file;
  CollectNode(*scene, *scene->mRootNode, aiMatrix4x4(), scale, mesh, file);
  if (mesh.triangles.size() > static_cast<size_t>(limits.max_triangles)) {
    throw Error(ErrorCode::kLimitExceeded,
                StrCat(file, ": ", mesh.triangles.size(), " triangles, over the limit of ",
                       limits.max_triangles, " (MeshLimits::max_triangles)"));
  }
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

TriangleMesh MakeIcosphereMesh(double r, int levels) {
  if (!std::isfinite(r) || r <= 0.0 || levels < 0 || levels > 10) {
    throw Error(ErrorCode::kInvalidArgument,
                StrCat("icosphere: expected a finite radius > 0 and levels in [0, 10], got ", r,
                       ", ", levels));
  }
  TriangleMesh m;
  m.source = "icosphere";
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  for (const Eigen::Vector3d& v :
       {Eigen::Vector3d(-1, t, 0), Eigen::Vector3d(1, t, 0), Eigen::Vector3d(-1, -t, 0),
        Eigen::Vector3d(1, -t, 0), Eigen::Vector3d(0, -1, t), Eigen::Vector3d(0, 1, t),
        Eigen::Vector3d(0, -1, -t), Eigen::Vector3d(0, 1, -t), Eigen::Vector3d(t, 0, -1),
        Eigen::Vector3d(t, 0, 1), Eigen::Vector3d(-t, 0, -1), Eigen::Vector3d(-t, 0, 1)}) {
    m.vertices_P.push_back(v.normalized() * r);
  }
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> midpoints;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = midpoints.find(key);
      if (it != midpoints.end()) return it->second;
      m.vertices_P.push_back((m.vertices_P[a] + m.vertices_P[b]).normalized() * r);
      return midpoints[key] = static_cast<int>(m.vertices_P.size()) - 1;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& tri : m.triangles) {
      const int ab = mid(tri[0], tri[1]), bc = mid(tri[1], tri[2]), ca = mid(tri[2], tri[0]);
      next.push_back({tri[0], ab, ca});
      next.push_back({tri[1], bc, ab});
      next.push_back({tri[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    m.triangles = std::move(next);
  }
  return m;
}

}  // namespace cfverify::geometry
