#include "cfverify/contact/closing.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "cfverify/common/error.h"

namespace cfverify::contact {

namespace {

using Eigen::Vector3d;

// The largest |gap| of the ECs of a query.
double MaxGap(const ContactResult& r) {
  double gap = 0.0;
  for (const ElementaryContact& ec : r.ecs) {
    const Vector3d d = ec.p_A_W - ec.p_B_W;
    gap = std::max(gap, ec.degenerate ? d.norm() : std::abs(ec.nhat_BA_W.dot(d)));
  }
  return gap;
}

// The least-norm move of A (in W) that closes the ECs of `r` to first order.
Pose ClosingMove(const ContactResult& r) {
  Vector3d c = Vector3d::Zero();
  for (const ElementaryContact& ec : r.ecs) c += ec.p_A_W;
  c /= static_cast<double>(r.ecs.size());
  // The rotation is scaled by the ECs' spread, so that its columns are lengths like the
  // translation's; one EC has no spread and uses its tolerance-sized floor.
  double spread = 0.0;
  for (const ElementaryContact& ec : r.ecs) spread = std::max(spread, (ec.p_A_W - c).norm());
  spread = std::max(spread, 10.0 * r.tolerance);
  // Rows: the change of a gap for the twist x = (v, spread * w) of A about c.
  Eigen::Index rows = 0;
  for (const ElementaryContact& ec : r.ecs) rows += ec.degenerate ? 3 : 1;
  Eigen::MatrixXd J(rows, 6);
  Eigen::VectorXd g(rows);
  Eigen::Index i = 0;
  auto add = [&](const Vector3d& u, const Vector3d& r_c, double gap) {
    J.row(i) << u.transpose(), r_c.cross(u).transpose() / spread;
    g[i++] = -gap;
  };
  for (const ElementaryContact& ec : r.ecs) {
    const Vector3d r_c = ec.p_A_W - c, d = ec.p_A_W - ec.p_B_W;
    if (ec.degenerate) {
      for (int k = 0; k < 3; ++k) add(Vector3d::Unit(k), r_c, d[k]);
    } else {
      add(ec.nhat_BA_W, r_c, ec.nhat_BA_W.dot(d));
    }
  }
  const Eigen::Matrix<double, 6, 1> x = J.completeOrthogonalDecomposition().solve(g);
  const Vector3d v = x.head<3>(), w = x.tail<3>() / spread;
  Pose D = Pose::Identity();
  const double angle = w.norm();
  if (angle > 0.0) D.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  D.translation() = c + v - D.linear() * c;
  return D;
}

}  // namespace

ClosedContacts CloseContacts(const ContactGeometry& a, const ContactGeometry& b, const Pose& X_WA,
                             const Pose& X_WB, const ContactResult& at,
                             const ContactOptions& options, double closed_gap, int max_moves) {
  if (at.penetrating || at.ecs.empty()) {
    throw Error(ErrorCode::kInvalidArgument,
                "CloseContacts: expected a query in contact without penetration");
  }
  ClosedContacts out;
  out.X_WA = X_WA;
  out.result = at;
  out.max_gap = MaxGap(at);
  ContactWorkspace ws;
  while (out.moves < max_moves && out.max_gap > closed_gap) {
    out.X_WA = ClosingMove(out.result) * out.X_WA;
    DetectContacts(a, b, out.X_WA, X_WB, options, ws, out.result);
    ++out.moves;
    if (out.result.penetrating || !(out.result.cf == at.cf) || out.result.ecs.empty()) {
      out.same_cf = false;
      out.max_gap = std::numeric_limits<double>::infinity();
      break;
    }
    out.max_gap = MaxGap(out.result);
  }
  return out;
}

}  // namespace cfverify::contact
