#include "cfverify/geometry/polyhedron.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cfverify/common/data_dir.h"
#include "cfverify/common/testing.h"

#include "cfverify/common/error.h"
#include "cfverify/geometry/polyhedron_json.h"
#include "cfverify/geometry/triangle_mesh.h"

namespace cfverify::geometry {
namespace {

using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using Vec3 = Eigen::Vector3d;

std::string DataPath(const std::string& relative) {
  return (RepositoryDataDir() / relative).string();
}

// ---------------------------------------------------------------------------------------------
// Box meshes triangulated in different ways. The corners of a box of full size s centred at
// the origin are c_i = ((i&1) ? +, (i&2) ? +, (i&4) ? +) s/2, as in MakeBoxMesh; each side is a
// quad (a, b, c, d) counter-clockwise seen from outside, with c = b + d - a.
constexpr std::array<std::array<int, 4>, 6> kBoxQuads = {{{0, 2, 3, 1},    // -z
                                                          {4, 5, 7, 6},    // +z
                                                          {0, 1, 5, 4},    // -y
                                                          {2, 6, 7, 3},    // +y
                                                          {0, 4, 6, 2},    // -x
                                                          {1, 3, 7, 5}}};  // +x

Vec3 BoxCorner(const Vec3& size, int i) {
  const Vec3 h = 0.5 * size;
  return Vec3((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
}

void AddTriangle(TriangleMesh& mesh, const Vec3& a, const Vec3& b, const Vec3& c) {
  const int base = static_cast<int>(mesh.vertices_P.size());
  mesh.vertices_P.insert(mesh.vertices_P.end(), {a, b, c});
  mesh.triangles.push_back({base, base + 1, base + 2});
}

// A triangle soup of the box where side k is an n[k] x n[k] grid of squares, each split along
// its diagonal from its (0, 0) corner, or along the other one when `other_diagonal`. With
// dyadic sizes and power-of-two n every grid point is exact, so shared points coincide bitwise.
TriangleMesh GridBox(const Vec3& size, const std::array<int, 6>& n, bool other_diagonal = false) {
  TriangleMesh mesh;
  mesh.source = "grid box";
  for (int k = 0; k < 6; ++k) {
    const auto& q = kBoxQuads[k];
    const Vec3 a = BoxCorner(size, q[0]);
    const Vec3 du = BoxCorner(size, q[1]) - a;
    const Vec3 dv = BoxCorner(size, q[3]) - a;
    auto p = [&](int i, int j) { return Vec3(a + du * i / n[k] + dv * j / n[k]); };
    for (int i = 0; i < n[k]; ++i) {
      for (int j = 0; j < n[k]; ++j) {
        if (!other_diagonal) {
          AddTriangle(mesh, p(i, j), p(i + 1, j), p(i + 1, j + 1));
          AddTriangle(mesh, p(i, j), p(i + 1, j + 1), p(i, j + 1));
        } else {
          AddTriangle(mesh, p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
          AddTriangle(mesh, p(i + 1, j), p(i, j + 1), p(i, j));
        }
      }
    }
  }
  return mesh;
}

// Each side split into 4 triangles around its centre (an indexed mesh of 14 vertices).
TriangleMesh CentreFanBox(const Vec3& size) {
  TriangleMesh mesh;
  mesh.source = "centre-fan box";
  for (int i = 0; i < 8; ++i) mesh.vertices_P.push_back(BoxCorner(size, i));
  for (const auto& q : kBoxQuads) {
    const int m = static_cast<int>(mesh.vertices_P.size());
    mesh.vertices_P.push_back(0.25 * (mesh.vertices_P[q[0]] + mesh.vertices_P[q[1]] +
                                      mesh.vertices_P[q[2]] + mesh.vertices_P[q[3]]));
    for (int k = 0; k < 4; ++k) mesh.triangles.push_back({q[k], q[(k + 1) % 4], m});
  }
  return mesh;
}

// `mesh` with its triangles in a shuffled order and each one's corners rotated (seeded).
TriangleMesh Shuffled(TriangleMesh mesh, unsigned seed) {
  std::mt19937 rng(seed);
  std::shuffle(mesh.triangles.begin(), mesh.triangles.end(), rng);
  for (auto& tri : mesh.triangles) std::rotate(tri.begin(), tri.begin() + rng() % 3, tri.end());
  return mesh;
}

// The counter-clockwise polygon `xy` extruded over z in [0, 1]; `top` triangulates it
// (counter-clockwise triangles of polygon indices).
TriangleMesh Prism(const std::vector<Eigen::Vector2d>& xy,
                   const std::vector<std::array<int, 3>>& top, const std::string& name) {
  const int n = static_cast<int>(xy.size());
  TriangleMesh mesh;
  mesh.source = name;
  for (const auto& p : xy) mesh.vertices_P.emplace_back(p.x(), p.y(), 0.0);
  for (const auto& p : xy) mesh.vertices_P.emplace_back(p.x(), p.y(), 1.0);
  for (const auto& [a, b, c] : top) {
    mesh.triangles.push_back({n + a, n + b, n + c});
    mesh.triangles.push_back({a, c, b});  // bottom, reversed
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    mesh.triangles.push_back({i, j, n + j});
    mesh.triangles.push_back({i, n + j, n + i});
  }
  return mesh;
}

// An L-shaped prism: the L (0,0) (2,0) (2,1) (1,1) (1,2) (0,2) extruded over z in [0, 1], its
// top a fan from (0,0) (every fan triangle is counter-clockwise and inside the L).
TriangleMesh LPrism() {
  return Prism({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}},
               {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}}, "L prism");
}

// A U-shaped prism: (0,0) (3,0) (3,2) (2,2) (2,1) (1,1) (1,2) (0,2); the two prong ends at
// y = 2 are coplanar faces that do not touch.
TriangleMesh UPrism() {
  return Prism({{0, 0}, {3, 0}, {3, 2}, {2, 2}, {2, 1}, {1, 1}, {1, 2}, {0, 2}},
               {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {0, 4, 5}, {0, 5, 7}, {5, 6, 7}}, "U prism");
}

Polyhedron LoadPart(const std::string& relative, double scale = 1.0) {
  return Polyhedron::FromMesh(LoadTriangleMesh(DataPath(relative), scale));
}

int CountHoles(const Polyhedron& poly) {
  int holes = 0;
  for (const auto& face : poly.faces()) holes += static_cast<int>(face.loops.size()) - 1;
  return holes;
}

int CountConcave(const Polyhedron& poly) {
  return static_cast<int>(std::count_if(poly.edges().begin(), poly.edges().end(),
                                        [](const BrepEdge& e) { return !e.convex; }));
}

double SignedArea2d(const std::vector<Eigen::Vector2d>& loop) {
  double area = 0.0;
  for (size_t i = 0; i < loop.size(); ++i) {
    const auto& p = loop[i];
    const auto& q = loop[(i + 1) % loop.size()];
    area += p.x() * q.y() - p.y() * q.x();
  }
  return 0.5 * area;
}

// Same counts, incidences, loops and edges at the same indices.
void ExpectSameTopology(const Polyhedron& a, const Polyhedron& b) {
  ASSERT_EQ(a.vertices().size(), b.vertices().size());
  ASSERT_EQ(a.edges().size(), b.edges().size());
  ASSERT_EQ(a.faces().size(), b.faces().size());
  EXPECT_EQ(a.genus(), b.genus());
  for (size_t i = 0; i < a.vertices().size(); ++i) {
    EXPECT_EQ(a.vertices()[i].edges, b.vertices()[i].edges) << "v" << i;
    EXPECT_EQ(a.vertices()[i].faces, b.vertices()[i].faces) << "v" << i;
  }
  for (size_t i = 0; i < a.edges().size(); ++i) {
    const BrepEdge& ea = a.edges()[i];
    const BrepEdge& eb = b.edges()[i];
    EXPECT_EQ(std::make_tuple(ea.v0, ea.v1, ea.face_left, ea.face_right, ea.convex),
              std::make_tuple(eb.v0, eb.v1, eb.face_left, eb.face_right, eb.convex))
        << "e" << i;
  }
  for (size_t i = 0; i < a.faces().size(); ++i) {
    const BrepFace& fa = a.faces()[i];
    const BrepFace& fb = b.faces()[i];
    EXPECT_LT((fa.normal_P - fb.normal_P).norm(), 1e-12) << "f" << i;
    ASSERT_EQ(fa.loops.size(), fb.loops.size()) << "f" << i;
    for (size_t k = 0; k < fa.loops.size(); ++k) {
      EXPECT_EQ(fa.loops[k].vertices, fb.loops[k].vertices) << "f" << i << " loop " << k;
      EXPECT_EQ(fa.loops[k].edges, fb.loops[k].edges) << "f" << i << " loop " << k;
    }
  }
}

// Two B-reps are the same solid with the same numbering: the same topology, and the same
// positions, normals, areas and volume (relative tolerance `tol`).
void ExpectSameBrep(const Polyhedron& a, const Polyhedron& b, double tol = 1e-12) {
  ExpectSameTopology(a, b);
  if (::testing::Test::HasFatalFailure()) return;
  EXPECT_NEAR(a.volume(), b.volume(), tol * std::abs(a.volume()));
  for (size_t i = 0; i < a.vertices().size(); ++i) {
    EXPECT_LT((a.vertices()[i].p_P - b.vertices()[i].p_P).norm(), tol * a.size()) << "v" << i;
    EXPECT_TRUE(a.vertices()[i].pseudo_normal_P.isApprox(b.vertices()[i].pseudo_normal_P, 1e-9))
        << "v" << i;
  }
  for (size_t i = 0; i < a.faces().size(); ++i) {
    EXPECT_NEAR(a.faces()[i].area, b.faces()[i].area, tol * a.faces()[i].area) << "f" << i;
  }
}

bool HasRepair(const Polyhedron& poly, const std::string& kind, int count) {
  for (const auto& r : poly.repairs()) {
    if (r.kind == kind && r.count == count) return true;
  }
  return false;
}

// Structural invariants that every B-rep must satisfy, checked from the outside.
void ExpectBrepInvariants(const Polyhedron& poly) {
  const auto& V = poly.vertices();
  const auto& E = poly.edges();
  const auto& F = poly.faces();
  for (size_t i = 0; i + 1 < V.size(); ++i) {
    const Vec3& p = V[i].p_P;
    const Vec3& q = V[i + 1].p_P;
    EXPECT_TRUE(std::tie(p.x(), p.y(), p.z()) < std::tie(q.x(), q.y(), q.z()))
        << "vertices not sorted by position at v" << i;
  }
  for (size_t i = 0; i < E.size(); ++i) {
    const BrepEdge& e = E[i];
    EXPECT_LT(e.v0, e.v1) << "e" << i;
    if (i + 1 < E.size()) {
      EXPECT_LT(std::make_pair(e.v0, e.v1), std::make_pair(E[i + 1].v0, E[i + 1].v1));
    }
    EXPECT_NE(e.face_left, e.face_right) << "e" << i;
    EXPECT_NEAR(e.direction_P.norm(), 1.0, 1e-12);
    EXPECT_NEAR((V[e.v1].p_P - V[e.v0].p_P).norm(), e.length, 1e-12 * poly.size());
    // face_left's loop runs v0 -> v1 through edge i; face_right's runs v1 -> v0.
    int left_uses = 0, right_uses = 0;
    for (int side = 0; side < 2; ++side) {
      const BrepFace& face = F[side == 0 ? e.face_left : e.face_right];
      for (const auto& loop : face.loops) {
        for (size_t k = 0; k < loop.vertices.size(); ++k) {
          const int from = loop.vertices[k];
          const int to = loop.vertices[(k + 1) % loop.vertices.size()];
          if (loop.edges[k] != static_cast<int>(i)) continue;
          if (side == 0 && from == e.v0 && to == e.v1) ++left_uses;
          if (side == 1 && from == e.v1 && to == e.v0) ++right_uses;
        }
      }
    }
    EXPECT_EQ(left_uses, 1) << "e" << i;
    EXPECT_EQ(right_uses, 1) << "e" << i;
    // The edge lies in both face planes.
    for (int f : {e.face_left, e.face_right}) {
      EXPECT_NEAR(F[f].normal_P.dot(V[e.v0].p_P), F[f].offset, 1e-9 * poly.size());
      EXPECT_NEAR(F[f].normal_P.dot(V[e.v1].p_P), F[f].offset, 1e-9 * poly.size());
    }
  }
  double area_sum = 0.0;
  for (size_t i = 0; i < F.size(); ++i) {
    const BrepFace& face = F[i];
    EXPECT_NEAR(face.normal_P.norm(), 1.0, 1e-12);
    EXPECT_NEAR(face.u_P.dot(face.normal_P), 0.0, 1e-12);
    EXPECT_LT((face.u_P.cross(face.v_P) - face.normal_P).norm(), 1e-12);
    ASSERT_EQ(face.loops.size(), face.loops_uv.size());
    double loop_area = 0.0;
    for (size_t k = 0; k < face.loops.size(); ++k) {
      const auto& loop = face.loops[k];
      ASSERT_GE(loop.vertices.size(), 3u);
      EXPECT_EQ(loop.vertices.front(),
                *std::min_element(loop.vertices.begin(), loop.vertices.end()))
          << "loop does not start at its smallest vertex";
      const double a = SignedArea2d(face.loops_uv[k]);
      if (k == 0) {
        EXPECT_GT(a, 0.0) << "f" << i << ": the outer loop must be counter-clockwise";
      } else {
        EXPECT_LT(a, 0.0) << "f" << i << ": a hole must be clockwise";
      }
      loop_area += a;
      for (size_t j = 0; j < loop.vertices.size(); ++j) {
        const Vec3& p = V[loop.vertices[j]].p_P;
        const Vec3 back = face.loops_uv[k][j].x() * face.u_P + face.loops_uv[k][j].y() * face.v_P +
                          face.offset * face.normal_P;
        EXPECT_LT((back - p).norm(), 1e-9 * poly.size());
      }
    }
    EXPECT_NEAR(loop_area, face.area, 1e-9 * face.area) << "f" << i;
    area_sum += face.area;
  }
  // Euler-Poincare with one shell.
  EXPECT_EQ(static_cast<int>(V.size()) - static_cast<int>(E.size()) + static_cast<int>(F.size()) -
                CountHoles(poly),
            2 * (1 - poly.genus()));
  // Divergence theorem: volume = sum over faces of area * offset / 3.
  double volume = 0.0;
  for (const auto& face : F) volume += face.area * face.offset / 3.0;
  EXPECT_NEAR(volume, poly.volume(), 1e-9 * std::abs(poly.volume()));
  EXPECT_GT(area_sum, 0.0);
}

// ---------------------------------------------------------------------------------------------

TEST(PolyhedronTest, BoxHasSixFacesTwelveConvexEdgesEightVertices) {
  const Polyhedron box = Polyhedron::FromMesh(MakeBoxMesh(Vec3(1, 2, 4)));
  EXPECT_EQ(box.vertices().size(), 8u);
  EXPECT_EQ(box.edges().size(), 12u);
  EXPECT_EQ(box.faces().size(), 6u);
  EXPECT_EQ(CountHoles(box), 0);
  EXPECT_EQ(box.genus(), 0);
  EXPECT_EQ(CountConcave(box), 0);
  EXPECT_DOUBLE_EQ(box.volume(), 8.0);
  EXPECT_TRUE(box.repairs().empty());
  EXPECT_EQ(box.name(), "box");
  EXPECT_TRUE(box.bounds_P().min().isApprox(Vec3(-0.5, -1, -2)));
  EXPECT_TRUE(box.bounds_P().max().isApprox(Vec3(0.5, 1, 2)));
  EXPECT_DOUBLE_EQ(box.size(), std::sqrt(1.0 + 4.0 + 16.0));
  ExpectBrepInvariants(box);
}

TEST(PolyhedronTest, BoxVerticesAreSortedLexicographically) {
  const Polyhedron box = Polyhedron::FromMesh(MakeBoxMesh(Vec3(1, 2, 4)));
  // x first, then y, then z: v0 = (-,-,-), v1 = (-,-,+), v2 = (-,+,-), ..., v7 = (+,+,+).
  for (int i = 0; i < 8; ++i) {
    const Vec3 expected((i & 4) ? 0.5 : -0.5, (i & 2) ? 1.0 : -1.0, (i & 1) ? 2.0 : -2.0);
    EXPECT_EQ(box.vertices()[i].p_P, expected) << "v" << i;
    EXPECT_EQ(box.vertices()[i].edges.size(), 3u);
    EXPECT_EQ(box.vertices()[i].faces.size(), 3u);
    // Angle-weighted mean of three orthogonal normals with equal (90 deg) angles.
    EXPECT_TRUE(box.vertices()[i].pseudo_normal_P.isApprox(
        Vec3(expected.x() / 0.5, expected.y(), expected.z() / 2.0) / std::sqrt(3.0), 1e-12));
  }
}

TEST(PolyhedronTest, BoxFacesAreOrderedBySmallestVertexThenNormal) {
  const Polyhedron box = Polyhedron::FromMesh(MakeBoxMesh(Vec3(1, 2, 4)));
  // v0 = (-,-,-) touches -x, -y, -z; lexicographic normal order: (-1,0,0) < (0,-1,0) < (0,0,-1).
  // v7 = (+,+,+) is the smallest vertex of none; +z (0,0,1) has v1 as its smallest vertex, +y
  // has v2 and +x has v4.
  const std::vector<Vec3> expected = {Vec3(-1, 0, 0), Vec3(0, -1, 0), Vec3(0, 0, -1),
                                      Vec3(0, 0, 1),  Vec3(0, 1, 0),  Vec3(1, 0, 0)};
  for (int f = 0; f < 6; ++f) {
    EXPECT_LT((box.faces()[f].normal_P - expected[f]).norm(), 1e-15) << "f" << f;
  }
  // -x face: x = -0.5, vertices v0..v3, outer loop counter-clockwise about -x starting at v0:
  // seen from -x, (y, z) with y to the left: v0 (-1,-2) -> v1 (-1,2) -> v3 (1,2) -> v2 (1,-2).
  EXPECT_THAT(box.faces()[0].loops[0].vertices, ElementsAre(0, 1, 3, 2));
  EXPECT_DOUBLE_EQ(box.faces()[0].area, 8.0);    // 2 x 4
  EXPECT_DOUBLE_EQ(box.faces()[0].offset, 0.5);  // (-1,0,0) . (-0.5, y, z)
  EXPECT_DOUBLE_EQ(box.faces()[2].area, 2.0);    // -z: 1 x 2
  EXPECT_TRUE(box.faces()[2].centroid_P.isApprox(Vec3(0, 0, -2)));
  for (const auto& face : box.faces()) EXPECT_EQ(face.triangles.size(), 2u);
}

TEST(PolyhedronTest, BoxEdgesSortedWithLeftFaceRunningFromV0ToV1) {
  const Polyhedron box = Polyhedron::FromMesh(MakeBoxMesh(Vec3(1, 2, 4)));
  // e0 = v0-v1: (-0.5,-1,-2) -> (-0.5,-1,2), along +z, between -x (f0) and -y (f1). Walking
  // up +z, seen from outside, -y lies on the left... check: the -x loop runs v0 -> v1.
  const BrepEdge& e0 = box.edges()[0];
  EXPECT_EQ(e0.v0, 0);
  EXPECT_EQ(e0.v1, 1);
  EXPECT_EQ(e0.face_left, 0);
  EXPECT_EQ(e0.face_right, 1);
  EXPECT_TRUE(e0.direction_P.isApprox(Vec3(0, 0, 1)));
  EXPECT_DOUBLE_EQ(e0.length, 4.0);
  EXPECT_TRUE(e0.convex);
  const std::vector<std::pair<int, int>> expected = {{0, 1}, {0, 2}, {0, 4}, {1, 3},
                                                     {1, 5}, {2, 3}, {2, 6}, {3, 7},
                                                     {4, 5}, {4, 6}, {5, 7}, {6, 7}};
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(std::make_pair(box.edges()[i].v0, box.edges()[i].v1), expected[i]) << "e" << i;
  }
}

TEST(PolyhedronTest, OtherDiagonalGivesTheSameBrep) {
  const Vec3 size(1, 2, 4);
  const Polyhedron reference = Polyhedron::FromMesh(MakeBoxMesh(size));
  const Polyhedron other =
      Polyhedron::FromMesh(GridBox(size, {1, 1, 1, 1, 1, 1}, /*other_diagonal=*/true));
  ExpectSameBrep(reference, other);
  EXPECT_TRUE(other.repairs().empty()) << "welding a soup of exact duplicates is no repair";
}

TEST(PolyhedronTest, CentreFanTriangulationGivesTheSameBrep) {
  const Vec3 size(1, 2, 4);
  const Polyhedron reference = Polyhedron::FromMesh(MakeBoxMesh(size));
  const Polyhedron fan = Polyhedron::FromMesh(CentreFanBox(size));
  ExpectSameBrep(reference, fan);
  EXPECT_EQ(fan.mesh().triangles.size(), 24u);
  EXPECT_EQ(fan.mesh().vertices_P.size(), 14u);  // 8 B-rep vertices first, then 6 centres
  for (int i = 0; i < 8; ++i) EXPECT_EQ(fan.mesh().vertices_P[i], fan.vertices()[i].p_P);
  for (const auto& face : fan.faces()) EXPECT_EQ(face.triangles.size(), 4u);
  EXPECT_TRUE(fan.repairs().empty());
}

TEST(PolyhedronTest, ShuffledAndRotatedTrianglesGiveTheSameBrep) {
  const Vec3 size(1, 2, 4);
  const Polyhedron reference = Polyhedron::FromMesh(MakeBoxMesh(size));
  for (unsigned seed : {1u, 2u, 3u}) {
    ExpectSameBrep(reference, Polyhedron::FromMesh(Shuffled(CentreFanBox(size), seed)));
    ExpectSameBrep(reference,
                   Polyhedron::FromMesh(Shuffled(GridBox(size, {2, 4, 1, 2, 4, 1}), seed)));
  }
}

TEST(PolyhedronTest, GridFacesMergeAndVerticesInsideEdgesAreRemoved) {
  const Vec3 size(1, 2, 4);
  // 4 x 4 grids: 16 interior points per side and 3 points inside each box edge, all dropped.
  const Polyhedron grid = Polyhedron::FromMesh(GridBox(size, {4, 4, 4, 4, 4, 4}));
  ExpectSameBrep(Polyhedron::FromMesh(MakeBoxMesh(size)), grid);
  EXPECT_EQ(grid.mesh().triangles.size(), 6u * 32u);
  EXPECT_EQ(grid.mesh().vertices_P.size(), 8u + 12u * 3u + 6u * 9u);
  ExpectBrepInvariants(grid);
}

TEST(PolyhedronTest, SubdividedFaceTJunctionsAreSplitAndReported) {
  const Vec3 size(1, 2, 4);
  // +z is a 2 x 2 grid, the sides 1 x 1: the midpoint of each of the 4 top edges lies inside
  // the top edge of a side triangle.
  const Polyhedron t = Polyhedron::FromMesh(GridBox(size, {1, 2, 1, 1, 1, 1}));
  ExpectSameBrep(Polyhedron::FromMesh(MakeBoxMesh(size)), t);
  EXPECT_TRUE(HasRepair(t, "split_t_junctions", 4));
  EXPECT_EQ(t.repairs().size(), 1u);
  // Each of the 4 split side triangles became 2: 12 - 2 + 8 + 4 = 22 triangles.
  EXPECT_EQ(t.mesh().triangles.size(), 10u + 8u + 4u);
}

TEST(PolyhedronTest, SeveralTJunctionsPerEdgeAndPerTriangle) {
  const Vec3 size(1, 2, 4);
  // +z 4 x 4 (3 points inside each top edge), the 4 sides 2 x 2 (their top-edge midpoints are
  // shared with +z; the 1/4 and 3/4 points of +z split each of the 2 side triangles on a top
  // edge: 2 per top edge = 8), bottom 1 x 1 (the sides' bottom-edge midpoints lie inside its
  // 4 edges = 4). The sides' vertical midpoints are shared: no T-junction there.
  const Polyhedron t = Polyhedron::FromMesh(GridBox(size, {1, 4, 2, 2, 2, 2}));
  ExpectSameBrep(Polyhedron::FromMesh(MakeBoxMesh(size)), t);
  EXPECT_TRUE(HasRepair(t, "split_t_junctions", 8 + 4)) << t.repairs()[0].count;
  ExpectBrepInvariants(t);
}

TEST(PolyhedronTest, TJunctionIsAnErrorWhenRepairIsOff) {
  BrepOptions options;
  options.repair = false;
  EXPECT_CFV_ERROR(Polyhedron::FromMesh(GridBox(Vec3(1, 2, 4), {1, 2, 1, 1, 1, 1}), options),
                   ErrorCode::kInvalidMesh,
                   AllOf(HasSubstr("T-junction"), HasSubstr("lies inside the edge")));
}

TEST(PolyhedronTest, DegenerateTrianglesAreRemovedAndReported) {
  TriangleMesh mesh = MakeBoxMesh(Vec3(1, 2, 4));
  // A triangle with a repeated vertex and a collinear sliver (v0, midpoint of v0-v1, v1).
  mesh.triangles.push_back({0, 0, 5});
  mesh.vertices_P.push_back(0.5 * (mesh.vertices_P[0] + mesh.vertices_P[1]));
  const int mid = static_cast<int>(mesh.vertices_P.size()) - 1;
  mesh.triangles.push_back({0, mid, 1});
  const Polyhedron poly = Polyhedron::FromMesh(mesh);
  EXPECT_TRUE(HasRepair(poly, "removed_degenerate_triangles", 2));
  // The midpoint is used by no triangle once the sliver is gone: only the two repairs.
  ExpectSameBrep(Polyhedron::FromMesh(MakeBoxMesh(Vec3(1, 2, 4))), poly);
  BrepOptions options;
  options.repair = false;
  EXPECT_CFV_ERROR(Polyhedron::FromMesh(mesh, options), ErrorCode::kInvalidMesh,
                   HasSubstr("is degenerate"));
}

TEST(PolyhedronTest, NearCoincidentVerticesOfAnIndexedMeshAreWeldedAndReported) {
  // A centre-fan box whose side centres are duplicated, one copy moved by 1e-9 (well inside
  // the weld tolerance 1e-6 * sqrt(21)).
  TriangleMesh mesh = CentreFanBox(Vec3(1, 2, 4));
  const int n = static_cast<int>(mesh.vertices_P.size());
  for (int i = 8; i < n; ++i) mesh.vertices_P.push_back(mesh.vertices_P[i] + Vec3(1e-9, 0, 0));
  for (size_t t = 0; t < mesh.triangles.size(); t += 2) mesh.triangles[t][2] += n - 8;
  const Polyhedron poly = Polyhedron::FromMesh(mesh);
  EXPECT_TRUE(HasRepair(poly, "welded_vertices", 6)) << poly.repairs().size();
  ExpectSameBrep(Polyhedron::FromMesh(MakeBoxMesh(Vec3(1, 2, 4))), poly);
  BrepOptions options;
  options.repair = false;
  EXPECT_CFV_ERROR(Polyhedron::FromMesh(mesh, options), ErrorCode::kInvalidMesh,
                   HasSubstr("farther apart than the weld tolerance"));
}

TEST(PolyhedronTest, InsideOutMeshIsFlippedAndReported) {
  TriangleMesh mesh = MakeBoxMesh(Vec3(1, 2, 4));
  for (auto& tri : mesh.triangles) std::swap(tri[1], tri[2]);
  const Polyhedron poly = Polyhedron::FromMesh(mesh);
  EXPECT_TRUE(HasRepair(poly, "flipped_orientation", 12));
  EXPECT_DOUBLE_EQ(poly.volume(), 8.0);
  ExpectSameBrep(Polyhedron::FromMesh(MakeBoxMesh(Vec3(1, 2, 4))), poly);
  BrepOptions options;
  options.repair = false;
  EXPECT_CFV_ERROR(Polyhedron::FromMesh(mesh, options), ErrorCode::kInvalidMesh,
                   AllOf(HasSubstr("expected a positive volume"), HasSubstr("inside-out")));
}

TEST(PolyhedronTest, NonConvexFaceAndConcaveEdgeOfAnLPrism) {
  const Polyhedron l = Polyhedron::FromMesh(LPrism());
  EXPECT_EQ(l.vertices().size(), 12u);
  EXPECT_EQ(l.edges().size(), 18u);
  EXPECT_EQ(l.faces().size(), 8u);
  EXPECT_DOUBLE_EQ(l.volume(), 3.0);
  ExpectBrepInvariants(l);
  // The only concave edge is the vertical one at the reflex corner (1, 1).
  ASSERT_EQ(CountConcave(l), 1);
  for (const auto& e : l.edges()) {
    if (e.convex) continue;
    EXPECT_EQ(l.vertices()[e.v0].p_P, Vec3(1, 1, 0));
    EXPECT_EQ(l.vertices()[e.v1].p_P, Vec3(1, 1, 1));
  }
  // The top face (+z) is the non-convex hexagon, area 3.
  int top = -1;
  for (size_t f = 0; f < l.faces().size(); ++f) {
    if (l.faces()[f].normal_P.isApprox(Vec3(0, 0, 1))) top = static_cast<int>(f);
  }
  ASSERT_GE(top, 0);
  EXPECT_EQ(l.faces()[top].loops.size(), 1u);
  EXPECT_EQ(l.faces()[top].loops[0].vertices.size(), 6u);
  EXPECT_DOUBLE_EQ(l.faces()[top].area, 3.0);
  EXPECT_TRUE(l.faces()[top].centroid_P.isApprox(Vec3(5.0 / 6.0, 5.0 / 6.0, 1.0)));
}

TEST(PolyhedronTest, FineGridRoundedToFloatStillMergesIntoSixFaces) {
  // A 60 x 60 x 50 mm block, turned so that no side is axis-aligned, as a float STL would
  // hold it: 32 x 32 grids (triangles of about 2 mm) with every coordinate rounded to float.
  // Coplanar triangles' normals then differ by rounding noise up to about 1e-5 rad, more than
  // coplanar_angle_tol; their vertices still lie well within the weld tolerance of the plane.
  TriangleMesh mesh = GridBox(Vec3(0.06, 0.06, 0.05), {32, 32, 32, 32, 32, 32});
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  for (auto& p : mesh.vertices_P) p = (R * p + Vec3(0.1, 0.2, 0.3)).cast<float>().cast<double>();
  double largest_angle = 0.0;  // between a triangle's normal and its side's exact normal
  for (const auto& [a, b, c] : mesh.triangles) {
    const Vec3 n = (mesh.vertices_P[b] - mesh.vertices_P[a])
                       .cross(mesh.vertices_P[c] - mesh.vertices_P[a])
                       .normalized();
    double best = M_PI;
    for (int axis = 0; axis < 3; ++axis) {
      for (double sign : {-1.0, 1.0}) {
        best = std::min(best, std::acos(std::clamp(n.dot(sign * R.col(axis)), -1.0, 1.0)));
      }
    }
    largest_angle = std::max(largest_angle, best);
  }
  EXPECT_GT(largest_angle, BrepOptions{}.coplanar_angle_tol);  // the test's premise
  const Polyhedron poly = Polyhedron::FromMesh(mesh);
  EXPECT_EQ(poly.faces().size(), 6u);
  EXPECT_EQ(poly.edges().size(), 12u);
  EXPECT_EQ(poly.vertices().size(), 8u);
  EXPECT_NEAR(poly.volume(), 0.06 * 0.06 * 0.05, 1e-12);
}

TEST(PolyhedronTest, CoplanarFacesThatDoNotTouchStaySeparate) {
  const Polyhedron u = Polyhedron::FromMesh(UPrism());
  EXPECT_EQ(u.vertices().size(), 16u);
  EXPECT_EQ(u.edges().size(), 24u);
  EXPECT_EQ(u.faces().size(), 10u);  // 8 walls, top, bottom
  EXPECT_DOUBLE_EQ(u.volume(), 5.0);
  EXPECT_EQ(CountConcave(u), 2);  // the vertical edges at the reflex corners (1,1) and (2,1)
  ExpectBrepInvariants(u);
  // +y faces: the two prong ends at y = 2 (coplanar, apart) and the slot's bottom at y = 1,
  // each 1 x 1.
  std::vector<std::pair<double, double>> offsets_and_areas;
  for (const auto& face : u.faces()) {
    if (face.normal_P.isApprox(Vec3(0, 1, 0))) {
      offsets_and_areas.emplace_back(face.offset, face.area);
    }
  }
  std::sort(offsets_and_areas.begin(), offsets_and_areas.end());
  EXPECT_THAT(offsets_and_areas, ElementsAre(std::make_pair(1.0, 1.0), std::make_pair(2.0, 1.0),
                                             std::make_pair(2.0, 1.0)));
}

TEST(PolyhedronTest, BuildingIsDeterministic) {
  const TriangleMesh mesh = Shuffled(GridBox(Vec3(1, 2, 4), {2, 4, 1, 2, 4, 1}), 7);
  EXPECT_EQ(PolyhedronToJson(Polyhedron::FromMesh(mesh)).dump(),
            PolyhedronToJson(Polyhedron::FromMesh(mesh)).dump());
}

TEST(PolyhedronTest, FiveThousandTrianglesBuildWellUnderASecond) {
  // 6 sides x 32 x 32 squares x 2 = 12288 triangles (36864 soup vertices).
  const TriangleMesh mesh = GridBox(Vec3(1, 2, 4), {32, 32, 32, 32, 32, 32});
  const auto start = std::chrono::steady_clock::now();
  const Polyhedron poly = Polyhedron::FromMesh(mesh);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(poly.faces().size(), 6u);
  EXPECT_EQ(poly.edges().size(), 12u);
#ifdef NDEBUG
  EXPECT_LT(seconds, 1.0);  // about 0.02 s on the development machine
#else
  EXPECT_LT(seconds, 5.0);  // unoptimised Eigen: about 0.5 s
#endif
  RecordProperty("build_seconds", std::to_string(seconds));
}

// --- Real parts (millimetre STL files, scale 0.001) ------------------------------------------

struct PartCounts {
  const char* file;
  int vertices, edges, faces, holes, genus, concave;
};

class AghPartTest : public ::testing::TestWithParam<PartCounts> {};

TEST_P(AghPartTest, HasTheExpectedCounts) {
  const PartCounts& c = GetParam();
  const Polyhedron poly = LoadPart(std::string("parts/agh_peg_hole/") + c.file, 0.001);
  EXPECT_EQ(static_cast<int>(poly.vertices().size()), c.vertices);
  EXPECT_EQ(static_cast<int>(poly.edges().size()), c.edges);
  EXPECT_EQ(static_cast<int>(poly.faces().size()), c.faces);
  EXPECT_EQ(CountHoles(poly), c.holes);
  EXPECT_EQ(poly.genus(), c.genus);
  EXPECT_EQ(CountConcave(poly), c.concave);
  EXPECT_TRUE(poly.repairs().empty());
  ExpectBrepInvariants(poly);
}

// Prisms of n sides: 2n vertices, 3n edges, n + 2 faces. A 60 x 60 x 50 block with an n-gon
// through-hole: 8 + 2n vertices, 12 + 3n edges, 6 + n faces, top and bottom each with 1 hole
// loop, genus 1 (V - E + F - H = 0); the n vertical hole edges are concave (270 deg inside),
// the 2n rim edges convex (90 deg). The board has 4 + 6 + 8 + 12 = 30 hole sides.
INSTANTIATE_TEST_SUITE_P(Parts, AghPartTest,
                         ::testing::Values(PartCounts{"4gon_peg.stl", 8, 12, 6, 0, 0, 0},
                                           PartCounts{"6gon_peg.stl", 12, 18, 8, 0, 0, 0},
                                           PartCounts{"8gon_peg.stl", 16, 24, 10, 0, 0, 0},
                                           PartCounts{"4gon_box_t5mm.stl", 16, 24, 10, 2, 1, 4},
                                           PartCounts{"6gon_box_t5mm.stl", 20, 30, 12, 2, 1, 6},
                                           PartCounts{"8gon_box_t5mm.stl", 24, 36, 14, 2, 1, 8},
                                           PartCounts{"insertion_box_t5mm.stl", 68, 102, 36, 8, 4,
                                                      30}),
                         [](const ::testing::TestParamInfo<PartCounts>& info) {
                           std::string name = info.param.file;
                           name = name.substr(0, name.find('.'));
                           std::replace(name.begin(), name.end(), '-', '_');
                           return "p" + name;
                         });

TEST_P(AghPartTest, TurnedAndRoundedToFloatKeepsItsCounts) {
  // The part turned and moved (seeded), then rounded to float as an STL file would store it:
  // the B-rep's elements must not depend on the part lying along the axes.
  const PartCounts& c = GetParam();
  TriangleMesh mesh =
      LoadTriangleMesh(DataPath(std::string("parts/agh_peg_hole/") + c.file), 0.001);
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int trial = 0; trial < 3; ++trial) {
    const Vec3 axis = Vec3(uniform(rng), uniform(rng), uniform(rng)).normalized();
    const Eigen::Matrix3d R = Eigen::AngleAxisd(3.0 * uniform(rng), axis).toRotationMatrix();
    const Vec3 offset(uniform(rng), uniform(rng), uniform(rng));
    TriangleMesh turned = mesh;
    for (auto& p : turned.vertices_P) p = (R * p + offset).cast<float>().cast<double>();
    const Polyhedron poly = Polyhedron::FromMesh(turned);
    EXPECT_EQ(static_cast<int>(poly.vertices().size()), c.vertices) << "trial " << trial;
    EXPECT_EQ(static_cast<int>(poly.edges().size()), c.edges) << "trial " << trial;
    EXPECT_EQ(static_cast<int>(poly.faces().size()), c.faces) << "trial " << trial;
    EXPECT_EQ(CountHoles(poly), c.holes) << "trial " << trial;
    EXPECT_EQ(poly.genus(), c.genus) << "trial " << trial;
    EXPECT_EQ(CountConcave(poly), c.concave) << "trial " << trial;
  }
}

TEST(PolyhedronTest, SquareHoleBlockTopAndBottomHaveOneHoleAndConcaveEdgesAreVertical) {
  const Polyhedron box = LoadPart("parts/agh_peg_hole/4gon_box_t5mm.stl", 0.001);
  int with_hole = 0;
  for (const auto& face : box.faces()) {
    if (face.loops.size() == 2) {
      ++with_hole;
      EXPECT_NEAR(std::abs(face.normal_P.z()), 1.0, 1e-12);
      EXPECT_EQ(face.loops[0].vertices.size(), 4u);
      EXPECT_EQ(face.loops[1].vertices.size(), 4u);
    }
  }
  EXPECT_EQ(with_hole, 2);
  for (const auto& e : box.edges()) {
    const Vec3 mid = 0.5 * (box.vertices()[e.v0].p_P + box.vertices()[e.v1].p_P);
    const bool inner = mid.head<2>().norm() < 0.025;  // the hole's half-diagonal is ~20.5 mm
    const bool vertical = std::abs(e.direction_P.z()) > 0.999;
    EXPECT_EQ(e.convex, !(inner && vertical)) << "edge at " << mid.transpose();
  }
  // Volume from the file's coordinates: 60 x 60 x 50 minus (2 x 14.4957)^2 x 50 mm^3, in m^3.
  // assimp reads coordinates as float: the hole's corners are at float(14.4957) mm.
  const double hole = 2 * static_cast<double>(14.4957f);
  EXPECT_NEAR(box.volume(), (60.0 * 60.0 * 50.0 - hole * hole * 50.0) * 1e-9, 1e-18);
}

TEST(PolyhedronTest, ScaleMultipliesVolumeByItsCube) {
  const Polyhedron mm = LoadPart("parts/agh_peg_hole/4gon_peg.stl", 1.0);
  const Polyhedron m = LoadPart("parts/agh_peg_hole/4gon_peg.stl", 0.001);
  // 4gon_peg: corners at +-14.1421 mm (read by assimp as a float), height 100 mm.
  const double side = 2 * static_cast<double>(14.1421f);
  EXPECT_NEAR(mm.volume(), side * side * 100.0, 1e-9);
  EXPECT_NEAR(m.volume(), mm.volume() * 1e-9, 1e-12 * m.volume());
  ExpectSameTopology(mm, m);
  for (size_t i = 0; i < m.vertices().size(); ++i) {
    EXPECT_TRUE(m.vertices()[i].p_P.isApprox(1e-3 * mm.vertices()[i].p_P, 1e-15));
  }
}

TEST(PolyhedronTest, CubeFilesInEveryFormatGiveTheSameBrep) {
  const Polyhedron reference = LoadPart("meshes/cube.stl");
  EXPECT_EQ(reference.faces().size(), 6u);
  EXPECT_DOUBLE_EQ(reference.volume(), 8.0);  // side 2
  EXPECT_TRUE(reference.bounds_P().min().isApprox(Vec3(-0.5, 0, 0.5)));
  for (const char* file :
       {"meshes/cube_binary.stl", "meshes/cube.obj", "meshes/cube.ply", "meshes/cube.off"}) {
    SCOPED_TRACE(file);
    const Polyhedron poly = LoadPart(file);
    ExpectSameBrep(reference, poly);
    EXPECT_TRUE(poly.repairs().empty());
  }
}

TEST(PolyhedronTest, TJunctionFileIsRepaired) {
  const Polyhedron poly = LoadPart("meshes/cube_t_junctions.obj");
  ExpectSameBrep(LoadPart("meshes/cube.stl"), poly);
  EXPECT_TRUE(HasRepair(poly, "split_t_junctions", 4));
}

// --- Bad input --------------------------------------------------------------------------------

TEST(PolyhedronErrorsTest, EmptyMeshIsEmptyMesh) {
  EXPECT_CFV_ERROR(Polyhedron::FromMesh(TriangleMesh{}), ErrorCode::kEmptyMesh,
                   HasSubstr("got no triangles"));
}

TEST(PolyhedronErrorsTest, OpenMeshNamesTheOpenEdge) {
  // cube.stl without its last triangle (corners (1.5,0,0.5), (1.5,2,2.5), (1.5,0,2.5)). Input
  // vertices are numbered 3t + k; corner (1.5,0,0.5) first appears as vertex 5 (triangle 1),
  // (1.5,0,2.5) as vertex 7 (triangle 2). The remaining triangle on that edge is triangle 4.
  EXPECT_CFV_ERROR(
      LoadPart("meshes/bad/cube_open.stl"), ErrorCode::kInvalidMesh,
      AllOf(HasSubstr("cube_open.stl: open edge between vertices 5 and 7 at (1.5, 0, 0.5) and "
                      "(1.5, 0, 2.5): expected every edge to be shared by 2 triangles, got 1 "
                      "(triangle 4)"),
            HasSubstr("the mesh has 3 open edges")));
}

TEST(PolyhedronErrorsTest, TwoCubesSharingAnEdgeAreNonManifold) {
  EXPECT_CFV_ERROR(LoadPart("meshes/bad/two_cubes_sharing_edge.stl"), ErrorCode::kInvalidMesh,
                   AllOf(HasSubstr("non-manifold edge between vertices"), HasSubstr("(1, 1, 0)"),
                         HasSubstr("(1, 1, 1)"), HasSubstr("expected 2 triangles, got 4")));
}

TEST(PolyhedronErrorsTest, FlippedTriangleIsInconsistentOrientation) {
  // Triangle 0 of cube.stl reversed to corners (-0.5,0,0.5), (1.5,2,0.5), (-0.5,2,0.5): its edge
  // from input vertex 0 to input vertex 1 is also used in that direction by triangle 1.
  EXPECT_CFV_ERROR(
      LoadPart("meshes/bad/cube_flipped_triangle.stl"), ErrorCode::kInvalidMesh,
      AllOf(HasSubstr("inconsistent orientation at the edge between vertices 0 and 1 at "
                      "(-0.5, 0, 0.5) and (1.5, 2, 0.5)"),
            HasSubstr("got both from vertex 0 to vertex 1 (triangles 0 and 1"),
            HasSubstr("the mesh has 3 such edges")));
}

TEST(PolyhedronErrorsTest, TwoCubesSharingAVertexAreANonManifoldVertex) {
  TriangleMesh mesh = MakeBoxMesh(Vec3(1, 1, 1));
  const TriangleMesh other = MakeBoxMesh(Vec3(1, 1, 1));
  const int base = static_cast<int>(mesh.vertices_P.size());
  for (const auto& p : other.vertices_P) mesh.vertices_P.push_back(p + Vec3(1, 1, 1));
  for (const auto& t : other.triangles) {
    mesh.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
  // Corner 7 of the first, (0.5, 0.5, 0.5), is corner 0 of the second (input vertex 8).
  EXPECT_CFV_ERROR(Polyhedron::FromMesh(mesh), ErrorCode::kInvalidMesh,
                   AllOf(HasSubstr("non-manifold vertex 7 at (0.5, 0.5, 0.5)"),
                         HasSubstr("expected its triangles to form 1 fan, got 2")));
}

TEST(PolyhedronErrorsTest, TwoSeparateCubesAreTwoShells) {
  TriangleMesh mesh = MakeBoxMesh(Vec3(1, 1, 1));
  const int base = static_cast<int>(mesh.vertices_P.size());
  for (int i = 0; i < base; ++i) mesh.vertices_P.push_back(mesh.vertices_P[i] + Vec3(3, 0, 0));
  for (int t = 0; t < 12; ++t) {
    const auto tri = mesh.triangles[t];
    mesh.triangles.push_back({tri[0] + base, tri[1] + base, tri[2] + base});
  }
  EXPECT_CFV_ERROR(Polyhedron::FromMesh(mesh), ErrorCode::kInvalidMesh,
                   HasSubstr("expected 1 connected shell (one closed surface), got 2"));
}

TEST(PolyhedronErrorsTest, NonFiniteVertexAndBadIndexAreInvalidMesh) {
  TriangleMesh nan = MakeBoxMesh(Vec3(1, 1, 1));
  nan.vertices_P[3].y() = std::nan("");
  EXPECT_CFV_ERROR(Polyhedron::FromMesh(nan), ErrorCode::kInvalidMesh,
                   AllOf(HasSubstr("vertex 3"), HasSubstr("non-finite coordinate")));
  TriangleMesh index = MakeBoxMesh(Vec3(1, 1, 1));
  index.triangles[5][1] = 8;
  EXPECT_CFV_ERROR(Polyhedron::FromMesh(index), ErrorCode::kInvalidMesh,
                   HasSubstr("triangle 5 refers to vertex 8: expected an index in [0, 8)"));
}

TEST(PolyhedronErrorsTest, FlatOrPointMeshIsInvalid) {
  TriangleMesh flat;
  flat.source = "flat";
  flat.vertices_P = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  flat.triangles = {{0, 1, 2}, {0, 2, 1}};  // both sides of one triangle: closed, zero volume
  EXPECT_CFV_ERROR(Polyhedron::FromMesh(flat), ErrorCode::kInvalidMesh,
                   HasSubstr("expected a solid with a volume above"));
  TriangleMesh point;
  point.vertices_P = {Vec3(1, 1, 1), Vec3(1, 1, 1), Vec3(1, 1, 1)};
  point.triangles = {{0, 1, 2}};
  EXPECT_CFV_ERROR(Polyhedron::FromMesh(point), ErrorCode::kInvalidMesh,
                   HasSubstr("expected a solid of non-zero size"));
}

TEST(PolyhedronErrorsTest, OptionsOutOfRangeAreInvalidArgument) {
  const TriangleMesh box = MakeBoxMesh(Vec3(1, 1, 1));
  for (double rel : {0.0, -1e-6, 0.5, std::nan("")}) {
    BrepOptions options;
    options.weld_tolerance_rel = rel;
    EXPECT_CFV_ERROR(Polyhedron::FromMesh(box, options), ErrorCode::kInvalidArgument,
                     HasSubstr("weld_tolerance_rel: expected a finite value in (0, 0.1"));
  }
  BrepOptions options;
  options.coplanar_angle_tol = -1.0;
  EXPECT_CFV_ERROR(Polyhedron::FromMesh(box, options), ErrorCode::kInvalidArgument,
                   HasSubstr("coplanar_angle_tol: expected a finite angle in [0, 0.1"));
}

// --- JSON ---------------------------------------------------------------------------------------

TEST(PolyhedronJsonTest, BoxDocumentHasCountsElementsAndFullPrecision) {
  const Polyhedron box = Polyhedron::FromMesh(MakeBoxMesh(Vec3(0.1, 0.2, 0.3)));
  const nlohmann::json doc = PolyhedronToJson(box);
  EXPECT_EQ(doc["name"], "box");
  EXPECT_EQ(doc["counts"]["vertices"], 8);
  EXPECT_EQ(doc["counts"]["edges"], 12);
  EXPECT_EQ(doc["counts"]["faces"], 6);
  EXPECT_EQ(doc["counts"]["holes"], 0);
  EXPECT_EQ(doc["counts"]["genus"], 0);
  EXPECT_EQ(doc["volume"].get<double>(), box.volume());
  EXPECT_EQ(doc["bounds"]["min"][0].get<double>(), -0.05);
  ASSERT_EQ(doc["vertices"].size(), 8u);
  EXPECT_EQ(doc["vertices"][0]["id"], "v0");
  // Round trip through text keeps every bit.
  const nlohmann::json parsed = nlohmann::json::parse(doc.dump());
  for (int i = 0; i < 8; ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(parsed["vertices"][i]["p"][k].get<double>(), box.vertices()[i].p_P[k]);
    }
  }
  EXPECT_EQ(doc["edges"][0]["id"], "e0");
  EXPECT_EQ(doc["edges"][0]["v"], nlohmann::json::array({"v0", "v1"}));
  EXPECT_EQ(doc["edges"][0]["faces"], nlohmann::json::array({"f0", "f1"}));
  EXPECT_EQ(doc["edges"][0]["convex"], true);
  EXPECT_EQ(doc["edges"][0]["length"].get<double>(), box.edges()[0].length);
  EXPECT_EQ(doc["faces"][0]["id"], "f0");
  EXPECT_EQ(doc["faces"][0]["loops"], nlohmann::json::parse(R"([["v0", "v1", "v3", "v2"]])"));
  EXPECT_EQ(doc["faces"][0]["normal"], nlohmann::json::array({-1.0, 0.0, 0.0}));
  EXPECT_TRUE(doc["repairs"].is_array());
  EXPECT_TRUE(doc["repairs"].empty());
}

TEST(PolyhedronJsonTest, HolesAndRepairsAreListed) {
  const nlohmann::json doc =
      PolyhedronToJson(LoadPart("parts/agh_peg_hole/4gon_box_t5mm.stl", 0.001));
  EXPECT_EQ(doc["counts"]["holes"], 2);
  EXPECT_EQ(doc["counts"]["genus"], 1);
  int two_loops = 0;
  for (const auto& face : doc["faces"]) two_loops += face["loops"].size() == 2 ? 1 : 0;
  EXPECT_EQ(two_loops, 2);

  const nlohmann::json fixed = PolyhedronToJson(LoadPart("meshes/cube_t_junctions.obj"));
  ASSERT_EQ(fixed["repairs"].size(), 1u);
  EXPECT_EQ(fixed["repairs"][0]["kind"], "split_t_junctions");
  EXPECT_EQ(fixed["repairs"][0]["count"], 4);
  EXPECT_THAT(fixed["repairs"][0]["detail"].get<std::string>(), HasSubstr("inside the edge"));
}

}  // namespace
}  // namespace cfverify::geometry
