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
  internal::ContactDetector(a, b, X_WA, X_WB, tol, workspace, result).Run(options.compute_distance);
}

ContactResult DetectContacts(const ContactGeometry& a, const ContactGeometry& b, const Pose& X_WA,
                             const Pose& X_WB, const ContactOptions& options) {
  ContactWorkspace workspace;
  ContactResult result;
  DetectContacts(a, b, X_WA, X_WB, options, workspace, result);
  return result;
}

}  // namespace cfverify::contact
