// CGAL's d-dimensional hull over exact rationals as the oracle for force closure and Q^.
// Wrench sets are built from integer contacts, axis normals and 4-edge cones with dyadic mu, so
// every coordinate is exact in doubles and the degenerate cases (facets through the origin,
// coplanar contacts, flat sets) are exactly degenerate, as in real data before rounding.
#include <catch2/catch.hpp>
#include <random>
#include <vector>

#include "exact_hull.hpp"
#include "fgrasp/quality.hpp"

using namespace fgrasp;

namespace {
using test::exact_oracle;
using test::Oracle;

// Exact 4-edge cone wrenches: f = n + mu * (+-t1 or +-t2) for axis n, t1, t2.
Wrenches exact_wrenches(const std::vector<Vec3>& contacts, const std::vector<int>& normal_axes,
                        double mu) {
  Wrenches w(4 * contacts.size(), 6);
  for (size_t i = 0; i < contacts.size(); ++i) {
    const int axis = normal_axes[i] % 3;
    const double sign = normal_axes[i] < 3 ? 1.0 : -1.0;
    const Vec3 n = sign * Vec3::Unit(axis);
    const Vec3 t1 = Vec3::Unit((axis + 1) % 3), t2 = Vec3::Unit((axis + 2) % 3);
    const Vec3 edges[4] = {n + mu * t1, n + mu * t2, n - mu * t1, n - mu * t2};
    for (int j = 0; j < 4; ++j) {
      w.row(4 * i + j).head<3>() = edges[j].transpose();
      w.row(4 * i + j).tail<3>() = contacts[i].cross(edges[j]).transpose();
    }
  }
  return w;
}
}  // namespace

TEST_CASE("force closure and Q^ agree with an exact hull on exactly degenerate wrench sets") {
  std::mt19937_64 rng(21);
  std::uniform_int_distribution<int> coord(-2, 2), axis(0, 5), count(3, 4), mu_pick(0, 2);
  const double mus[3] = {0.5, 1.0, 2.0};
  int boundary = 0, inside = 0, outside = 0, flat = 0;
  for (int k = 0; k < 150; ++k) {
    const int m = count(rng);
    std::vector<Vec3> c(m);
    std::vector<int> a(m);
    for (int i = 0; i < m; ++i) {
      c[i] = Vec3(coord(rng), coord(rng), coord(rng));
      a[i] = axis(rng);
    }
    const Wrenches w = exact_wrenches(c, a, mus[mu_pick(rng)]);
    const Oracle o = exact_oracle(w);
    const QualityResult r = quality_qhull(w);
    INFO("case " << k);
    if (o.dimension < 6) {
      ++flat;
      REQUIRE(r.status == HullStatus::Flat);
      REQUIRE(r.quality == 0.0);
      REQUIRE(r.signed_quality <= 0.0);
      continue;
    }
    REQUIRE(r.status != HullStatus::Flat);
    if (o.side == CGAL::ON_BOUNDARY) {
      ++boundary;
      REQUIRE(r.signed_quality == 0.0);
      REQUIRE(r.quality == 0.0);
      REQUIRE_FALSE(r.force_closed);
    } else if (o.side == CGAL::ON_BOUNDED_SIDE) {
      ++inside;
      REQUIRE(r.force_closed);
      REQUIRE(r.quality == Approx(o.signed_quality).margin(1e-12));
    } else {
      ++outside;
      REQUIRE_FALSE(r.force_closed);
      REQUIRE(r.signed_quality == Approx(o.signed_quality).margin(1e-12));
    }
  }
  // The sample must exercise every class, or the test proves little.
  CHECK(boundary > 0);
  CHECK(inside > 0);
  CHECK(outside > 0);
  CHECK(flat > 0);
}
