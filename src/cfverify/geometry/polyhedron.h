#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cfverify/geometry/triangle_mesh.h"

namespace cfverify::geometry {

// The boundary representation of a closed polyhedral solid (docs/brep.md): faces are maximal
// planar regions (possibly non-convex, possibly with holes), edges are where two faces of
// different planes meet, vertices are where edges meet at an angle. All coordinates are in the
// part's frame P, in metres. Elements are named fN, eN, vN by their index; the numbering is
// canonical: it depends on the solid, not on how it was triangulated or ordered in the file.

struct BrepVertex {
  Eigen::Vector3d p_P;
  std::vector<int> edges;  // incident edges, ascending
  std::vector<int> faces;  // incident faces, ascending
  // Unit angle-weighted mean of the incident faces' outward normals.
  Eigen::Vector3d pseudo_normal_P;
};

struct BrepEdge {
  int v0 = -1;  // v0 < v1
  int v1 = -1;
  // The face whose boundary loop runs v0 -> v1 (seen from outside, it lies to the left of the
  // edge when walking from v0 to v1), and the face whose loop runs v1 -> v0.
  int face_left = -1;
  int face_right = -1;
  // True when the solid is locally convex at the edge (interior dihedral angle < 180 deg).
  bool convex = true;
  Eigen::Vector3d direction_P;  // unit vector from v0 to v1
  double length = 0.0;
};

// A closed boundary loop of a face. edges[i] joins vertices[i] and vertices[(i + 1) % n].
struct BrepLoop {
  std::vector<int> vertices;
  std::vector<int> edges;
};

struct BrepFace {
  Eigen::Vector3d normal_P;  // unit outward normal
  double offset = 0.0;       // normal_P . p = offset for every point p of the face's plane
  // Orthonormal in-plane basis with u_P x v_P = normal_P. A plane point is
  // p = x u_P + y v_P + offset normal_P, with (x, y) its 2-D coordinates below.
  Eigen::Vector3d u_P;
  Eigen::Vector3d v_P;
  // loops[0] is the outer boundary, counter-clockwise about normal_P; the others are holes,
  // clockwise. loops_uv[k][i] are the 2-D coordinates of loops[k].vertices[i].
  std::vector<BrepLoop> loops;
  std::vector<std::vector<Eigen::Vector2d>> loops_uv;
  double area = 0.0;  // m^2, holes excluded
  Eigen::Vector3d centroid_P;
  std::vector<int> triangles;  // indices into Polyhedron::mesh().triangles merged into this face
};

// What the builder changed in the input mesh so that it could be accepted.
// Kinds (docs/brep.md, "Repairs"): "welded_vertices" (positions within the weld tolerance
// that were not identical; identical copies, as in every STL, are no repair),
// "removed_degenerate_triangles", "split_t_junctions", "flipped_orientation" (the whole mesh
// was inside-out), "removed_unused_vertices" (vertices no triangle uses).
struct MeshRepair {
  std::string kind;  // "welded_vertices", "split_t_junctions", "removed_degenerate_triangles", ...
  int count = 0;     // how many elements it touched
  std::string detail;  // human-readable, with positions where useful
};

struct BrepOptions {
  // Vertices closer than this fraction of the bounding-box diagonal are welded into one.
  double weld_tolerance_rel = 1e-6;
  // Adjacent triangles whose normals differ by less than this angle (rad) and whose vertices lie
  // within weld tolerance of a common plane are merged into one face. A small triangle's normal
  // is only known to about 2 * weld tolerance / (its smallest height), and that larger angle is
  // allowed for it (float STL coordinates), the plane-distance test still applying.
  double coplanar_angle_tol = 1e-6;
  // Repair what can be repaired safely (duplicated vertices, T-junctions, zero-area triangles);
  // when false, any such defect is an error.
  bool repair = true;
};

// An immutable, validated polyhedral solid. A Polyhedron that exists is closed, 2-manifold,
// consistently oriented with outward normals, of positive volume, and satisfies the
// Euler-Poincare formula V - E + F - H = 2 (S - G) for its faces' H hole loops.
class Polyhedron {
 public:
  // Builds the B-rep of `mesh` and validates it. Throws Error(kEmptyMesh) or
  // Error(kInvalidMesh) naming the problem and where it is, e.g.
  // "open edge between vertices 12 and 40 at (x, y, z) and (x, y, z)" (vertex and triangle
  // numbers are indices into `mesh`), and Error(kInvalidArgument) for options out of range.
  // Cost: O(n log n) in the number of triangles (about 20 ms for 12,000 in a Release build).
  static Polyhedron FromMesh(const TriangleMesh& mesh, const BrepOptions& options = {});

  const std::vector<BrepVertex>& vertices() const { return vertices_; }
  const std::vector<BrepEdge>& edges() const { return edges_; }
  const std::vector<BrepFace>& faces() const { return faces_; }

  // The welded, repaired triangle mesh the B-rep was built from (it may still hold vertices
  // that lie inside straight B-rep edges). Outward, counter-clockwise triangles. Its vertices
  // 0..V-1 are the B-rep vertices 0..V-1; its triangles are grouped by face, in face order.
  const TriangleMesh& mesh() const { return mesh_; }
  const std::vector<MeshRepair>& repairs() const { return repairs_; }

  const Eigen::AlignedBox3d& bounds_P() const { return bounds_P_; }
  double size() const { return bounds_P_.diagonal().norm(); }  // bounding-box diagonal, m
  double volume() const { return volume_; }                    // m^3
  int genus() const { return genus_; }                         // through-holes
  const std::string& name() const { return mesh_.source; }

 private:
  friend class PolyhedronBuilder;
  Polyhedron() = default;

  std::vector<BrepVertex> vertices_;
  std::vector<BrepEdge> edges_;
  std::vector<BrepFace> faces_;
  TriangleMesh mesh_;
  std::vector<MeshRepair> repairs_;
  Eigen::AlignedBox3d bounds_P_;
  double volume_ = 0.0;
  int genus_ = 0;
};

}  // namespace cfverify::geometry
