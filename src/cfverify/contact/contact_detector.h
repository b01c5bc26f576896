#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "cfverify/common/pose.h"
#include "cfverify/contact/contact_types.h"
#include "cfverify/geometry/aabb_tree.h"
#include "cfverify/geometry/polyhedron.h"

namespace cfverify::contact {

// Immutable per-part data for contact queries: the B-rep plus bounding boxes and trees over its
// elements and triangles, and each face's boundary as 2-D segments. Built once per part, shared
// by any number of threads.
class ContactGeometry {
 public:
  explicit ContactGeometry(geometry::Polyhedron poly);

  const geometry::Polyhedron& poly() const { return poly_; }

  // One boundary segment of a face, in the face's 2-D (u, v) coordinates.
  struct FaceSegment {
    Eigen::Vector2d a, b;
    int edge = -1;
    bool convex = true;  // the B-rep edge it lies on is convex
  };
  const std::vector<FaceSegment>& face_segments(int face) const { return face_segments_[face]; }
  // The box of a face in its (u, v) coordinates.
  const Eigen::AlignedBox2d& face_box_uv(int face) const { return face_boxes_uv_[face]; }
  // A face's triangles in its (u, v) coordinates, counter-clockwise, with their boxes.
  struct FaceTriangle {
    std::array<Eigen::Vector2d, 3> q;
    Eigen::AlignedBox2d box;
  };
  const std::vector<FaceTriangle>& face_triangles_uv(int face) const {
    return face_triangles_uv_[face];
  }
  // True when a face is one convex loop: its overlap with another face is one clip.
  bool FaceConvex(int face) const { return face_convex_[face]; }

  int num_elements() const { return static_cast<int>(element_boxes_P_.size()); }
  // Element e of kind k has index ElementSlot(k, e) in element_boxes_P().
  int ElementSlot(ElementKind kind, int index) const {
    return kind == ElementKind::kVertex ? index
           : kind == ElementKind::kEdge ? num_vertices_ + index
                                        : num_vertices_ + num_edges_ + index;
  }
  ElementRef SlotElement(int slot) const {
    if (slot < num_vertices_) return {ElementKind::kVertex, slot};
    if (slot < num_vertices_ + num_edges_) return {ElementKind::kEdge, slot - num_vertices_};
    return {ElementKind::kFace, slot - num_vertices_ - num_edges_};
  }
  const std::vector<Eigen::AlignedBox3d>& element_boxes_P() const { return element_boxes_P_; }
  // One tree over the boxes of the edges and faces (item i is slot num_vertices + i). A
  // vertex is not an item: its box lies in its edges' boxes, so it rides along with one of
  // them, CarriedVertices(edge). Queries traverse A's tree, its boxes moved to B's frame as
  // they are reached, against B's: one dual traversal instead of one query per element.
  const geometry::AabbTree& element_tree() const { return element_tree_; }
  int TreeItemSlot(int item) const { return num_vertices_ + item; }
  // The end vertices (-1: none) that ride along with an edge: each vertex with its first edge.
  const std::array<int, 2>& CarriedVertices(int edge) const { return carried_[edge]; }
  const geometry::AabbTree& triangle_tree() const { return triangle_tree_; }
  // The face a triangle of poly().mesh() was merged into.
  int TriangleFace(int triangle) const { return triangle_face_[triangle]; }

  // True when element `inner` lies in the closure of element `outer` (is `outer` itself or one
  // of its boundary elements).
  bool InClosure(ElementRef inner, ElementRef outer) const;

  // One vertex of each connected piece of the surface (vertices joined by an edge or by a
  // face), for the containment test of a piece that no other part's element comes near.
  const std::vector<int>& component_vertices() const { return component_vertices_; }
  // The piece a vertex belongs to: an index into component_vertices().
  int VertexComponent(int v) const { return vertex_component_[v]; }
  // A sphere that holds every vertex (so every point) of the part, in its frame: the centre
  // of the vertices' box and the largest distance of a vertex from it.
  const Eigen::Vector3d& centre_P() const { return centre_P_; }
  double radius() const { return radius_; }
  // A number no other geometry built in this process has (a copy keeps it: same elements),
  // so that what a workspace keeps of a query is never taken for another part's.
  std::uint64_t id() const { return id_; }

 private:
  geometry::Polyhedron poly_;
  int num_vertices_ = 0;
  int num_edges_ = 0;
  std::vector<std::vector<FaceSegment>> face_segments_;
  std::vector<Eigen::AlignedBox2d> face_boxes_uv_;
  std::vector<std::vector<FaceTriangle>> face_triangles_uv_;
  std::vector<bool> face_convex_;
  std::vector<Eigen::AlignedBox3d> element_boxes_P_;
  geometry::AabbTree element_tree_;
  std::vector<std::array<int, 2>> carried_;  // by edge
  geometry::AabbTree triangle_tree_;
  std::vector<int> triangle_face_;
  std::vector<std::vector<int>> face_vertices_;  // sorted, for InClosure
  std::vector<std::vector<int>> face_edges_;     // sorted
  std::vector<int> component_vertices_;
  std::vector<int> vertex_component_;
  Eigen::Vector3d centre_P_ = Eigen::Vector3d::Zero();
  double radius_ = 0.0;
  std::uint64_t id_ = 0;
};

inline bool ContactGeometry::InClosure(ElementRef inner, ElementRef outer) const {
  if (inner == outer) return true;
  if (outer.kind == ElementKind::kEdge) {
    const auto& e = poly_.edges()[outer.index];
    return inner.kind == ElementKind::kVertex && (inner.index == e.v0 || inner.index == e.v1);
  }
  if (outer.kind == ElementKind::kFace && inner.kind != ElementKind::kFace) {
    const auto& list =
        inner.kind == ElementKind::kVertex ? face_vertices_[outer.index] : face_edges_[outer.index];
    return std::binary_search(list.begin(), list.end(), inner.index);
  }
  return false;
}

// True when the element pair (ea of A, eb of B) lies in the closure of principal contact `pc`:
// ea in the closure of pc.a and eb in the closure of pc.b. The one closure rule of the
// neighbour rules, the relaxation's kept ECs and the controller's spring roles.
inline bool PairInClosure(const ContactGeometry& a, const ContactGeometry& b, ElementRef ea,
                          ElementRef eb, const PrincipalContact& pc) {
  return a.InClosure(ea, pc.a) && b.InClosure(eb, pc.b);
}

// True when the pair lies in the closure of at least one PC of `cf`.
inline bool PairInClosure(const ContactGeometry& a, const ContactGeometry& b, ElementRef ea,
                          ElementRef eb, const ContactFormation& cf) {
  for (const PrincipalContact& pc : cf.pcs) {
    if (PairInClosure(a, b, ea, eb, pc)) return true;
  }
  return false;
}

// True when EC `ec`, of a query's PC `of`, holds principal contact `pc` in place: its elements
// lie in pc's closure and its normal is one pc constrains. An EC's normal comes from its PC's
// face (B's for a vertex-face or edge-face, A's for a face-vertex or face-edge, either of a
// face-face) or, for an edge or vertex contact, from its elements. It is pc's when that face
// is pc's own, or holds pc's edge for two crossing edges; an edge or vertex contact's must lie
// in pc's closure; any normal holds parallel edges and vertex contacts. A cube edge lying
// along the corner line of a floor and a wall touches both: the EC of its face-face contact
// with the wall, along the wall's normal, lies in the closure of the floor's PC but does not
// hold the cube on the floor.
inline bool EcHolds(const ContactGeometry& a, const ContactGeometry& b, const ElementaryContact& ec,
                    const PrincipalContact& of, const PrincipalContact& pc) {
  if (!PairInClosure(a, b, ec.a, ec.b, pc)) return false;
  if (IsDegenerate(pc.type)) return true;
  const bool face_a = of.a.kind == ElementKind::kFace, face_b = of.b.kind == ElementKind::kFace;
  if (!face_a && !face_b) return PairInClosure(a, b, of.a, of.b, pc);
  if (pc.type == PcType::kEdgeEdgeCross) {
    return (face_a && a.InClosure(pc.a, of.a)) || (face_b && b.InClosure(pc.b, of.b));
  }
  return (face_a && of.a == pc.a) || (face_b && of.b == pc.b);
}

// True when EC `ec` of a query whose CF is `found` holds at least one PC of `cf`. An EC
// without its PC (not from that query) holds by the closure rule alone.
inline bool EcHolds(const ContactGeometry& a, const ContactGeometry& b,
                    const ContactFormation& found, const ElementaryContact& ec,
                    const ContactFormation& cf) {
  const bool known = ec.pc >= 0 && ec.pc < static_cast<int>(found.pcs.size());
  for (const PrincipalContact& pc : cf.pcs) {
    if (known ? EcHolds(a, b, ec, found.pcs[ec.pc], pc) : PairInClosure(a, b, ec.a, ec.b, pc)) {
      return true;
    }
  }
  return false;
}

// The parallel-edge rule: two edges of lengths la and lb with unit directions ua and ub (in
// one frame) are parallel when the sine of their angle, times the shorter length, is at most
// the tolerance, i.e. the shorter edge's ends stray at most `tol` from parallel. Their contact
// is then edge-edge-parallel (degenerate), not a crossing.
inline bool EdgesParallel(const Eigen::Vector3d& ua, const Eigen::Vector3d& ub, double la,
                          double lb, double tol) {
  return ua.cross(ub).norm() * std::min(la, lb) <= tol;
}

struct ContactOptions {
  // Two elements closer than this are in contact (metres). A value <= 0 selects
  // DefaultTolerance(A, B).
  double tolerance = 0.0;
  // When A and B are apart, also find the minimum distance and the closest elements (a
  // nearest-element search; skip it in loops that only need the contact set).
  bool compute_distance = true;
  // Candidate reuse between queries (docs/contacts.md, "Candidate reuse"), for loops whose A
  // moves a little from one query to the next: > 0 keeps in the workspace the element pairs
  // whose boxes overlap when grown by tolerance + reuse_skin, and a later query of the same
  // parts, tolerance and skin whose A lies within reuse_skin of that pose (no point of A
  // farther) tests those pairs by the exact box test instead of traversing the trees. The
  // results are those of a query without reuse.
  double reuse_skin = 0.0;
};

// 1e-4 times the smaller part's bounding-box diagonal: 10 um for a 10 cm part.
double DefaultTolerance(const ContactGeometry& a, const ContactGeometry& b);

// What DetectContacts found. Every point and normal is expressed in the query frame W.
struct ContactResult {
  double tolerance = 0.0;    // the tolerance used, metres
  bool penetrating = false;  // A and B overlap by more than the tolerance
  double depth = 0.0;        // estimated penetration depth, metres (docs/contacts.md)
  // Separation: the minimum distance when apart (> tolerance; +inf when not computed), the
  // smallest EC distance when in contact, -depth when penetrating.
  double distance = 0.0;
  // The closest elements (apart), the deepest pair (penetrating), or the EC with the smallest
  // distance (in contact); p_*_W are their closest points.
  ElementRef closest_a, closest_b;
  Eigen::Vector3d closest_p_A_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d closest_p_B_W = Eigen::Vector3d::Zero();
  ContactFormation cf;
  std::vector<ElementaryContact> ecs;

  bool in_contact() const { return !cf.empty(); }
};

// Scratch space for DetectContacts; one per thread. Its buffers are reused: after a warm-up
// query of similar size, queries do not allocate. The members are internal working storage.
struct ContactWorkspace {
  // Sizes every buffer for queries between a and b, so that even the first query does not
  // allocate (for loops that must not allocate at all).
  void Reserve(const ContactGeometry& a, const ContactGeometry& b);

  struct Touch {
    PcType type;
    ElementRef a, b;
    bool dominated;  // another touching pair's elements hold both of these in their closures
  };
  // Per-query stamps: an entry equal to `epoch` was computed (or marked) by this query, so
  // nothing is cleared between queries and only what a query touches costs anything.
  std::uint32_t epoch = 0;
  // A's vertices, face normals and plane offsets in B's frame, and A's element boxes (by slot,
  // grown by the tolerance), each computed when first needed, with their stamps.
  std::vector<Eigen::Vector3d> p_A_B;
  std::vector<Eigen::Vector3d> nhat_A_B;
  std::vector<double> offset_A_B;
  std::vector<Eigen::AlignedBox3d> boxes_A_B;
  std::vector<std::uint32_t> p_A_B_stamp, nhat_A_B_stamp, boxes_A_B_stamp;
  // The brute-force path (the reference, and small parts): A's tree refitted in B's frame.
  geometry::AabbTreeBoxes tree_A_B;
  std::vector<int> near_slots;  // the flat broad phase: B's elements near A's box
  std::vector<std::pair<ElementRef, ElementRef>> candidates;  // from the broad phase
  std::vector<std::pair<ElementRef, ElementRef>> ordered;     // candidates, largest first
  std::vector<Touch> touching;
  std::vector<Eigen::Vector2d> poly2d, scratch2d, clip_a, clip_b;
  std::vector<double> cuts;
  std::vector<std::pair<double, double>> intervals, removed;
  std::vector<std::array<double, 4>> pieces;   // (t_lo, tag_lo, t_hi, tag_hi)
  std::vector<std::array<double, 3>> pierced;  // (edge, depth, face)
  // Penetration, per part (0: A, 1: B): the edges and faces in a candidate pair, the vertices
  // decided (tested or reached), those touching, the faces crossed by the flood, and the
  // vertices inside the other part.
  struct PartMarks {
    std::vector<std::uint32_t> edge_near, face_near, vertex_decided, vertex_touching, vertex_near,
        face_flooded, component_near;
    std::vector<int> near_edges, near_faces, near_vertices, inside, queue;
  };
  std::array<PartMarks, 2> marks;
  // Distance: the elements whose nearest-element searches can give the minimum, as
  // (step, index) with step 0 for A's vertices, 1 for B's, 2 for A's edges, and the
  // distance found for them.
  std::vector<std::pair<std::array<int, 2>, double>> near_searches;
  // Candidate reuse (ContactOptions::reuse_skin): two slots, so that two kinds of query (a
  // controller's contact check and its neighbour list) can alternate on one workspace.
  struct ReusedPairs {
    std::uint64_t a = 0, b = 0;  // ContactGeometry::id() of A and B (0: empty slot)
    double tolerance = 0.0, skin = 0.0;
    Pose X_BA = Pose::Identity();  // A's pose in B's frame when the pairs were found
    std::vector<std::pair<ElementRef, ElementRef>> pairs;
    std::vector<std::array<int, 2>> slots;  // of each pair's elements (ElementSlot)
    std::uint64_t last_use = 0;
  };
  std::array<ReusedPairs, 2> reused;
  std::uint64_t reuse_clock = 0;
  std::uint64_t reuse_builds = 0, reuse_hits = 0;  // statistics, for tests and benchmarks
};

// Finds every principal contact between A (at X_WA) and B (at X_WB) within the tolerance,
// decomposes each into elementary contacts, and reports penetration or, when apart, the
// minimum distance (docs/contacts.md gives the rules). Cost: the node pairs of the two element
// trees whose boxes come within the tolerance (or, for the distance, within the minimum
// distance), and the elements there: it follows the size of the contact region, not n_A or
// n_B (except a part whose vertices lie deep inside the other, each of which is measured).
void DetectContacts(const ContactGeometry& a, const ContactGeometry& b, const Pose& X_WA,
                    const Pose& X_WB, const ContactOptions& options, ContactWorkspace& workspace,
                    ContactResult& result);

// Convenience form that allocates its own workspace and result.
ContactResult DetectContacts(const ContactGeometry& a, const ContactGeometry& b, const Pose& X_WA,
                             const Pose& X_WB, const ContactOptions& options = {});

}  // namespace cfverify::contact
