#include "cfverify/geometry/primitives.h"

#include <algorithm>
#include <cmath>

namespace cfverify::geometry {

Eigen::Vector3d ClosestPointOnSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                      const Eigen::Vector3d& b, double* t) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  double s = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  if (t) *t = s;
  return a + s * ab;
}

double SegmentSegmentClosest(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                             const Eigen::Vector3d& q0, const Eigen::Vector3d& q1, double* s_out,
                             double* t_out, Eigen::Vector3d* c_p, Eigen::Vector3d* c_q) {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kTiny = 1e-300;
  double s = 0.0, t = 0.0;
  if (a <= kTiny && e <= kTiny) {
    s = t = 0.0;
  } else if (a <= kTiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kTiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      // Non-parallel: closest point of the infinite lines, clamped to the first segment.
      // Parallel: any s works; take 0 and let the clamping below fix t.
      s = denom > 1e-14 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  const Eigen::Vector3d cp = p0 + s * d1, cq = q0 + t * d2;
  if (s_out) *s_out = s;
  if (t_out) *t_out = t;
  if (c_p) *c_p = cp;
  if (c_q) *c_q = cq;
  return (cp - cq).norm();
}

double PointSegmentDistance2d(const Eigen::Vector2d& q, const Eigen::Vector2d& a,
                              const Eigen::Vector2d& b) {
  return std::sqrt(PointSegmentSquaredDistance2d(q, a, b));
}

namespace {
double Cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}
}  // namespace

bool SegmentCrossing2d(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                       const Eigen::Vector2d& q0, const Eigen::Vector2d& q1, double* s, double* t) {
  const Eigen::Vector2d r = p1 - p0, d = q1 - q0;
  const double denom = Cross2(r, d);
  if (std::abs(denom) <= 1e-14 * r.norm() * d.norm()) return false;
  const Eigen::Vector2d w = q0 - p0;
  const double ss = Cross2(w, d) / denom, tt = Cross2(w, r) / denom;
  if (ss < 0.0 || ss > 1.0 || tt < 0.0 || tt > 1.0) return false;
  if (s) *s = ss;
  if (t) *t = tt;
  return true;
}

bool SegmentCapsuleInterval2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                              const Eigen::Vector2d& c, const Eigen::Vector2d& d, double r,
                              double* t0, double* t1) {
  // The capsule is the union of a rectangle and two discs, all convex, and so is its
  // intersection with the line; the hull of the pieces' intervals is the answer.
  const Eigen::Vector2d v = b - a;
  double lo = 2.0, hi = -1.0;
  auto disc = [&](const Eigen::Vector2d& centre) {
    const Eigen::Vector2d w = a - centre;
    const double A = v.squaredNorm(), B = 2.0 * v.dot(w), C = w.squaredNorm() - r * r;
    if (A <= 0.0) {
      if (C <= 0.0) lo = std::min(lo, 0.0), hi = std::max(hi, 1.0);
      return;
    }
    const double disc2 = B * B - 4.0 * A * C;
    if (disc2 < 0.0) return;
    const double sq = std::sqrt(disc2);
    lo = std::min(lo, (-B - sq) / (2.0 * A));
    hi = std::max(hi, (-B + sq) / (2.0 * A));
  };
  disc(c);
  disc(d);
  // Rectangle: |(p - c) . e| <= len/2-ish along the axis and |(p - c) x e| <= r across it.
  const Eigen::Vector2d axis = d - c;
  const double len = axis.norm();
  if (len > 0.0) {
    const Eigen::Vector2d e = axis / len;
    const Eigen::Vector2d nrm(-e.y(), e.x());
    double rlo = -1e300, rhi = 1e300;
    auto slab = [&](double p0, double dp, double lo_bound, double hi_bound) {
      if (std::abs(dp) < 1e-300) {
        if (p0 < lo_bound || p0 > hi_bound) rlo = 1e300, rhi = -1e300;
        return;
      }
      double ta = (lo_bound - p0) / dp, tb = (hi_bound - p0) / dp;
      if (ta > tb) std::swap(ta, tb);
      rlo = std::max(rlo, ta);
      rhi = std::min(rhi, tb);
    };
    slab((a - c).dot(e), v.dot(e), 0.0, len);
    slab((a - c).dot(nrm), v.dot(nrm), -r, r);
    if (rlo <= rhi) lo = std::min(lo, rlo), hi = std::max(hi, rhi);
  }
  lo = std::max(lo, 0.0);
  hi = std::min(hi, 1.0);
  if (lo > hi) return false;
  *t0 = lo;
  *t1 = hi;
  return true;
}

void ClipConvexPolygon2d(const std::vector<Eigen::Vector2d>& subject,
                         const std::vector<Eigen::Vector2d>& clip,
                         std::vector<Eigen::Vector2d>& out, std::vector<Eigen::Vector2d>& input) {
  out.assign(subject.begin(), subject.end());
  const size_t n = clip.size();
  for (size_t i = 0; i < n && !out.empty(); ++i) {
    const Eigen::Vector2d& c0 = clip[i];
    const Eigen::Vector2d& c1 = clip[i + 1 < n ? i + 1 : 0];
    const Eigen::Vector2d edge = c1 - c0;
    auto side = [&](const Eigen::Vector2d& p) { return Cross2(edge, p - c0); };  // >= 0 inside
    // An edge with the whole polygon on its inner side leaves it as it is.
    if (std::all_of(out.begin(), out.end(), [&](const auto& p) { return side(p) >= 0.0; })) {
      continue;
    }
    input.swap(out);
    out.clear();
    // Each vertex p with the next, q (the first after the last); q's side is the next p's.
    const size_t m = input.size();
    const double s_first = side(input[0]);
    double sp = s_first;
    for (size_t j = 0; j < m; ++j) {
      const Eigen::Vector2d& p = input[j];
      const bool last = j + 1 == m;
      const Eigen::Vector2d& q = input[last ? 0 : j + 1];
      const double sq = last ? s_first : side(q);
      if (sp >= 0.0) out.push_back(p);
      if ((sp >= 0.0) != (sq >= 0.0)) out.push_back(p + (sp / (sp - sq)) * (q - p));
      sp = sq;
    }
  }
}

double PolygonArea2d(const std::vector<Eigen::Vector2d>& polygon) {
  if (polygon.empty()) return 0.0;
  double twice = 0.0;
  for (size_t i = 0; i + 1 < polygon.size(); ++i) twice += Cross2(polygon[i], polygon[i + 1]);
  twice += Cross2(polygon.back(), polygon.front());
  return 0.5 * twice;
}

double MeasureMinus(const std::vector<std::pair<double, double>>& intervals,
                    std::vector<std::pair<double, double>>& removed) {
  std::sort(removed.begin(), removed.end());
  // Merge the removed intervals.
  size_t m = 0;
  for (size_t i = 0; i < removed.size(); ++i) {
    if (m > 0 && removed[i].first <= removed[m - 1].second) {
      removed[m - 1].second = std::max(removed[m - 1].second, removed[i].second);
    } else {
      removed[m++] = removed[i];
    }
  }
  removed.resize(m);
  double total = 0.0;
  for (const auto& [a, b] : intervals) {
    double length = b - a;
    for (const auto& [c, d] : removed) {
      length -= std::max(0.0, std::min(b, d) - std::max(a, c));
    }
    total += std::max(0.0, length);
  }
  return total;
}

}  // namespace cfverify::geometry
