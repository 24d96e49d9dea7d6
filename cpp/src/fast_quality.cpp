// The fast exact quality path: pair test, minimum-norm point, EPA, certified hull.
#include "fgrasp/fast_quality.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/QR>

#include "fgrasp/tolerance.hpp"
#include "polytope6.hpp"

namespace fgrasp {

namespace {

// Certificate slacks, relative to max(1, max|w|); all far inside the 1e-10 band and far above
// the ~1e-15 rounding of 6-D dot products on these inputs.
constexpr double kVisibleRel = 1e-12;   // a point beyond a facet by less is beneath it
constexpr double kConvergeRel = 1e-12;  // EPA stops when no point is further beyond its facet
constexpr double kCheckRel = 1e-11;     // the hull certificate: every point beneath every facet
constexpr double kOriginRel = 1e-14;    // the minimum-norm point has reached the origin
constexpr int kMaxEpaSteps = 512;
constexpr int kMaxShortcutPoints = 4096;

double wrench_scale(const Wrenches& w) {
  double s = 0.0;
  for (Index i = 0; i < w.rows(); ++i) s = std::max(s, w.row(i).squaredNorm());
  return std::max(1.0, std::sqrt(s));
}

QualityResult certified(double signed_q, double band, Solver solver, int facets) {
  QualityResult r;
  r.signed_quality = std::abs(signed_q) <= band ? 0.0 : signed_q;
  r.force_closed = r.signed_quality > band;
  r.quality = r.force_closed ? r.signed_quality : 0.0;
  r.facets = facets;
  r.status = HullStatus::Full;
  r.solver = solver;
  return r;
}

// Q = 0 is proven; Q^ is not known beyond Q^ <= band (callers asking for Q^ never get this).
QualityResult zero_quality(Solver solver) { return certified(0.0, 1.0, solver, 0); }

// Greedy completion of an affinely independent set to 7 points: each step adds the point
// farthest from the current affine hull. Returns the last (smallest) distance, 0 on failure.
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

struct EpaOutcome {
  enum class Kind { Converged, ForceClosed, Broken } kind = Kind::Broken;
  double lambda = 0.0;  // Converged: the certified facet's offset; ForceClosed: a lower bound
};

// Expanding polytope: grows the inner polytope towards the facet of conv W nearest the origin.
EpaOutcome expand(detail::Polytope6& poly, const Wrenches& w, double converge, bool stop_if_fc,
                  double fc_threshold) {
  EpaOutcome out;
  const auto& facets = poly.facets();
  for (int step = 0; step < kMaxEpaSteps; ++step) {
    int nearest = -1;
    for (int f = 0; f < static_cast<int>(facets.size()); ++f)
      if (facets[f].alive && (nearest < 0 || facets[f].offset < facets[nearest].offset))
        nearest = f;
    if (nearest < 0) return out;
    const double lambda = facets[nearest].offset;
    if (stop_if_fc && lambda > fc_threshold) {
      out.kind = EpaOutcome::Kind::ForceClosed;
      out.lambda = lambda;
      return out;
    }
    int support = -1;
    double beyond = -HUGE_VAL;
    for (Index i = 0; i < w.rows(); ++i) {
      const double d = poly.distance(facets[nearest], static_cast<int>(i));
      if (d > beyond) {
        beyond = d;
        support = static_cast<int>(i);
      }
    }
    if (beyond <= converge) {
      // The certified facet's hyperplane, recomputed from its vertices (no pencil drift).
      if (!poly.refine(nearest)) return out;
      for (Index i = 0; i < w.rows(); ++i)
        if (poly.distance(facets[nearest], static_cast<int>(i)) > converge) return out;
      out.kind = EpaOutcome::Kind::Converged;
      out.lambda = facets[nearest].offset;
      return out;
    }
    if (poly.insert(support) != detail::Polytope6::Insert::Added) return out;
  }
  return out;
}

// The shortcut of hull_min_offset (see there); poly must have been reset on w.
bool facet_at_min_norm_point(const detail::Polytope6& poly, const Wrenches& w, double scale,
                             double& q) {
  const Index n = w.rows();
  const detail::MinNormPoint mn = detail::min_norm_point(w, -HUGE_VAL);  // to convergence
  if (mn.kind != detail::MinNormPoint::Kind::Touching) return false;
  const double nx = mn.x.norm();
  const double check = kCheckRel * scale;
  if (!(nx > 1e3 * check)) return false;
  const Vec6 u = mn.x / nx;
  // Candidates: the points on the supporting hyperplane <u, .> = |x| (up to the slack).
  int cand[kMaxShortcutPoints];
  int nc = 0;
  for (Index i = 0; i < n && nc < kMaxShortcutPoints; ++i)
    if (w.row(i).dot(u) - nx <= check) cand[nc++] = static_cast<int>(i);
  if (nc < 6) return false;
  // Greedy: start from the candidate farthest from x, then repeatedly the one farthest from
  // the affine hull so far; every residual must stay above the flatness threshold.
  const double thick = 36.0 * std::sqrt(static_cast<double>(n)) * kRankRelTol * scale;
  std::array<int, 6> v;
  Eigen::Matrix<double, 6, 5> basis;
  Vec6 origin = Vec6::Zero();
  for (int t = 0; t < 6; ++t) {
    double best = -1.0;
    int pick = -1;
    Vec6 best_r;
    for (int c = 0; c < nc; ++c) {
      const int i = cand[c];
      if (std::find(v.begin(), v.begin() + t, i) != v.begin() + t) continue;
      Vec6 r = w.row(i).transpose() - (t == 0 ? mn.x : origin);
      for (int pass = 0; pass < 2; ++pass)
        for (int b = 0; b < t - 1; ++b) r -= basis.col(b).dot(r) * basis.col(b);
      const double d = r.squaredNorm();
      if (d > best) {
        best = d;
        pick = i;
        best_r = r;
      }
    }
    if (pick < 0) return false;
    v[t] = pick;
    if (t == 0) {
      origin = w.row(pick).transpose();
    } else {
      const double d = std::sqrt(best);
      if (!(d > thick)) return false;
      basis.col(t - 1) = best_r / d;
    }
  }
  detail::Polytope6::Facet f;
  if (!poly.plane_through(v, f)) return false;
  for (Index i = 0; i < n; ++i)
    if (!(poly.distance(f, static_cast<int>(i)) <= check)) return false;
  for (int k = 0; k < 6; ++k)
    if (!(std::abs(poly.distance(f, v[k])) <= check)) return false;
  if (!(f.offset <= -nx + check)) return false;
  q = f.offset;
  return true;
}

// The full hull of W for min_j lambda_j; false if it cannot be built and certified.
bool hull_min_offset(detail::Polytope6& poly, const Wrenches& w, double scale, double& q,
                     int& facets) {
  const Index n = w.rows();
  const Vec6 centroid = w.colwise().mean().transpose();
  int far = 0;
  double far_d = -1.0;
  for (Index i = 0; i < n; ++i) {
    const double d = (w.row(i).transpose() - centroid).squaredNorm();
    if (d > far_d) {
      far_d = d;
      far = static_cast<int>(i);
    }
  }
  int s[7] = {far};
  if (!(extend_simplex(w, s, 1) > 0.0)) return false;
  double min_height = 0.0;
  if (!poly.reset(w.data(), n, s, kVisibleRel * scale, min_height)) return false;
  // quality_qhull calls W flat when a singular value of the centred set is <= kRankRelTol times
  // the largest. A simplex of W with smallest height h has every singular value >= h / 12, and
  // the largest is <= 2 sqrt(n) max|w|: thinner simplices go to qhull, which decides.
  if (!(min_height > 36.0 * std::sqrt(static_cast<double>(n)) * kRankRelTol * scale))
    return false;
  // Shortcut: the minimum-norm point x of conv W (Wolfe, run to convergence) gives the lower
  // bound Q^ >= -dist(0, conv W) >= -|x| (every facet has some point of conv W beneath it, the
  // nearest one at distance dist(0, conv W) <= |x| since x is in conv W). If the points of W on
  // the hyperplane <u, .> = |x| (u = x / |x|) contain a robustly affinely independent 6-set, the
  // hyperplane through it is certified as a facet of conv W with the same per-facet test the
  // full hull applies below (all of W beneath it, its vertices on it, elimination pivots not
  // thin), so Q^ <= lambda. With lambda <= -|x| + kCheckRel * scale, Q^ = lambda within the
  // certificate slack, and the hull is not needed. Otherwise (x on a lower-dimensional face,
  // where Q^ > -|x|) the full hull decides.
  if (facet_at_min_norm_point(poly, w, scale, q)) {
    facets = 1;
    return true;
  }
  if (!poly.build_hull()) return false;
  // Certificate (Mehlhorn et al., "Checking geometric programs"): the complex is closed (every
  // ridge has two facets, checked on insertion), every facet passes through its own vertices and
  // has the interior point beneath it (checked on creation), it is locally convex at every
  // ridge, and every point that is not a vertex is beneath every facet. In R^6 a closed locally
  // convex surface is the boundary of a convex polytope, here conv W, so its hyperplanes are
  // exactly conv W's facet hyperplanes.
  const double check = kCheckRel * scale;
  const auto& all = poly.facets();
  // Every point against every facet, not only the non-vertices: this subsumes the local
  // convexity test (the vertex opposite a ridge is a point of W) and is stricter than it. The
  // points are stored by coordinate so that the distances of one facet to all points are one
  // contiguous, vectorisable loop; the summation order is that of Polytope6::distance, so the
  // values are bit-identical to it.
  thread_local std::vector<double> xt, dist;
  xt.resize(6 * static_cast<size_t>(n));
  dist.resize(static_cast<size_t>(n));
  for (Index i = 0; i < n; ++i)
    for (int c = 0; c < 6; ++c) xt[c * n + i] = w(i, c);
  const double* x0 = xt.data();
  const double *x1 = x0 + n, *x2 = x1 + n, *x3 = x2 + n, *x4 = x3 + n, *x5 = x4 + n;
  double* d = dist.data();
  int nearest = -1;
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
    // The adjacency is symmetric (the ridge table also checked that every ridge has two facets).
    for (int k = 0; k < 6; ++k) {
      const auto& g = all[F.nb[k]];
      int back = 0;
      for (int j = 0; j < 6; ++j) back += g.nb[j] == f;
      if (back != 1 || !g.alive) return false;
    }
    if (nearest < 0 || F.offset < all[nearest].offset) nearest = f;
  }
  if (nearest < 0 || !poly.refine(nearest)) return false;
  for (Index i = 0; i < n; ++i)
    if (poly.distance(all[nearest], static_cast<int>(i)) > check) return false;
  q = all[nearest].offset;
  facets = poly.alive();
  return facets > 0;
}

}  // namespace

namespace detail {

bool pair_test_rejects(const Wrenches& w, const ContactLayout& layout) {
  const Index m = layout.count;
  const int l = layout.edges;
  if (!layout.contacts || m < 3 || l < 1 || m * l != w.rows()) return false;
  const auto contact = [&](Index i) { return Eigen::Map<const Vec3>(layout.contacts + 3 * i); };
  for (Index i = 0; i < m; ++i) {
    for (Index j = i + 1; j < m; ++j) {
      // Rotation about the line c_i c_j vanishes on both contacts' wrenches; at contact k it
      // reads s <f, a_k> whatever the centre z and torque scale s > 0.
      const Vec3 d = contact(j) - contact(i);
      if (!(d.squaredNorm() > 0.0)) continue;  // coincident contacts span no hyperplane
      int sign = 0;
      bool one_side = true;
      for (Index k = 0; k < m && one_side; ++k) {
        if (k == i || k == j) continue;
        const Vec3 e = contact(k) - contact(i);
        const Vec3 a = d.cross(e);
        // Rounding of <f, a>: a tilt this small changes Q by ~1e-15 max|w|, far inside the band.
        const double tol = 1e-14 * d.norm() * e.norm();
        for (int r = 0; r < l; ++r) {
          const auto f = w.row(k * l + r).head<3>();
          const double t = f.dot(a) / std::max(1.0, f.norm());
          if (t > tol) {
            if (sign < 0) one_side = false;
            sign = 1;
          } else if (t < -tol) {
            if (sign > 0) one_side = false;
            sign = -1;
          }
          if (!one_side) break;
        }
      }
      if (one_side) return true;
    }
  }
  return false;
}

namespace {
// Weights alpha (summing to 1) of the point of least norm in the affine hull of the rows s[0..k).
bool affine_minimum(const Wrenches& w, const int* s, int k, double* alpha) {
  if (k == 1) {
    alpha[0] = 1.0;
    return true;
  }
  using Edges = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 6>;
  Edges e(6, k - 1);
  const Vec6 base = w.row(s[0]).transpose();
  for (int t = 1; t < k; ++t) e.col(t - 1) = w.row(s[t]).transpose() - base;
  Eigen::ColPivHouseholderQR<Edges> qr(e);
  qr.setThreshold(1e-12);
  if (qr.rank() < k - 1) return false;
  const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> beta = qr.solve(-base);
  double sum = 0.0;
  for (int t = 1; t < k; ++t) {
    alpha[t] = beta(t - 1);
    sum += alpha[t];
  }
  alpha[0] = 1.0 - sum;
  return true;
}
}  // namespace

MinNormPoint min_norm_point(const Wrenches& w, double slack) {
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
  Vec6 x = w.row(s[0]).transpose();
  const auto finish = [&](MinNormPoint::Kind kind) {
    out.kind = kind;
    out.x = x;
    out.size = size;
    std::copy(s, s + size, out.simplex);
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

}  // namespace detail

std::optional<QualityResult> fast_quality(const Wrenches& w, Want want,
                                          const ContactLayout& layout, Index max_hull_points) {
  using detail::MinNormPoint;
  const Index n = w.rows();
  const double scale = wrench_scale(w);
  const double band = quality_tolerance(w);
  const bool signed_wanted = want == Want::Signed;
  const bool has_layout =
      layout.contacts && layout.edges > 0 && layout.count * layout.edges == n;

  // 1. No interior: fewer than 7 points, or two contacts (their wrenches span a 5-D subspace).
  if (n < 7 || (has_layout && layout.count <= 2)) {
    if (signed_wanted) return std::nullopt;  // Q^ = -dist(0, aff W): quality_qhull's policy
    QualityResult r = zero_quality(Solver::Flat);
    r.status = HullStatus::Flat;
    return r;
  }
  thread_local detail::Polytope6 poly;
  const auto signed_by_hull = [&]() -> std::optional<QualityResult> {
    if (n > max_hull_points) return std::nullopt;
    double q = 0.0;
    int facets = 0;
    if (!hull_min_offset(poly, w, scale, q, facets)) return std::nullopt;
    return certified(q, band, Solver::Hull, facets);
  };

  // 2. The contact-pair test: a supporting hyperplane through the origin, Q = 0.
  if (has_layout && detail::pair_test_rejects(w, layout))
    return signed_wanted ? signed_by_hull() : zero_quality(Solver::PairTest);

  // 3. The minimum-norm point.
  const MinNormPoint mn = detail::min_norm_point(w, 0.01 * band);
  if (mn.kind == MinNormPoint::Kind::Separated)
    return signed_wanted ? signed_by_hull() : zero_quality(Solver::MinNorm);
  if (mn.kind == MinNormPoint::Kind::Failed) return std::nullopt;

  // 4. EPA from the minimum-norm simplex (completed to 7 points if the origin is on a face).
  int s[7];
  std::copy(mn.simplex, mn.simplex + mn.size, s);
  if (mn.kind == MinNormPoint::Kind::Touching && !(extend_simplex(w, s, mn.size) > 0.0))
    return std::nullopt;
  double min_height = 0.0;
  if (!poly.reset(w.data(), n, s, kVisibleRel * scale, min_height)) return std::nullopt;
  // Below this Q, quality_qhull might call W flat (a ball of radius Q in conv W makes every
  // singular value >= sqrt(2) Q; the largest is <= 2 sqrt(n) max|w|): let it decide.
  const double flat_guard = 1.5 * std::sqrt(2.0 * n) * kRankRelTol * scale;
  const EpaOutcome e = expand(poly, w, kConvergeRel * scale, want == Want::ForceClosure,
                              std::max(band, flat_guard));
  switch (e.kind) {
    case EpaOutcome::Kind::Broken:
      return std::nullopt;
    case EpaOutcome::Kind::ForceClosed: {
      // A lower bound on Q above the band: force closure is all that is certified.
      QualityResult r = certified(e.lambda, band, Solver::Epa, poly.alive());
      r.quality = r.signed_quality = 1.0;
      return r;
    }
    case EpaOutcome::Kind::Converged:
      break;
  }
  if (e.lambda > band) {
    if (e.lambda <= flat_guard) return std::nullopt;
    return certified(e.lambda, band, Solver::Epa, poly.alive());
  }
  // Q^ <= band by the last facet. With the origin within band of conv W, also Q^ >= -band.
  if (!signed_wanted) return certified(0.0, band, Solver::Epa, poly.alive());
  if (mn.x.norm() <= band) return certified(0.0, band, Solver::Epa, poly.alive());
  return signed_by_hull();
}

}  // namespace fgrasp
