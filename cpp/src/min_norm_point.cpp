// Wolfe's minimum-norm-point algorithm on the rows of a wrench set.
#include "min_norm_point.hpp"

#include <algorithm>
#include <cmath>

#include "certificates.hpp"

namespace fgrasp::detail {

namespace {
// Weights alpha (summing to 1) of the point of least norm in the affine hull of the rows s[0..k).
// Least squares min |base + E beta| over the edges E = w[s[t]] - base by Gram-Schmidt with
// column pivoting (each step takes the edge furthest from the span so far, orthogonalised twice):
// false if an edge's residual is within 1e-12 of the first pivot, the rank test of a
// column-pivoted QR with that threshold. Fixed sizes, no allocation: it runs in every step of
// Wolfe's algorithm.
bool affine_minimum(const Wrenches& w, const int* s, int k, double* alpha) {
  if (k == 1) {
    alpha[0] = 1.0;
    return true;
  }
  const int m = k - 1;
  const Vec6 base = w.row(s[0]).transpose();
  Vec6 e[6], q[6];
  int order[6];
  double r[6][6];
  for (int t = 0; t < m; ++t) {
    e[t] = w.row(s[t + 1]).transpose() - base;
    order[t] = t;
  }
  double first = 0.0;
  for (int c = 0; c < m; ++c) {
    // The remaining edge with the largest residual against q[0..c).
    int pick = c;
    double best = -1.0;
    Vec6 residual = Vec6::Zero();
    for (int j = c; j < m; ++j) {
      Vec6 v = e[order[j]];
      for (int pass = 0; pass < 2; ++pass)
        for (int i = 0; i < c; ++i) v -= q[i].dot(v) * q[i];
      const double n2 = v.squaredNorm();
      if (n2 > best) {
        best = n2;
        pick = j;
        residual = v;
      }
    }
    std::swap(order[c], order[pick]);
    const double d = std::sqrt(best);
    if (c == 0) first = d;
    if (!(d > 1e-12 * first) || !(d > 0.0)) return false;
    q[c] = residual / d;
    for (int i = 0; i < c; ++i) r[i][c] = q[i].dot(e[order[c]]);
    r[c][c] = d;
  }
  // beta (in pivot order) = -R^-1 Q^T base.
  double beta[6];
  for (int c = m - 1; c >= 0; --c) {
    double v = -q[c].dot(base);
    for (int j = c + 1; j < m; ++j) v -= r[c][j] * beta[j];
    beta[c] = v / r[c][c];
  }
  double sum = 0.0;
  for (int c = 0; c < m; ++c) {
    alpha[order[c] + 1] = beta[c];
    sum += beta[c];
  }
  alpha[0] = 1.0 - sum;
  return true;
}
}  // namespace

MinNormPoint min_norm_point(const Wrenches& w, double slack, const int* start, int start_size) {
  MinNormPoint out;
  const Index n = w.rows();
  if (n == 0) return out;
  const double scale = wrench_scale(w);
  int s[7];
  double lam[7];
  int size = 1;
  {
    Index p = 0;
    double best = HUGE_VAL;
    for (Index i = 0; i < n; ++i) {
      const double d = w.row(i).squaredNorm();
      if (d < best) {
        best = d;
        p = i;
      }
    }
    s[0] = static_cast<int>(p);
    lam[0] = 1.0;
  }
  if (start && start_size >= 1 && start_size <= 6) {
    bool fits = true;
    for (int t = 0; t < start_size; ++t) fits = fits && start[t] >= 0 && start[t] < n;
    double alpha[7];
    if (fits && affine_minimum(w, start, start_size, alpha)) {
      bool positive = true;
      for (int t = 0; t < start_size; ++t) positive = positive && alpha[t] > 0.0;
      if (positive) {
        size = start_size;
        std::copy(start, start + start_size, s);
        std::copy(alpha, alpha + start_size, lam);
      }
    }
  }
  Vec6 x = Vec6::Zero();
  for (int t = 0; t < size; ++t) x += lam[t] * w.row(s[t]).transpose();
  const auto finish = [&](MinNormPoint::Kind kind) {
    out.kind = kind;
    out.x = x;
    out.size = size;
    std::copy(s, s + size, out.simplex);
    std::copy(lam, lam + size, out.weights);
    return out;
  };
  for (int major = 0; major < 200; ++major) {
    const double nx = x.norm();
    if (nx <= kOriginRel * scale) return finish(MinNormPoint::Kind::Touching);
    Index j = 0;
    double lowest = HUGE_VAL;
    for (Index i = 0; i < n; ++i) {
      const double d = w.row(i).dot(x);
      if (d < lowest) {
        lowest = d;
        j = i;
      }
    }
    // Every point on the far side of the hyperplane <u, .> = -slack, u = x / |x|: Q <= slack.
    if (lowest >= -slack * nx) return finish(MinNormPoint::Kind::Separated);
    if (std::find(s, s + size, static_cast<int>(j)) != s + size)
      return finish(MinNormPoint::Kind::Touching);  // no progress left in floating point
    s[size] = static_cast<int>(j);
    lam[size] = 0.0;
    ++size;
    bool settled = false;
    for (int minor = 0; minor < 8 && !settled; ++minor) {
      double alpha[7];
      if (!affine_minimum(w, s, size, alpha)) return finish(MinNormPoint::Kind::Failed);
      bool positive = true;
      for (int t = 0; t < size; ++t) positive = positive && alpha[t] > 0.0;
      if (positive) {
        std::copy(alpha, alpha + size, lam);
        settled = true;
        break;
      }
      // Move from lam towards alpha until the first weight reaches zero; drop it.
      double theta = 1.0;
      int drop = -1;
      for (int t = 0; t < size; ++t)
        if (alpha[t] <= 0.0) {
          const double th = lam[t] / (lam[t] - alpha[t]);
          if (th < theta || drop < 0) {
            theta = th;
            drop = t;
          }
        }
      if (drop == size - 1 && theta == 0.0 && s[drop] == static_cast<int>(j))
        return finish(MinNormPoint::Kind::Touching);  // the new point cannot help: converged
      int kept = 0;
      for (int t = 0; t < size; ++t) {
        const double v = (1.0 - theta) * lam[t] + theta * alpha[t];
        if (t == drop || !(v > 0.0)) continue;
        s[kept] = s[t];
        lam[kept] = v;
        ++kept;
      }
      size = kept;
      if (size == 0) return finish(MinNormPoint::Kind::Failed);
      double total = 0.0;
      for (int t = 0; t < size; ++t) total += lam[t];
      for (int t = 0; t < size; ++t) lam[t] /= total;
    }
    if (!settled) return finish(MinNormPoint::Kind::Failed);
    x.setZero();
    for (int t = 0; t < size; ++t) x += lam[t] * w.row(s[t]).transpose();
    if (size == 7) return finish(MinNormPoint::Kind::Inside);
  }
  return finish(MinNormPoint::Kind::Failed);
}

}  // namespace fgrasp::detail
