// Step 5 of the contact query (contact_detector.cc): penetration, A's vertices inside B, B's
// inside A and edges piercing faces, with an estimate of the depth.
#include "cfverify/contact/detector_internal.h"

namespace cfverify::contact::internal {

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

bool ContactDetector::VertexInside(int part, int v) const {
  if (part == 0) {
    const Vector3d& p = pA(v);
    return B_.poly().bounds_P().contains(p) && PointInside(B_, p);
  }
  const Vector3d p = X_AB_ * pB(v);
  return A_.poly().bounds_P().contains(p) && PointInside(A_, p);
}

void ContactDetector::InsideVertices(int part) {
  using K = ElementKind;
  const ContactGeometry& g = part == 0 ? A_ : B_;
  const auto& V = g.poly().vertices();
  const auto& E = g.poly().edges();
  const auto& F = g.poly().faces();
  auto& m = ws_.marks[part];
  const std::uint32_t epoch = ws_.epoch;
  m.inside.clear();
  // A vertex that touches the other part is within the tolerance of its surface, so it cannot
  // be deeper than the tolerance: it is never measured.
  for (const auto& t : ws_.touching) {
    const ElementRef e = part == 0 ? t.a : t.b;
    if (e.kind == K::kVertex) m.vertex_touching[e.index] = epoch;
  }
  if (BruteForce(static_cast<int>(V.size()), kSmallPenetration)) {
    for (int v = 0; v < static_cast<int>(V.size()); ++v) {
      if (m.vertex_touching[v] != epoch && VertexInside(part, v)) m.inside.push_back(v);
    }
    return;
  }
  // An edge or a face that meets the other part's surface is in a candidate pair: the others
  // lie wholly inside or wholly outside it, and so do their vertices. So the vertices of the
  // near edges and faces are tested, and the flood goes from those inside along the other
  // edges and faces.
  m.near_edges.clear();
  m.near_faces.clear();
  m.near_vertices.clear();
  m.queue.clear();
  for (const auto& [a, b] : ws_.candidates) {
    const ElementRef e = part == 0 ? a : b;
    if (e.kind == K::kEdge && m.edge_near[e.index] != epoch) {
      m.edge_near[e.index] = epoch;
      m.near_edges.push_back(e.index);
    } else if (e.kind == K::kFace && m.face_near[e.index] != epoch) {
      m.face_near[e.index] = epoch;
      m.near_faces.push_back(e.index);
    }
  }
  auto add_near = [&](int v) {
    if (m.vertex_near[v] == epoch) return;
    m.vertex_near[v] = epoch;
    m.near_vertices.push_back(v);
    m.component_near[g.VertexComponent(v)] = epoch;
  };
  for (int e : m.near_edges) add_near(E[e].v0), add_near(E[e].v1);
  for (int f : m.near_faces) {
    for (const auto& loop : F[f].loops) {
      for (int v : loop.vertices) add_near(v);
    }
  }
  // Whether a vertex's side decides another vertex's: a far edge or face joins it to a vertex
  // that is not near (a touching vertex is tested only then).
  auto leads = [&](int v) {
    for (int e : V[v].edges) {
      if (m.edge_near[e] != epoch && m.vertex_near[E[e].v0 + E[e].v1 - v] != epoch) return true;
    }
    for (int f : V[v].faces) {
      if (m.face_near[f] == epoch) continue;
      for (const auto& loop : F[f].loops) {
        for (int w : loop.vertices) {
          if (m.vertex_near[w] != epoch) return true;
        }
      }
    }
    return false;
  };
  for (int v : m.near_vertices) {
    m.vertex_decided[v] = epoch;
    const bool touching = m.vertex_touching[v] == epoch;
    if (touching && !leads(v)) continue;
    if (!VertexInside(part, v)) continue;
    if (!touching) m.inside.push_back(v);
    m.queue.push_back(v);
  }
  // A piece of the surface with nothing near the other part is wholly inside it or wholly
  // outside: one vertex decides.
  const auto& pieces = g.component_vertices();
  for (size_t c = 0; c < pieces.size(); ++c) {
    if (m.component_near[c] == epoch) continue;
    const int v = pieces[c];
    m.vertex_decided[v] = epoch;
    if (VertexInside(part, v)) m.inside.push_back(v), m.queue.push_back(v);
  }
  // The flood: along far edges and faces, every vertex reached is inside too.
  auto reach = [&](int w) {
    if (m.vertex_decided[w] == epoch) return;
    m.vertex_decided[w] = epoch;
    m.inside.push_back(w);
    m.queue.push_back(w);
  };
  for (size_t i = 0; i < m.queue.size(); ++i) {
    const int v = m.queue[i];
    for (int e : V[v].edges) {
      if (m.edge_near[e] != epoch) reach(E[e].v0 + E[e].v1 - v);
    }
    for (int f : V[v].faces) {
      if (m.face_near[f] == epoch || m.face_flooded[f] == epoch) continue;
      m.face_flooded[f] = epoch;
      for (const auto& loop : F[f].loops) {
        for (int w : loop.vertices) reach(w);
      }
    }
  }
  std::sort(m.inside.begin(), m.inside.end());
}

void ContactDetector::Penetration() {
  using K = ElementKind;
  double depth = 0.0;
  ElementRef deep_a, deep_b;
  auto record = [&](double d, ElementRef a, ElementRef b) {
    if (d > depth) depth = d, deep_a = a, deep_b = b;
  };
  // (a) A's vertices inside B, (b) B's vertices inside A, in index order: their distance to
  // the surface.
  InsideVertices(0);
  for (int v : ws_.marks[0].inside) {
    int face = -1;
    record(PointSurfaceDistance(B_, pA(v), &face), {K::kVertex, v}, {K::kFace, face});
  }
  InsideVertices(1);
  for (int v : ws_.marks[1].inside) {
    int face = -1;
    record(PointSurfaceDistance(A_, X_AB_ * pB(v), &face), {K::kFace, face}, {K::kVertex, v});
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

}  // namespace cfverify::contact::internal
