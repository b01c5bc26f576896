// Step 6 of the contact query (contact_detector.cc): the minimum distance and the closest
// elements when A and B are apart.
#include "cfverify/contact/detector_internal.h"

namespace cfverify::contact::internal {

namespace {

using K = ElementKind;

// Distance from point p (frame of g) to element `e` of g, with the closest point; +inf when
// the pair is credited to a lower-dimensional element (the closest point on an edge's end, or
// outside a face) or, for a face, when it cannot come under `bound`.
double PointElement(const ContactGeometry& g, ElementRef e, const Vector3d& p, Vector3d* closest,
                    double bound) {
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
}

// Near-ties: the searches whose pairs come within this relative margin of the minimum are
// replayed in the reference order (a margin far above the 1e-12 of Nearest::Offer).
constexpr double kSlack = 1e-9;

}  // namespace

// The three nearest-element searches of the reference order: from a vertex of A (in B's
// tree, each edge with the vertices that ride along), from a vertex of B (in A's frame,
// against A's own tree; A's vertices were paired with B's vertices by the first), and from an
// edge of A (edge-edge pairs with interior closest points), each pruned by the best so far.
void ContactDetector::NearestFromVertexA(int v, Nearest& n) const {
  const ElementRef a{K::kVertex, v};
  const Vector3d& p = pA(v);
  B_.element_tree().QueryNear(
      p, [&] { return n.best; },
      [&](int item) {
        const ElementRef b = B_.SlotElement(B_.TreeItemSlot(item));
        Vector3d c = Vector3d::Zero();
        n.Offer(PointElement(B_, b, p, &c, n.best), a, b, p, c);
        if (b.kind != K::kEdge) return;
        for (int w : B_.CarriedVertices(b.index)) {
          if (w < 0) continue;
          const ElementRef bw{K::kVertex, w};
          n.Offer(PointElement(B_, bw, p, &c, n.best), a, bw, p, c);
        }
      });
}

void ContactDetector::NearestFromVertexB(int w, Nearest& n) const {
  const ElementRef b{K::kVertex, w};
  const Vector3d& p = pB(w);
  const Vector3d p_A = X_AB_ * p;
  A_.element_tree().QueryNear(
      p_A, [&] { return n.best; },
      [&](int item) {
        const ElementRef a = A_.SlotElement(A_.TreeItemSlot(item));
        Vector3d c = Vector3d::Zero();
        const double d = PointElement(A_, a, p_A, &c, n.best);
        if (d < n.best) n.Offer(d, a, b, X_BA_ * c, p);
      });
}

void ContactDetector::NearestFromEdgeA(int e, Nearest& n) const {
  const ElementRef a{K::kEdge, e};
  const Vector3d a0 = pA_of_edge(e, 0), a1 = pA_of_edge(e, 1);
  Eigen::AlignedBox3d box(a0, a0);
  box.extend(a1);
  B_.element_tree().QueryNearBy(
      [&box](const Eigen::AlignedBox3d& other) {
        return geometry::BoxesSquaredDistance(box, other);
      },
      [&] { return n.best; },
      [&](int item) {
        const ElementRef b = B_.SlotElement(B_.TreeItemSlot(item));
        if (b.kind != K::kEdge) return;
        double s, t;
        Vector3d ca, cb;
        const double d = geometry::SegmentSegmentClosest(a0, a1, pB_of_edge(b.index, 0),
                                                         pB_of_edge(b.index, 1), &s, &t, &ca, &cb);
        if (s > 0.0 && s < 1.0 && t > 0.0 && t < 1.0) n.Offer(d, a, b, ca, cb);
      });
}

void ContactDetector::NearestPairs(int item_a, int item_b, double* best, double slack) const {
  // Every pair the three searches would offer between these two items and the vertices that
  // ride along with them, each noted with the search that offers it.
  const ElementRef ia = A_.SlotElement(A_.TreeItemSlot(item_a));
  const ElementRef ib = B_.SlotElement(B_.TreeItemSlot(item_b));
  static constexpr std::array<int, 2> kNone{-1, -1};
  const auto& carried_a = ia.kind == K::kEdge ? A_.CarriedVertices(ia.index) : kNone;
  const auto& carried_b = ib.kind == K::kEdge ? B_.CarriedVertices(ib.index) : kNone;
  auto note = [&](double d, int step, int index) {
    if (d == kInf || d > *best * (1 + slack)) return;
    *best = std::min(*best, d);
    ws_.near_searches.push_back({{step, index}, d});
  };
  Vector3d c;
  for (int va : carried_a) {
    if (va < 0) continue;
    const Vector3d& p = pA(va);
    note(PointElement(B_, ib, p, &c, *best * (1 + slack)), 0, va);
    for (int vb : carried_b) {
      if (vb >= 0) note(PointElement(B_, {K::kVertex, vb}, p, &c, kInf), 0, va);
    }
  }
  for (int vb : carried_b) {
    if (vb < 0) continue;
    note(PointElement(A_, ia, X_AB_ * pB(vb), &c, *best * (1 + slack)), 1, vb);
  }
  if (ia.kind == K::kEdge && ib.kind == K::kEdge) {
    double s, t;
    Vector3d ca, cb;
    const double d = geometry::SegmentSegmentClosest(
        pA_of_edge(ia.index, 0), pA_of_edge(ia.index, 1), pB_of_edge(ib.index, 0),
        pB_of_edge(ib.index, 1), &s, &t, &ca, &cb);
    if (s > 0.0 && s < 1.0 && t > 0.0 && t < 1.0) note(d, 2, ia.index);
  }
}

void ContactDetector::Distance() {
  // The minimum over vertex-element pairs both ways and edge-edge pairs. The reference runs
  // one search per vertex of A, vertex of B and edge of A, in that order, each pruned by the
  // best so far, and keeps the first pair found on a tie. The query finds the minimum by one
  // nearest-pair search of A's tree (moved to B's frame as it goes) against B's, notes the
  // searches whose pairs come within kSlack of it, and replays only those, in the reference
  // order: the same pair, the same points.
  Nearest n;
  const auto num = [](const ContactGeometry& g) {
    return static_cast<int>(g.poly().vertices().size() + g.poly().edges().size());
  };
  if (BruteForce(num(A_) + num(B_), kSmallDistance)) {
    for (int v = 0; v < static_cast<int>(A_.poly().vertices().size()); ++v) {
      NearestFromVertexA(v, n);
    }
    for (int w = 0; w < static_cast<int>(B_.poly().vertices().size()); ++w) {
      NearestFromVertexB(w, n);
    }
    for (int e = 0; e < static_cast<int>(A_.poly().edges().size()); ++e) NearestFromEdgeA(e, n);
  } else {
    auto& searches = ws_.near_searches;
    searches.clear();
    double best = kInf;
    A_.element_tree().QueryPairsNearMoved(
        B_.element_tree(), [&](const Eigen::AlignedBox3d& box) { return MovedBoxA(box, 0.0); },
        [&] { return best * (1 + kSlack); },
        [&](int item_a, int item_b) { NearestPairs(item_a, item_b, &best, kSlack); });
    std::sort(searches.begin(), searches.end());
    for (size_t i = 0; i < searches.size(); ++i) {
      const auto [step, index] = searches[i].first;
      if (i > 0 && searches[i - 1].first == searches[i].first) continue;
      // Sorted by search, then distance: the first entry of a search is its least.
      if (searches[i].second > best * (1 + kSlack)) continue;
      if (step == 0) {
        NearestFromVertexA(index, n);
      } else if (step == 1) {
        NearestFromVertexB(index, n);
      } else {
        NearestFromEdgeA(index, n);
      }
    }
  }
  r_.distance = n.best;
  r_.closest_a = n.a;
  r_.closest_b = n.b;
  r_.closest_p_A_W = n.pa;  // moved to W by ToWorld()
  r_.closest_p_B_W = n.pb;
}

}  // namespace cfverify::contact::internal
