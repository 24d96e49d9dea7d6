#pragma once
// CGAL's d-dimensional hull over exact rationals of the very same doubles: the oracle for force
// closure and Q^ in the C++ tests; and dist(0, aff P) of rational points, exactly.
#include <CGAL/Cartesian_d.h>
#include <CGAL/Convex_hull_d.h>
#include <CGAL/Gmpq.h>

#include <array>
#include <cmath>
#include <vector>

#include "fgrasp/types.hpp"

namespace fgrasp::test {
using Kernel = CGAL::Cartesian_d<CGAL::Gmpq>;
using Hull = CGAL::Convex_hull_d<Kernel>;
using PointD = Kernel::Point_d;

struct Oracle {
  int dimension;            // affine dimension of conv W
  CGAL::Bounded_side side;  // where the origin lies (for full-dimensional hulls)
  double signed_quality;    // min over facets of the signed distance, if full-dimensional
};

inline Oracle exact_oracle(const Wrenches& w) {
  Hull hull(6);
  std::vector<CGAL::Gmpq> coords(6);
  CGAL::Gmpq centroid[6];
  for (Index i = 0; i < w.rows(); ++i) {
    for (int k = 0; k < 6; ++k) {
      coords[k] = CGAL::Gmpq(w(i, k));
      centroid[k] += coords[k];
    }
    hull.insert(PointD(6, coords.begin(), coords.end()));
  }
  Oracle o{hull.current_dimension(), CGAL::ON_UNBOUNDED_SIDE, 0.0};
  if (o.dimension < 6) return o;
  const std::vector<CGAL::Gmpq> origin(6);
  o.side = hull.bounded_side(PointD(6, origin.begin(), origin.end()));
  double best = HUGE_VAL;
  for (auto f : hull.all_facets()) {
    const auto h = hull.hyperplane_supporting(f);
    // h(x) = sum_k a_k x_k + a_6; the hull lies on the side where h(centroid) has its sign.
    CGAL::Gmpq at_centroid = h.coefficient(6) * CGAL::Gmpq(static_cast<int>(w.rows()));
    double norm2 = 0.0;
    for (int k = 0; k < 6; ++k) {
      at_centroid += h.coefficient(k) * centroid[k];
      norm2 += CGAL::to_double(h.coefficient(k)) * CGAL::to_double(h.coefficient(k));
    }
    const double lambda = CGAL::to_double(h.coefficient(6)) / std::sqrt(norm2) *
                          (CGAL::sign(at_centroid) > 0 ? 1.0 : -1.0);
    best = std::min(best, lambda);
  }
  o.signed_quality = best;
  return o;
}

using Rational = CGAL::Gmpq;
using RationalPoint = std::array<Rational, 6>;

inline Rational dot(const RationalPoint& a, const RationalPoint& b) {
  Rational s;
  for (int k = 0; k < 6; ++k) s += a[k] * b[k];
  return s;
}

/// dist(0, aff P)^2 of rational points, exact: Gram-Schmidt over the rationals (no square roots)
/// on the differences p_i - p_0, then the residual of p_0. `dimension` gets dim aff P.
inline Rational exact_affine_distance2(const std::vector<RationalPoint>& p, int* dimension) {
  std::vector<RationalPoint> basis;
  const auto reduce = [&](RationalPoint r) {
    for (const RationalPoint& b : basis) {
      const Rational c = dot(r, b) / dot(b, b);
      for (int k = 0; k < 6; ++k) r[k] -= c * b[k];
    }
    return r;
  };
  for (size_t i = 1; i < p.size(); ++i) {
    RationalPoint d;
    for (int k = 0; k < 6; ++k) d[k] = p[i][k] - p[0][k];
    d = reduce(d);
    if (CGAL::sign(dot(d, d)) != CGAL::ZERO) basis.push_back(d);
  }
  if (dimension) *dimension = static_cast<int>(basis.size());
  const RationalPoint r = reduce(p[0]);
  return dot(r, r);
}

}  // namespace fgrasp::test
