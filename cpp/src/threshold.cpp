// The certified minimum-friction prediction of threshold.hpp.
#include "threshold.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "certificates.hpp"

namespace fgrasp::detail {

namespace {
using Mat6 = Eigen::Matrix<double, 6, 6>;

// Every row of w at least -kVisibleRel * scale along the unit normal: conv W lies in that
// half-space, so no ball about the origin wider than the slack fits, Q^ <= slack < band.
bool supports(const Wrenches& w, const Vec6& normal) {
  return (w * normal).minCoeff() >= -kVisibleRel * wrench_scale(w);
}

// The Q = 0 plateau: the contact pairs whose hyperplane through the origin has every other
// contact's force on one side at mu (as pair_test_rejects decides it), and the friction value at
// which the last of them lets a force across (inf: never; NaN: no pair rejects). Along the
// hyperplane of pair (i, j), a force f of contact k reads <f, (c_j - c_i) x (c_k - c_i)>.
double pair_root(const Wrenches& w, const Wrenches& ahead, double mu, double step,
                 const ContactLayout& layout) {
  const Index m = layout.count;
  const int l = layout.edges;
  if (!layout.contacts || m < 3 || l < 1 || m * l != w.rows()) return NAN;
  const auto contact = [&](Index i) { return Eigen::Map<const Vec3>(layout.contacts + 3 * i); };
  double root = NAN;
  for (Index i = 0; i < m; ++i) {
    for (Index j = i + 1; j < m; ++j) {
      const int sign = pair_side(w, layout, i, j);
      if (sign == kBothSides) continue;
      if (sign == 0) return HUGE_VAL;  // every force on the hyperplane: flat at this mu
      double cross = HUGE_VAL;         // how much more friction until a force of the others crosses
      const Vec3 d = contact(j) - contact(i);
      for (Index k = 0; k < m; ++k) {
        if (k == i || k == j) continue;
        const Vec3 a = d.cross(contact(k) - contact(i));
        for (int r = 0; r < l; ++r) {
          // <f, a> on the side of the others, now and a friction step ahead (affine in mu).
          const double now = sign * w.row(k * l + r).head<3>().dot(a);
          const double rate = sign * ahead.row(k * l + r).head<3>().dot(a) - now;
          if (rate < 0.0) cross = std::min(cross, std::max(0.0, now) * step / -rate);
        }
      }
      root = std::isnan(root) ? mu + cross : std::max(root, mu + cross);
    }
  }
  return root;
}

// The least t > 0 at which the six face rows of W(mu) + t B are linearly dependent (inf: none).
double face_root(const Wrenches& w, const Wrenches& ahead, double step, const int* face) {
  Mat6 slope;
  for (int k = 0; k < 6; ++k) slope.row(k) = (ahead.row(face[k]) - w.row(face[k])) / step;
  // det(W_S^T + t B_S^T) = det(W_S^T) det(I + t K), K = W_S^-T B_S^T: t = -1 / lambda for the
  // real eigenvalues lambda < 0 of K.
  const Eigen::PartialPivLU<Mat6> lu(face_rows(w, face).transpose());
  if (!(std::abs(lu.determinant()) > 0.0)) return HUGE_VAL;
  const Mat6 k = lu.solve(slope.transpose());
  if (!k.allFinite()) return HUGE_VAL;
  const Eigen::EigenSolver<Mat6> eigen(k, false);
  double t = HUGE_VAL;
  for (int i = 0; i < 6; ++i) {
    const std::complex<double> lambda = eigen.eigenvalues()[i];
    if (lambda.real() < 0.0 && std::abs(lambda.imag()) <= 1e-12 * std::abs(lambda))
      t = std::min(t, -1.0 / lambda.real());
  }
  return t;
}
}  // namespace

ThresholdBracket predict_threshold(const Wrenches& w, double mu, const int* face, double below,
                                   double half_width, Method method, const ContactLayout& layout,
                                   const std::function<Wrenches(double)>& wrenches_at,
                                   WarmStart* record) {
  ThresholdBracket out;
  const Index n = w.rows();
  // B = dW/dmu, by a difference over a step of the size of mu (W is affine in mu).
  const double step = std::max(1.0, mu);
  const Wrenches ahead = wrenches_at(mu + step);
  const double pair = pair_root(w, ahead, mu, step, layout);
  const bool plateau = !std::isnan(pair);
  if (!plateau && !face) return out;
  const double root = plateau ? pair : mu + face_root(w, ahead, step, face);
  const double open_at = std::max(mu, root - half_width);
  const double closed_at = root + half_width;
  if (!std::isfinite(root) || !(closed_at < below)) return out;

  if (open_at > mu) {
    const Wrenches low = wrenches_at(open_at);
    bool open = false;
    if (plateau) {
      open = pair_test_rejects(low, layout);
    } else {
      Vec6 normal;
      open = face_normal(low, face, normal) && supports(low, normal);
    }
    if (!open) return out;
    out.open = open_at;
  }

  const Wrenches high = wrenches_at(closed_at);
  // The closed test starts from the face and the row deepest behind it.
  WarmStart hint;
  const WarmStart* start = nullptr;
  int simplex[7];
  if (!plateau && simplex_behind_face(high, face, simplex)) {
    hint.kind = WarmStart::Kind::Inside;
    hint.rows = n;
    hint.inner.assign(simplex, simplex + 7);
    start = &hint;
  }
  const QualityResult q = evaluate(high, method, Want::ForceClosure, layout, start, record);
  if (q.force_closed) out.closed = closed_at;
  else out.open = closed_at;
  return out;
}

}  // namespace fgrasp::detail
