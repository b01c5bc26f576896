#include "cfverify/graph/neighbour_rules.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include <Eigen/SVD>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"
#include "cfverify/contact/neighbours.h"

namespace cfverify::graph {

using contact::ContactFormation;
using contact::ContactGeometry;
using contact::ElementaryContact;
using contact::ElementKind;
using contact::ElementRef;
using contact::PcType;
using contact::PrincipalContact;
using Vector6d = Eigen::Matrix<double, 6, 1>;

std::vector<ElementRef> ClosureOf(const ContactGeometry& g, ElementRef e) {
  std::vector<ElementRef> out{e};
  const auto& poly = g.poly();
  if (e.kind == ElementKind::kEdge) {
    const auto& edge = poly.edges()[e.index];
    out.push_back({ElementKind::kVertex, edge.v0});
    out.push_back({ElementKind::kVertex, edge.v1});
  } else if (e.kind == ElementKind::kFace) {
    for (const auto& loop : poly.faces()[e.index].loops) {
      for (int v : loop.vertices) out.push_back({ElementKind::kVertex, v});
      for (int k : loop.edges) out.push_back({ElementKind::kEdge, k});
    }
  }
  std::sort(out.begin(), out.end(),
            [](const ElementRef& x, const ElementRef& y) { return x.Key() < y.Key(); });
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

PcType PcTypeAt(const ContactGeometry& a, const ContactGeometry& b, ElementRef ea, ElementRef eb,
                const Pose& X_BA, double tolerance) {
  bool parallel = false;
  if (ea.kind == ElementKind::kEdge && eb.kind == ElementKind::kEdge) {
    const auto& edge_a = a.poly().edges()[ea.index];
    const auto& edge_b = b.poly().edges()[eb.index];
    parallel = contact::EdgesParallel(X_BA.linear() * edge_a.direction_P, edge_b.direction_P,
                                      edge_a.length, edge_b.length, tolerance);
  }
  return contact::PcTypeOf(ea.kind, eb.kind, parallel);
}

std::vector<PrincipalContact> BoundaryPcs(const ContactGeometry& a, const ContactGeometry& b,
                                          const PrincipalContact& pc, const Pose& X_BA,
                                          double tolerance) {
  std::vector<PrincipalContact> out;
  for (const ElementRef& ea : ClosureOf(a, pc.a)) {
    for (const ElementRef& eb : ClosureOf(b, pc.b)) {
      if (ea == pc.a && eb == pc.b) continue;
      if (ea.kind == ElementKind::kVertex && eb.kind == ElementKind::kVertex) continue;
      out.push_back({PcTypeAt(a, b, ea, eb, X_BA, tolerance), ea, eb});
    }
  }
  return out;
}

namespace {

int EcsInClosure(const ContactGeometry& a, const ContactGeometry& b,
                 const std::vector<ElementaryContact>& ecs, const PrincipalContact& pc) {
  int n = 0;
  for (const ElementaryContact& ec : ecs) n += PairInClosure(a, b, ec.a, ec.b, pc) ? 1 : 0;
  return n;
}

}  // namespace

std::optional<Vector6d> RelaxingTwist(const std::vector<ElementaryContact>& ecs,
                                      const std::vector<bool>& kept, const Eigen::Vector3d& p_BC,
                                      double length) {
  // Unit wrench rows w = [n; ((p - c) x n) / length]: the normal velocity of EC k under the
  // scaled twist t' = [v_C; length w] is w_k . t'.
  std::vector<Vector6d> kept_rows, broken_rows;
  for (size_t k = 0; k < ecs.size(); ++k) {
    const Eigen::Vector3d n = ecs[k].nhat_BA_W;
    Vector6d w;
    w.head<3>() = n;
    w.tail<3>() = (ecs[k].point_W() - p_BC).cross(n) / length;
    (kept[k] ? kept_rows : broken_rows).push_back(w);
  }
  if (broken_rows.empty()) return std::nullopt;
  // N: an orthonormal basis of the twists that keep every kept EC (first order).
  Eigen::MatrixXd N;
  if (kept_rows.empty()) {
    N = Eigen::MatrixXd::Identity(6, 6);
  } else {
    Eigen::MatrixXd K(static_cast<Eigen::Index>(kept_rows.size()), 6);
    for (size_t i = 0; i < kept_rows.size(); ++i)
      K.row(static_cast<Eigen::Index>(i)) = kept_rows[i];
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(K, Eigen::ComputeFullV);
    const auto& s = svd.singularValues();
    int rank = 0;
    for (Eigen::Index i = 0; i < s.size(); ++i) rank += s[i] > 1e-9 * std::max(1.0, s[0]) ? 1 : 0;
    if (rank == 6) return std::nullopt;
    N = svd.matrixV().rightCols(6 - rank);
  }
  // The broken ECs' rows in that subspace, normalised (Gordan's condition does not depend on
  // their lengths). One that vanishes there cannot be broken to first order.
  std::vector<Eigen::VectorXd> u;
  for (const Vector6d& w : broken_rows) {
    Eigen::VectorXd uk = N.transpose() * w;
    const double norm = uk.norm();
    if (norm < 1e-9) return std::nullopt;
    u.push_back(uk / norm);
  }
  // Gilbert's iteration for the point x of the hull of u nearest the origin. Any x with
  // u_k . x > 0 for every k is a twist that breaks them all.
  Eigen::VectorXd x = u[0];
  for (int iter = 0; iter < 2000; ++iter) {
    const double xn = x.norm();
    if (xn < 1e-10) return std::nullopt;  // the origin is in the hull
    size_t j = 0;
    double lowest = u[0].dot(x);
    for (size_t k = 1; k < u.size(); ++k) {
      const double d = u[k].dot(x);
      if (d < lowest) lowest = d, j = k;
    }
    if (lowest > 1e-6 * xn) {
      const Eigen::VectorXd t = N * x;
      Vector6d twist;
      twist.head<3>() = t.head(3);
      twist.tail<3>() = t.tail(3) / length;
      return twist;
    }
    const Eigen::VectorXd d = u[j] - x;
    const double dd = d.squaredNorm();
    if (dd < 1e-30) return std::nullopt;
    const double gamma = std::clamp(-x.dot(d) / dd, 0.0, 1.0);
    if (gamma <= 0.0) return std::nullopt;  // x is the nearest point, and it breaks nothing
    x += gamma * d;
  }
  return std::nullopt;
}

bool CfLess(const ContactFormation& x, const ContactFormation& y) {
  if (x.pcs.size() != y.pcs.size()) return x.pcs.size() < y.pcs.size();
  for (size_t i = 0; i < x.pcs.size(); ++i) {
    const auto kx = std::make_tuple(x.pcs[i].Key(), static_cast<int>(x.pcs[i].type));
    const auto ky = std::make_tuple(y.pcs[i].Key(), static_cast<int>(y.pcs[i].type));
    if (kx != ky) return kx < ky;
  }
  return false;
}

std::vector<NeighbourHypothesis> HypothesizeNeighbours(
    const ContactGeometry& a, const ContactGeometry& b, const contact::ContactResult& at,
    const Pose& X_BA, const Eigen::Vector3d& p_AC, double length, HypothesisStats* stats,
    std::int64_t max_combinations) {
  const ContactFormation& from = at.cf;
  if (from.empty()) {
    throw Error(ErrorCode::kInvalidArgument,
                "HypothesizeNeighbours: expected a CF with contact, got {}");
  }
  HypothesisStats local;
  HypothesisStats& st = stats ? *stats : local;
  // Per PC of CF_i: keep it, drop it (nullopt), or replace it by a boundary PC that has at
  // least its minimum number of the configuration's ECs in its closure.
  std::vector<std::vector<std::optional<PrincipalContact>>> choices;
  std::int64_t combinations = 1;
  for (const PrincipalContact& pc : from.pcs) {
    std::vector<std::optional<PrincipalContact>> c{pc, std::nullopt};
    for (const PrincipalContact& q : BoundaryPcs(a, b, pc, X_BA, at.tolerance)) {
      if (EcsInClosure(a, b, at.ecs, q) >= contact::PcConstraints(q.type)) c.push_back(q);
    }
    combinations *= static_cast<std::int64_t>(c.size());
    if (combinations > max_combinations) {
      throw Error(ErrorCode::kInvalidArgument,
                  StrCat("HypothesizeNeighbours: ", from.ToString(), " has more than ",
                         max_combinations, " combinations of PC choices"));
    }
    choices.push_back(std::move(c));
  }
  // Every combination but "keep all".
  std::vector<ContactFormation> candidates;
  std::vector<size_t> pick(choices.size(), 0);
  for (;;) {
    size_t i = 0;
    while (i < pick.size() && ++pick[i] == choices[i].size()) pick[i++] = 0;
    if (i == pick.size()) break;  // wrapped around to "keep all"
    ++st.combinations;
    ContactFormation cf;
    for (size_t k = 0; k < pick.size(); ++k) {
      if (choices[k][pick[k]]) cf.pcs.push_back(*choices[k][pick[k]]);
    }
    cf.Canonicalize();
    // A CF never holds a PC in the closure of another (the detector's dominance rule).
    bool dominated = false;
    for (size_t p = 0; p < cf.pcs.size() && !dominated; ++p) {
      for (size_t q = 0; q < cf.pcs.size() && !dominated; ++q) {
        dominated = p != q && PairInClosure(a, b, cf.pcs[q].a, cf.pcs[q].b, cf.pcs[p]);
      }
    }
    if (!dominated) candidates.push_back(std::move(cf));
  }
  std::sort(candidates.begin(), candidates.end(), CfLess);
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());

  std::vector<NeighbourHypothesis> out;
  const Eigen::Vector3d p_BC = X_BA * p_AC;
  for (ContactFormation& to : candidates) {
    if (!contact::IsLessConstrainedNeighbour(a, b, from, to)) {
      throw Error(
          ErrorCode::kInternal,
          StrCat("HypothesizeNeighbours: ", to.ToString(), " is not a neighbour of ",
                 from.ToString(), ": ", contact::WhyNotLessConstrainedNeighbour(a, b, from, to)));
    }
    NeighbourHypothesis h;
    h.kept.resize(at.ecs.size());
    for (size_t k = 0; k < at.ecs.size(); ++k)
      h.kept[k] = PairInClosure(a, b, at.ecs[k].a, at.ecs[k].b, to);
    bool enough = true;
    for (const PrincipalContact& q : to.pcs) {
      int n = 0;
      for (size_t k = 0; k < at.ecs.size(); ++k) {
        n += h.kept[k] && PairInClosure(a, b, at.ecs[k].a, at.ecs[k].b, q) ? 1 : 0;
      }
      enough = enough && n >= contact::PcConstraints(q.type);
    }
    if (!enough) {
      ++st.pruned_ec_count;
      continue;
    }
    const std::optional<Vector6d> twist = RelaxingTwist(at.ecs, h.kept, p_BC, length);
    if (!twist) {
      ++st.pruned_motion;
      continue;
    }
    h.twist = *twist;
    h.to = std::move(to);
    out.push_back(std::move(h));
  }
  return out;
}

}  // namespace cfverify::graph
