#include <algorithm>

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
  const auto begin = element_boxes_P_.begin();
  kind_trees_[0] = geometry::AabbTree({begin, begin + num_vertices_});
  kind_trees_[1] = geometry::AabbTree({begin + num_vertices_, begin + num_vertices_ + num_edges_});
  kind_trees_[2] = geometry::AabbTree({begin + num_vertices_ + num_edges_, element_boxes_P_.end()});

  const auto& mesh = poly_.mesh();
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

  // Parents: an element, then the edges and faces whose closure holds it.
  parents_.resize(element_boxes_P_.size());
  for (size_t v = 0; v < V.size(); ++v) {
    auto& p = parents_[ElementSlot(ElementKind::kVertex, v)];
    p.push_back({ElementKind::kVertex, static_cast<int>(v)});
    for (int e : V[v].edges) p.push_back({ElementKind::kEdge, e});
    for (int f : V[v].faces) p.push_back({ElementKind::kFace, f});
  }
  for (size_t e = 0; e < E.size(); ++e) {
    auto& p = parents_[ElementSlot(ElementKind::kEdge, e)];
    p.push_back({ElementKind::kEdge, static_cast<int>(e)});
    p.push_back({ElementKind::kFace, E[e].face_left});
    if (E[e].face_right != E[e].face_left) p.push_back({ElementKind::kFace, E[e].face_right});
  }
  for (size_t f = 0; f < F.size(); ++f) {
    parents_[ElementSlot(ElementKind::kFace, f)].push_back(
        {ElementKind::kFace, static_cast<int>(f)});
  }
}

bool ContactGeometry::InClosure(ElementRef inner, ElementRef outer) const {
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

const std::vector<ElementRef>& ContactGeometry::Parents(ElementRef e) const {
  return parents_[ElementSlot(e.kind, e.index)];
}

double DefaultTolerance(const ContactGeometry& a, const ContactGeometry& b) {
  return 1e-4 * std::min(a.poly().size(), b.poly().size());
}

}  // namespace cfverify::contact
