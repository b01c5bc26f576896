// Step 4 of the contact query (contact_detector.cc): each principal contact's elementary
// contacts, the corners of its contact region, with their points and normals.
#include "cfverify/contact/detector_internal.h"

namespace cfverify::contact::internal {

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

// Face-face: the corners of the overlap of the two faces: (i) A's corners over B's face,
// (ii) B's corners under A's face, (iii) crossings of the two faces' boundaries.
void ContactDetector::FaceFaceEcs(const PrincipalContact& pc, int ipc) {
  using K = ElementKind;
  const auto& polyA = A_.poly();
  const auto& polyB = B_.poly();
  const BrepFace& FB = polyB.faces()[pc.b.index];
  const BrepFace& FA = polyA.faces()[pc.a.index];
  const Vector3d& n = FB.normal_P;
  // (i) A's face corners over B's face.
  const size_t first = r_.ecs.size();
  for (const auto& loop : FA.loops) {
    for (int v : loop.vertices) {
      const Vector3d& p = pA(v);
      if (!OverOrNearFace(B_, pc.b.index, FaceUv(FB, p), tol_)) continue;
      AddEc(EcType::kVertexFace, {K::kVertex, v}, pc.b, ipc, p, p - (n.dot(p) - FB.offset) * n, n,
            false);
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
      const double t = (offA(pc.a.index) - na.dot(p)) / na.dot(n);
      AddEc(EcType::kFaceVertex, pc.a, {K::kVertex, w}, ipc, p + t * n, p, n, false);
    }
  }
  // (iii) Crossings of A's boundary edges with B's, away from their end vertices.
  for (const auto& loop : FA.loops) {
    for (size_t j = 0; j < loop.edges.size(); ++j) {
      const int ea = loop.edges[j];
      const Vector3d a0 = pA(loop.vertices[j]);
      const Vector3d a1 = pA(loop.vertices[j + 1 < loop.vertices.size() ? j + 1 : 0]);
      const Vector2d qa0 = FaceUv(FB, a0), qa1 = FaceUv(FB, a1);
      const double la = (qa1 - qa0).norm();
      // A boundary segment whose box misses the edge's grown by twice the tolerance cannot
      // cross it (the margin is far above the rounding of the crossing test).
      const Vector2d lo = qa0.cwiseMin(qa1).array() - 2 * tol_;
      const Vector2d hi = qa0.cwiseMax(qa1).array() + 2 * tol_;
      for (const auto& s : B_.face_segments(pc.b.index)) {
        if (SegmentMissesBox2d(s.a, s.b, lo, hi)) continue;
        double ss, tt;
        if (!geometry::SegmentCrossing2d(qa0, qa1, s.a, s.b, &ss, &tt)) continue;
        const double lb = (s.b - s.a).norm();
        if (ss * la <= tol_ || (1 - ss) * la <= tol_ || tt * lb <= tol_ || (1 - tt) * lb <= tol_) {
          continue;
        }
        const Vector3d p_A = a0 + ss * (a1 - a0);
        const Vector2d qb = s.a + tt * (s.b - s.a);
        const Vector3d p_B = qb.x() * FB.u_P + qb.y() * FB.v_P + FB.offset * n;
        AddEc(EcType::kEdgeEdge, {K::kEdge, ea}, {K::kEdge, s.edge}, ipc, p_A, p_B, n, false);
      }
    }
  }
}

// Edge-face and face-edge: the ends of the pieces of the edge over the face.
void ContactDetector::EdgeFaceEcs(const PrincipalContact& pc, int ipc) {
  using K = ElementKind;
  const auto& polyA = A_.poly();
  const auto& polyB = B_.poly();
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
}

// Parallel edges (degenerate): the two ends of their common stretch.
void ContactDetector::ParallelEdgeEcs(const PrincipalContact& pc, int ipc) {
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
    AddEc(EcType::kEdgeEdge, pc.a, pc.b, ipc, p_A, geometry::ClosestPointOnSegment(p_A, b0, b1), n,
          true);
  }
}

// Vertex-edge, edge-vertex and vertex-vertex (degenerate): one EC.
void ContactDetector::DegenerateEcs(const PrincipalContact& pc, int ipc) {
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
  const EcType type = pc.type == PcType::kEdgeVertex ? EcType::kFaceVertex : EcType::kVertexFace;
  AddEc(type, pc.a, pc.b, ipc, p_A, p_B, n.normalized(), true);
}

void ContactDetector::ElementaryContacts() {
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
      case PcType::kFaceFace:
        FaceFaceEcs(pc, ipc);
        break;
      case PcType::kEdgeFace:
      case PcType::kFaceEdge:
        EdgeFaceEcs(pc, ipc);
        break;
      case PcType::kEdgeEdgeParallel:
        ParallelEdgeEcs(pc, ipc);
        break;
      case PcType::kVertexEdge:
      case PcType::kEdgeVertex:
      case PcType::kVertexVertex:
        DegenerateEcs(pc, ipc);
        break;
    }
  }
}

}  // namespace cfverify::contact::internal
