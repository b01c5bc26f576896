// Contact detection between two polyhedra at given poses (docs/contacts.md).
//
// The query runs in B's frame:
//   1. broad phase: A's element tree, in A's frame with its boxes moved to B's frame as it
//      goes (grown by the tolerance), against the tree of B's element boxes, gives candidate
//      element pairs; only the elements of A it reaches are transformed. With reuse, the
//      pairs of an earlier query at a larger growth stand in for the trees while A stays
//      within the skin of where that query saw it;
//   2. touching: each candidate pair is tested by a rule for its pair of element kinds (a
//      table of functions, one per kind pair); a contact is credited to the lowest-dimensional
//      elements that explain it (a vertex near a convex edge of a face touches the edge, not
//      the face);
//   3. principal contacts: touching pairs not dominated by another touching pair whose
//      elements' closures hold theirs (a face-face contact hides its edges and vertices);
//   4. elementary contacts: the corners of each PC's contact region;
//   5. penetration: A's vertices inside B (those near B, and those a flood along A's
//      surface reaches from them), B's inside A, and edges piercing faces;
//   6. distance and closest elements when apart (a nearest-pair search of the two trees).
#include <algorithm>
#include <cmath>

#include "cfverify/common/error.h"
#include "cfverify/contact/detector_internal.h"

namespace cfverify::contact {
namespace internal {

void ContactDetector::Run(bool compute_distance) {
  r_.tolerance = tol_;
  r_.penetrating = false;
  r_.depth = 0.0;
  r_.distance = kInf;
  r_.closest_a = r_.closest_b = ElementRef{};
  r_.cf.pcs.clear();
  r_.ecs.clear();
  StartQuery();
  if (skin_ > 0.0) {
    ReusedBroadPhase();
  } else {
    FreshBroadPhase();
  }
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

void ContactDetector::StartQuery() {
  // Stamps older than the epoch are stale, so nothing needs clearing; when the counter wraps
  // (once in 2^32 queries), every stamp is reset.
  if (++ws_.epoch == 0) {
    for (auto* v : {&ws_.p_A_B_stamp, &ws_.nhat_A_B_stamp, &ws_.boxes_A_B_stamp}) {
      std::fill(v->begin(), v->end(), 0u);
    }
    for (auto& m : ws_.marks) {
      for (auto* v : {&m.edge_near, &m.face_near, &m.vertex_decided, &m.vertex_touching,
                      &m.vertex_near, &m.face_flooded, &m.component_near}) {
        std::fill(v->begin(), v->end(), 0u);
      }
    }
    ws_.epoch = 1;
  }
  const auto& poly = A_.poly();
  const size_t nv = poly.vertices().size(), nf = poly.faces().size();
  ws_.p_A_B.resize(nv);
  ws_.p_A_B_stamp.resize(nv, 0u);
  ws_.nhat_A_B.resize(nf);
  ws_.offset_A_B.resize(nf);
  ws_.nhat_A_B_stamp.resize(nf, 0u);
  ws_.boxes_A_B.resize(A_.num_elements());
  ws_.boxes_A_B_stamp.resize(A_.num_elements(), 0u);
  for (int part = 0; part < 2; ++part) {
    const auto& p = (part == 0 ? A_ : B_).poly();
    auto& m = ws_.marks[part];
    for (auto* v : {&m.vertex_decided, &m.vertex_touching, &m.vertex_near}) {
      v->resize(p.vertices().size(), 0u);
    }
    m.edge_near.resize(p.edges().size(), 0u);
    m.face_near.resize(p.faces().size(), 0u);
    m.face_flooded.resize(p.faces().size(), 0u);
    m.component_near.resize((part == 0 ? A_ : B_).component_vertices().size(), 0u);
  }
}

void ContactDetector::TransformFaceA(int f) const {
  const auto& F = A_.poly().faces()[f];
  ws_.nhat_A_B[f] = X_BA_.linear() * F.normal_P;
  ws_.offset_A_B[f] = F.offset + ws_.nhat_A_B[f].dot(X_BA_.translation());
  ws_.nhat_A_B_stamp[f] = ws_.epoch;
}

void ContactDetector::BoxA(int slot) const {
  // A's element box in B's frame, grown by grow_ (a face's outer loop bounds it).
  const Vector3d grow = Vector3d::Constant(grow_);
  const ElementRef e = A_.SlotElement(slot);
  Eigen::AlignedBox3d box;
  switch (e.kind) {
    case ElementKind::kVertex:
      box = Eigen::AlignedBox3d(pA(e.index), pA(e.index));
      break;
    case ElementKind::kEdge:
      box = Eigen::AlignedBox3d(pA_of_edge(e.index, 0), pA_of_edge(e.index, 0));
      box.extend(pA_of_edge(e.index, 1));
      break;
    case ElementKind::kFace:
      for (int v : A_.poly().faces()[e.index].loops[0].vertices) box.extend(pA(v));
      break;
  }
  box.min() -= grow;
  box.max() += grow;
  ws_.boxes_A_B[slot] = box;
  ws_.boxes_A_B_stamp[slot] = ws_.epoch;
}

Eigen::AlignedBox3d ContactDetector::MovedBoxA(const Eigen::AlignedBox3d& box_A,
                                               double grow) const {
  const Vector3d c = X_BA_ * (0.5 * (box_A.min() + box_A.max()));
  const Vector3d h = abs_R_BA_ * (0.5 * (box_A.max() - box_A.min()));
  // The margin covers the rounding of the moved centre and of the exact boxes built from
  // moved vertices.
  const Vector3d g = h.array() + grow + 1e-12 * (c.cwiseAbs() + h).array();
  return {c - g, c + g};
}

void ContactDetector::TransformA() {
  const auto& V = A_.poly().vertices();
  for (size_t v = 0; v < V.size(); ++v) ws_.p_A_B[v] = X_BA_ * V[v].p_P;
  std::fill(ws_.p_A_B_stamp.begin(), ws_.p_A_B_stamp.end(), ws_.epoch);
  for (size_t f = 0; f < A_.poly().faces().size(); ++f) TransformFaceA(static_cast<int>(f));
}

void ContactDetector::BoxesA(bool refit) {
  // Every element box of A in B's frame, from A's vertices all moved (TransformA), built as
  // BoxA builds one; and A's tree refitted from them.
  const auto& poly = A_.poly();
  const Vector3d grow = Vector3d::Constant(grow_);
  const auto& p = ws_.p_A_B;
  auto* box = ws_.boxes_A_B.data();
  for (const Vector3d& v : p) *box++ = Eigen::AlignedBox3d(v - grow, v + grow);
  for (const auto& e : poly.edges()) {
    *box++ =
        Eigen::AlignedBox3d(p[e.v0].cwiseMin(p[e.v1]) - grow, p[e.v0].cwiseMax(p[e.v1]) + grow);
  }
  for (const auto& f : poly.faces()) {
    Eigen::AlignedBox3d b;
    for (int v : f.loops[0].vertices) b.extend(p[v]);
    *box++ = Eigen::AlignedBox3d(b.min() - grow, b.max() + grow);
  }
  std::fill(ws_.boxes_A_B_stamp.begin(), ws_.boxes_A_B_stamp.end(), ws_.epoch);
  if (!refit) return;
  A_.element_tree().Refit([&](int item) { return ws_.boxes_A_B[A_.TreeItemSlot(item)]; },
                          ws_.tree_A_B);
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

}  // namespace internal

void DetectContacts(const ContactGeometry& a, const ContactGeometry& b, const Pose& X_WA,
                    const Pose& X_WB, const ContactOptions& options, ContactWorkspace& workspace,
                    ContactResult& result) {
  const double tol = options.tolerance > 0.0 ? options.tolerance : DefaultTolerance(a, b);
  if (!std::isfinite(tol)) {
    throw Error(ErrorCode::kInvalidArgument, "contact tolerance must be finite");
  }
  if (!(options.reuse_skin >= 0.0) || !std::isfinite(options.reuse_skin)) {
    throw Error(ErrorCode::kInvalidArgument, "contact reuse_skin must be finite and >= 0");
  }
  internal::ContactDetector(a, b, X_WA, X_WB, tol, workspace, result, internal::QueryPath::kAuto,
                            options.reuse_skin)
      .Run(options.compute_distance);
}

namespace internal {
void DetectContactsBy(QueryPath path, const ContactGeometry& a, const ContactGeometry& b,
                      const Pose& X_WA, const Pose& X_WB, const ContactOptions& options,
                      ContactWorkspace& workspace, ContactResult& result) {
  const double tol = options.tolerance > 0.0 ? options.tolerance : DefaultTolerance(a, b);
  ContactDetector(a, b, X_WA, X_WB, tol, workspace, result, path, options.reuse_skin)
      .Run(options.compute_distance);
}
}  // namespace internal

ContactResult DetectContacts(const ContactGeometry& a, const ContactGeometry& b, const Pose& X_WA,
                             const Pose& X_WB, const ContactOptions& options) {
  ContactWorkspace workspace;
  ContactResult result;
  DetectContacts(a, b, X_WA, X_WB, options, workspace, result);
  return result;
}

}  // namespace cfverify::contact
