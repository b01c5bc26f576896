// Steps 1-3 of the contact query (contact_detector.cc): the broad phase, the touching rule of
// each pair of element kinds, and the principal contacts among the touching pairs.
#include "cfverify/contact/detector_internal.h"

namespace cfverify::contact::internal {

[[gnu::always_inline]] inline bool ContactDetector::SeparatedByFacePlane(ElementRef a,
                                                                         ElementRef b) const {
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
    const double d = offA(a.index);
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

void ContactDetector::AddCandidates(int item_a, int item_b) {
  // The pair of items, then the vertices that ride along with either edge (A's first, then
  // B's, each with A's item and its vertices): every pair of elements of A and B is reached
  // exactly once this way. Each element with its slot.
  struct Member {
    ElementRef e;
    int slot;
  };
  auto members = [](const ContactGeometry& g, int item, std::array<Member, 3>& m) {
    const int slot = g.TreeItemSlot(item);
    const ElementRef e = g.SlotElement(slot);
    int n = 0;
    m[n++] = {e, slot};
    if (e.kind == ElementKind::kEdge) {
      for (int v : g.CarriedVertices(e.index)) {
        if (v >= 0) m[n++] = {{ElementKind::kVertex, v}, g.ElementSlot(ElementKind::kVertex, v)};
      }
    }
    return n;
  };
  std::array<Member, 3> ma, mb;
  const int na = members(A_, item_a, ma), nb = members(B_, item_b, mb);
  const auto& boxes_B = B_.element_boxes_P();
  for (int j = 0; j < nb; ++j) {
    const Eigen::AlignedBox3d& box_b = boxes_B[mb[j].slot];
    for (int i = 0; i < na; ++i) {
      if (geometry::BoxesOverlap(boxA(ma[i].slot), box_b) &&
          (all_overlapping_ || !SeparatedByFacePlane(ma[i].e, mb[j].e))) {
        ws_.candidates.emplace_back(ma[i].e, mb[j].e);
      }
    }
  }
}

void ContactDetector::BroadPhase() {
  // A's tree stays in A's frame: each node box it reaches is moved to B's frame as a box
  // that holds it (grown by the tolerance), and only the items it reaches get their exact
  // boxes, from their vertices moved one by one. The pairs kept are those of the reference
  // path, whose exact boxes overlap; only their order differs.
  ws_.candidates.clear();
  A_.element_tree().QueryPairsMoved(
      B_.element_tree(), [&](const Eigen::AlignedBox3d& box) { return MovedBoxA(box, grow_); },
      [&](int item_a, int item_b, const Eigen::AlignedBox3d& box_b) {
        if (geometry::BoxesOverlap(boxA(A_.TreeItemSlot(item_a)), box_b)) {
          AddCandidates(item_a, item_b);
        }
      });
}

void ContactDetector::BroadPhaseReference() {
  ws_.candidates.clear();
  A_.element_tree().QueryPairs(ws_.tree_A_B, B_.element_tree(),
                               [&](int item_a, int item_b) { AddCandidates(item_a, item_b); });
}

void ContactDetector::FlatBroadPhase() {
  // Two small parts, without trees: every element box of A against those of B that meet A's
  // box. Without the face-plane reject: for parts this small, the touching rules and the
  // piercing test reject those pairs as cheaply.
  ws_.candidates.clear();
  TransformA();
  BoxesA(false);
  Eigen::AlignedBox3d box_A;  // A's vertices' boxes hold all of A's element boxes
  for (size_t v = 0; v < A_.poly().vertices().size(); ++v) box_A.extend(ws_.boxes_A_B[v]);
  const auto& boxes_B = B_.element_boxes_P();
  auto& near = ws_.near_slots;
  near.clear();
  Eigen::AlignedBox3d box_near;
  for (int j = 0; j < B_.num_elements(); ++j) {
    if (geometry::BoxesOverlap(box_A, boxes_B[j])) {
      near.push_back(j);
      box_near.extend(boxes_B[j]);
    }
  }
  if (near.empty()) return;
  for (int i = 0; i < A_.num_elements(); ++i) {
    const Eigen::AlignedBox3d& box_a = ws_.boxes_A_B[i];
    if (!geometry::BoxesOverlap(box_a, box_near)) continue;
    const ElementRef a = A_.SlotElement(i);
    for (int j : near) {
      if (geometry::BoxesOverlap(box_a, boxes_B[j])) {
        ws_.candidates.emplace_back(a, B_.SlotElement(j));
      }
    }
  }
}

void ContactDetector::FreshBroadPhase() {
  // Two small parts: no trees; a small A: all of it moved and boxed, then the refitted trees;
  // else the moved node boxes.
  if (path_ == QueryPath::kAuto && A_.num_elements() <= kSmallBroadPhase &&
      B_.num_elements() <= kSmallFlat) {
    FlatBroadPhase();
  } else if (BruteForce(A_.num_elements(), kSmallBroadPhase)) {
    TransformA();
    BoxesA(true);
    BroadPhaseReference();
  } else {
    BroadPhase();
  }
}

bool ContactDetector::WithinSkin(const Pose& X_BA_then) const {
  // A point p of A moves by (R - R0)(p - c) + (X c - X0 c), with c the centre of A's sphere:
  // at most |X c - X0 c| + |R - R0| r, where |R - R0| = |R0^T R - I| = sqrt(3 - trace(R0^T R)).
  const Vector3d& c = A_.centre_P();
  const double centre = (X_BA_ * c - X_BA_then * c).norm();
  const double trace = (X_BA_then.linear().transpose() * X_BA_.linear()).trace();
  const double turn = std::sqrt(std::max(0.0, 3.0 - trace));
  const double bound = centre + turn * A_.radius();
  // The margin covers the rounding of the moved vertices and of the bound itself.
  const double margin = 1e-12 * (X_BA_.translation().norm() + c.norm() + A_.radius()) + 1e-15;
  return bound + margin <= skin_;
}

void ContactDetector::ReusedBroadPhase() {
  auto& slots = ws_.reused;
  ContactWorkspace::ReusedPairs* slot = nullptr;
  for (auto& r : slots) {
    if (r.a == A_.id() && r.b == B_.id() && r.tolerance == tol_ && r.skin == skin_) slot = &r;
  }
  if (slot != nullptr && WithinSkin(slot->X_BA)) {
    ++ws_.reuse_hits;
  } else {
    if (slot == nullptr) {
      slot = slots[0].last_use <= slots[1].last_use ? &slots[0] : &slots[1];
    }
    // Every pair whose boxes overlap grown by tol + skin: while no point of A moves farther
    // than the skin, each pair whose boxes overlap grown by tol is among them.
    grow_ = tol_ + skin_;
    all_overlapping_ = true;
    FreshBroadPhase();
    grow_ = tol_;
    all_overlapping_ = false;
    slot->a = A_.id();
    slot->b = B_.id();
    slot->tolerance = tol_;
    slot->skin = skin_;
    slot->X_BA = X_BA_;
    slot->pairs.swap(ws_.candidates);
    slot->slots.clear();
    for (const auto& [a, b] : slot->pairs) {
      slot->slots.push_back({A_.ElementSlot(a.kind, a.index), B_.ElementSlot(b.kind, b.index)});
    }
    ++ws_.reuse_builds;
    StartQuery();  // a new epoch: A's boxes are grown by the tolerance again
  }
  slot->last_use = ++ws_.reuse_clock;
  // The exact test of the broad phase (BoxA's box against B's, then the face planes).
  const auto& boxes_B = B_.element_boxes_P();
  ws_.candidates.clear();
  for (size_t i = 0; i < slot->pairs.size(); ++i) {
    const auto& [a, b] = slot->pairs[i];
    const auto& [slot_a, slot_b] = slot->slots[i];
    if (geometry::BoxesOverlap(boxA(slot_a), boxes_B[slot_b]) && !SeparatedByFacePlane(a, b)) {
      ws_.candidates.emplace_back(a, b);
    }
  }
}

// The touching rule of each pair of element kinds (docs/contacts.md, "touching"), A's kind
// first. Each takes the two elements' indices; edge-edge also says whether they are parallel.
bool ContactDetector::VertexVertex(int va, int vb, bool*) {
  return (pA(va) - pB(vb)).norm() <= tol_;
}
bool ContactDetector::VertexEdge(int va, int eb, bool*) {
  return PointTouchesEdge(pA(va), pB_of_edge(eb, 0), pB_of_edge(eb, 1), tol_);
}
bool ContactDetector::VertexFace(int va, int fb, bool*) {
  return PointTouchesFace(B_, fb, pA(va), tol_);
}
bool ContactDetector::EdgeVertex(int ea, int vb, bool*) {
  return PointTouchesEdge(pB(vb), pA_of_edge(ea, 0), pA_of_edge(ea, 1), tol_);
}
bool ContactDetector::EdgeEdge(int ea, int eb, bool* parallel) {
  const EdgeEdgeTouch t =
      EdgesTouch(pA_of_edge(ea, 0), pA_of_edge(ea, 1), pB_of_edge(eb, 0), pB_of_edge(eb, 1), tol_);
  *parallel = t.parallel;
  return t.touch;
}
bool ContactDetector::EdgeFace(int ea, int fb, bool*) {
  // A's edge, given in B's frame, against B's face.
  return SegmentFaceTouch(B_, fb, pA_of_edge(ea, 0), pA_of_edge(ea, 1), false);
}
bool ContactDetector::FaceVertex(int fa, int vb, bool*) {
  // B's vertex, in A's frame, against A's face.
  return PointTouchesFace(A_, fa, X_AB_ * pB(vb), tol_);
}
bool ContactDetector::FaceEdge(int fa, int eb, bool*) {
  // B's edge, in A's frame, against A's face.
  return SegmentFaceTouch(A_, fa, X_AB_ * pB_of_edge(eb, 0), X_AB_ * pB_of_edge(eb, 1), false);
}
bool ContactDetector::FaceFace(int fa, int fb, bool*) { return FaceFaceTouch(fa, fb); }

bool ContactDetector::Touches(ElementRef a, ElementRef b, bool* parallel) {
  using Rule = bool (ContactDetector::*)(int, int, bool*);
  // Indexed [kind of A's element][kind of B's element] (vertex, edge, face).
  static constexpr Rule kRules[3][3] = {
      {&ContactDetector::VertexVertex, &ContactDetector::VertexEdge, &ContactDetector::VertexFace},
      {&ContactDetector::EdgeVertex, &ContactDetector::EdgeEdge, &ContactDetector::EdgeFace},
      {&ContactDetector::FaceVertex, &ContactDetector::FaceEdge, &ContactDetector::FaceFace},
  };
  *parallel = false;
  return (this->*kRules[static_cast<int>(a.kind)][static_cast<int>(b.kind)])(a.index, b.index,
                                                                             parallel);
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
  // A boundary segment whose box misses the segment's box grown by twice the tolerance
  // neither crosses the segment nor comes within the tolerance of it (the margin is far above
  // the rounding of either test): neither test runs for it.
  const Vector2d lo = box.min().array() - 2 * tol_, hi = box.max().array() + 2 * tol_;
  auto far = [&](const ContactGeometry::FaceSegment& s) {
    return SegmentMissesBox2d(s.a, s.b, lo, hi);
  };

  // Cut the segment where it crosses the face boundary; keep the pieces over the face.
  ws_.cuts.clear();
  ws_.cuts.push_back(0.0);
  ws_.cuts.push_back(-1.0);  // tag: no boundary segment
  for (size_t i = 0; i < segs.size(); ++i) {
    double s, t;
    if (far(segs[i])) continue;
    if (geometry::SegmentCrossing2d(q0, q1, segs[i].a, segs[i].b, &s, &t) && s > 0.0 && s < 1.0) {
      ws_.cuts.push_back(s);
      ws_.cuts.push_back(static_cast<double>(i));
    }
  }
  ws_.cuts.push_back(1.0);
  ws_.cuts.push_back(-1.0);
  // Sort (t, tag) pairs by t (with at most one cut, strictly inside (0, 1), they are sorted).
  const size_t n = ws_.cuts.size() / 2;
  auto* cut = reinterpret_cast<std::array<double, 2>*>(ws_.cuts.data());
  if (n > 3) std::sort(cut, cut + n, [](const auto& x, const auto& y) { return x[0] < y[0]; });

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
    if (s.convex && !far(s) &&
        geometry::SegmentCapsuleInterval2d(q0, q1, s.a, s.b, tol_, &t0, &t1)) {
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
  // Add the overlap of convex pieces tri_a and piece_b (B's, counter-clockwise); false when a
  // corner of it lies off B's plane by more than the tolerance.
  auto add_overlap = [&](const std::vector<Vector2d>& piece_b) {
    geometry::ClipConvexPolygon2d(tri_a, piece_b, ws_.poly2d, ws_.scratch2d);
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
    if (!add_overlap(FB.loops_uv[0])) return false;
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
        if (!add_overlap(tri_b)) return false;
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
  if (EdgesParallel(ua, ub, la, lb, tol)) {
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

}  // namespace cfverify::contact::internal
