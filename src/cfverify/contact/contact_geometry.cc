#include <algorithm>
#include <atomic>
#include <numeric>

#include "cfverify/contact/contact_detector.h"

namespace cfverify::contact {

using geometry::Polyhedron;

ContactGeometry::ContactGeometry(Polyhedron poly)
    : poly_(std::move(poly)),
      num_vertices_(static_cast<int>(poly_.vertices().size())),
      num_edges_(static_cast<int>(poly_.edges().size())) {
  const auto& V = poly_.vertices();
  const auto& E = poly_.edges();
  const auto& F = poly_.faces();

  static std::atomic<std::uint64_t> next_id{1};
  id_ = next_id.fetch_add(1, std::memory_order_relaxed);

  // The bounding sphere: the vertices' box centre and the farthest vertex from it.
  Eigen::AlignedBox3d all;
  for (const auto& v : V) all.extend(v.p_P);
  if (!V.empty()) centre_P_ = all.center();
  for (const auto& v : V) radius_ = std::max(radius_, (v.p_P - centre_P_).norm());

  // Each face's boundary as 2-D segments, with the convexity of the edge they lie on.
  face_segments_.resize(F.size());
  face_vertices_.resize(F.size());
  face_edges_.resize(F.size());
  for (size_t f = 0; f < F.size(); ++f) {
    for (size_t k = 0; k < F[f].loops.size(); ++k) {
      const auto& loop = F[f].loops[k];
      const auto& uv = F[f].loops_uv[k];
      const size_t n = loop.vertices.size();
      for (size_t i = 0; i < n; ++i) {
        const int e = loop.edges[i];
        face_segments_[f].push_back({uv[i], uv[(i + 1) % n], e, E[e].convex});
        face_vertices_[f].push_back(loop.vertices[i]);
        face_edges_[f].push_back(e);
      }
    }
    std::sort(face_vertices_[f].begin(), face_vertices_[f].end());
    std::sort(face_edges_[f].begin(), face_edges_[f].end());
  }

  // Each face's box and triangles in its (u, v) coordinates, for face-face overlap.
  const auto& mesh = poly_.mesh();
  face_boxes_uv_.resize(F.size());
  face_triangles_uv_.resize(F.size());
  for (size_t f = 0; f < F.size(); ++f) {
    for (const auto& s : face_segments_[f]) face_boxes_uv_[f].extend(s.a);
    for (int t : F[f].triangles) {
      FaceTriangle tri;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d& p = mesh.vertices_P[mesh.triangles[t][k]];
        tri.q[k] = {F[f].u_P.dot(p), F[f].v_P.dot(p)};
        tri.box.extend(tri.q[k]);
      }
      const Eigen::Vector2d e1 = tri.q[1] - tri.q[0], e2 = tri.q[2] - tri.q[0];
      if (e1.x() * e2.y() - e1.y() * e2.x() < 0.0) std::swap(tri.q[1], tri.q[2]);
      face_triangles_uv_[f].push_back(tri);
    }
  }
  face_convex_.assign(F.size(), false);
  for (size_t f = 0; f < F.size(); ++f) {
    if (F[f].loops.size() != 1) continue;
    const auto& uv = F[f].loops_uv[0];
    bool convex = true;
    for (size_t i = 0; i < uv.size(); ++i) {
      const Eigen::Vector2d e0 = uv[(i + 1) % uv.size()] - uv[i];
      const Eigen::Vector2d e1 = uv[(i + 2) % uv.size()] - uv[(i + 1) % uv.size()];
      convex = convex && e0.x() * e1.y() - e0.y() * e1.x() > 0.0;
    }
    face_convex_[f] = convex;
  }

  // Boxes of every element, in slot order: vertices, edges, faces.
  element_boxes_P_.reserve(V.size() + E.size() + F.size());
  for (const auto& v : V) element_boxes_P_.emplace_back(v.p_P, v.p_P);
  for (const auto& e : E) {
    Eigen::AlignedBox3d box(V[e.v0].p_P, V[e.v0].p_P);
    box.extend(V[e.v1].p_P);
    element_boxes_P_.push_back(box);
  }
  for (const auto& f : F) {
    Eigen::AlignedBox3d box;
    for (const auto& loop : f.loops) {
      for (int v : loop.vertices) box.extend(V[v].p_P);
    }
    element_boxes_P_.push_back(box);
  }
  element_tree_ =
      geometry::AabbTree({element_boxes_P_.begin() + num_vertices_, element_boxes_P_.end()},
                         geometry::AabbTree::Split::kSurfaceArea);
  carried_.assign(E.size(), {-1, -1});
  for (size_t v = 0; v < V.size(); ++v) {
    const int e = V[v].edges.front();
    carried_[e][E[e].v0 == static_cast<int>(v) ? 0 : 1] = static_cast<int>(v);
  }

  std::vector<Eigen::AlignedBox3d> triangle_boxes;
  triangle_boxes.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    Eigen::AlignedBox3d box(mesh.vertices_P[t[0]], mesh.vertices_P[t[0]]);
    box.extend(mesh.vertices_P[t[1]]);
    box.extend(mesh.vertices_P[t[2]]);
    triangle_boxes.push_back(box);
  }
  triangle_tree_ = geometry::AabbTree(triangle_boxes);
  triangle_face_.assign(mesh.triangles.size(), -1);
  for (size_t f = 0; f < F.size(); ++f) {
    for (int t : F[f].triangles) triangle_face_[t] = static_cast<int>(f);
  }

  // The surface's connected pieces: vertices joined by an edge or by a face (a face with a
  // hole joins its loops, which no edge does), by union-find.
  std::vector<int> parent(V.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  auto join = [&](int u, int v) {
    u = root(u), v = root(v);
    if (u != v) parent[std::max(u, v)] = std::min(u, v);
  };
  for (const auto& e : E) join(e.v0, e.v1);
  for (const auto& f : F) {
    for (const auto& loop : f.loops) {
      for (int v : loop.vertices) join(f.loops[0].vertices[0], v);
    }
  }
  // Each root is the piece's least vertex, so it comes before the rest of its piece.
  vertex_component_.assign(V.size(), -1);
  for (size_t v = 0; v < V.size(); ++v) {
    const int r = root(static_cast<int>(v));
    if (r == static_cast<int>(v)) {
      vertex_component_[v] = static_cast<int>(component_vertices_.size());
      component_vertices_.push_back(r);
    } else {
      vertex_component_[v] = vertex_component_[r];
    }
  }
}

void ContactWorkspace::Reserve(const ContactGeometry& a, const ContactGeometry& b) {
  const size_t n = a.num_elements() + b.num_elements();
  const size_t va = a.poly().vertices().size(), fa = a.poly().faces().size();
  p_A_B.reserve(va);
  p_A_B_stamp.reserve(va);
  nhat_A_B.reserve(fa);
  offset_A_B.reserve(fa);
  nhat_A_B_stamp.reserve(fa);
  boxes_A_B.reserve(a.num_elements());
  boxes_A_B_stamp.reserve(a.num_elements());
  tree_A_B.nodes.reserve(2 * a.num_elements());
  tree_A_B.items.reserve(a.num_elements());
  near_slots.reserve(b.num_elements());
  candidates.reserve(4 * n);
  ordered.reserve(4 * n);
  touching.reserve(2 * n);
  for (auto* v : {&poly2d, &scratch2d, &clip_a, &clip_b}) v->reserve(64 + n);
  cuts.reserve(64 + 2 * n);
  intervals.reserve(64 + 2 * n);
  removed.reserve(64 + 2 * n);
  pieces.reserve(64 + 2 * n);
  pierced.reserve(64 + 2 * n);
  for (int part = 0; part < 2; ++part) {
    const auto& poly = (part == 0 ? a : b).poly();
    const size_t nv = poly.vertices().size(), ne = poly.edges().size(), nf = poly.faces().size();
    PartMarks& m = marks[part];
    for (auto* v : {&m.vertex_decided, &m.vertex_touching, &m.vertex_near}) v->reserve(nv);
    m.edge_near.reserve(ne);
    m.face_near.reserve(nf);
    m.face_flooded.reserve(nf);
    m.component_near.reserve((part == 0 ? a : b).component_vertices().size());
    for (auto* v : {&m.near_edges, &m.near_faces, &m.near_vertices, &m.inside, &m.queue}) {
      v->reserve(nv + ne + nf);
    }
  }
  near_searches.reserve(64 + n);
  for (ReusedPairs& r : reused) {
    r.pairs.reserve(8 * n);
    r.slots.reserve(8 * n);
  }
}

double DefaultTolerance(const ContactGeometry& a, const ContactGeometry& b) {
  return 1e-4 * std::min(a.poly().size(), b.poly().size());
}

}  // namespace cfverify::contact
