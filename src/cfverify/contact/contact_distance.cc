// Step 6 of the contact query (contact_detector.cc): the minimum distance and the closest
// elements when A and B are apart.
#include "cfverify/contact/detector_internal.h"

namespace cfverify::contact::internal {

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

}  // namespace cfverify::contact::internal
