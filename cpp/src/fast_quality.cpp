// The fast exact quality path: pair test, minimum-norm point, EPA, certified hull
// (docs/algorithms/fast-quality.md).
#include "fast_quality.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <vector>

#include "affine_hull.hpp"
#include "certificates.hpp"
#include "fgrasp/tolerance.hpp"
#include "min_norm_point.hpp"
#include "outside_quality.hpp"
#include "polytope6.hpp"
#include "snap_quality.hpp"

namespace fgrasp {

namespace {

constexpr int kMaxEpaSteps = 512;

using detail::extend_simplex;
using detail::kCheckRel;
using detail::kConvergeRel;
using detail::kOriginRel;
using detail::kVisibleRel;
using detail::snap_quality;
using detail::wrench_scale;

// Q = 0 is proven; Q^ is not known beyond Q^ <= band (callers asking for Q^ never get this).
QualityResult zero_quality(Solver solver) { return snap_quality(0.0, 1.0, solver, 0); }

struct EpaOutcome {
  enum class Kind { Converged, ForceClosed, Broken } kind = Kind::Broken;
  double lambda = 0.0;  // Converged: the certified facet's offset; ForceClosed: a lower bound
  std::array<int, 6> facet{};      // Converged: the certified facet's vertices (rows of W)
  std::array<double, 6> normal{};  // Converged: its recomputed hyperplane's unit normal
  double runner_up = HUGE_VAL;     // Converged: least offset of a facet on another hyperplane
};

// Facets of one simplicial polytope on one hyperplane (a triangulated non-simplicial facet) have
// normals equal to rounding; two hyperplanes closer than this are one for the kink test.
constexpr double kSamePlane = 1e-8;

// The least offset of a live facet of poly whose hyperplane is not that of `normal`.
double runner_up_offset(const detail::Polytope6& poly, const double* normal) {
  double best = HUGE_VAL;
  for (const auto& f : poly.facets()) {
    if (!f.alive || !(f.offset < best)) continue;
    double d = 0.0;
    for (int c = 0; c < 6; ++c) d += (f.normal[c] - normal[c]) * (f.normal[c] - normal[c]);
    if (std::sqrt(d) > kSamePlane) best = f.offset;
  }
  return best;
}

// Expanding polytope: grows the inner polytope towards the facet of conv W nearest the origin.
EpaOutcome expand(detail::Polytope6& poly, const Wrenches& w, double converge, double thin,
                  bool stop_if_fc, double fc_threshold) {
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
      detail::Polytope6::Facet c;
      if (!detail::canonical_plane(poly, facets[nearest].v, nullptr, converge, thin, c)) return out;
      // The recomputed plane supports W up to the hull certificate's slack: on facets holding
      // many nearly coplanar points (finely edged soft contacts) its six points may tilt it past
      // the convergence slack by rounding.
      const double check = converge / kConvergeRel * detail::kCheckRel;
      for (Index i = 0; i < w.rows(); ++i)
        if (poly.distance(c, static_cast<int>(i)) > check) return out;
      out.kind = EpaOutcome::Kind::Converged;
      out.lambda = c.offset;
      out.facet = facets[nearest].v;
      std::copy(c.normal, c.normal + 6, out.normal.begin());
      out.runner_up = runner_up_offset(poly, c.normal);
      return out;
    }
    if (poly.insert(support) != detail::Polytope6::Insert::Added) return out;
  }
  return out;
}

// Q^ of W with the origin outside conv W (near: Wolfe's minimum-norm point of conv W, run to
// convergence): the local hull of outside_quality.hpp, or where that cannot certify its answer the
// full hull of W. False if neither can be built and certified. `record` (if any) gets the local
// hull's certificates.
bool hull_min_offset(detail::Polytope6& poly, const Wrenches& w, const detail::MinNormPoint& near,
                     double scale, double& q, int& facets, Solver& solver, WarmStart* record) {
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
  // Thinner simplices go to qhull, which decides whether W is flat (thin_threshold).
  const double thin = detail::thin_threshold(scale);
  double min_height = 0.0;
  if (!poly.reset(w.data(), n, s, kVisibleRel * scale, min_height) || !(min_height > thin))
    return false;
  solver = Solver::LocalHull;
  if (detail::outside_min_offset(poly, w, near.x, scale, q, facets, nullptr, record)) {
    if (record) {
      record->kind = WarmStart::Kind::Outside;
      std::copy(s, s + 7, record->simplex.begin());
      record->answer_size = 6;
      record->answer = record->facet;  // outside_min_offset also set its hyperplane
    }
    return true;
  }
  if (record) record->kind = WarmStart::Kind::None;
  solver = Solver::Hull;
  // The full hull (the local one may have reused poly), certified as certify_hull documents.
  if (!poly.reset(w.data(), n, s, kVisibleRel * scale, min_height)) return false;
  if (!poly.build_hull()) return false;
  const double check = kCheckRel * scale;
  int nearest = -1;
  detail::Polytope6::Facet c;
  if (!detail::certify_hull(poly, w, check, nearest) ||
      !detail::canonical_plane(poly, poly.facets()[nearest].v, nullptr, check, thin, c))
    return false;
  for (Index i = 0; i < n; ++i)
    if (poly.distance(c, static_cast<int>(i)) > check) return false;
  q = c.offset;
  facets = poly.alive();
  if (record) {
    record->answer_size = 6;
    record->answer = c.v;
    std::copy(c.normal, c.normal + 6, record->answer_normal.begin());
    record->answer_offset = c.offset;
    record->runner_up = runner_up_offset(poly, c.normal);
  }
  return facets > 0;
}

// The warm start of hull_min_offset: the local hull from a recorded simplex, point x and facet.
bool warm_min_offset(detail::Polytope6& poly, const Wrenches& w, const WarmStart& hint,
                     double scale, double& q, int& facets) {
  const Index n = w.rows();
  for (int v : hint.simplex)
    if (v < 0 || v >= n) return false;
  if (hint.near_size < 1 || hint.near_size > 6) return false;
  // Wolfe's point again, from the recorded active set (a step or two): when the nearest point
  // lies on the recorded facet, Q^ = -|x| settles it at once.
  const detail::MinNormPoint near =
      detail::min_norm_point(w, -HUGE_VAL, hint.near_points.data(), hint.near_size);
  const Vec6 x = near.x;
  double min_height = 0.0;
  if (!poly.reset(w.data(), n, hint.simplex.data(), kVisibleRel * scale, min_height) ||
      !(min_height > detail::thin_threshold(scale)))
    return false;
  return detail::outside_min_offset(poly, w, x, scale, q, facets, &hint, nullptr);
}

}  // namespace

namespace detail {

int pair_side(const Wrenches& w, const ContactLayout& layout, Index i, Index j) {
  const Index m = layout.count;
  const int l = layout.edges;
  const auto contact = [&](Index c) { return Eigen::Map<const Vec3>(layout.contacts + 3 * c); };
  // Rotation about the line c_i c_j vanishes on both contacts' wrenches; at contact k it reads
  // s <f, a_k> whatever the centre z and torque scale s > 0.
  const Vec3 d = contact(j) - contact(i);
  if (!(d.squaredNorm() > 0.0)) return kBothSides;  // coincident contacts span no hyperplane
  int sign = 0;
  for (Index k = 0; k < m; ++k) {
    if (k == i || k == j) continue;
    const Vec3 e = contact(k) - contact(i);
    const Vec3 a = d.cross(e);
    // Rounding of <f, a>: a tilt this small changes Q by ~1e-15 max|w|, far inside the band.
    const double tol = 1e-14 * d.norm() * e.norm();
    for (int r = 0; r < l; ++r) {
      const auto f = w.row(k * l + r).head<3>();
      const double t = f.dot(a) / std::max(1.0, f.norm());
      if (t > tol) {
        if (sign < 0) return kBothSides;
        sign = 1;
      } else if (t < -tol) {
        if (sign > 0) return kBothSides;
        sign = -1;
      }
    }
  }
  return sign;
}

bool face_normal(const Wrenches& w, const int* face, Vec6& normal) {
  const Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>> lu(face_rows(w, face));
  if (!(std::abs(lu.determinant()) > 0.0)) return false;
  const Vec6 a = lu.solve(Vec6::Ones());
  const double norm = a.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) return false;
  normal = a / norm;
  return true;
}

bool simplex_behind_face(const Wrenches& w, const int* face, int* simplex) {
  Vec6 normal;
  if (!face_normal(w, face, normal)) return false;
  int deepest = -1;
  double depth = HUGE_VAL;
  for (Index r = 0; r < w.rows(); ++r) {
    if (std::find(face, face + 6, static_cast<int>(r)) != face + 6) continue;
    const double h = w.row(r).dot(normal);
    if (h < depth) {
      depth = h;
      deepest = static_cast<int>(r);
    }
  }
  if (deepest < 0) return false;
  std::copy(face, face + 6, simplex);
  simplex[6] = deepest;
  return true;
}

bool pair_test_rejects(const Wrenches& w, const ContactLayout& layout) {
  const Index m = layout.count;
  const int l = layout.edges;
  if (!layout.contacts || m < 3 || l < 1 || m * l != w.rows()) return false;
  for (Index i = 0; i < m; ++i)
    for (Index j = i + 1; j < m; ++j)
      if (pair_side(w, layout, i, j) != kBothSides) return true;
  return false;
}

}  // namespace detail

std::optional<QualityResult> fast_quality(const Wrenches& w, Want want, const ContactLayout& layout,
                                          Index max_hull_points, const WarmStart* hint,
                                          WarmStart* record) {
  using detail::MinNormPoint;
  const Index n = w.rows();
  const double scale = wrench_scale(w);
  const double band = quality_tolerance(w);
  const bool signed_wanted = want == Want::Signed;
  const bool has_layout = layout.contacts && layout.edges > 0 && layout.count * layout.edges == n;
  WarmStart own;  // a hint that is also the record is read before the record is written
  if (hint && hint == record) {
    own = *hint;
    hint = &own;
  }
  if (record) {
    record->kind = WarmStart::Kind::None;
    record->rows = n;
    record->near_size = 0;
    record->answer_size = 0;
    record->runner_up = HUGE_VAL;
  }
  if (hint && hint->rows != n) hint = nullptr;

  // 1. No interior: fewer than 7 points, or two contacts (their wrenches span a 5-D subspace).
  if (n < 7 || (has_layout && layout.count <= 2)) {
    if (signed_wanted) return std::nullopt;  // Q^ = -dist(0, aff W): quality_qhull's policy
    QualityResult r = zero_quality(Solver::Flat);
    r.status = HullStatus::Flat;
    return r;
  }
  thread_local detail::Polytope6 poly;
  // Below this Q, quality_qhull might call W flat: let it decide. A ball of radius Q about the
  // origin in conv W makes W at least 2 Q wide along every direction, so some wrench lies Q from
  // the centroid along it, and Q above the rank band (with a margin for rounding) proves W is not
  // flat (tolerance.hpp).
  const double flat_guard = 2.0 * kRankRelTol * scale;
  // The EPA from poly (reset on W around the origin); nullopt where it breaks or where it proves
  // Q^ <= band (set `outside`: the caller goes on).
  bool outside = false;
  const auto epa = [&]() -> std::optional<QualityResult> {
    const EpaOutcome e = expand(poly, w, kConvergeRel * scale, detail::thin_threshold(scale),
                                want == Want::ForceClosure, std::max(band, flat_guard));
    if (e.kind == EpaOutcome::Kind::Broken) return std::nullopt;
    if (e.kind == EpaOutcome::Kind::Converged && !(e.lambda > band)) {
      outside = true;
      return std::nullopt;
    }
    if (!(e.lambda > flat_guard)) return std::nullopt;
    if (record) {
      record->kind = WarmStart::Kind::Inside;
      record->inner = poly.vertices();
      if (e.kind == EpaOutcome::Kind::Converged) {
        record->answer_size = 6;
        record->answer = e.facet;
        record->answer_normal = e.normal;
        record->answer_offset = e.lambda;
        record->runner_up = e.runner_up;
      }
    }
    QualityResult r = snap_quality(e.lambda, band, Solver::Epa, poly.alive());
    // ForceClosed: a lower bound on Q above the band, so force closure is all that is certified.
    if (e.kind == EpaOutcome::Kind::ForceClosed) r.quality = r.signed_quality = 1.0;
    return r;
  };
  // Q^ <= band is proven by the caller. Wolfe's algorithm run to convergence gives a point x of
  // conv W, so Q^ >= -dist(0, conv W) >= -|x|: with |x| <= band the origin is on the boundary
  // up to the band and Q^ snaps to 0 (on the Q^ = 0 plateau of a pair hyperplane through the
  // origin, about a third of Algorithm 1's evaluations). Otherwise the hull decides.
  // Two distinct rows closer than the thin threshold (a nearly collapsed cone, nearly repeated
  // contacts) may carry facets through thin simplices, which the hulls below cannot build and
  // their certificates cannot see: Q^ outside is then left to quality_qhull.
  int close = -1;  // not yet known
  const auto has_close_rows = [&] {
    if (close < 0) close = detail::has_close_rows(w, detail::thin_threshold(scale));
    return close == 1;
  };
  const auto signed_outside = [&](Solver bound) -> std::optional<QualityResult> {
    // From a nearby set's active set if there is one (the same point, in fewer steps).
    const bool warm = hint && hint->near_size > 0;
    const MinNormPoint near = detail::min_norm_point(
        w, -HUGE_VAL, warm ? hint->near_points.data() : nullptr, warm ? hint->near_size : 0);
    if (record && near.size <= 6) {
      record->near_size = near.size;
      std::copy(near.simplex, near.simplex + near.size, record->near_points.begin());
      std::copy(near.weights, near.weights + near.size, record->near_weights.begin());
    }
    if (near.x.norm() <= band) return snap_quality(0.0, band, bound, 0);
    if (n > max_hull_points || has_close_rows()) return std::nullopt;
    double q = 0.0;
    int facets = 0;
    Solver solver = Solver::Hull;
    if (!hull_min_offset(poly, w, near, scale, q, facets, solver, record)) return std::nullopt;
    return snap_quality(q, band, solver, facets);
  };

  // Warm starts (see WarmStart): tried first, the cold search below wherever they fail.
  if (hint && hint->kind == WarmStart::Kind::Outside && signed_wanted && n <= max_hull_points &&
      !has_close_rows()) {
    double q = 0.0;
    int facets = 0;
    // The certified facet below zero proves Q^ < 0; the local hull gives its exact value.
    if (warm_min_offset(poly, w, *hint, scale, q, facets))
      return snap_quality(q, band, Solver::LocalHull, facets);
  }
  // From a nearby call's answer: where its facet is this call's answer too (nearby friction
  // values, the nodes of a quadrature), the EPA starts on it and converges in a step or two
  // instead of growing the polytope again.
  if (hint && hint->kind == WarmStart::Kind::Inside && hint->answer_size == 6) {
    bool fits = true;
    for (int v : hint->answer) fits = fits && v >= 0 && v < n;
    int s[7];
    double min_height = 0.0;
    if (fits && detail::simplex_behind_face(w, hint->answer.data(), s) &&
        poly.reset(w.data(), n, s, kVisibleRel * scale, min_height))
      if (auto r = epa()) return r;
  }
  if (hint && hint->kind == WarmStart::Kind::Inside && hint->inner.size() >= 7) {
    bool fits = true;
    for (int v : hint->inner) fits = fits && v >= 0 && v < n;
    double min_height = 0.0;
    if (fits && poly.reset(w.data(), n, hint->inner.data(), kVisibleRel * scale, min_height)) {
      for (size_t t = 7; t < hint->inner.size() && fits; ++t)
        fits = poly.insert(hint->inner[t]) != detail::Polytope6::Insert::Broken;
      // The answer's own certificate: its facet supports W and is the inner polytope's nearest,
      // at lambda > 0, so that polytope (inside conv W) holds the origin and Q >= lambda.
      if (fits)
        if (auto r = epa()) return r;
    }
  }

  // 2. The contact-pair test: a supporting hyperplane through the origin, Q = 0.
  if (has_layout && detail::pair_test_rejects(w, layout))
    return signed_wanted ? signed_outside(Solver::PairTest) : zero_quality(Solver::PairTest);

  // 3. The minimum-norm point.
  const MinNormPoint mn = detail::min_norm_point(w, 0.01 * band);
  // Where the origin is outside, the rows Wolfe's point ended on are the face of conv W nearest
  // the origin (or close to it): the minimum-friction search predicts its threshold from them
  // (threshold.hpp). Only force-closure tests record them, so the other wants' warm starts are
  // unchanged.
  if (record && want == Want::ForceClosure && mn.kind != MinNormPoint::Kind::Inside &&
      mn.size <= 6) {
    record->near_size = mn.size;
    std::copy(mn.simplex, mn.simplex + mn.size, record->near_points.begin());
    std::copy(mn.weights, mn.weights + mn.size, record->near_weights.begin());
  }
  if (mn.kind == MinNormPoint::Kind::Separated)
    return signed_wanted ? signed_outside(Solver::MinNorm) : zero_quality(Solver::MinNorm);
  if (mn.kind == MinNormPoint::Kind::Failed) return std::nullopt;

  // 4. EPA from the minimum-norm simplex (completed to 7 points if the origin is on a face).
  int s[7];
  std::copy(mn.simplex, mn.simplex + mn.size, s);
  if (mn.kind == MinNormPoint::Kind::Touching && !(extend_simplex(w, s, mn.size) > 0.0))
    return std::nullopt;
  double min_height = 0.0;
  if (!poly.reset(w.data(), n, s, kVisibleRel * scale, min_height)) return std::nullopt;
  outside = false;
  if (auto r = epa()) return r;
  if (!outside) return std::nullopt;
  // Q^ <= band by the last facet. With the origin within band of conv W, also Q^ >= -band.
  if (!signed_wanted || mn.x.norm() <= band)
    return snap_quality(0.0, band, Solver::Epa, poly.alive());
  return signed_outside(Solver::Epa);
}

}  // namespace fgrasp
