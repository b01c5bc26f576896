// Contact detection between two polyhedra at given poses (docs/contacts.md).
//
// The query runs in B's frame:
//   1. broad phase: A's elements, boxed in B's frame and grown by the tolerance, against the
//      tree of B's element boxes, give candidate element pairs;
//   2. touching: each candidate pair is tested by a rule for its pair of element kinds (a
//      table of functions, one per kind pair); a contact is credited to the lowest-dimensional
//      elements that explain it (a vertex near a convex edge of a face touches the edge, not
//      the face);
//   3. principal contacts: touching pairs not dominated by another touching pair whose
//      elements' closures hold theirs (a face-face contact hides its edges and vertices);
//   4. elementary contacts: the corners of each PC's contact region;
//   5. penetration: A's vertices inside B, B's inside A, and edges piercing faces;
//   6. distance and closest elements when apart.
#include <algorithm>
#include <cmath>
#include <limits>

#include "cfverify/common/error.h"
#include "cfverify/contact/contact_detector.h"
#include "cfverify/geometry/primitives.h"

namespace cfverify::contact {

using Eigen::Vector2d;
using Eigen::Vector3d;
using geometry::BrepFace;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// 2-D coordinates of p (in the face's polyhedron frame) in the face's (u, v) basis.
Vector2d FaceUv(const BrepFace& f, const Vector3d& p) { return {f.u_P.dot(p), f.v_P.dot(p)}; }

// Crossing-number test against every loop: holes are handled by parity.
bool InsideFace(const ContactGeometry& g, int face, const Vector2d& q) {
  bool inside = false;
  for (const auto& s : g.face_segments(face)) {
    if ((s.a.y() > q.y()) != (s.b.y() > q.y())) {
      const double x = s.a.x() + (q.y() - s.a.y()) / (s.b.y() - s.a.y()) * (s.b.x() - s.a.x());
      if (q.x() < x) inside = !inside;
    }
  }
  return inside;
}

// Distance from q to the nearest boundary segment of a face.
double FaceBoundaryDistance(const ContactGeometry& g, int face, const Vector2d& q) {
  double d2 = kInf;
  for (const auto& s : g.face_segments(face)) {
    d2 = std::min(d2, geometry::PointSegmentSquaredDistance2d(q, s.a, s.b));
  }
  return std::sqrt(d2);
}

// q lies over the face or within tol of its boundary.
bool OverOrNearFace(const ContactGeometry& g, int face, const Vector2d& q, double tol) {
  if (InsideFace(g, face, q)) return true;
  for (const auto& s : g.face_segments(face)) {
    if (geometry::PointSegmentSquaredDistance2d(q, s.a, s.b) <= tol * tol) return true;
  }
  return false;
}

// A point p (in the frame of g) touches face f of g: it lies within tol of the face's plane,
// over the face, and farther than tol from every convex boundary edge of the face (near a
// convex edge the contact belongs to the edge; near a concave one, to both faces).
bool PointTouchesFace(const ContactGeometry& g, int face, const Vector3d& p, double tol) {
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
bool PointTouchesEdge(const Vector3d& p, const Vector3d& e0, const Vector3d& e1, double tol) {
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
                         const Vector3d& b1, double tol) {
  EdgeEdgeTouch out;
  const Vector3d da = a1 - a0, db = b1 - b0;
  // Quick reject: the distance between the two lines bounds the segments' from below.
  const Vector3d axis = da.cross(db);
  const double axis2 = axis.squaredNorm();
  if (axis2 > 1e-20 * da.squaredNorm() * db.squaredNorm()) {
    const double sep = (b0 - a0).dot(axis);
    if (sep * sep > tol * tol * axis2) return out;
  }
  if (geometry::SegmentSegmentClosest(a0, a1, b0, b1, nullptr, nullptr, nullptr, nullptr) > tol) {
    return out;
  }
  const double la = da.norm(), lb = db.norm();
  const Vector3d ua = da / la, ub = db / lb;
  if (ua.cross(ub).norm() * std::min(la, lb) <= tol) {
    // Parallel within tolerance: the common stretch, measured along A's edge.
    const double s0 = (b0 - a0).dot(ua), s1 = (b1 - a0).dot(ua);
    const double lo = std::max(0.0, std::min(s0, s1)), hi = std::min(la, std::max(s0, s1));
    if (hi - lo <= tol) return out;  // only an end vertex touches
    const Vector3d plo = a0 + lo * ua, phi = a0 + hi * ua;
    if ((geometry::ClosestPointOnSegment(plo, b0, b1) - plo).norm() > tol ||
        (geometry::ClosestPointOnSegment(phi, b0, b1) - phi).norm() > tol) {
      return out;
    }
    out.touch = out.parallel = true;
    return out;
  }
  // Crossing: no end vertex may be within tol of the other edge (that is a vertex contact).
  auto near = [tol](const Vector3d& p, const Vector3d& e0, const Vector3d& e1) {
    return (geometry::ClosestPointOnSegment(p, e0, e1) - p).norm() <= tol;
  };
  if (near(a0, b0, b1) || near(a1, b0, b1) || near(b0, a0, a1) || near(b1, a0, a1)) return out;
  out.touch = true;
  return out;
}

class ContactDetector {
 public:
  ContactDetector(const ContactGeometry& a, const ContactGeometry& b, const Pose& X_WA,
                  const Pose& X_WB, double tol, ContactWorkspace& ws, ContactResult& result)
      : A_(a),
        B_(b),
        X_WB_(X_WB),
        X_BA_(X_WB.inverse() * X_WA),
        X_AB_(X_BA_.inverse()),
        tol_(tol),
        ws_(ws),
        r_(result) {}

  void Run(bool compute_distance);

 private:
  // Positions and directions of both parts in B's frame.
  const Vector3d& pA(int v) const { return ws_.p_A_B[v]; }
  const Vector3d& pB(int v) const { return B_.poly().vertices()[v].p_P; }
  const Vector3d& nA(int f) const { return ws_.nhat_A_B[f]; }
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

  void TransformA();
  void BoxesA();
  // Calls visit(a', b') for the pair (a, b) of tree items and the pairs of the vertices that
  // ride along with them.
  template <typename Visit>
  void ForEachPairNear(ElementRef a, ElementRef b, Visit&& visit) const;
  // True when a face of one pair member has the other member wholly beyond the tolerance on
  // one side of its plane (a cheap reject before the exact tests).
  bool SeparatedByFacePlane(ElementRef a, ElementRef b) const;
  void BroadPhase();
  void Touching();
  void Principal();
  void ElementaryContacts();
  void Penetration();
  void Distance();
  void ToWorld();

  bool Touches(ElementRef a, ElementRef b, bool* parallel);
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
  const double tol_;
  ContactWorkspace& ws_;
  ContactResult& r_;
};

void ContactDetector::Run(bool compute_distance) {
  r_.tolerance = tol_;
  r_.penetrating = false;
  r_.depth = 0.0;
  r_.distance = kInf;
  r_.closest_a = r_.closest_b = ElementRef{};
  r_.cf.pcs.clear();
  r_.ecs.clear();
  TransformA();
  BoxesA();
  BroadPhase();
  Touching();
  Principal();
  ElementaryContacts();
  Penetration();
  if (r_.penetrating) {
    r_.distance = -r_.depth;
  } else if (!r_.ecs.empty()) {
    // In contact: the smallest EC distance and its elements.
    const ElementaryContact* best = &r_.ecs[0];
    for (const auto& ec : r_.ecs) {
      if (ec.distance < best->distance) best = &ec;
    }
    r_.distance = best->distance;
    r_.closest_a = best->a;
    r_.closest_b = best->b;
    r_.closest_p_A_W = best->p_A_W;
    r_.closest_p_B_W = best->p_B_W;
  } else if (compute_distance) {
    Distance();
  }
  ToWorld();
}

bool ContactDetector::SeparatedByFacePlane(ElementRef a, ElementRef b) const {
  using K = ElementKind;
  // Signed distances of the other element's vertices to the face's plane (in B's frame): all
  // beyond the tolerance on one side means neither touching nor piercing is possible.
  double lo = kInf, hi = -kInf;
  auto add = [&](double sd) { lo = std::min(lo, sd), hi = std::max(hi, sd); };
  if (b.kind == K::kFace) {
    const BrepFace& f = B_.poly().faces()[b.index];
    auto sd = [&](int v) { return f.normal_P.dot(pA(v)) - f.offset; };
    switch (a.kind) {
      case K::kVertex:
        add(sd(a.index));
        break;
      case K::kEdge:
        add(sd(A_.poly().edges()[a.index].v0));
        add(sd(A_.poly().edges()[a.index].v1));
        break;
      case K::kFace:
        for (int v : A_.poly().faces()[a.index].loops[0].vertices) add(sd(v));
        break;
    }
  } else if (a.kind == K::kFace) {
    const Vector3d& n = nA(a.index);
    const double d = ws_.offset_A_B[a.index];
    if (b.kind == K::kVertex) {
      add(n.dot(pB(b.index)) - d);
    } else {
      add(n.dot(pB_of_edge(b.index, 0)) - d);
      add(n.dot(pB_of_edge(b.index, 1)) - d);
    }
  } else {
    return false;
  }
  return lo > tol_ || hi < -tol_;
}

void ContactDetector::TransformA() {
  const auto& V = A_.poly().vertices();
  const auto& F = A_.poly().faces();
  ws_.p_A_B.resize(V.size());
  ws_.nhat_A_B.resize(F.size());
  for (size_t v = 0; v < V.size(); ++v) ws_.p_A_B[v] = X_BA_ * V[v].p_P;
  ws_.offset_A_B.resize(F.size());
  for (size_t f = 0; f < F.size(); ++f) {
    ws_.nhat_A_B[f] = X_BA_.linear() * F[f].normal_P;
    ws_.offset_A_B[f] = F[f].offset + ws_.nhat_A_B[f].dot(X_BA_.translation());
  }
}

void ContactDetector::BoxesA() {
  // A's element boxes in B's frame, grown by the tolerance (a face's outer loop bounds it),
  // and A's tree refitted from them.
  const auto& poly = A_.poly();
  const Vector3d grow = Vector3d::Constant(tol_);
  auto& boxes = ws_.boxes_A_B;
  boxes.resize(poly.vertices().size() + poly.edges().size() + poly.faces().size());
  auto grown = [&](Eigen::AlignedBox3d box) {
    box.min() -= grow;
    box.max() += grow;
    return box;
  };
  for (size_t v = 0; v < poly.vertices().size(); ++v) {
    boxes[A_.ElementSlot(ElementKind::kVertex, v)] = grown({pA(v), pA(v)});
  }
  for (size_t e = 0; e < poly.edges().size(); ++e) {
    Eigen::AlignedBox3d box(pA_of_edge(e, 0), pA_of_edge(e, 0));
    box.extend(pA_of_edge(e, 1));
    boxes[A_.ElementSlot(ElementKind::kEdge, e)] = grown(box);
  }
  for (size_t f = 0; f < poly.faces().size(); ++f) {
    Eigen::AlignedBox3d box;
    for (int v : poly.faces()[f].loops[0].vertices) box.extend(pA(v));
    boxes[A_.ElementSlot(ElementKind::kFace, f)] = grown(box);
  }
  A_.element_tree().Refit([&](int item) { return boxes[A_.TreeItemSlot(item)]; }, ws_.tree_A_B);
}

template <typename Visit>
void ContactDetector::ForEachPairNear(ElementRef a, ElementRef b, Visit&& visit) const {
  // The pair itself, then the vertices that ride along with either edge: every pair of
  // elements of A and B is reached exactly once this way.
  static constexpr std::array<int, 2> kNone{-1, -1};
  const auto& carried_a = a.kind == ElementKind::kEdge ? A_.CarriedVertices(a.index) : kNone;
  const auto& carried_b = b.kind == ElementKind::kEdge ? B_.CarriedVertices(b.index) : kNone;
  visit(a, b);
  for (int va : carried_a) {
    if (va >= 0) visit(ElementRef{ElementKind::kVertex, va}, b);
  }
  for (int vb : carried_b) {
    if (vb < 0) continue;
    visit(a, ElementRef{ElementKind::kVertex, vb});
    for (int va : carried_a) {
      if (va >= 0)
        visit(ElementRef{ElementKind::kVertex, va}, ElementRef{ElementKind::kVertex, vb});
    }
  }
}

void ContactDetector::BroadPhase() {
  ws_.candidates.clear();
  const auto& boxes_B = B_.element_boxes_P();
  A_.element_tree().QueryPairs(ws_.tree_A_B, B_.element_tree(), [&](int item_a, int item_b) {
    ForEachPairNear(A_.SlotElement(A_.TreeItemSlot(item_a)),
                    B_.SlotElement(B_.TreeItemSlot(item_b)), [&](ElementRef a, ElementRef b) {
                      const auto& box_a = ws_.boxes_A_B[A_.ElementSlot(a.kind, a.index)];
                      const auto& box_b = boxes_B[B_.ElementSlot(b.kind, b.index)];
                      if (geometry::BoxesOverlap(box_a, box_b) && !SeparatedByFacePlane(a, b)) {
                        ws_.candidates.emplace_back(a, b);
                      }
                    });
  });
}

bool ContactDetector::Touches(ElementRef a, ElementRef b, bool* parallel) {
  using K = ElementKind;
  *parallel = false;
  // One rule per pair of element kinds (docs/contacts.md, "touching").
  switch (static_cast<int>(a.kind) * 3 + static_cast<int>(b.kind)) {
    case 0:  // vertex-vertex
      return (pA(a.index) - pB(b.index)).norm() <= tol_;
    case 1:  // vertex-edge
      return PointTouchesEdge(pA(a.index), pB_of_edge(b.index, 0), pB_of_edge(b.index, 1), tol_);
    case 2:  // vertex-face
      return PointTouchesFace(B_, b.index, pA(a.index), tol_);
    case 3:  // edge-vertex
      return PointTouchesEdge(pB(b.index), pA_of_edge(a.index, 0), pA_of_edge(a.index, 1), tol_);
    case 4: {  // edge-edge
      const EdgeEdgeTouch t = EdgesTouch(pA_of_edge(a.index, 0), pA_of_edge(a.index, 1),
                                         pB_of_edge(b.index, 0), pB_of_edge(b.index, 1), tol_);
      *parallel = t.parallel;
      return t.touch;
    }
    case 5:  // edge-face: A's edge, given in B's frame, against B's face
      return SegmentFaceTouch(B_, b.index, pA_of_edge(a.index, 0), pA_of_edge(a.index, 1), false);
    case 6:  // face-vertex: B's vertex, in A's frame, against A's face
      return PointTouchesFace(A_, a.index, X_AB_ * pB(b.index), tol_);
    case 7:  // face-edge: B's edge, in A's frame, against A's face
      return SegmentFaceTouch(A_, a.index, X_AB_ * pB_of_edge(b.index, 0),
                              X_AB_ * pB_of_edge(b.index, 1), false);
    case 8:
      return FaceFaceTouch(a.index, b.index);
  }
  (void)K::kVertex;
  return false;
}

bool ContactDetector::SegmentFaceTouch(const ContactGeometry& g, int face, const Vector3d& p0,
                                       const Vector3d& p1, bool keep_pieces) {
  const BrepFace& f = g.poly().faces()[face];
  const double sd0 = f.normal_P.dot(p0) - f.offset, sd1 = f.normal_P.dot(p1) - f.offset;
  // Quick rejects: both ends on one side beyond the tolerance, or a segment (nearly)
  // perpendicular to the face, whose contact is a point.
  if ((sd0 > tol_ && sd1 > tol_) || (sd0 < -tol_ && sd1 < -tol_)) return false;
  // The stretch within the tolerance of the plane bounds the contact: a steep segment only
  // crosses that slab.
  const double length = (p1 - p0).norm();
  if (sd1 != sd0) {
    const double ta = (-tol_ - sd0) / (sd1 - sd0), tb = (tol_ - sd0) / (sd1 - sd0);
    const double lo = std::max(0.0, std::min(ta, tb)), hi = std::min(1.0, std::max(ta, tb));
    if ((hi - lo) * length <= tol_) return false;
  }
  const Vector2d q0 = FaceUv(f, p0), q1 = FaceUv(f, p1);
  if ((q1 - q0).norm() <= tol_) return false;
  // A segment whose (u, v) box misses the face's cannot lie over it.
  Eigen::AlignedBox2d box(q0, q0);
  box.extend(q1);
  if (!box.intersects(g.face_box_uv(face))) return false;
  const auto& segs = g.face_segments(face);

  // Cut the segment where it crosses the face boundary; keep the pieces over the face.
  ws_.cuts.clear();
  ws_.cuts.push_back(0.0);
  ws_.cuts.push_back(-1.0);  // tag: no boundary segment
  for (size_t i = 0; i < segs.size(); ++i) {
    double s, t;
    if (geometry::SegmentCrossing2d(q0, q1, segs[i].a, segs[i].b, &s, &t) && s > 0.0 && s < 1.0) {
      ws_.cuts.push_back(s);
      ws_.cuts.push_back(static_cast<double>(i));
    }
  }
  ws_.cuts.push_back(1.0);
  ws_.cuts.push_back(-1.0);
  // Sort (t, tag) pairs by t.
  const size_t n = ws_.cuts.size() / 2;
  auto* cut = reinterpret_cast<std::array<double, 2>*>(ws_.cuts.data());
  std::sort(cut, cut + n, [](const auto& x, const auto& y) { return x[0] < y[0]; });

  ws_.intervals.clear();
  if (keep_pieces) ws_.pieces.clear();
  for (size_t i = 0; i + 1 < n; ++i) {
    const double lo = cut[i][0], hi = cut[i + 1][0];
    if (hi - lo <= 0.0) continue;
    const double mid = 0.5 * (lo + hi);
    if (!InsideFace(g, face, q0 + mid * (q1 - q0))) continue;
    // The piece must lie within the tolerance of the plane over its whole length (the signed
    // distance is linear along it, so its ends decide).
    if (std::abs(sd0 + lo * (sd1 - sd0)) > tol_ || std::abs(sd0 + hi * (sd1 - sd0)) > tol_) {
      continue;
    }
    // Merge with the previous piece when they meet (a cut through a vertex of the boundary).
    if (!ws_.intervals.empty() && ws_.intervals.back().second == lo) {
      ws_.intervals.back().second = hi;
      if (keep_pieces) ws_.pieces.back()[3] = cut[i + 1][1], ws_.pieces.back()[2] = hi;
    } else {
      ws_.intervals.emplace_back(lo, hi);
      if (keep_pieces) ws_.pieces.push_back({lo, cut[i][1], hi, cut[i + 1][1]});
    }
  }
  if (ws_.intervals.empty()) return false;

  // Credit to convex boundary edges what lies within the tolerance of them.
  ws_.removed.clear();
  for (const auto& s : segs) {
    double t0, t1;
    if (s.convex && geometry::SegmentCapsuleInterval2d(q0, q1, s.a, s.b, tol_, &t0, &t1)) {
      ws_.removed.emplace_back(t0, t1);
    }
  }
  return geometry::MeasureMinus(ws_.intervals, ws_.removed) * length > tol_;
}

bool ContactDetector::FaceFaceTouch(int fa, int fb) {
  const BrepFace& FA = A_.poly().faces()[fa];
  const BrepFace& FB = B_.poly().faces()[fb];
  const Vector3d& na = nA(fa);
  const Vector3d& nb = FB.normal_P;
  const double cos_ab = na.dot(nb);
  if (cos_ab > -0.5) return false;  // not facing each other
  // Quick reject: A's face wholly on one side of B's plane beyond the tolerance.
  double sd_min = kInf, sd_max = -kInf;
  for (int v : FA.loops[0].vertices) {
    const double sd = nb.dot(pA(v)) - FB.offset;
    sd_min = std::min(sd_min, sd);
    sd_max = std::max(sd_max, sd);
  }
  if (sd_min > tol_ || sd_max < -tol_) return false;
  // A's plane in B's frame: na . p = da.
  const double da = na.dot(X_BA_ * (FA.offset * FA.normal_P));
  auto height = [&](const Vector2d& q) {
    // Height of A's plane above B's plane at the 2-D point q of B's face.
    const Vector3d p = q.x() * FB.u_P + q.y() * FB.v_P + FB.offset * nb;
    return (da - na.dot(p)) / cos_ab;
  };
  // Every vertex of A's face must be within the tolerance of B's plane where it is over B's
  // face; we check the overlap polygons' corners, which is exact for the planar pieces.
  const auto& meshA = A_.poly().mesh();
  double area = 0.0;
  Eigen::AlignedBox2d extent;
  auto& tri_a = ws_.clip_a;
  auto& tri_b = ws_.clip_b;
  // Add the overlap of convex pieces tri_a and tri_b (B's counter-clockwise); false when a
  // corner of it lies off B's plane by more than the tolerance.
  auto add_overlap = [&]() {
    geometry::ClipConvexPolygon2d(tri_a, tri_b, ws_.poly2d, ws_.scratch2d);
    if (ws_.poly2d.size() < 3) return true;
    const double piece = std::abs(geometry::PolygonArea2d(ws_.poly2d));
    if (piece <= 0.0) return true;
    for (const Vector2d& q : ws_.poly2d) {
      if (std::abs(height(q)) > tol_) return false;
      extent.extend(q);
    }
    area += piece;
    return true;
  };
  if (A_.FaceConvex(fa) && B_.FaceConvex(fb)) {
    // Two convex faces: one clip of the loops.
    tri_a.clear();
    for (int v : FA.loops[0].vertices) tri_a.push_back(FaceUv(FB, pA(v)));
    tri_b.assign(FB.loops_uv[0].begin(), FB.loops_uv[0].end());
    if (!add_overlap()) return false;
  } else {
    // Otherwise triangle by triangle.
    for (int ta : FA.triangles) {
      tri_a.resize(3);
      Eigen::AlignedBox2d box_a;
      for (int k = 0; k < 3; ++k) {
        tri_a[k] = FaceUv(FB, X_BA_ * meshA.vertices_P[meshA.triangles[ta][k]]);
        box_a.extend(tri_a[k]);
      }
      for (const auto& tb : B_.face_triangles_uv(fb)) {
        if (!box_a.intersects(tb.box)) continue;  // cheap reject before clipping
        tri_b.assign(tb.q.begin(), tb.q.end());
        if (!add_overlap()) return false;
      }
    }
  }
  if (area <= 0.0) return false;
  // A sliver narrower than the tolerance is an edge contact, not a face contact. The region
  // must also be larger than the tolerance: a region shrunk to a point has an area that is
  // all rounding error (two faces meeting at one corner), and area / extent would be noise.
  const double extent_length = extent.diagonal().norm();
  return extent_length > tol_ && area / extent_length > tol_;
}

void ContactDetector::Touching() {
  // A touching pair is principal unless another touching pair's elements hold both of its
  // elements in their closures (the paper's "not boundary elements of other contacting
  // elements"). Such a dominating pair has a larger sum of element dimensions, so the
  // candidates are decided largest first, and a pair dominated by one already found needs no
  // test: a face-face contact settles its edges and vertices at once. Pairs with a vertex are
  // still tested, since Penetration() skips touching vertices.
  auto dims = [](const std::pair<ElementRef, ElementRef>& c) {
    return static_cast<int>(c.first.kind) + static_cast<int>(c.second.kind);
  };
  // A counting sort, stable: by decreasing sum, then in broad-phase order.
  std::array<int, 6> start{};
  for (const auto& c : ws_.candidates) ++start[5 - dims(c)];
  for (int k = 1; k < 6; ++k) start[k] += start[k - 1];
  ws_.ordered.resize(ws_.candidates.size());
  for (auto it = ws_.candidates.rbegin(); it != ws_.candidates.rend(); ++it) {
    ws_.ordered[--start[5 - dims(*it)]] = *it;
  }
  ws_.touching.clear();
  for (const auto& [a, b] : ws_.ordered) {
    bool dominated = false;
    for (const auto& t : ws_.touching) {
      // Only a pair of elements at least as large on both sides can hold this one.
      if (!t.dominated && t.a.kind >= a.kind && t.b.kind >= b.kind && A_.InClosure(a, t.a) &&
          B_.InClosure(b, t.b)) {
        dominated = true;
        break;
      }
    }
    if (dominated && a.kind != ElementKind::kVertex && b.kind != ElementKind::kVertex) continue;
    bool parallel = false;
    if (Touches(a, b, &parallel)) {
      ws_.touching.push_back({PcTypeOf(a.kind, b.kind, parallel), a, b, dominated});
    }
  }
}

void ContactDetector::Principal() {
  for (const auto& t : ws_.touching) {
    if (!t.dominated) r_.cf.pcs.push_back({t.type, t.a, t.b});
  }
  r_.cf.Canonicalize();
}

Vector3d ContactDetector::OutwardA(ElementRef e) const {
  const auto& poly = A_.poly();
  Vector3d n;
  switch (e.kind) {
    case ElementKind::kVertex:
      n = poly.vertices()[e.index].pseudo_normal_P;
      break;
    case ElementKind::kEdge: {
      const auto& edge = poly.edges()[e.index];
      n = poly.faces()[edge.face_left].normal_P + poly.faces()[edge.face_right].normal_P;
      break;
    }
    case ElementKind::kFace:
      n = poly.faces()[e.index].normal_P;
      break;
  }
  return X_BA_.linear() * n.normalized();
}

Vector3d ContactDetector::OutwardB(ElementRef e) const {
  const auto& poly = B_.poly();
  switch (e.kind) {
    case ElementKind::kVertex:
      return poly.vertices()[e.index].pseudo_normal_P;
    case ElementKind::kEdge: {
      const auto& edge = poly.edges()[e.index];
      return (poly.faces()[edge.face_left].normal_P + poly.faces()[edge.face_right].normal_P)
          .normalized();
    }
    case ElementKind::kFace:
      return poly.faces()[e.index].normal_P;
  }
  return Vector3d::UnitZ();
}

void ContactDetector::AddEc(EcType type, ElementRef a, ElementRef b, int pc, const Vector3d& p_A,
                            const Vector3d& p_B, const Vector3d& n, bool degenerate) {
  ElementaryContact ec;
  ec.type = type;
  ec.a = a;
  ec.b = b;
  ec.pc = pc;
  ec.degenerate = degenerate;
  // Still in B's frame here; ToWorld() moves every EC to W.
  ec.p_A_W = p_A;
  ec.p_B_W = p_B;
  ec.nhat_BA_W = n;
  ec.distance = (p_A - p_B).dot(n);
  r_.ecs.push_back(ec);
}

void ContactDetector::ElementaryContacts() {
  using K = ElementKind;
  const auto& polyA = A_.poly();
  const auto& polyB = B_.poly();
  for (size_t i = 0; i < r_.cf.pcs.size(); ++i) {
    const PrincipalContact& pc = r_.cf.pcs[i];
    const int ipc = static_cast<int>(i);
    switch (pc.type) {
      case PcType::kVertexFace: {
        const Vector3d& p = pA(pc.a.index);
        const Vector3d& n = nB(pc.b.index);
        const double sd = n.dot(p) - polyB.faces()[pc.b.index].offset;
        AddEc(EcType::kVertexFace, pc.a, pc.b, ipc, p, p - sd * n, n, false);
        break;
      }
      case PcType::kFaceVertex: {
        const Vector3d& p = pB(pc.b.index);
        const Vector3d n = -nA(pc.a.index);
        const double sd_a =
            (X_AB_ * p).dot(polyA.faces()[pc.a.index].normal_P) - polyA.faces()[pc.a.index].offset;
        AddEc(EcType::kFaceVertex, pc.a, pc.b, ipc, p + sd_a * n, p, n, false);
        break;
      }
      case PcType::kEdgeEdgeCross: {
        Vector3d ca, cb;
        geometry::SegmentSegmentClosest(pA_of_edge(pc.a.index, 0), pA_of_edge(pc.a.index, 1),
                                        pB_of_edge(pc.b.index, 0), pB_of_edge(pc.b.index, 1),
                                        nullptr, nullptr, &ca, &cb);
        const Vector3d da = pA_of_edge(pc.a.index, 1) - pA_of_edge(pc.a.index, 0);
        const Vector3d db = pB_of_edge(pc.b.index, 1) - pB_of_edge(pc.b.index, 0);
        Vector3d n = da.cross(db).normalized();
        // From B into A: along B's outward side and against A's.
        if (n.dot(OutwardB(pc.b) - OutwardA(pc.a)) < 0.0) n = -n;
        AddEc(EcType::kEdgeEdge, pc.a, pc.b, ipc, ca, cb, n, false);
        break;
      }
      case PcType::kFaceFace: {
        const BrepFace& FB = polyB.faces()[pc.b.index];
        const BrepFace& FA = polyA.faces()[pc.a.index];
        const Vector3d& n = FB.normal_P;
        // (i) A's face corners over B's face.
        const size_t first = r_.ecs.size();
        for (const auto& loop : FA.loops) {
          for (int v : loop.vertices) {
            const Vector3d& p = pA(v);
            if (!OverOrNearFace(B_, pc.b.index, FaceUv(FB, p), tol_)) continue;
            AddEc(EcType::kVertexFace, {K::kVertex, v}, pc.b, ipc, p,
                  p - (n.dot(p) - FB.offset) * n, n, false);
          }
        }
        // (ii) B's face corners under A's face, unless an A corner is already there.
        for (const auto& loop : FB.loops) {
          for (int w : loop.vertices) {
            const Vector3d& p = pB(w);
            const Vector3d p_A = X_AB_ * p;
            if (!OverOrNearFace(A_, pc.a.index, FaceUv(FA, p_A), tol_)) continue;
            bool duplicate = false;
            for (size_t k = first; k < r_.ecs.size(); ++k) {
              duplicate = duplicate || (r_.ecs[k].p_A_W - p).norm() <= tol_;
            }
            if (duplicate) continue;
            // A's point: where the line through p along the normal meets A's plane.
            const Vector3d& na = nA(pc.a.index);
            const double t = (ws_.offset_A_B[pc.a.index] - na.dot(p)) / na.dot(n);
            AddEc(EcType::kFaceVertex, pc.a, {K::kVertex, w}, ipc, p + t * n, p, n, false);
          }
        }
        // (iii) Crossings of A's boundary edges with B's, away from their end vertices.
        for (const auto& loop : FA.loops) {
          for (size_t j = 0; j < loop.edges.size(); ++j) {
            const int ea = loop.edges[j];
            const Vector3d a0 = pA(loop.vertices[j]);
            const Vector3d a1 = pA(loop.vertices[(j + 1) % loop.vertices.size()]);
            const Vector2d qa0 = FaceUv(FB, a0), qa1 = FaceUv(FB, a1);
            const double la = (qa1 - qa0).norm();
            for (const auto& s : B_.face_segments(pc.b.index)) {
              double ss, tt;
              if (!geometry::SegmentCrossing2d(qa0, qa1, s.a, s.b, &ss, &tt)) continue;
              const double lb = (s.b - s.a).norm();
              if (ss * la <= tol_ || (1 - ss) * la <= tol_ || tt * lb <= tol_ ||
                  (1 - tt) * lb <= tol_) {
                continue;
              }
              const Vector3d p_A = a0 + ss * (a1 - a0);
              const Vector2d qb = s.a + tt * (s.b - s.a);
              const Vector3d p_B = qb.x() * FB.u_P + qb.y() * FB.v_P + FB.offset * n;
              AddEc(EcType::kEdgeEdge, {K::kEdge, ea}, {K::kEdge, s.edge}, ipc, p_A, p_B, n, false);
            }
          }
        }
        break;
      }
      case PcType::kEdgeFace:
      case PcType::kFaceEdge: {
        // The contact region is the pieces of the edge over the face; their ends are ECs: an
        // end vertex of the edge (vertex-face / face-vertex) or a crossing with the face's
        // boundary (edge-edge).
        const bool a_is_edge = pc.type == PcType::kEdgeFace;
        const ContactGeometry& g = a_is_edge ? B_ : A_;
        const int face = a_is_edge ? pc.b.index : pc.a.index;
        const int edge = a_is_edge ? pc.a.index : pc.b.index;
        // Segment in the face owner's frame; ECs are built in B's frame.
        const Vector3d e0 = a_is_edge ? pA_of_edge(edge, 0) : X_AB_ * pB_of_edge(edge, 0);
        const Vector3d e1 = a_is_edge ? pA_of_edge(edge, 1) : X_AB_ * pB_of_edge(edge, 1);
        SegmentFaceTouch(g, face, e0, e1, true);
        const BrepFace& F = g.poly().faces()[face];
        const Vector3d n = a_is_edge ? nB(face) : Vector3d(-nA(face));
        const auto& edge_rec = (a_is_edge ? polyA : polyB).edges()[edge];
        for (const auto& piece : ws_.pieces) {
          for (int end = 0; end < 2; ++end) {
            const double t = piece[2 * end];
            const int tag = static_cast<int>(piece[2 * end + 1]);
            const Vector3d p_face = e0 + t * (e1 - e0);  // on the edge, face owner's frame
            const Vector3d proj = p_face - (F.normal_P.dot(p_face) - F.offset) * F.normal_P;
            // Point on the edge and its projection on the face, in B's frame.
            const Vector3d on_edge = a_is_edge ? p_face : X_BA_ * p_face;
            const Vector3d on_face = a_is_edge ? proj : X_BA_ * proj;
            if (tag < 0) {
              const int v = t < 0.5 ? edge_rec.v0 : edge_rec.v1;
              if (a_is_edge) {
                AddEc(EcType::kVertexFace, {K::kVertex, v}, pc.b, ipc, on_edge, on_face, n, false);
              } else {
                AddEc(EcType::kFaceVertex, pc.a, {K::kVertex, v}, ipc, on_face, on_edge, n, false);
              }
            } else {
              const ElementRef other{K::kEdge, g.face_segments(face)[tag].edge};
              if (a_is_edge) {
                AddEc(EcType::kEdgeEdge, pc.a, other, ipc, on_edge, on_face, n, false);
              } else {
                AddEc(EcType::kEdgeEdge, other, pc.b, ipc, on_face, on_edge, n, false);
              }
            }
          }
        }
        break;
      }
      case PcType::kEdgeEdgeParallel: {
        // Two ECs at the ends of the common stretch; the normal bisects the two edges'
        // outward directions, perpendicular to them.
        const Vector3d a0 = pA_of_edge(pc.a.index, 0), a1 = pA_of_edge(pc.a.index, 1);
        const Vector3d b0 = pB_of_edge(pc.b.index, 0), b1 = pB_of_edge(pc.b.index, 1);
        const Vector3d ua = (a1 - a0).normalized();
        Vector3d n = OutwardB(pc.b) - OutwardA(pc.a);
        n = (n - n.dot(ua) * ua).normalized();
        const double s0 = (b0 - a0).dot(ua), s1 = (b1 - a0).dot(ua);
        const double lo = std::max(0.0, std::min(s0, s1));
        const double hi = std::min((a1 - a0).norm(), std::max(s0, s1));
        for (const double s : {lo, hi}) {
          const Vector3d p_A = a0 + s * ua;
          AddEc(EcType::kEdgeEdge, pc.a, pc.b, ipc, p_A,
                geometry::ClosestPointOnSegment(p_A, b0, b1), n, true);
        }
        break;
      }
      case PcType::kVertexEdge:
      case PcType::kEdgeVertex:
      case PcType::kVertexVertex: {
        // One EC whose normal bisects the outward directions of the two elements,
        // perpendicular to the edge when there is one.
        Vector3d n = OutwardB(pc.b) - OutwardA(pc.a);
        Vector3d p_A, p_B;
        if (pc.type == PcType::kVertexEdge) {
          const Vector3d b0 = pB_of_edge(pc.b.index, 0), b1 = pB_of_edge(pc.b.index, 1);
          const Vector3d ub = (b1 - b0).normalized();
          n -= n.dot(ub) * ub;
          p_A = pA(pc.a.index);
          p_B = geometry::ClosestPointOnSegment(p_A, b0, b1);
        } else if (pc.type == PcType::kEdgeVertex) {
          const Vector3d a0 = pA_of_edge(pc.a.index, 0), a1 = pA_of_edge(pc.a.index, 1);
          const Vector3d ua = (a1 - a0).normalized();
          n -= n.dot(ua) * ua;
          p_B = pB(pc.b.index);
          p_A = geometry::ClosestPointOnSegment(p_B, a0, a1);
        } else {
          p_A = pA(pc.a.index);
          p_B = pB(pc.b.index);
        }
        if (n.norm() < 1e-12) n = OutwardB(pc.b);
        const EcType type =
            pc.type == PcType::kEdgeVertex ? EcType::kFaceVertex : EcType::kVertexFace;
        AddEc(type, pc.a, pc.b, ipc, p_A, p_B, n.normalized(), true);
        break;
      }
    }
  }
}

bool ContactDetector::PointInside(const ContactGeometry& g, const Vector3d& p) const {
  // Parity of the crossings of a ray in a fixed generic direction with the triangles.
  static const Vector3d kDir = Vector3d(0.4369, 0.7152, 0.5457).normalized();
  const Vector3d inv(1.0 / kDir.x(), 1.0 / kDir.y(), 1.0 / kDir.z());
  const auto& mesh = g.poly().mesh();
  int crossings = 0;
  g.triangle_tree().QueryIf(
      [&](const Eigen::AlignedBox3d& box) {
        // Slab test of the ray p + s kDir, s >= 0, against the box.
        const Vector3d t0 = (box.min() - p).cwiseProduct(inv);
        const Vector3d t1 = (box.max() - p).cwiseProduct(inv);
        const double enter = t0.cwiseMin(t1).maxCoeff(), leave = t0.cwiseMax(t1).minCoeff();
        return leave >= std::max(enter, 0.0);
      },
      [&](int t) {
        // Moller-Trumbore.
        const Vector3d& v0 = mesh.vertices_P[mesh.triangles[t][0]];
        const Vector3d e1 = mesh.vertices_P[mesh.triangles[t][1]] - v0;
        const Vector3d e2 = mesh.vertices_P[mesh.triangles[t][2]] - v0;
        const Vector3d h = kDir.cross(e2);
        const double det = e1.dot(h);
        if (std::abs(det) < 1e-300) return;
        const Vector3d s = p - v0;
        const double u = s.dot(h) / det;
        if (u < 0.0 || u > 1.0) return;
        const Vector3d q = s.cross(e1);
        const double v = kDir.dot(q) / det;
        if (v < 0.0 || u + v > 1.0) return;
        if (e2.dot(q) / det > 0.0) ++crossings;
      });
  return crossings % 2 == 1;
}

double ContactDetector::PointSurfaceDistance(const ContactGeometry& g, const Vector3d& p,
                                             int* face) const {
  // Nearest triangle of the mesh; triangle-point distance by projection and edge fallback.
  const auto& mesh = g.poly().mesh();
  double best = kInf;
  g.triangle_tree().QueryNear(
      p, [&] { return best; },
      [&](int t) {
        const Vector3d& a = mesh.vertices_P[mesh.triangles[t][0]];
        const Vector3d& b = mesh.vertices_P[mesh.triangles[t][1]];
        const Vector3d& c = mesh.vertices_P[mesh.triangles[t][2]];
        const Vector3d n = (b - a).cross(c - a);
        double d = kInf;
        if (n.squaredNorm() > 0.0) {
          const Vector3d nn = n.normalized();
          const Vector3d q = p - nn.dot(p - a) * nn;
          const bool inside = (b - a).cross(q - a).dot(n) >= 0 &&
                              (c - b).cross(q - b).dot(n) >= 0 && (a - c).cross(q - c).dot(n) >= 0;
          if (inside) d = std::abs(nn.dot(p - a));
        }
        d = std::min({d, (geometry::ClosestPointOnSegment(p, a, b) - p).norm(),
                      (geometry::ClosestPointOnSegment(p, b, c) - p).norm(),
                      (geometry::ClosestPointOnSegment(p, c, a) - p).norm()});
        if (d < best) {
          best = d;
          if (face) *face = g.TriangleFace(t);
        }
      });
  return best;
}

void ContactDetector::Penetration() {
  using K = ElementKind;
  double depth = 0.0;
  ElementRef deep_a, deep_b;
  auto record = [&](double d, ElementRef a, ElementRef b) {
    if (d > depth) depth = d, deep_a = a, deep_b = b;
  };
  Eigen::AlignedBox3d boxB = B_.poly().bounds_P(), boxA = A_.poly().bounds_P();
  // (a) A's vertices inside B, (b) B's vertices inside A: their distance to the surface. A
  // vertex that touches the other part is within the tolerance of its surface, so it cannot
  // be deeper than the tolerance: skip those.
  auto touches = [&](ElementRef e, bool of_a) {
    for (const auto& t : ws_.touching) {
      if ((of_a ? t.a : t.b) == e) return true;
    }
    return false;
  };
  for (size_t v = 0; v < A_.poly().vertices().size(); ++v) {
    const Vector3d& p = pA(v);
    if (boxB.exteriorDistance(p) > 0.0) continue;
    if (touches({K::kVertex, static_cast<int>(v)}, true) || !PointInside(B_, p)) continue;
    int face = -1;
    record(PointSurfaceDistance(B_, p, &face), {K::kVertex, static_cast<int>(v)}, {K::kFace, face});
  }
  for (size_t v = 0; v < B_.poly().vertices().size(); ++v) {
    const Vector3d p = X_AB_ * pB(v);
    if (boxA.exteriorDistance(p) > 0.0) continue;
    if (touches({K::kVertex, static_cast<int>(v)}, false) || !PointInside(A_, p)) continue;
    int face = -1;
    record(PointSurfaceDistance(A_, p, &face), {K::kFace, face}, {K::kVertex, static_cast<int>(v)});
  }
  // (c) Edges piercing faces' interiors. Through one face, an edge is in by the smaller of
  // its inner end's depth and the piercing point's distance to the face's boundary (how far it
  // would move to get out that way); an edge piercing several faces is in by the least of
  // these, and the part by the most over its edges.
  auto pierce = [&](const ContactGeometry& g, int face, const Vector3d& p0, const Vector3d& p1) {
    const BrepFace& f = g.poly().faces()[face];
    const double sd0 = f.normal_P.dot(p0) - f.offset, sd1 = f.normal_P.dot(p1) - f.offset;
    if ((sd0 < 0.0) == (sd1 < 0.0) || std::min(sd0, sd1) >= -tol_) return -1.0;
    const Vector3d c = p0 + (sd0 / (sd0 - sd1)) * (p1 - p0);
    const Vector2d q = FaceUv(f, c);
    if (!InsideFace(g, face, q)) return -1.0;
    return std::min(-std::min(sd0, sd1), FaceBoundaryDistance(g, face, q));
  };
  auto& pierced = ws_.pierced;  // (edge slot in a combined A-then-B numbering, depth, face)
  pierced.clear();
  const int edges_a = static_cast<int>(A_.poly().edges().size());
  for (const auto& [a, b] : ws_.candidates) {
    if (a.kind == K::kEdge && b.kind == K::kFace) {
      const double d = pierce(B_, b.index, pA_of_edge(a.index, 0), pA_of_edge(a.index, 1));
      if (d >= 0.0)
        pierced.push_back({static_cast<double>(a.index), d, static_cast<double>(b.index)});
    } else if (a.kind == K::kFace && b.kind == K::kEdge) {
      const double d =
          pierce(A_, a.index, X_AB_ * pB_of_edge(b.index, 0), X_AB_ * pB_of_edge(b.index, 1));
      if (d >= 0.0) {
        pierced.push_back(
            {static_cast<double>(edges_a + b.index), d, static_cast<double>(a.index)});
      }
    }
  }
  std::sort(pierced.begin(), pierced.end());
  for (size_t i = 0; i < pierced.size();) {
    // pierced is sorted by edge, then depth: the first entry of each run is its least depth.
    const int edge = static_cast<int>(pierced[i][0]);
    const int face = static_cast<int>(pierced[i][2]);
    if (edge < edges_a) {
      record(pierced[i][1], {K::kEdge, edge}, {K::kFace, face});
    } else {
      record(pierced[i][1], {K::kFace, face}, {K::kEdge, edge - edges_a});
    }
    while (i < pierced.size() && static_cast<int>(pierced[i][0]) == edge) ++i;
  }
  r_.depth = depth;
  r_.penetrating = depth > tol_;
  if (r_.penetrating) {
    r_.closest_a = deep_a;
    r_.closest_b = deep_b;
  }
}

void ContactDetector::Distance() {
  using K = ElementKind;
  // The minimum over vertex-element pairs both ways and edge-edge pairs, pruned by the best
  // so far.
  double best = kInf;
  ElementRef best_a, best_b;
  Vector3d best_pa = Vector3d::Zero(), best_pb = Vector3d::Zero();  // in B's frame
  auto offer = [&](double d, ElementRef a, ElementRef b, const Vector3d& pa, const Vector3d& pb) {
    // Prefer strictly nearer pairs; on a tie keep the first found, deterministic.
    if (d < best * (1 - 1e-12)) best = d, best_a = a, best_b = b, best_pa = pa, best_pb = pb;
  };
  // Distance from point p (frame of g) to element `e` of g, with the closest point.
  auto point_element = [](const ContactGeometry& g, ElementRef e, const Vector3d& p,
                          Vector3d* closest, double bound) {
    const auto& poly = g.poly();
    switch (e.kind) {
      case K::kVertex:
        *closest = poly.vertices()[e.index].p_P;
        break;
      case K::kEdge: {
        const auto& edge = poly.edges()[e.index];
        double t;
        *closest = geometry::ClosestPointOnSegment(p, poly.vertices()[edge.v0].p_P,
                                                   poly.vertices()[edge.v1].p_P, &t);
        if (t <= 0.0 || t >= 1.0) return kInf;  // a vertex is as near: credit the vertex
        break;
      }
      case K::kFace: {
        const BrepFace& f = poly.faces()[e.index];
        const double sd = f.normal_P.dot(p) - f.offset;
        if (std::abs(sd) >= bound) return kInf;  // cannot improve: skip the polygon test
        if (!InsideFace(g, e.index, FaceUv(f, p))) return kInf;  // an edge is nearer
        *closest = p - sd * f.normal_P;
        break;
      }
    }
    return (*closest - p).norm();
  };
  // One nearest-pair search over both element trees; the pair's kinds pick the test.
  // Nearest-element searches in the other part's tree (edges and faces, each edge with the
  // vertices that ride along): from each vertex of A, from each vertex of B (in A's frame,
  // against A's own tree), and from each edge of A for edge-edge pairs.
  for (size_t v = 0; v < A_.poly().vertices().size(); ++v) {
    const ElementRef a{K::kVertex, static_cast<int>(v)};
    const Vector3d& p = pA(v);
    B_.element_tree().QueryNear(
        p, [&] { return best; },
        [&](int item) {
          const ElementRef b = B_.SlotElement(B_.TreeItemSlot(item));
          Vector3d c = Vector3d::Zero();
          offer(point_element(B_, b, p, &c, best), a, b, p, c);
          if (b.kind != K::kEdge) return;
          for (int w : B_.CarriedVertices(b.index)) {
            if (w < 0) continue;
            const ElementRef bw{K::kVertex, w};
            offer(point_element(B_, bw, p, &c, best), a, bw, p, c);
          }
        });
  }
  for (size_t w = 0; w < B_.poly().vertices().size(); ++w) {
    const ElementRef b{K::kVertex, static_cast<int>(w)};
    const Vector3d& p = pB(w);
    const Vector3d p_A = X_AB_ * p;
    A_.element_tree().QueryNear(
        p_A, [&] { return best; },
        [&](int item) {
          // A's vertices were paired with B's vertices above.
          const ElementRef a = A_.SlotElement(A_.TreeItemSlot(item));
          Vector3d c = Vector3d::Zero();
          const double d = point_element(A_, a, p_A, &c, best);
          if (d < best) offer(d, a, b, X_BA_ * c, p);
        });
  }
  for (size_t e = 0; e < A_.poly().edges().size(); ++e) {
    const ElementRef a{K::kEdge, static_cast<int>(e)};
    const Vector3d a0 = pA_of_edge(e, 0), a1 = pA_of_edge(e, 1);
    Eigen::AlignedBox3d box(a0, a0);
    box.extend(a1);
    B_.element_tree().QueryNearBy(
        [&box](const Eigen::AlignedBox3d& other) {
          return geometry::BoxesSquaredDistance(box, other);
        },
        [&] { return best; },
        [&](int item) {
          const ElementRef b = B_.SlotElement(B_.TreeItemSlot(item));
          if (b.kind != K::kEdge) return;
          double s, t;
          Vector3d ca, cb;
          const double d = geometry::SegmentSegmentClosest(
              a0, a1, pB_of_edge(b.index, 0), pB_of_edge(b.index, 1), &s, &t, &ca, &cb);
          if (s > 0.0 && s < 1.0 && t > 0.0 && t < 1.0) offer(d, a, b, ca, cb);
        });
  }
  r_.distance = best;
  r_.closest_a = best_a;
  r_.closest_b = best_b;
  r_.closest_p_A_W = best_pa;  // moved to W by ToWorld()
  r_.closest_p_B_W = best_pb;
}

void ContactDetector::ToWorld() {
  for (auto& ec : r_.ecs) {
    ec.p_A_W = X_WB_ * ec.p_A_W;
    ec.p_B_W = X_WB_ * ec.p_B_W;
    ec.nhat_BA_W = X_WB_.linear() * ec.nhat_BA_W;
  }
  if (!r_.penetrating) {
    r_.closest_p_A_W = X_WB_ * r_.closest_p_A_W;
    r_.closest_p_B_W = X_WB_ * r_.closest_p_B_W;
  }
}

}  // namespace

void DetectContacts(const ContactGeometry& a, const ContactGeometry& b, const Pose& X_WA,
                    const Pose& X_WB, const ContactOptions& options, ContactWorkspace& workspace,
                    ContactResult& result) {
  const double tol = options.tolerance > 0.0 ? options.tolerance : DefaultTolerance(a, b);
  if (!std::isfinite(tol)) {
    throw Error(ErrorCode::kInvalidArgument, "contact tolerance must be finite");
  }
  ContactDetector(a, b, X_WA, X_WB, tol, workspace, result).Run(options.compute_distance);
}

ContactResult DetectContacts(const ContactGeometry& a, const ContactGeometry& b, const Pose& X_WA,
                             const Pose& X_WB, const ContactOptions& options) {
  ContactWorkspace workspace;
  ContactResult result;
  DetectContacts(a, b, X_WA, X_WB, options, workspace, result);
  return result;
}

}  // namespace cfverify::contact
