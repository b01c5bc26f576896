#pragma once

// The contact query's machinery (contact_detector.h is its interface): the shared point and
// segment tests and the detector, whose steps live in one file each. Not a public header.
#include <algorithm>
#include <cmath>
#include <limits>

#include "cfverify/contact/contact_detector.h"
#include "cfverify/geometry/primitives.h"

namespace cfverify::contact::internal {

using Eigen::Vector2d;
using Eigen::Vector3d;
using geometry::BrepFace;

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// 2-D coordinates of p (in the face's polyhedron frame) in the face's (u, v) basis.
inline Vector2d FaceUv(const BrepFace& f, const Vector3d& p) {
  return {f.u_P.dot(p), f.v_P.dot(p)};
}

// Crossing-number test against every loop: holes are handled by parity.
inline bool InsideFace(const ContactGeometry& g, int face, const Vector2d& q) {
  bool inside = false;
  for (const auto& s : g.face_segments(face)) {
    if ((s.a.y() > q.y()) != (s.b.y() > q.y())) {
      const double x = s.a.x() + (q.y() - s.a.y()) / (s.b.y() - s.a.y()) * (s.b.x() - s.a.x());
      if (q.x() < x) inside = !inside;
    }
  }
  return inside;
}

// True when the 2-D segment a-b lies wholly beyond one side of the box [lo, hi].
inline bool SegmentMissesBox2d(const Vector2d& a, const Vector2d& b, const Vector2d& lo,
                               const Vector2d& hi) {
  return (a.array() < lo.array() && b.array() < lo.array()).any() ||
         (a.array() > hi.array() && b.array() > hi.array()).any();
}

// Distance from q to the nearest boundary segment of a face.
inline double FaceBoundaryDistance(const ContactGeometry& g, int face, const Vector2d& q) {
  double d2 = kInf;
  for (const auto& s : g.face_segments(face)) {
    d2 = std::min(d2, geometry::PointSegmentSquaredDistance2d(q, s.a, s.b));
  }
  return std::sqrt(d2);
}

// q lies over the face or within tol of its boundary.
inline bool OverOrNearFace(const ContactGeometry& g, int face, const Vector2d& q, double tol) {
  if (InsideFace(g, face, q)) return true;
  for (const auto& s : g.face_segments(face)) {
    if (geometry::PointSegmentSquaredDistance2d(q, s.a, s.b) <= tol * tol) return true;
  }
  return false;
}

// A point p (in the frame of g) touches face f of g: it lies within tol of the face's plane,
// over the face, and farther than tol from every convex boundary edge of the face (near a
// convex edge the contact belongs to the edge; near a concave one, to both faces).
inline bool PointTouchesFace(const ContactGeometry& g, int face, const Vector3d& p, double tol) {
  const BrepFace& f = g.poly().faces()[face];
  if (std::abs(f.normal_P.dot(p) - f.offset) > tol) return false;
  const Vector2d q = FaceUv(f, p);
  double boundary2 = kInf;
  for (const auto& s : g.face_segments(face)) {
    const double d2 = geometry::PointSegmentSquaredDistance2d(q, s.a, s.b);
    if (s.convex && d2 <= tol * tol) return false;
    boundary2 = std::min(boundary2, d2);
  }
  return boundary2 <= tol * tol || InsideFace(g, face, q);
}

// A point touches an edge: within tol of it, and farther than tol from both end vertices.
inline bool PointTouchesEdge(const Vector3d& p, const Vector3d& e0, const Vector3d& e1,
                             double tol) {
  if ((geometry::ClosestPointOnSegment(p, e0, e1) - p).squaredNorm() > tol * tol) return false;
  return (p - e0).squaredNorm() > tol * tol && (p - e1).squaredNorm() > tol * tol;
}

struct EdgeEdgeTouch {
  bool touch = false;
  bool parallel = false;
};

// Two edges touch when their segments come within tol, either along a common stretch longer
// than tol (parallel, degenerate) or at one crossing point away from all four end vertices.
EdgeEdgeTouch EdgesTouch(const Vector3d& a0, const Vector3d& a1, const Vector3d& b0,
                         const Vector3d& b1, double tol);

// Which steps take the brute-force path: kAuto, those of small parts (the query); kReference,
// all (every vertex and box of A moved, A's tree refitted, every vertex tested for penetration,
// one nearest-element search per vertex and edge for the distance); kSublinear, none. All
// three give the same results; the equivalence test compares them.
enum class QueryPath { kAuto, kReference, kSublinear };

class ContactDetector {
 public:
  ContactDetector(const ContactGeometry& a, const ContactGeometry& b, const Pose& X_WA,
                  const Pose& X_WB, double tol, ContactWorkspace& ws, ContactResult& result,
                  QueryPath path = QueryPath::kAuto, double reuse_skin = 0.0)
      : A_(a),
        B_(b),
        X_WB_(X_WB),
        X_BA_(X_WB.inverse() * X_WA),
        X_AB_(X_BA_.inverse()),
        abs_R_BA_(X_BA_.linear().cwiseAbs()),
        tol_(tol),
        grow_(tol),
        skin_(reuse_skin),
        path_(path),
        ws_(ws),
        r_(result) {}

  void Run(bool compute_distance);

 private:
  // Each step's file: contact_detector.cc (Run, TransformA, BoxesA, ToWorld),
  // contact_touching.cc (BroadPhase, Touching, Principal and the touching rules),
  // contact_ecs.cc (ElementaryContacts), contact_penetration.cc, contact_distance.cc.
  // Positions and directions of both parts in B's frame; A's are transformed when first
  // asked for in a query (a stamp per vertex and face), so a query pays only for the part of A
  // it looks at.
  const Vector3d& pA(int v) const {
    if (ws_.p_A_B_stamp[v] != ws_.epoch) {
      ws_.p_A_B[v] = X_BA_ * A_.poly().vertices()[v].p_P;
      ws_.p_A_B_stamp[v] = ws_.epoch;
    }
    return ws_.p_A_B[v];
  }
  const Vector3d& pB(int v) const { return B_.poly().vertices()[v].p_P; }
  const Vector3d& nA(int f) const {
    if (ws_.nhat_A_B_stamp[f] != ws_.epoch) TransformFaceA(f);
    return ws_.nhat_A_B[f];
  }
  // A's face plane in B's frame: nA(f) . p = offA(f).
  double offA(int f) const {
    if (ws_.nhat_A_B_stamp[f] != ws_.epoch) TransformFaceA(f);
    return ws_.offset_A_B[f];
  }
  void TransformFaceA(int f) const;
  // The box of A's element at `slot`, in B's frame, grown by grow_ (the tolerance, but for
  // the broad phase that finds the pairs to reuse).
  const Eigen::AlignedBox3d& boxA(int slot) const {
    if (ws_.boxes_A_B_stamp[slot] != ws_.epoch) BoxA(slot);
    return ws_.boxes_A_B[slot];
  }
  void BoxA(int slot) const;
  // A box of A's frame moved to B's: holds what the box holds, grown by `grow` (the centre
  // moved, the half sizes times |R_BA|, a rounding margin added).
  Eigen::AlignedBox3d MovedBoxA(const Eigen::AlignedBox3d& box_A, double grow) const;
  const Vector3d& nB(int f) const { return B_.poly().faces()[f].normal_P; }
  Vector3d pA_of_edge(int e, int end) const {
    const auto& edge = A_.poly().edges()[e];
    return pA(end == 0 ? edge.v0 : edge.v1);
  }
  Vector3d pB_of_edge(int e, int end) const {
    const auto& edge = B_.poly().edges()[e];
    return pB(end == 0 ? edge.v0 : edge.v1);
  }
  // Mean outward direction at an element, in B's frame (for degenerate normals).
  Vector3d OutwardA(ElementRef e) const;
  Vector3d OutwardB(ElementRef e) const;

  // Sizes the per-query stamps and starts a new epoch.
  void StartQuery();
  // The reference path: all of A transformed and boxed, A's tree refitted.
  void TransformA();
  void BoxesA(bool refit);
  // True when a face of one pair member has the other member wholly beyond the tolerance on
  // one side of its plane (a cheap reject before the exact tests).
  bool SeparatedByFacePlane(ElementRef a, ElementRef b) const;
  // Offers the pair of A's and B's tree items (and their riding vertices) whose boxes overlap.
  void AddCandidates(int item_a, int item_b);
  void BroadPhase();
  void BroadPhaseReference();
  // The broad phase without reuse: the path for A's size, candidates into ws_.candidates.
  void FreshBroadPhase();
  // Two small parts (kAuto): every element box of A against those of B that meet A's box,
  // without trees and without the face-plane reject.
  void FlatBroadPhase();
  // The broad phase with candidate reuse (skin_ > 0): the reused pairs of a slot that matches
  // and whose pose A has not left by more than the skin, else those of a new broad phase at
  // tol + skin; the candidates are those of the pairs that pass the exact box test.
  void ReusedBroadPhase();
  // Whether no point of A at X_BA_ lies farther than the skin from where it was at X_BA_then.
  bool WithinSkin(const Pose& X_BA_then) const;
  void Touching();
  void Principal();
  void ElementaryContacts();
  // The ECs of one principal contact (its index ipc in r_.cf), by type.
  void FaceFaceEcs(const PrincipalContact& pc, int ipc);
  void EdgeFaceEcs(const PrincipalContact& pc, int ipc);
  void ParallelEdgeEcs(const PrincipalContact& pc, int ipc);
  void DegenerateEcs(const PrincipalContact& pc, int ipc);
  void Penetration();
  // The vertices of one part (0: A, 1: B) inside the other, into ws_.marks[part].inside,
  // ascending: every vertex (reference), or those near the other part and those joined to
  // them by edges and faces that come near nothing of it (the flood of docs/contacts.md).
  void InsideVertices(int part);
  bool VertexInside(int part, int v) const;
  void Distance();
  // The nearest-element searches of the distance step, each offering its pairs to `best`.
  struct Nearest {
    double best = kInf;
    ElementRef a, b;
    Vector3d pa = Vector3d::Zero(), pb = Vector3d::Zero();  // in B's frame
    void Offer(double d, ElementRef ea, ElementRef eb, const Vector3d& p_a, const Vector3d& p_b) {
      // Prefer strictly nearer pairs; on a tie keep the first found, deterministic.
      if (d < best * (1 - 1e-12)) best = d, a = ea, b = eb, pa = p_a, pb = p_b;
    }
  };
  void NearestFromVertexA(int v, Nearest& n) const;
  void NearestFromVertexB(int w, Nearest& n) const;
  void NearestFromEdgeA(int e, Nearest& n) const;
  // The least distance over the pairs of A's item and B's item and their riding vertices,
  // with the searches that reach it noted in ws_.near_searches (bound: prune above this).
  void NearestPairs(int item_a, int item_b, double* best, double slack) const;
  void ToWorld();

  // Whether elements a (of A) and b (of B) touch, by the rule of their kinds' pair.
  bool Touches(ElementRef a, ElementRef b, bool* parallel);
  bool VertexVertex(int va, int vb, bool* parallel);
  bool VertexEdge(int va, int eb, bool* parallel);
  bool VertexFace(int va, int fb, bool* parallel);
  bool EdgeVertex(int ea, int vb, bool* parallel);
  bool EdgeEdge(int ea, int eb, bool* parallel);
  bool EdgeFace(int ea, int fb, bool* parallel);
  bool FaceVertex(int fa, int vb, bool* parallel);
  bool FaceEdge(int fa, int eb, bool* parallel);
  bool FaceFace(int fa, int fb, bool* parallel);
  bool FaceFaceTouch(int fa, int fb);
  // Segment p0-p1, given in the frame of g, against face `face` of g: does it lie on the face
  // over a stretch longer than tol? With keep_pieces, ws_.pieces receives the stretches over
  // the face, each end tagged with the boundary segment it crosses there (-1 at the
  // segment's own end points).
  bool SegmentFaceTouch(const ContactGeometry& g, int face, const Vector3d& p0, const Vector3d& p1,
                        bool keep_pieces);
  void AddEc(EcType type, ElementRef a, ElementRef b, int pc, const Vector3d& p_A,
             const Vector3d& p_B, const Vector3d& n, bool degenerate);
  double PointSurfaceDistance(const ContactGeometry& g, const Vector3d& p, int* face) const;
  bool PointInside(const ContactGeometry& g, const Vector3d& p) const;

  const ContactGeometry& A_;
  const ContactGeometry& B_;
  const Pose& X_WB_;
  const Pose X_BA_;
  const Pose X_AB_;
  const Eigen::Matrix3d abs_R_BA_;
  const double tol_;
  double grow_;  // what A's boxes are grown by: tol_, or tol_ + skin_ for pairs to reuse
  const double skin_;
  bool all_overlapping_ = false;  // AddCandidates keeps every pair whose boxes overlap
  const QueryPath path_;
  // Whether a step takes the brute-force path, for a part of `size` against the step's limit.
  bool BruteForce(int size, int small) const {
    return path_ == QueryPath::kReference || (path_ == QueryPath::kAuto && size <= small);
  }
  // Below these sizes the brute-force steps are the faster ones (they give the same results):
  // A's elements for the broad phase (moving and refitting all of A's boxes beats moving the
  // tree's boxes as it goes; with B's elements below kSmallFlat too, no trees at all), a
  // part's vertices for penetration, and the vertices and edges of both parts for the distance.
  static constexpr int kSmallBroadPhase = 128;
  static constexpr int kSmallFlat = 256;
  static constexpr int kSmallPenetration = 64;
  static constexpr int kSmallDistance = 128;
  ContactWorkspace& ws_;
  ContactResult& r_;
};

// DetectContacts by the given path (for tests: kAuto is DetectContacts itself).
void DetectContactsBy(QueryPath path, const ContactGeometry& a, const ContactGeometry& b,
                      const Pose& X_WA, const Pose& X_WB, const ContactOptions& options,
                      ContactWorkspace& workspace, ContactResult& result);

}  // namespace cfverify::contact::internal
