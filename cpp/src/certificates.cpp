#include "certificates.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace fgrasp::detail {

double wrench_scale(const Wrenches& w) {
  double s = 0.0;
  for (Index i = 0; i < w.rows(); ++i) s = std::max(s, w.row(i).squaredNorm());
  return std::max(1.0, std::sqrt(s));
}

double extend_simplex(const Wrenches& w, int* s, int size) {
  Eigen::Matrix<double, 6, 6> basis;
  const Vec6 origin = w.row(s[0]).transpose();
  int k = 0;  // basis vectors so far
  auto residual = [&](Index i) {
    Vec6 r = w.row(i).transpose() - origin;
    for (int pass = 0; pass < 2; ++pass)  // twice: Gram-Schmidt loses orthogonality otherwise
      for (int b = 0; b < k; ++b) r -= basis.col(b).dot(r) * basis.col(b);
    return r;
  };
  double last = HUGE_VAL;
  for (int t = 1; t < 7; ++t) {
    Vec6 r;
    if (t < size) {
      r = residual(s[t]);
    } else {
      double best = -1.0;
      int pick = -1;
      for (Index i = 0; i < w.rows(); ++i) {
        if (std::find(s, s + t, static_cast<int>(i)) != s + t) continue;
        const double d = residual(i).squaredNorm();
        if (d > best) {
          best = d;
          pick = static_cast<int>(i);
        }
      }
      if (pick < 0) return 0.0;
      s[t] = pick;
      r = residual(pick);
    }
    const double d = r.norm();
    if (!(d > 0.0)) return 0.0;
    last = std::min(last, d);
    basis.col(k++) = r / d;
  }
  return last;
}

bool certify_hull(const Polytope6& poly, const Wrenches& points, double check, int& nearest) {
  const Index n = points.rows();
  const auto& all = poly.facets();
  // The points are stored by coordinate so that the distances of one facet to all points are one
  // contiguous, vectorisable loop; the summation order is that of Polytope6::distance, so the
  // values are bit-identical to it.
  thread_local std::vector<double> xt, dist;
  xt.resize(6 * static_cast<size_t>(n));
  dist.resize(static_cast<size_t>(n));
  for (Index i = 0; i < n; ++i)
    for (int c = 0; c < 6; ++c) xt[c * n + i] = points(i, c);
  const double* x0 = xt.data();
  const double *x1 = x0 + n, *x2 = x1 + n, *x3 = x2 + n, *x4 = x3 + n, *x5 = x4 + n;
  double* d = dist.data();
  nearest = -1;
  for (int f = 0; f < static_cast<int>(all.size()); ++f) {
    const auto& F = all[f];
    if (!F.alive) continue;
    const double n0 = F.normal[0], n1 = F.normal[1], n2 = F.normal[2], n3 = F.normal[3],
                 n4 = F.normal[4], n5 = F.normal[5], off = -F.offset;
    double above = 0.0;  // counts the points not beneath (NaN included), branch-free
    for (Index i = 0; i < n; ++i) {
      const double di =
          off + n0 * x0[i] + n1 * x1[i] + n2 * x2[i] + n3 * x3[i] + n4 * x4[i] + n5 * x5[i];
      d[i] = di;
      above += di <= check ? 0.0 : 1.0;
    }
    int bad = above != 0.0;
    for (int k = 0; k < 6; ++k) bad |= !(d[F.v[k]] >= -check);
    if (bad) return false;
    for (int k = 0; k < 6; ++k) {
      const auto& g = all[F.nb[k]];
      int back = 0;
      for (int j = 0; j < 6; ++j) back += g.nb[j] == f;
      if (back != 1 || !g.alive) return false;
    }
    if (nearest < 0 || F.offset < all[nearest].offset) nearest = f;
  }
  return nearest >= 0;
}

bool canonical_plane(const Polytope6& poly, const std::array<int, 6>& v, const int* label,
                     double check, double thin, Polytope6::Facet& out) {
  const auto key = [&](int i) { return label ? label[i] : i; };
  const auto by_label = [&](int a, int b) { return key(a) < key(b); };
  std::array<int, 6> sorted = v;
  std::sort(sorted.begin(), sorted.end(), by_label);
  Polytope6::Facet first;
  if (!poly.plane_through(sorted, first)) return false;
  thread_local std::vector<int> on;
  on.clear();
  for (int p = 0; p < static_cast<int>(poly.count()); ++p)
    if (std::abs(poly.distance(first, p)) <= check) on.push_back(p);
  if (on.size() <= 6) {
    out = first;
    return true;
  }
  std::sort(on.begin(), on.end(), by_label);
  std::array<int, 6> pick;
  Eigen::Matrix<double, 6, 5> basis;
  const Eigen::Map<const Vec6> origin(poly.point(on[0]));
  pick[0] = on[0];
  int k = 0;
  for (size_t i = 1; i < on.size() && k < 5; ++i) {
    Vec6 r = Eigen::Map<const Vec6>(poly.point(on[i])) - origin;
    for (int pass = 0; pass < 2; ++pass)
      for (int b = 0; b < k; ++b) r -= basis.col(b).dot(r) * basis.col(b);
    const double d = r.norm();
    if (!(d > thin)) continue;
    basis.col(k) = r / d;
    pick[++k] = on[i];
  }
  if (k < 5) {  // no thick six among them in label order: the vertices' own plane
    out = first;
    return true;
  }
  // Points within `check` of a hyperplane need not lie on one facet: beside a nearly collapsed
  // cone, two facets sharing a ridge can be that close at their points and still differ at the
  // origin by far more (their offsets by ~check times the ratio of the origin's distance to the
  // cone's width). Then the six picked may span the neighbour's hyperplane: the facet is left to
  // the caller's fallback rather than given another facet's offset.
  return poly.plane_through(pick, out) && std::abs(out.offset - first.offset) <= check;
}

}  // namespace fgrasp::detail
