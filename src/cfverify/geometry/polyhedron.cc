// Builds the B-rep of a closed triangle mesh (docs/brep.md): weld, repair, validate, merge
// coplanar triangles into faces, trace boundary loops and edges, number everything canonically.
#include "cfverify/geometry/polyhedron.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"

namespace cfverify::geometry {
namespace {

using Vec3 = Eigen::Vector3d;
using Key3 = std::array<int64_t, 3>;

// Normals are quantized to this step before they are compared for the canonical face order,
// so that rounding noise in a component (e.g. +-1e-17 instead of 0) cannot flip it.
constexpr double kNormalQuantum = 1e-6;

// The largest accepted tolerances (also written out in the messages): beyond them the builder
// would merge real features.
constexpr double kMaxWeldToleranceRel = 0.1;
constexpr double kMaxCoplanarAngleTol = 0.1;

// Union-find whose root is always the smallest index of its set, so that the sets and their
// representatives do not depend on the order of the unions.
class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  int Find(int i) {
    while (parent_[i] != i) {
      parent_[i] = parent_[parent_[i]];
      i = parent_[i];
    }
    return i;
  }
  void Union(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a < b) parent_[b] = a;
    if (b < a) parent_[a] = b;
  }

 private:
  std::vector<int> parent_;
};

// Grid cell of `p` (relative to `origin`) for cells of size `step`.
Key3 CellOf(const Vec3& p, const Vec3& origin, double step) {
  const Vec3 q = (p - origin) / step;
  return {static_cast<int64_t>(std::floor(q.x())), static_cast<int64_t>(std::floor(q.y())),
          static_cast<int64_t>(std::floor(q.z()))};
}

// `p` rounded to a grid of step `step` (relative to `origin`): the canonical order's key.
Key3 RoundedKey(const Vec3& p, const Vec3& origin, double step) {
  const Vec3 q = (p - origin) / step;
  return {std::llround(q.x()), std::llround(q.y()), std::llround(q.z())};
}

bool LexLess(const Vec3& a, const Vec3& b) {
  return std::tie(a.x(), a.y(), a.z()) < std::tie(b.x(), b.y(), b.z());
}

// Interior angle (rad) at corner a of triangle (a, b, c).
double CornerAngle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 u = b - a;
  const Vec3 w = c - a;
  return std::atan2(u.cross(w).norm(), u.dot(w));
}

// Angle (rad) between two unit vectors, accurate for small angles.
double AngleBetween(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

std::string JoinInts(const std::vector<int>& values, size_t max_count = 8) {
  std::string out;
  for (size_t i = 0; i < values.size() && i < max_count; ++i) {
    out += (i ? ", " : "") + std::to_string(values[i]);
  }
  if (values.size() > max_count) out += StrCat(", ... (", values.size(), " in total)");
  return out;
}

// "1 open edge", "3 open edges".
std::string Count(int n, const std::string& noun) {
  return StrCat(n, " ", noun, n == 1 ? "" : "s");
}

inline int Next(int h) { return h - h % 3 + (h % 3 + 1) % 3; }
inline int Prev(int h) { return h - h % 3 + (h % 3 + 2) % 3; }

}  // namespace

// Builds one Polyhedron from one mesh. The stages run in order; each either succeeds or throws
// Error naming the problem. Vertex and triangle numbers in messages are indices into the
// input mesh (for welded vertices, the smallest input index of the welded group).
class PolyhedronBuilder {
 public:
  PolyhedronBuilder(const TriangleMesh& mesh, const BrepOptions& options)
      : in_(mesh), options_(options), name_(mesh.source.empty() ? "mesh" : mesh.source) {}

  Polyhedron Build() {
    CheckInput();
    Weld();
    RemoveDegenerateTriangles();
    SplitTJunctions();
    BuildAdjacency();
    CheckVertexFans();
    CheckSingleShell();
    OrientOutward();
    GrowFaces();
    MergeCoplanarFaces();
    TraceBoundaries();
    Canonicalize();
    ComputeGeometry();
    CheckEulerPoincare();
    return std::move(out_);
  }

 private:
  [[noreturn]] void Fail(const std::string& message) const {
    throw Error(ErrorCode::kInvalidMesh, StrCat(name_, ": ", message));
  }
  [[noreturn]] void Internal(const std::string& message) const {
    throw Error(ErrorCode::kInternal, StrCat(name_, ": internal error in the B-rep builder: ",
                                             message, " (please report it with the mesh)"));
  }

  int NumTris() const { return static_cast<int>(tris_.size()); }
  int Tail(int h) const { return tris_[h / 3][h % 3]; }
  int Head(int h) const { return tris_[h / 3][(h % 3 + 1) % 3]; }
  int FaceOfHalfEdge(int h) const { return tri_face_[h / 3]; }
  bool IsBoundary(int h) const { return FaceOfHalfEdge(h) != FaceOfHalfEdge(twin_[h]); }

  // "vertex 12 at (x, y, z)" for welded vertex w.
  std::string VertexText(int w) const {
    return StrCat("vertex ", origin_[w], " at ", FormatVector(pts_[w]));
  }
  // "vertices 12 and 40 at (x, y, z) and (x, y, z)".
  std::string EdgeText(int a, int b) const {
    return StrCat("vertices ", origin_[a], " and ", origin_[b], " at ", FormatVector(pts_[a]),
                  " and ", FormatVector(pts_[b]));
  }

  // Options in range, indices in range, coordinates finite.
  void CheckInput() {
    if (!std::isfinite(options_.weld_tolerance_rel) || options_.weld_tolerance_rel <= 0.0 ||
        options_.weld_tolerance_rel > kMaxWeldToleranceRel) {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat(name_,
                         ": BrepOptions::weld_tolerance_rel: expected a finite value in (0, 0.1], "
                         "got ",
                         options_.weld_tolerance_rel));
    }
    if (!std::isfinite(options_.coplanar_angle_tol) || options_.coplanar_angle_tol < 0.0 ||
        options_.coplanar_angle_tol > kMaxCoplanarAngleTol) {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat(name_,
                         ": BrepOptions::coplanar_angle_tol: expected a finite angle in [0, 0.1] "
                         "rad, got ",
                         options_.coplanar_angle_tol));
    }
    if (in_.triangles.empty()) {
      throw Error(ErrorCode::kEmptyMesh,
                  StrCat(name_, ": expected a closed triangle mesh, got no triangles"));
    }
    const int n = static_cast<int>(in_.vertices_P.size());
    for (size_t t = 0; t < in_.triangles.size(); ++t) {
      for (int i : in_.triangles[t]) {
        if (i < 0 || i >= n) {
          Fail(StrCat("triangle ", t, " refers to vertex ", i, ": expected an index in [0, ", n,
                      ")"));
        }
        if (!in_.vertices_P[i].allFinite()) {
          Fail(StrCat("vertex ", i, " (of triangle ", t, ") has a non-finite coordinate ",
                      FormatVector(in_.vertices_P[i]), ": expected finite coordinates"));
        }
      }
    }
  }

  // Welds input vertices closer than the weld tolerance (union-find over a sorted grid, so
  // the result does not depend on hash order). Every welded vertex is the mean of its group.
  void Weld() {
    const std::vector<char> used = SetScaleFromUsedVertices();
    int num_used = 0;
    DisjointSets sets = GroupNearVertices(used, &num_used);
    MergeGroups(sets, used);
    ReportWelds(used, num_used);
    tris_.reserve(in_.triangles.size());
    for (size_t t = 0; t < in_.triangles.size(); ++t) {
      const auto& tri = in_.triangles[t];
      tris_.push_back({welded_[tri[0]], welded_[tri[1]], welded_[tri[2]]});
      tri_origin_.push_back(static_cast<int>(t));
    }
  }

  // Which input vertices some triangle uses; their bounding box sets the scale (diagonal_, the
  // weld tolerance tol_, the grid origin). Fails on a solid of no size.
  std::vector<char> SetScaleFromUsedVertices() {
    const int n = static_cast<int>(in_.vertices_P.size());
    std::vector<char> used(n, 0);
    for (const auto& tri : in_.triangles) {
      for (int i : tri) used[i] = 1;
    }
    Eigen::AlignedBox3d box;
    for (int i = 0; i < n; ++i) {
      if (used[i]) box.extend(in_.vertices_P[i]);
    }
    const double diagonal = box.diagonal().norm();
    if (!(diagonal > 0.0) || !std::isfinite(diagonal)) {
      Fail(StrCat("all vertices lie at ", FormatVector(box.min()),
                  ": expected a solid of non-zero size, got a bounding-box diagonal of ",
                  diagonal));
    }
    diagonal_ = diagonal;
    tol_ = options_.weld_tolerance_rel * diagonal;
    origin_P_ = box.min();

    return used;
  }

  // Groups the used vertices: exact copies, then distinct positions within the tolerance.
  DisjointSets GroupNearVertices(const std::vector<char>& used, int* num_used) {
    const int n = static_cast<int>(in_.vertices_P.size());
    // Exact copies first (a soup holds each position several times): sort by position and
    // join equal neighbours; `distinct` keeps the smallest input index of each position.
    std::vector<std::pair<std::array<double, 3>, int>> sorted;  // (position, input index)
    sorted.reserve(n);
    for (int i = 0; i < n; ++i) {
      const Vec3& p = in_.vertices_P[i];
      if (used[i]) sorted.push_back({{p.x(), p.y(), p.z()}, i});
    }
    *num_used = static_cast<int>(sorted.size());
    std::sort(sorted.begin(), sorted.end());
    DisjointSets sets(n);
    std::vector<int> distinct;
    for (size_t k = 0; k < sorted.size(); ++k) {
      if (k > 0 && sorted[k].first == sorted[k - 1].first) {
        sets.Union(sorted[k].second, sorted[k - 1].second);
      } else {
        distinct.push_back(sorted[k].second);
      }
    }
    // Then near copies: sort the distinct positions by grid cell (cells of the tolerance's
    // size) and compare each cell with its 26 neighbours and itself.
    std::vector<std::pair<Key3, int>> cells;
    cells.reserve(distinct.size());
    for (int i : distinct) cells.emplace_back(CellOf(in_.vertices_P[i], origin_P_, tol_), i);
    std::sort(cells.begin(), cells.end());
    const double tol2 = tol_ * tol_;
    for (size_t c = 0; c < cells.size();) {
      size_t c_end = c;
      while (c_end < cells.size() && cells[c_end].first == cells[c].first) ++c_end;
      const Key3& key = cells[c].first;
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dz = -1; dz <= 1; ++dz) {
            const Key3 nk = {key[0] + dx, key[1] + dy, key[2] + dz};
            if (nk < key) continue;  // each pair of cells once
            auto it = std::lower_bound(cells.begin(), cells.end(), std::make_pair(nk, -1));
            for (; it != cells.end() && it->first == nk; ++it) {
              for (size_t m = c; m < c_end; ++m) {
                const int i = cells[m].second;
                const int j = it->second;
                if (i != j && (in_.vertices_P[i] - in_.vertices_P[j]).squaredNorm() <= tol2) {
                  sets.Union(i, j);
                }
              }
            }
          }
        }
      }
      c = c_end;
    }

    return sets;
  }

  // One welded vertex per group, numbered in the order of the groups' smallest input index.
  void MergeGroups(DisjointSets& sets, const std::vector<char>& used) {
    const int n = static_cast<int>(in_.vertices_P.size());
    // Welded ids in the order of the groups' smallest input index.
    welded_.assign(n, -1);
    std::vector<int> group_size;
    for (int i = 0; i < n; ++i) {
      if (!used[i]) continue;
      const int root = sets.Find(i);
      if (welded_[root] < 0) {
        welded_[root] = static_cast<int>(pts_.size());
        pts_.push_back(Vec3::Zero());
        origin_.push_back(root);
        group_size.push_back(0);
      }
      const int w = welded_[root];
      welded_[i] = w;
      pts_[w] += in_.vertices_P[i];
      ++group_size[w];
    }
    // The mean of identical copies can differ from them in the last bit: keep the copy then.
    for (size_t w = 0; w < pts_.size(); ++w) pts_[w] /= group_size[w];
    std::vector<char> identical(pts_.size(), 1);
    for (int i = 0; i < n; ++i) {
      if (used[i] && in_.vertices_P[i] != in_.vertices_P[origin_[welded_[i]]]) {
        identical[welded_[i]] = 0;
      }
    }
    for (size_t w = 0; w < pts_.size(); ++w) {
      if (identical[w]) pts_[w] = in_.vertices_P[origin_[w]];
    }
  }

  // The repairs welding made (moved vertices, unused ones), or the failure when repair is off.
  void ReportWelds(const std::vector<char>& used, int num_used) {
    const int n = static_cast<int>(in_.vertices_P.size());
    // Exact duplicates (a triangle soup such as STL, or assimp's per-face vertices) are only
    // indexing; welding positions that differ is a repair that moves geometry.
    int moved = 0;
    double largest_move = 0.0;
    int moved_example = -1;
    for (int i = 0; i < n; ++i) {
      if (!used[i]) continue;
      const int w = welded_[i];
      if (in_.vertices_P[i] != in_.vertices_P[origin_[w]]) {
        if (!options_.repair) {
          Fail(StrCat("vertices ", origin_[w], " and ", i, " at ",
                      FormatVector(in_.vertices_P[origin_[w]]), " and ",
                      FormatVector(in_.vertices_P[i]), " are ",
                      (in_.vertices_P[i] - in_.vertices_P[origin_[w]]).norm(),
                      " apart: expected distinct vertices farther apart than the weld tolerance ",
                      tol_, " (repair is off)"));
        }
        ++moved;
      }
      const double move = (in_.vertices_P[i] - pts_[w]).norm();
      if (move > largest_move) {
        largest_move = move;
        moved_example = w;
      }
    }
    if (moved > 0) {
      repairs_.push_back(
          {"welded_vertices", moved,
           StrCat("welded ", moved, " vertices lying within the weld tolerance ", tol_,
                  " of another but not at the same position; the largest move is ", largest_move,
                  " at ", FormatVector(pts_[moved_example]))});
    }
    const int unused = n - num_used;
    if (unused > 0) {
      repairs_.push_back({"removed_unused_vertices", unused,
                          StrCat("ignored ", unused, " vertices that no triangle uses")});
    }
  }

  // Drops triangles that welding collapsed or whose height is within the weld tolerance.
  void RemoveDegenerateTriangles() {
    std::vector<std::array<int, 3>> kept;
    std::vector<int> kept_origin;
    std::vector<int> removed;
    for (int t = 0; t < NumTris(); ++t) {
      const auto& [a, b, c] = tris_[t];
      bool degenerate = a == b || b == c || c == a;
      if (!degenerate) {
        const Vec3 ab = pts_[b] - pts_[a];
        const Vec3 bc = pts_[c] - pts_[b];
        const Vec3 ca = pts_[a] - pts_[c];
        const double longest = std::max({ab.norm(), bc.norm(), ca.norm()});
        degenerate = ab.cross(-ca).norm() / longest <= tol_;  // the height on the longest side
      }
      if (degenerate) {
        if (!options_.repair) {
          Fail(StrCat("triangle ", tri_origin_[t], " between vertices ", origin_[a], ", ",
                      origin_[b], " and ", origin_[c], " at ", FormatVector(pts_[a]), ", ",
                      FormatVector(pts_[b]), " and ", FormatVector(pts_[c]),
                      " is degenerate: expected a height above the weld tolerance ", tol_,
                      " (repair is off)"));
        }
        removed.push_back(tri_origin_[t]);
      } else {
        kept.push_back(tris_[t]);
        kept_origin.push_back(tri_origin_[t]);
      }
    }
    if (kept.empty()) {
      Fail(StrCat("expected a closed triangle mesh, got only degenerate triangles (",
                  removed.size(), ")"));
    }
    if (!removed.empty()) {
      repairs_.push_back({"removed_degenerate_triangles", static_cast<int>(removed.size()),
                          StrCat("removed zero-area triangles ", JoinInts(removed))});
    }
    tris_ = std::move(kept);
    tri_origin_ = std::move(kept_origin);
  }

  // A T-junction is a vertex lying inside an edge of a triangle on the other side (as left
  // by subdividing one face but not its neighbour). Only edges without a matching reverse
  // half-edge are examined, against the vertices of such edges; each is split into a fan.
  void SplitTJunctions() {
    int splits = 0;
    std::string example;
    for (int pass = 0; pass < 64; ++pass) {
      std::vector<std::pair<int, int>> directed;
      directed.reserve(3 * tris_.size());
      for (int h = 0; h < 3 * NumTris(); ++h) directed.emplace_back(Tail(h), Head(h));
      std::sort(directed.begin(), directed.end());
      std::vector<int> unmatched;
      for (int h = 0; h < 3 * NumTris(); ++h) {
        if (!std::binary_search(directed.begin(), directed.end(),
                                std::make_pair(Head(h), Tail(h)))) {
          unmatched.push_back(h);
        }
      }
      if (unmatched.empty()) break;

      // Candidate vertices, sorted by x for a range search along each edge.
      std::vector<int> candidates;
      for (int h : unmatched) {
        candidates.push_back(Tail(h));
        candidates.push_back(Head(h));
      }
      std::sort(candidates.begin(), candidates.end());
      candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
      std::sort(candidates.begin(), candidates.end(), [&](int a, int b) {
        return std::make_pair(pts_[a].x(), a) < std::make_pair(pts_[b].x(), b);
      });

      std::vector<char> split_done(tris_.size(), 0);
      bool changed = false;
      for (int h : unmatched) {
        const int t = h / 3;
        if (split_done[t]) continue;  // one edge per triangle per pass
        const int a = Tail(h);
        const int b = Head(h);
        const int c = tris_[t][(h % 3 + 2) % 3];
        const Vec3 d = pts_[b] - pts_[a];
        const double x_lo = std::min(pts_[a].x(), pts_[b].x()) - tol_;
        const double x_hi = std::max(pts_[a].x(), pts_[b].x()) + tol_;
        auto it = std::lower_bound(candidates.begin(), candidates.end(), x_lo,
                                   [&](int v, double x) { return pts_[v].x() < x; });
        std::vector<std::pair<double, int>> inside;  // (parameter along a->b, vertex)
        for (; it != candidates.end() && pts_[*it].x() <= x_hi; ++it) {
          const int m = *it;
          if (m == a || m == b || m == c) continue;
          const Vec3 am = pts_[m] - pts_[a];
          const double s = am.dot(d) / d.squaredNorm();
          if (s <= 0.0 || s >= 1.0) continue;
          if ((am - s * d).norm() > tol_) continue;
          if (am.norm() <= tol_ || (pts_[m] - pts_[b]).norm() <= tol_) continue;
          inside.emplace_back(s, m);
        }
        if (inside.empty()) continue;
        std::sort(inside.begin(), inside.end());
        if (!options_.repair) {
          Fail(
              StrCat(VertexText(inside[0].second), " lies inside the edge of triangle ",
                     tri_origin_[t], " between ", EdgeText(a, b),
                     " (a T-junction): expected edges to meet only at their ends (repair is off)"));
        }
        if (example.empty()) {
          example =
              StrCat(VertexText(inside[0].second), " inside the edge between ", EdgeText(a, b));
        }
        // (a, b, c) becomes the fan (a, m1, c), (m1, m2, c), ..., (mk, b, c): same orientation.
        std::vector<int> chain = {a};
        for (const auto& [s, m] : inside) chain.push_back(m);
        chain.push_back(b);
        tris_[t] = {chain[0], chain[1], c};
        for (size_t i = 1; i + 1 < chain.size(); ++i) {
          tris_.push_back({chain[i], chain[i + 1], c});
          tri_origin_.push_back(tri_origin_[t]);
        }
        split_done[t] = 1;
        splits += static_cast<int>(inside.size());
        changed = true;
      }
      if (!changed) break;
    }
    if (splits > 0) {
      repairs_.push_back({"split_t_junctions", splits,
                          StrCat("split triangle edges at ", splits,
                                 " vertices lying inside them, e.g. ", example)});
    }
  }

  // Pairs every half-edge with its reverse; throws on open, non-manifold and inconsistently
  // oriented edges (the first in vertex order, with the number of such edges).
  void BuildAdjacency() {
    const int nh = 3 * NumTris();
    std::vector<std::tuple<int, int, int>> edges;  // (min vertex, max vertex, half-edge)
    edges.reserve(nh);
    for (int h = 0; h < nh; ++h) {
      edges.emplace_back(std::min(Tail(h), Head(h)), std::max(Tail(h), Head(h)), h);
    }
    std::sort(edges.begin(), edges.end());
    twin_.assign(nh, -1);
    int open = 0, non_manifold = 0, misoriented = 0;
    std::string open_text, non_manifold_text, misoriented_text;
    for (size_t i = 0; i < edges.size();) {
      size_t j = i;
      while (j < edges.size() && std::get<0>(edges[j]) == std::get<0>(edges[i]) &&
             std::get<1>(edges[j]) == std::get<1>(edges[i])) {
        ++j;
      }
      const int a = std::get<0>(edges[i]);
      const int b = std::get<1>(edges[i]);
      std::vector<int> tris;
      for (size_t k = i; k < j; ++k) tris.push_back(tri_origin_[std::get<2>(edges[k]) / 3]);
      if (j - i == 1) {
        if (open++ == 0) {
          open_text = StrCat("open edge between ", EdgeText(a, b),
                             ": expected every edge to be shared by 2 triangles, got 1 (triangle ",
                             tris[0], ")");
        }
      } else if (j - i > 2) {
        if (non_manifold++ == 0) {
          non_manifold_text =
              StrCat("non-manifold edge between ", EdgeText(a, b), ": expected 2 triangles, got ",
                     j - i, " sharing it (triangles ", JoinInts(tris), ")");
        }
      } else {
        const int h0 = std::get<2>(edges[i]);
        const int h1 = std::get<2>(edges[i + 1]);
        if (Tail(h0) == Tail(h1)) {
          if (misoriented++ == 0) {
            misoriented_text =
                StrCat("inconsistent orientation at the edge between ", EdgeText(a, b),
                       ": expected its 2 triangles to use it in opposite directions, got both from "
                       "vertex ",
                       origin_[Tail(h0)], " to vertex ", origin_[Head(h0)], " (triangles ", tris[0],
                       " and ", tris[1], "; one of them is flipped)");
          }
        } else {
          twin_[h0] = h1;
          twin_[h1] = h0;
        }
      }
      i = j;
    }
    if (open > 0) Fail(StrCat(open_text, "; the mesh has ", Count(open, "open edge")));
    if (non_manifold > 0) {
      Fail(StrCat(non_manifold_text, "; the mesh has ", Count(non_manifold, "non-manifold edge")));
    }
    if (misoriented > 0) {
      Fail(StrCat(misoriented_text, "; the mesh has ", Count(misoriented, "such edge")));
    }
  }

  // The triangles around each vertex must form one fan (a disc), not several touching at it.
  void CheckVertexFans() {
    const int nh = 3 * NumTris();
    std::vector<char> visited(nh, 0);
    std::vector<int> fans(pts_.size(), 0);
    for (int h = 0; h < nh; ++h) {
      if (visited[h]) continue;
      const int v = Tail(h);
      ++fans[v];
      int g = h;
      do {
        visited[g] = 1;
        g = twin_[Prev(g)];  // the next half-edge leaving v, around v
      } while (g != h);
    }
    for (size_t v = 0; v < pts_.size(); ++v) {
      if (fans[v] > 1) {
        Fail(StrCat("non-manifold ", VertexText(static_cast<int>(v)),
                    ": expected its triangles to form 1 fan, got ", fans[v],
                    " fans touching only at the vertex"));
      }
    }
  }

  // One connected closed surface (cavities and several bodies are not supported).
  void CheckSingleShell() {
    std::vector<int> shell(tris_.size(), -1);
    int shells = 0;
    int second = -1;
    for (int seed = 0; seed < NumTris(); ++seed) {
      if (shell[seed] >= 0) continue;
      if (shells == 1) second = seed;
      std::vector<int> stack = {seed};
      shell[seed] = shells;
      while (!stack.empty()) {
        const int t = stack.back();
        stack.pop_back();
        for (int k = 0; k < 3; ++k) {
          const int u = twin_[3 * t + k] / 3;
          if (shell[u] < 0) {
            shell[u] = shells;
            stack.push_back(u);
          }
        }
      }
      ++shells;
    }
    if (shells > 1) {
      Fail(StrCat("expected 1 connected shell (one closed surface), got ", shells,
                  "; e.g. triangle ", tri_origin_[0], " and triangle ", tri_origin_[second],
                  " are on different shells"));
    }
  }

  // Signed volume; a closed surface with all triangles inside-out is flipped (a safe repair).
  void OrientOutward() {
    const Vec3 ref = 0.5 * (origin_P_ + MaxCorner());
    double volume6 = 0.0;
    for (const auto& [a, b, c] : tris_) {
      volume6 += (pts_[a] - ref).dot((pts_[b] - ref).cross(pts_[c] - ref));
    }
    double volume = volume6 / 6.0;
    const double min_volume = 1e-3 * options_.weld_tolerance_rel * std::pow(diagonal_, 3);
    if (std::abs(volume) <= min_volume) {
      Fail(StrCat("expected a solid with a volume above ", min_volume, ", got ", volume,
                  " (a flat or doubly covered surface)"));
    }
    if (volume < 0.0) {
      if (!options_.repair) {
        Fail(StrCat("expected a positive volume (outward-facing triangles), got ", volume,
                    ": the mesh is inside-out (repair is off)"));
      }
      for (auto& tri : tris_) std::swap(tri[1], tri[2]);
      BuildAdjacency();
      repairs_.push_back({"flipped_orientation", NumTris(),
                          StrCat("the mesh was inside-out (volume ", volume, "); flipped all ",
                                 NumTris(), " triangles")});
      volume = -volume;
    }
    out_.volume_ = volume;
  }

  Vec3 MaxCorner() const {
    Vec3 m = pts_[0];
    for (const auto& p : pts_) m = m.cwiseMax(p);
    return m;
  }

  // Plane of a set of triangles: normal from the summed cross products (their area-weighted
  // mean, independent of how a planar region is triangulated), through the area centroid.
  struct PlaneSum {
    Vec3 cross = Vec3::Zero();   // sum of (b - a) x (c - a)
    Vec3 moment = Vec3::Zero();  // sum of area * centroid
    double area = 0.0;
    void Add(const PlaneSum& o) {
      cross += o.cross;
      moment += o.moment;
      area += o.area;
    }
    Vec3 Normal() const { return cross.normalized(); }
    Vec3 Point() const { return moment / area; }
  };

  PlaneSum TrianglePlane(int t) const {
    const auto& [a, b, c] = tris_[t];
    PlaneSum s;
    s.cross = (pts_[b] - pts_[a]).cross(pts_[c] - pts_[a]);
    s.area = 0.5 * s.cross.norm();
    s.moment = s.area * (pts_[a] + pts_[b] + pts_[c]) / 3.0;
    return s;
  }

  // The angle a triangle's normal may differ from a plane's by: coplanar_angle_tol, or more
  // for a small triangle whose normal is only known to about 2 tol / (its smallest height)
  // when its vertices are known to tol (float STL files: ~1e-5 rad for 1 mm triangles).
  double AllowedAngle(int t) const {
    return std::max(options_.coplanar_angle_tol, 2.0 * tol_ / tri_height_[t]);
  }

  bool TriangleFitsPlane(int t, const PlaneSum& plane) const {
    const Vec3 n = plane.Normal();
    const Vec3 p = plane.Point();
    if (AngleBetween(TrianglePlane(t).Normal(), n) > AllowedAngle(t)) return false;
    for (int v : tris_[t]) {
      if (std::abs(n.dot(pts_[v] - p)) > tol_) return false;
    }
    return true;
  }

  // Region growing over edge-adjacent triangles that fit the region's current fitted plane.
  void GrowFaces() {
    tri_height_.resize(tris_.size());
    for (int t = 0; t < NumTris(); ++t) {
      const auto& [a, b, c] = tris_[t];
      const double longest = std::max(
          {(pts_[b] - pts_[a]).norm(), (pts_[c] - pts_[b]).norm(), (pts_[a] - pts_[c]).norm()});
      tri_height_[t] = 2.0 * TrianglePlane(t).area / longest;
    }
    tri_face_.assign(tris_.size(), -1);
    face_planes_.clear();
    for (int seed = 0; seed < NumTris(); ++seed) {
      if (tri_face_[seed] >= 0) continue;
      const int f = static_cast<int>(face_planes_.size());
      PlaneSum plane = TrianglePlane(seed);
      tri_face_[seed] = f;
      std::vector<int> queue = {seed};
      for (size_t q = 0; q < queue.size(); ++q) {
        const int t = queue[q];
        for (int k = 0; k < 3; ++k) {
          const int u = twin_[3 * t + k] / 3;
          if (tri_face_[u] >= 0 || !TriangleFitsPlane(u, plane)) continue;
          tri_face_[u] = f;
          plane.Add(TrianglePlane(u));
          queue.push_back(u);
        }
      }
      face_planes_.push_back(plane);
    }
  }

  // Merges adjacent faces whose fitted planes agree (region growing can stop early when the
  // plane estimate of a young region is poor), until no pair merges.
  void MergeCoplanarFaces() {
    for (int round = 0; round < 100; ++round) {
      const int nf = static_cast<int>(face_planes_.size());
      std::vector<std::vector<int>> face_tris(nf);
      for (int t = 0; t < NumTris(); ++t) face_tris[tri_face_[t]].push_back(t);
      std::vector<std::pair<int, int>> pairs;
      for (int h = 0; h < 3 * NumTris(); ++h) {
        const int f = FaceOfHalfEdge(h);
        const int g = FaceOfHalfEdge(twin_[h]);
        if (f < g) pairs.emplace_back(f, g);
      }
      std::sort(pairs.begin(), pairs.end());
      pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
      // A face's normal is as uncertain as that of its best-shaped triangle.
      std::vector<double> allowed(nf, 0.0);
      for (int f = 0; f < nf; ++f) {
        allowed[f] = AllowedAngle(face_tris[f][0]);
        for (int t : face_tris[f]) allowed[f] = std::min(allowed[f], AllowedAngle(t));
      }
      DisjointSets sets(nf);
      bool merged = false;
      for (const auto& [f, g] : pairs) {
        if (AngleBetween(face_planes_[f].Normal(), face_planes_[g].Normal()) >
            allowed[f] + allowed[g]) {
          continue;
        }
        PlaneSum both = face_planes_[f];
        both.Add(face_planes_[g]);
        bool fits = true;
        for (int face : {f, g}) {
          for (int t : face_tris[face]) fits = fits && TriangleFitsPlane(t, both);
        }
        if (fits) {
          sets.Union(f, g);
          merged = true;
        }
      }
      if (!merged) return;
      std::vector<int> relabel(nf, -1);
      std::vector<PlaneSum> planes;
      for (int f = 0; f < nf; ++f) {
        const int root = sets.Find(f);
        if (relabel[root] < 0) {
          relabel[root] = static_cast<int>(planes.size());
          planes.emplace_back();
        }
        relabel[f] = relabel[root];
        planes[relabel[f]].Add(face_planes_[f]);
      }
      for (int& f : tri_face_) f = relabel[f];
      face_planes_ = std::move(planes);
    }
  }

  // The boundary half-edge of the same face that follows boundary half-edge h: rotate about
  // head(h) through the face's triangles until an edge to another face is found.
  int NextBoundaryHalfEdge(int h) const {
    int g = Next(h);
    for (int guard = 0; !IsBoundary(g); ++guard) {
      if (guard > 3 * NumTris()) Internal("a face boundary does not close");
      g = Next(twin_[g]);
    }
    return g;
  }

  // Finds the B-rep vertices (where 3 or more face boundaries meet, or 2 at an angle), the
  // boundary loops of every face and the B-rep edges between consecutive B-rep vertices.
  void TraceBoundaries() {
    const int nh = 3 * NumTris();
    const int nv = static_cast<int>(pts_.size());
    // Boundary half-edges leaving each vertex: one per incident B-rep-edge piece.
    std::vector<std::vector<int>> out(nv);
    for (int h = 0; h < nh; ++h) {
      if (IsBoundary(h)) out[Tail(h)].push_back(h);
    }
    is_brep_vertex_.assign(nv, 0);
    for (int v = 0; v < nv; ++v) {
      const auto& hs = out[v];
      if (hs.size() >= 3) {
        is_brep_vertex_[v] = 1;
      } else if (hs.size() == 2) {
        // On a straight edge between the same two faces: drop it, unless it is a corner.
        const Vec3 a = pts_[Head(hs[0])];
        const Vec3 b = pts_[Head(hs[1])];
        const Vec3 ab = b - a;
        const double s = (pts_[v] - a).dot(ab) / ab.squaredNorm();
        const int f0 = FaceOfHalfEdge(hs[0]), g0 = FaceOfHalfEdge(twin_[hs[0]]);
        const int f1 = FaceOfHalfEdge(hs[1]), g1 = FaceOfHalfEdge(twin_[hs[1]]);
        const bool same_faces = (f0 == g1 && g0 == f1) || (f0 == f1 && g0 == g1);
        const bool straight = s > 0.0 && s < 1.0 && (pts_[v] - a - s * ab).norm() <= tol_;
        is_brep_vertex_[v] = !(same_faces && straight);
      } else if (hs.size() == 1) {
        Internal(StrCat(VertexText(v), " has a single boundary edge"));
      }
    }

    // Mesh-level boundary loops of every face.
    std::vector<char> visited(nh, 0);
    std::vector<std::vector<int>> mesh_loops;  // boundary half-edges in order
    for (int h = 0; h < nh; ++h) {
      if (visited[h] || !IsBoundary(h)) continue;
      std::vector<int> loop;
      int g = h;
      do {
        if (visited[g]) Internal(StrCat("boundary loop through ", VertexText(Tail(g))));
        visited[g] = 1;
        loop.push_back(g);
        g = NextBoundaryHalfEdge(g);
      } while (g != h);
      mesh_loops.push_back(std::move(loop));
    }
    // A loop without any B-rep vertex cannot be planar and closed; should tolerances make
    // every vertex look straight, its smallest vertex becomes one (the same from both sides).
    for (const auto& loop : mesh_loops) {
      bool any = false;
      for (int h : loop) any = any || is_brep_vertex_[Tail(h)];
      if (any) continue;
      int best = Tail(loop[0]);
      for (int h : loop) {
        if (LexLess(pts_[Tail(h)], pts_[best])) best = Tail(h);
      }
      is_brep_vertex_[best] = 1;
    }

    CutLoopsIntoEdges(mesh_loops);
  }

  // Cuts each mesh-level boundary loop at its B-rep vertices into edges (raw_edges_, loops_);
  // an edge is created by the first of its two sides met, the other side must be the reverse.
  void CutLoopsIntoEdges(const std::vector<std::vector<int>>& mesh_loops) {
    edge_of_.assign(3 * NumTris(), -1);
    loops_.clear();
    for (const auto& loop : mesh_loops) {
      size_t start = 0;
      while (!is_brep_vertex_[Tail(loop[start])]) ++start;
      RawLoop raw;
      raw.face = FaceOfHalfEdge(loop[0]);
      const size_t n = loop.size();
      for (size_t k = 0; k < n;) {
        std::vector<int> piece;
        do {
          piece.push_back(loop[(start + k) % n]);
          ++k;
        } while (!is_brep_vertex_[Head(piece.back())]);
        const int s = Tail(piece.front());
        const int e = Head(piece.back());
        int edge = edge_of_[piece.front()];
        if (edge < 0) {
          edge = static_cast<int>(raw_edges_.size());
          RawEdge re;
          re.start = s;
          re.end = e;
          re.left = FaceOfHalfEdge(piece.front());
          re.right = FaceOfHalfEdge(twin_[piece.front()]);
          for (int h : piece) {
            if (FaceOfHalfEdge(h) != re.left || FaceOfHalfEdge(twin_[h]) != re.right) {
              Internal(StrCat("the edge from ", VertexText(s), " changes faces"));
            }
            edge_of_[h] = edge;
            edge_of_[twin_[h]] = edge;
          }
          if (s == e) Internal(StrCat("an edge from ", VertexText(s), " to itself"));
          raw_edges_.push_back(re);
        } else if (raw_edges_[edge].start != e || raw_edges_[edge].end != s) {
          Internal(StrCat("the two sides of the edge at ", VertexText(s), " differ"));
        }
        raw.vertices.push_back(s);
        raw.edges.push_back(edge);
      }
      loops_.push_back(std::move(raw));
    }
  }

  // The canonical numbering of Canonicalize: new ids by old index.
  struct Numbering {
    std::vector<int> order;  // the mesh's used vertices in their new order
    std::vector<char> used;  // by old vertex: in some triangle
    int num_brep_vertices = 0;
    std::vector<std::vector<int>> face_loops;  // by old face: its loops (indices into loops_)
    std::vector<int> face_id, edge_id;         // by old face, old edge
  };

  // Numbers vertices by position, faces by (smallest vertex, normal), edges by (v0, v1);
  // loops start at their smallest vertex, the outer loop first. Fills the element arrays.
  void Canonicalize() {
    Numbering n;
    NumberVertices(n);
    NumberFaces(n);
    NumberEdges(n);
    out_.vertices_.resize(n.num_brep_vertices);
    for (int v = 0; v < static_cast<int>(pts_.size()); ++v) {
      if (n.used[v] && is_brep_vertex_[v]) out_.vertices_[vertex_id_[v]].p_P = pts_[v];
    }
    BuildFaces(n);
    BuildMesh(n);
    out_.repairs_ = repairs_;
  }

  // B-rep vertices first, then the other mesh vertices, each by position (vertex_id_).
  void NumberVertices(Numbering& n) {
    const int nv = static_cast<int>(pts_.size());
    std::vector<Key3> keys(nv);
    for (int v = 0; v < nv; ++v) keys[v] = RoundedKey(pts_[v], origin_P_, tol_);
    auto position_less = [&](int a, int b) {
      if (keys[a] != keys[b]) return keys[a] < keys[b];
      if (pts_[a] != pts_[b]) return LexLess(pts_[a], pts_[b]);
      return a < b;
    };
    std::vector<int>& order = n.order;
    std::vector<char>& used = n.used;
    used.assign(nv, 0);
    for (const auto& tri : tris_) {
      for (int v : tri) used[v] = 1;
    }
    for (int v = 0; v < nv; ++v) {
      if (used[v]) order.push_back(v);
    }
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      if (is_brep_vertex_[a] != is_brep_vertex_[b]) return is_brep_vertex_[a] > is_brep_vertex_[b];
      return position_less(a, b);
    });
    vertex_id_.assign(nv, -1);
    for (size_t i = 0; i < order.size(); ++i) {
      vertex_id_[order[i]] = static_cast<int>(i);
      if (is_brep_vertex_[order[i]]) ++n.num_brep_vertices;
    }
  }

  // Faces by (smallest new vertex id, normal).
  void NumberFaces(Numbering& n) {
    const int nf = static_cast<int>(face_planes_.size());
    std::vector<std::vector<int>>& face_loops = n.face_loops;
    face_loops.assign(nf, {});
    for (size_t l = 0; l < loops_.size(); ++l) {
      face_loops[loops_[l].face].push_back(static_cast<int>(l));
    }
    std::vector<int> face_order(nf);
    std::iota(face_order.begin(), face_order.end(), 0);
    std::vector<std::vector<int>> face_vertex_sets(nf);
    std::vector<Key3> face_normal_keys(nf);
    for (int f = 0; f < nf; ++f) {
      for (int l : face_loops[f]) {
        for (int v : loops_[l].vertices) face_vertex_sets[f].push_back(vertex_id_[v]);
      }
      std::sort(face_vertex_sets[f].begin(), face_vertex_sets[f].end());
      if (face_vertex_sets[f].empty()) {
        Internal(
            StrCat("the face through ", FormatVector(face_planes_[f].Point()), " has no boundary"));
      }
      face_normal_keys[f] = RoundedKey(face_planes_[f].Normal(), Vec3::Zero(), kNormalQuantum);
    }
    std::sort(face_order.begin(), face_order.end(), [&](int a, int b) {
      if (face_vertex_sets[a][0] != face_vertex_sets[b][0]) {
        return face_vertex_sets[a][0] < face_vertex_sets[b][0];
      }
      if (face_normal_keys[a] != face_normal_keys[b]) {
        return face_normal_keys[a] < face_normal_keys[b];
      }
      const Vec3 na = face_planes_[a].Normal();
      const Vec3 nb = face_planes_[b].Normal();
      if (na != nb) return LexLess(na, nb);
      return face_vertex_sets[a] < face_vertex_sets[b];
    });
    std::vector<int>& face_id = n.face_id;
    face_id.assign(nf, 0);
    for (int i = 0; i < nf; ++i) face_id[face_order[i]] = i;
  }

  // Edges by (v0, v1) with v0 < v1; face_left is the face whose loop runs v0 -> v1.
  void NumberEdges(Numbering& n) {
    const std::vector<int>& face_id = n.face_id;
    const int ne = static_cast<int>(raw_edges_.size());
    std::vector<std::tuple<int, int, int, int, int>> edge_keys;  // v0, v1, left, right, raw
    for (int e = 0; e < ne; ++e) {
      const RawEdge& re = raw_edges_[e];
      int v0 = vertex_id_[re.start], v1 = vertex_id_[re.end];
      int left = face_id[re.left], right = face_id[re.right];
      if (v0 > v1) {
        std::swap(v0, v1);
        std::swap(left, right);
      }
      edge_keys.emplace_back(v0, v1, left, right, e);
    }
    std::sort(edge_keys.begin(), edge_keys.end());
    std::vector<int>& edge_id = n.edge_id;
    edge_id.assign(ne, 0);
    out_.edges_.resize(ne);
    for (int i = 0; i < ne; ++i) {
      auto [v0, v1, left, right, raw] = edge_keys[i];
      edge_id[raw] = i;
      BrepEdge& edge = out_.edges_[i];
      edge.v0 = v0;
      edge.v1 = v1;
      edge.face_left = left;
      edge.face_right = right;
    }
  }

  // Faces and their loops, each loop from its smallest vertex, the outer loop first.
  void BuildFaces(const Numbering& n) {
    const int nf = static_cast<int>(face_planes_.size());
    const std::vector<std::vector<int>>& face_loops = n.face_loops;
    const std::vector<int>& face_id = n.face_id;
    const std::vector<int>& edge_id = n.edge_id;
    out_.faces_.resize(nf);
    for (int f = 0; f < nf; ++f) {
      BrepFace& face = out_.faces_[face_id[f]];
      face.normal_P = face_planes_[f].Normal();
      std::vector<BrepLoop> loops;
      for (int l : face_loops[f]) {
        BrepLoop loop;
        for (int v : loops_[l].vertices) loop.vertices.push_back(vertex_id_[v]);
        for (int e : loops_[l].edges) loop.edges.push_back(edge_id[e]);
        const auto first = std::min_element(loop.vertices.begin(), loop.vertices.end());
        const auto shift = first - loop.vertices.begin();
        std::rotate(loop.vertices.begin(), first, loop.vertices.end());
        std::rotate(loop.edges.begin(), loop.edges.begin() + shift, loop.edges.end());
        if (loop.vertices.size() < 3) {
          Fail(StrCat("a boundary loop of the face with normal ", FormatVector(face.normal_P),
                      " has ", loop.vertices.size(), " vertices: expected at least 3"));
        }
        loops.push_back(std::move(loop));
      }
      // Outer loop: positive signed area about the normal; holes negative.
      std::vector<double> areas;
      int outer = -1, outer_count = 0;
      for (size_t k = 0; k < loops.size(); ++k) {
        Vec3 sum = Vec3::Zero();
        const auto& vs = loops[k].vertices;
        const Vec3& p0 = out_.vertices_[vs[0]].p_P;
        for (size_t i = 1; i + 1 < vs.size(); ++i) {
          sum += (out_.vertices_[vs[i]].p_P - p0).cross(out_.vertices_[vs[i + 1]].p_P - p0);
        }
        areas.push_back(0.5 * sum.dot(face.normal_P));
        if (areas.back() > 0.0) {
          outer = static_cast<int>(k);
          ++outer_count;
        }
      }
      if (outer_count != 1) {
        Fail(StrCat("the face with normal ", FormatVector(face.normal_P), " through ",
                    FormatVector(face_planes_[f].Point()),
                    ": expected 1 counter-clockwise outer boundary loop, got ", outer_count,
                    " (of ", loops.size(), " loops)"));
      }
      std::swap(loops[0], loops[outer]);
      std::sort(loops.begin() + 1, loops.end(),
                [](const BrepLoop& a, const BrepLoop& b) { return a.vertices[0] < b.vertices[0]; });
      face.loops = std::move(loops);
    }
  }

  // The repaired mesh, renumbered: vertex i < V is B-rep vertex i; triangles by face.
  void BuildMesh(const Numbering& n) {
    const std::vector<int>& order = n.order;
    const std::vector<int>& face_id = n.face_id;
    TriangleMesh& mesh = out_.mesh_;
    mesh.source = in_.source;
    mesh.vertices_P.resize(order.size());
    for (size_t i = 0; i < order.size(); ++i) mesh.vertices_P[i] = pts_[order[i]];
    std::vector<std::pair<int, std::array<int, 3>>> tris;
    for (int t = 0; t < NumTris(); ++t) {
      std::array<int, 3> tri = {vertex_id_[tris_[t][0]], vertex_id_[tris_[t][1]],
                                vertex_id_[tris_[t][2]]};
      std::rotate(tri.begin(), std::min_element(tri.begin(), tri.end()), tri.end());
      tris.emplace_back(face_id[tri_face_[t]], tri);
    }
    std::sort(tris.begin(), tris.end());
    mesh.triangles.clear();
    for (size_t t = 0; t < tris.size(); ++t) {
      mesh.triangles.push_back(tris[t].second);
      out_.faces_[tris[t].first].triangles.push_back(static_cast<int>(t));
    }
  }

  // Per-element geometry: face planes, areas, centroids, 2-D frames and loops; edge
  // directions, lengths and convexity; vertex incidences and pseudo-normals; bounds.
  void ComputeGeometry() {
    const TriangleMesh& mesh = out_.mesh_;
    for (BrepFace& face : out_.faces_) {
      PlaneSum sum;
      for (int t : face.triangles) {
        const auto& [a, b, c] = mesh.triangles[t];
        const Vec3 cross = (mesh.vertices_P[b] - mesh.vertices_P[a])
                               .cross(mesh.vertices_P[c] - mesh.vertices_P[a]);
        const double area = 0.5 * cross.norm();
        sum.cross += cross;
        sum.area += area;
        sum.moment += area * (mesh.vertices_P[a] + mesh.vertices_P[b] + mesh.vertices_P[c]) / 3.0;
      }
      face.normal_P = sum.Normal();
      face.area = sum.area;
      face.centroid_P = sum.Point();
      face.offset = face.normal_P.dot(face.centroid_P);
      // u along the first edge of the outer loop (canonical), projected into the plane.
      const auto& outer = face.loops[0].vertices;
      const Vec3 d = out_.vertices_[outer[1]].p_P - out_.vertices_[outer[0]].p_P;
      face.u_P = (d - d.dot(face.normal_P) * face.normal_P).normalized();
      face.v_P = face.normal_P.cross(face.u_P);
      face.loops_uv.clear();
      for (const BrepLoop& loop : face.loops) {
        std::vector<Eigen::Vector2d> uv;
        for (int v : loop.vertices) {
          const Vec3& p = out_.vertices_[v].p_P;
          uv.emplace_back(p.dot(face.u_P), p.dot(face.v_P));
        }
        face.loops_uv.push_back(std::move(uv));
      }
    }
    for (int e = 0; e < static_cast<int>(out_.edges_.size()); ++e) {
      BrepEdge& edge = out_.edges_[e];
      const Vec3 d = out_.vertices_[edge.v1].p_P - out_.vertices_[edge.v0].p_P;
      edge.length = d.norm();
      edge.direction_P = d / edge.length;
      // Walking v0 -> v1 with face_left on the left seen from outside, the solid is convex
      // there when n_left x n_right points along the walk.
      const Vec3& n_left = out_.faces_[edge.face_left].normal_P;
      const Vec3& n_right = out_.faces_[edge.face_right].normal_P;
      edge.convex = n_left.cross(n_right).dot(edge.direction_P) > 0.0;
      out_.vertices_[edge.v0].edges.push_back(e);
      out_.vertices_[edge.v1].edges.push_back(e);
    }
    for (int f = 0; f < static_cast<int>(out_.faces_.size()); ++f) {
      for (const BrepLoop& loop : out_.faces_[f].loops) {
        for (int v : loop.vertices) out_.vertices_[v].faces.push_back(f);
      }
    }
    const int nv = static_cast<int>(out_.vertices_.size());
    std::vector<Vec3> pseudo(nv, Vec3::Zero());
    for (int f = 0; f < static_cast<int>(out_.faces_.size()); ++f) {
      for (int t : out_.faces_[f].triangles) {
        const auto& tri = mesh.triangles[t];
        for (int k = 0; k < 3; ++k) {
          if (tri[k] >= nv) continue;
          const double angle =
              CornerAngle(mesh.vertices_P[tri[k]], mesh.vertices_P[tri[(k + 1) % 3]],
                          mesh.vertices_P[tri[(k + 2) % 3]]);
          pseudo[tri[k]] += angle * out_.faces_[f].normal_P;
        }
      }
    }
    out_.bounds_P_.setEmpty();
    for (int v = 0; v < nv; ++v) {
      BrepVertex& vertex = out_.vertices_[v];
      std::sort(vertex.edges.begin(), vertex.edges.end());
      std::sort(vertex.faces.begin(), vertex.faces.end());
      vertex.faces.erase(std::unique(vertex.faces.begin(), vertex.faces.end()), vertex.faces.end());
      vertex.pseudo_normal_P = pseudo[v].normalized();
      out_.bounds_P_.extend(vertex.p_P);
    }
  }

  // V - E + F - H = 2 (S - G) with S = 1; G from the triangle mesh (V - E + T = 2 - 2G).
  void CheckEulerPoincare() {
    int mesh_vertices = static_cast<int>(out_.mesh_.vertices_P.size());
    const int t = static_cast<int>(out_.mesh_.triangles.size());
    const int mesh_chi = mesh_vertices - 3 * t / 2 + t;
    if (mesh_chi > 2 || mesh_chi % 2 != 0) {
      Internal(StrCat("the triangle mesh has Euler characteristic ", mesh_chi,
                      ": expected an even number <= 2 for a closed orientable surface"));
    }
    int holes = 0;
    for (const BrepFace& face : out_.faces_) holes += static_cast<int>(face.loops.size()) - 1;
    const int v = static_cast<int>(out_.vertices_.size());
    const int e = static_cast<int>(out_.edges_.size());
    const int f = static_cast<int>(out_.faces_.size());
    const int chi = v - e + f - holes;
    if (chi != mesh_chi) {
      Fail(StrCat("Euler-Poincare check failed: expected V - E + F - H = 2 (S - G) = ", mesh_chi,
                  " (S = 1 shell, genus G = ", (2 - mesh_chi) / 2, " from the triangle mesh), got ",
                  v, " - ", e, " + ", f, " - ", holes, " = ", chi,
                  " (a face is not a planar region with holes)"));
    }
    out_.genus_ = (2 - mesh_chi) / 2;
  }

  struct RawEdge {
    int start = -1, end = -1;  // welded vertices; `left` is the face whose loop runs start->end
    int left = -1, right = -1;
  };
  struct RawLoop {
    int face = -1;
    std::vector<int> vertices;  // welded B-rep vertices in loop order
    std::vector<int> edges;     // raw edge from vertices[i] to vertices[i + 1]
  };

  const TriangleMesh& in_;
  const BrepOptions options_;
  const std::string name_;
  double tol_ = 0.0;         // absolute weld tolerance, m
  double diagonal_ = 0.0;    // bounding-box diagonal of the input, m
  Vec3 origin_P_;            // minimum corner of the input's bounding box
  std::vector<int> welded_;  // input vertex -> welded vertex
  std::vector<Vec3> pts_;    // welded vertex positions
  std::vector<int> origin_;  // welded vertex -> smallest input vertex index (for messages)
  std::vector<std::array<int, 3>> tris_;  // current triangles (welded ids)
  std::vector<int> tri_origin_;           // current triangle -> input triangle index
  std::vector<int> twin_;                 // half-edge 3t + k -> reverse half-edge
  std::vector<int> tri_face_;             // triangle -> face (builder numbering)
  std::vector<double> tri_height_;        // triangle -> its smallest height, m
  std::vector<PlaneSum> face_planes_;
  std::vector<char> is_brep_vertex_;
  std::vector<int> edge_of_;  // half-edge -> raw edge
  std::vector<RawEdge> raw_edges_;
  std::vector<RawLoop> loops_;
  std::vector<int> vertex_id_;  // welded vertex -> canonical id
  std::vector<MeshRepair> repairs_;
  Polyhedron out_;
};

Polyhedron Polyhedron::FromMesh(const TriangleMesh& mesh, const BrepOptions& options) {
  return PolyhedronBuilder(mesh, options).Build();
}

}  // namespace cfverify::geometry
