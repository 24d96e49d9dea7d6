// Wrench sets that span less than R^6 (Q = 0, Q^ = -dist(0, aff W)) and nearly collapsed cones,
// under the rank band of tolerance.hpp: closed forms, CGAL's exact arithmetic on rational inputs,
// and every method against every other.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/QR>

#include "affine_hull.hpp"
#include "exact_hull.hpp"
#include "fgrasp/cone.hpp"
#include "fgrasp/quality.hpp"
#include "fgrasp/tolerance.hpp"
#include "helpers.hpp"

using namespace fgrasp;

namespace {

using Vec6L = Eigen::Matrix<long double, 6, 1>;

// dist(0, p + span(dirs)) in long double (twice-orthogonalised Gram-Schmidt): the closed forms.
double affine_distance(const Vec6& p, const std::vector<Vec6>& dirs) {
  std::vector<Vec6L> basis;
  const auto reduce = [&](Vec6L r) {
    for (int pass = 0; pass < 2; ++pass)
      for (const Vec6L& b : basis) r -= b.dot(r) * b;
    return r;
  };
  for (const Vec6& d : dirs) {
    const Vec6L r = reduce(d.cast<long double>());
    if (r.norm() > 1e-12L * d.norm()) basis.push_back(r / r.norm());
  }
  return static_cast<double>(reduce(p.cast<long double>()).norm());
}

Vec6 wrench(const Vec3& c, const Vec3& f) {
  Vec6 w;
  w << f, c.cross(f);
  return w;
}

// The wrench of the cone's axis and the directions of its plane, as wrench_points builds them.
struct Cone {
  Vec6 axis;
  Vec6 d1, d2;
};

Cone cone_of(const Vec3& c, const Vec3& normal) {
  const Vec3 n = normal.normalized();
  Vec3 t1, t2;
  tangent_frame(n, default_tangent(n), t1, t2);
  return {wrench(c, n), wrench(c, t1), wrench(c, t2)};
}

Grasp grasp_of(const std::vector<Vec3>& contacts, const std::vector<Vec3>& normals) {
  Grasp g;
  g.contacts.resize(static_cast<Index>(contacts.size()), 3);
  g.normals.resize(static_cast<Index>(contacts.size()), 3);
  for (size_t i = 0; i < contacts.size(); ++i) {
    g.contacts.row(static_cast<Index>(i)) = contacts[i].transpose();
    g.normals.row(static_cast<Index>(i)) = normals[i].transpose();
  }
  return g;
}

// Q^ of a flat W by every method, want and layout: each must give qhull's Q^, Q = 0 and no force
// closure. Returns the qhull value.
double every_method(const Wrenches& w, const ContactLayout& layout, double tolerance) {
  const QualityResult qhull = quality_qhull(w);
  CHECK(qhull.status == HullStatus::Flat);
  const double ref = qhull.signed_quality;
  for (Method method : {Method::Auto, Method::Qhull, Method::Fast}) {
    for (const ContactLayout& l : {ContactLayout{}, layout}) {
      INFO("method " << static_cast<int>(method) << ", layout " << (l.contacts != nullptr));
      const QualityResult s = evaluate(w, method, Want::Signed, l);
      CHECK(s.signed_quality == Approx(ref).epsilon(tolerance).margin(tolerance));
      CHECK(evaluate(w, method, Want::Quality, l).quality == 0.0);
      CHECK_FALSE(evaluate(w, method, Want::ForceClosure, l).force_closed);
    }
  }
  return ref;
}

const Vec3 kContact(0.68588196, -0.67348783, 1.44001943);
const Vec3 kNormal(0.55222668, -0.12340998, -0.82450935);

}  // namespace

TEST_CASE("the example contact: -|w| at mu = 0 and 1e-12, the cone's plane at 1e-9, repeated too") {
  const Cone k = cone_of(kContact, kNormal);
  const double point = -k.axis.norm();                          // -1.863176
  const double plane = -affine_distance(k.axis, {k.d1, k.d2});  // -1.618418
  REQUIRE(point == Approx(-1.863176).epsilon(1e-6));
  REQUIRE(plane == Approx(-1.618418).epsilon(1e-6));
  for (int copies : {1, 2}) {
    const Grasp g =
        grasp_of(std::vector<Vec3>(copies, kContact), std::vector<Vec3>(copies, kNormal));
    const ContactLayout layout{g.contacts.data(), copies, 8};
    INFO(copies << " copies");
    for (double mu : {0.0, 1e-12}) {
      INFO("mu " << mu);
      CHECK(every_method(wrench_points(g, mu), layout, 1e-12) == Approx(point).epsilon(1e-12));
    }
    // A cone 1e-9 wide is rounded to ~1e-16 / 1e-9 of its width: its plane is that accurate.
    CHECK(every_method(wrench_points(g, 1e-9), layout, 1e-12) == Approx(plane).epsilon(1e-6));
  }
}

TEST_CASE("a single contact switches from one point to its cone's plane where the band says") {
  // tolerance.hpp: band = 1e-10 * 1.863; the cone's narrower principal direction reaches 1.19 mu
  // from its axis, its wider one (orthogonal to the axis wrench) leaves the distance as it is.
  const Cone k = cone_of(kContact, kNormal);
  const Grasp g = grasp_of({kContact}, {kNormal});
  const ContactLayout layout{g.contacts.data(), 1, 8};
  for (double mu : {1e-11, 5e-11, 1e-10, 1.5e-10}) {
    INFO("mu " << mu);
    CHECK(every_method(wrench_points(g, mu), layout, 1e-12) ==
          Approx(-k.axis.norm()).epsilon(1e-12));
  }
  const double plane = -affine_distance(k.axis, {k.d1, k.d2});
  for (double mu : {1.6e-10, 3e-10, 1e-8, 1e-4, 0.5, 2.0}) {
    INFO("mu " << mu);
    CHECK(every_method(wrench_points(g, mu), layout, 1e-12) ==
          Approx(plane).epsilon(std::max(1e-12, 3e-16 / mu)));
  }
}

TEST_CASE("flat Q^ does not move with the last digits of the input") {
  std::mt19937_64 rng(41);
  std::uniform_int_distribution<int> ulps(-4, 4);
  const auto nudge = [&](double x) {
    for (int u = ulps(rng); u != 0; u += u > 0 ? -1 : 1) x = std::nextafter(x, u > 0 ? 1e3 : -1e3);
    return x;
  };
  for (double mu : {0.0, 1e-12, 1e-9}) {
    const double reference = quality(grasp_of({kContact}, {kNormal}), mu).signed_quality;
    for (int k = 0; k < 100; ++k) {
      Grasp g = grasp_of({kContact, kContact}, {kNormal, kNormal});
      g.contacts = g.contacts.unaryExpr(nudge);
      g.normals = g.normals.unaryExpr(nudge);
      const Wrenches w = wrench_points(g, mu);
      for (Method method : {Method::Qhull, Method::Fast}) {
        INFO("mu " << mu << ", case " << k);
        CHECK(evaluate(w, method, Want::Signed).signed_quality ==
              Approx(reference).epsilon(mu == 1e-9 ? 1e-6 : 1e-12));
      }
    }
  }
}

TEST_CASE("closed forms of dist(0, aff W): a point, a line, one cone's plane, four points") {
  std::mt19937_64 rng(42);
  for (int k = 0; k < 40; ++k) {
    const Grasp g = test::random_grasp(rng, 4);
    std::vector<Vec3> c, n;
    for (int i = 0; i < 4; ++i) {
      c.push_back(g.contacts.row(i).transpose());
      n.push_back(g.normals.row(i).transpose());
    }
    INFO("case " << k);
    const Cone a = cone_of(c[0], n[0]), b = cone_of(c[1], n[1]);
    // One contact: a point at mu = 0, the cone's plane with friction.
    const Grasp one = grasp_of({c[0]}, {n[0]});
    const ContactLayout l1{one.contacts.data(), 1, 8};
    CHECK(every_method(wrench_points(one, 0.0), l1, 1e-12) ==
          Approx(-a.axis.norm()).epsilon(1e-12));
    CHECK(every_method(wrench_points(one, 0.7), l1, 1e-12) ==
          Approx(-affine_distance(a.axis, {a.d1, a.d2})).epsilon(1e-12));
    // Two contacts at mu = 0: the line through their wrenches.
    const Grasp two = grasp_of({c[0], c[1]}, {n[0], n[1]});
    const ContactLayout l2{two.contacts.data(), 2, 8};
    CHECK(every_method(wrench_points(two, 0.0), l2, 1e-12) ==
          Approx(-affine_distance(a.axis, {b.axis - a.axis})).epsilon(1e-12));
    // Four contacts at mu = 0: the 3-D affine hull of four points.
    std::vector<Vec6> dirs;
    for (int i = 1; i < 4; ++i) dirs.push_back(cone_of(c[i], n[i]).axis - a.axis);
    const Grasp four = grasp_of(c, n);
    const ContactLayout l4{four.contacts.data(), 4, 8};
    CHECK(every_method(wrench_points(four, 0.0), l4, 1e-12) ==
          Approx(-affine_distance(a.axis, dirs)).epsilon(1e-11));
    // Two contacts with friction span a 5-D subspace, two at one point the 3-D subspace of the
    // forces there: aff W holds the origin, Q^ = 0.
    CHECK(every_method(wrench_points(two, 0.4), l2, 1e-12) == 0.0);
    const Grasp shared = grasp_of({c[0], c[0]}, {n[0], n[1]});
    CHECK(every_method(wrench_points(shared, 0.4), l2, 1e-12) == 0.0);
  }
}

TEST_CASE("coplanar contacts at mu = 0: forces in the plane, Q^ = -dist(0, aff W)") {
  std::mt19937_64 rng(43);
  std::normal_distribution<double> gauss;
  for (int k = 0; k < 30; ++k) {
    std::vector<Vec3> c, n;
    for (int i = 0; i < 3; ++i) {
      c.emplace_back(gauss(rng), gauss(rng), 0.0);
      n.emplace_back(gauss(rng), gauss(rng), 0.0);
    }
    const Grasp g = grasp_of(c, n);
    const ContactLayout layout{g.contacts.data(), 3, 8};
    const Vec6 p0 = cone_of(c[0], n[0]).axis;
    const double d =
        affine_distance(p0, {cone_of(c[1], n[1]).axis - p0, cone_of(c[2], n[2]).axis - p0});
    INFO("case " << k);
    CHECK(every_method(wrench_points(g, 0.0), layout, 1e-12) == Approx(-d).epsilon(1e-11));
    // A fourth contact in the plane: W fills the 3-D subspace of planar wrenches.
    c.emplace_back(gauss(rng), gauss(rng), 0.0);
    n.emplace_back(gauss(rng), gauss(rng), 0.0);
    const Grasp g4 = grasp_of(c, n);
    CHECK(every_method(wrench_points(g4, 0.0), ContactLayout{g4.contacts.data(), 4, 8}, 1e-12) ==
          0.0);
  }
}

namespace {
// A normal with rational coordinates and a rational unit tangent orthogonal to it (as integer
// vectors over a common denominator): the cone edges n +- mu t1, n +- mu t2 of edges = 4 are then
// rational, and so are their wrenches.
struct RationalFrame {
  int n[3], t[3], d;
};
const RationalFrame kFrames[] = {{{0, 0, 1}, {1, 0, 0}, 1},   {{1, 2, 2}, {2, 1, -2}, 3},
                                 {{2, 3, 6}, {3, -6, 2}, 7},  {{0, 3, 4}, {1, 0, 0}, 5},
                                 {{4, 4, 7}, {8, -1, -4}, 9}, {{-2, -1, 2}, {1, 2, 2}, 3},
                                 {{3, 0, -4}, {0, 1, 0}, 5},  {{6, -2, -3}, {2, 3, 2}, 7},
                                 {{4, 3, 0}, {0, 0, 5}, 5},   {{3, -4, 0}, {0, 0, 5}, 5}};

struct RationalCase {
  Grasp grasp;
  std::vector<test::RationalPoint> points;
};

RationalCase rational_case(const std::vector<std::array<int, 3>>& contacts,
                           const std::vector<int>& frames, int mu_num, int mu_den) {
  using test::Rational;
  RationalCase r;
  const Index m = static_cast<Index>(contacts.size());
  r.grasp.contacts.resize(m, 3);
  r.grasp.normals.resize(m, 3);
  r.grasp.tangents = Points3(m, 3);
  const Rational mu(mu_num, mu_den);
  for (Index i = 0; i < m; ++i) {
    const RationalFrame& f = kFrames[frames[static_cast<size_t>(i)]];
    Rational c[3], n[3], t1[3];
    for (int k = 0; k < 3; ++k) {
      r.grasp.contacts(i, k) = contacts[static_cast<size_t>(i)][k];
      r.grasp.normals(i, k) = f.n[k];
      (*r.grasp.tangents)(i, k) = f.t[k];
      c[k] = contacts[static_cast<size_t>(i)][k];
      n[k] = Rational(f.n[k], f.d);
      t1[k] = Rational(f.t[k], f.d);
    }
    const Rational t2[3] = {n[1] * t1[2] - n[2] * t1[1], n[2] * t1[0] - n[0] * t1[2],
                            n[0] * t1[1] - n[1] * t1[0]};
    // The edges in wrench_points' order: phi = 0, pi/2, pi, 3 pi/2.
    const Rational* dirs[4] = {t1, t2, t1, t2};
    for (int j = 0; j < 4; ++j) {
      const Rational s = j < 2 ? mu : -mu;
      Rational fj[3];
      for (int k = 0; k < 3; ++k) fj[k] = n[k] + s * dirs[j][k];
      test::RationalPoint p;
      for (int k = 0; k < 3; ++k) p[k] = fj[k];
      p[3] = c[1] * fj[2] - c[2] * fj[1];
      p[4] = c[2] * fj[0] - c[0] * fj[2];
      p[5] = c[0] * fj[1] - c[1] * fj[0];
      r.points.push_back(p);
    }
  }
  return r;
}
}  // namespace

TEST_CASE("flat rational wrench sets: Q^ is CGAL's exact -dist(0, aff W) to 1e-12, every method") {
  std::mt19937_64 rng(44);
  std::uniform_int_distribution<int> coord(-3, 3), frame(0, 7), mu_pick(0, 3), kind(0, 5);
  std::uniform_int_distribution<int> in_plane(8, 9);
  const int mus[4][2] = {{1, 2}, {1, 4}, {3, 8}, {1, 1}};
  int with_offset = 0, through_origin = 0, tiny_cases = 0;
  for (int k = 0; k < 160; ++k) {
    // 0: one contact with friction (a plane); 1: m <= 6 contacts at mu = 0 (points);
    // 2: one contact repeated; 3: two contacts at one point; 4: two contacts with friction;
    // 5: contacts and normals in the plane z = 0 at mu = 0.
    const int which = kind(rng);
    const int m = which == 1 ? 1 + k % 6 : which == 5 ? 3 + k % 2 : which == 0 ? 1 : 2;
    std::vector<std::array<int, 3>> c(static_cast<size_t>(m));
    std::vector<int> f(static_cast<size_t>(m));
    for (int i = 0; i < m; ++i) {
      c[static_cast<size_t>(i)] = {coord(rng), coord(rng), which == 5 ? 0 : coord(rng)};
      f[static_cast<size_t>(i)] = which == 5 ? in_plane(rng) : frame(rng);
    }
    if (which == 2 || which == 3) c[1] = c[0];
    if (which == 2) f[1] = f[0];
    const bool frictionless = which == 1 || which == 5;
    // Every fourth case of those, a cone 2^-40 wide, far below the band: each cone is its axis.
    const bool tiny = k % 4 == 3 && which <= 2;
    const auto& mu = mus[mu_pick(rng)];
    const bool exact_frictionless = frictionless || tiny;
    const RationalCase r =
        rational_case(c, f, exact_frictionless ? 0 : mu[0], exact_frictionless ? 1 : mu[1]);
    int dimension = 0;
    const double exact =
        std::sqrt(CGAL::to_double(test::exact_affine_distance2(r.points, &dimension)));
    REQUIRE(dimension < 6);
    tiny_cases += tiny;
    const double mu_double = tiny           ? std::ldexp(1.0, -40)
                             : frictionless ? 0.0
                                            : static_cast<double>(mu[0]) / mu[1];
    const Wrenches w = wrench_points(r.grasp, mu_double, WrenchOptions{4, 1.0});
    const ContactLayout layout{r.grasp.contacts.data(), m, 4};
    INFO("case " << k << ": kind " << which << ", m " << m << ", mu " << mu_double << ", exact dim "
                 << dimension << ", dist " << exact);
    CHECK(detail::analyse_affine_hull(w, rank_tolerance(w)).dimension == dimension);
    const double got = every_method(w, layout, 1e-12);
    if (exact <= quality_tolerance(w)) {
      ++through_origin;
      CHECK(got == 0.0);
    } else {
      ++with_offset;
      CHECK(got == Approx(-exact).epsilon(1e-12));
    }
  }
  CHECK(with_offset > 30);
  CHECK(through_origin > 20);
  CHECK(tiny_cases > 10);
}

TEST_CASE("nearly collapsed cones of seven contacts: the fast path gives qhull's Q^") {
  // Four contacts at one point, edges = 6: at mu = 1e-12 every cone is within the band of a point
  // (one row stands for each), at 1e-9 the cones are resolved and their thin facets are qhull's.
  int outside = 0;
  for (int seed = 0; seed < 40; ++seed) {
    std::mt19937_64 rng(static_cast<unsigned>(seed) + 4500u);
    Grasp g = test::random_grasp(rng, 7);
    for (int i = 1; i < 4; ++i) g.contacts.row(i) = g.contacts.row(0);
    const ContactLayout layout{g.contacts.data(), 7, 6};
    for (double mu : {1e-12, 1e-9}) {
      const Wrenches w = wrench_points(g, mu, WrenchOptions{6, 1.0});
      const QualityResult ref = evaluate(w, Method::Qhull, Want::Signed);
      outside += ref.signed_quality < 0.0;
      INFO("seed " << seed << ", mu " << mu);
      for (Method method : {Method::Auto, Method::Fast})
        for (const ContactLayout& l : {ContactLayout{}, layout}) {
          CHECK(evaluate(w, method, Want::Signed, l).signed_quality ==
                Approx(ref.signed_quality).margin(1e-9));
          CHECK(evaluate(w, method, Want::Quality, l).quality == Approx(ref.quality).margin(1e-9));
        }
    }
  }
  CHECK(outside > 40);
}

TEST_CASE("tiny friction on random grasps: every method gives the same Q^") {
  std::mt19937_64 rng(45);
  for (int k = 0; k < 300; ++k) {
    const int m = 3 + k % 5;
    const Grasp g = test::random_grasp(rng, m);
    const double mu = k % 3 == 0 ? 1e-12 : k % 3 == 1 ? 1e-11 : 1e-10;
    const WrenchOptions o{4 + 2 * (k % 3), 1.0};
    const Wrenches w = wrench_points(g, mu, o);
    const ContactLayout layout{g.contacts.data(), m, o.edges};
    const QualityResult ref = evaluate(w, Method::Qhull, Want::Signed);
    INFO("case " << k << ", m " << m << ", mu " << mu);
    for (Method method : {Method::Auto, Method::Fast})
      CHECK(evaluate(w, method, Want::Signed, layout).signed_quality ==
            Approx(ref.signed_quality).margin(1e-9));
  }
}

TEST_CASE("the affine hull keeps a direction only where some wrench lies beyond the band") {
  const double band = 1e-10;
  Wrenches w = Wrenches::Zero(4, 6);
  w.col(0).setConstant(2.0);  // all at (2, 0, ..., 0) ...
  w(1, 1) = 3.0;              // ... but one row 3 away along e_1
  w(2, 2) = 0.9 * band;       // and one within the band along e_2
  const detail::AffineHull a = detail::analyse_affine_hull(w, band);
  CHECK(a.dimension == 1);
  CHECK(a.offset == Approx(2.0).epsilon(1e-12));  // the line through (2, t, 0, ...) misses 0 by 2
  w(2, 2) = 3.0 * band;                           // now it counts
  CHECK(detail::analyse_affine_hull(w, band).dimension == 2);
  CHECK(detail::analyse_affine_hull(Wrenches(0, 6), band).dimension == 0);
}

TEST_CASE("rows closer than the band stand for their centroid; exact duplicates change nothing") {
  std::mt19937_64 rng(46);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Wrenches w = Wrenches::NullaryExpr(6, 6, [&] { return unit(rng); });
  w.row(3) = w.row(1);  // an exact duplicate
  w.row(4) = w.row(0);
  w(4, 5) += 1e-11;  // a near one
  w.row(5) = w.row(4);
  w(5, 2) += 1e-11;  // near 4 and 0: one component {0, 4, 5}
  Wrenches out;
  REQUIRE(detail::merge_close_rows(w, 1e-10, out));
  const Eigen::RowVectorXd centroid = (w.row(0) + w.row(4) + w.row(5)) / 3.0;
  for (const Index i : {0, 4, 5}) CHECK((out.row(i) - centroid).norm() < 1e-15);
  CHECK(out.row(4) == out.row(0));
  CHECK(out.row(5) == out.row(0));
  CHECK(out.row(1) == w.row(1));
  CHECK(out.row(2) == w.row(2));
  CHECK(out.row(3) == w.row(3));
  CHECK(detail::has_close_rows(w, 1e-10));
  // The components do not depend on the rows' order (the old first-row rule did).
  const std::vector<Index> perm = {5, 2, 4, 1, 3, 0};
  Wrenches permuted(6, 6), out_permuted;
  for (Index i = 0; i < 6; ++i) permuted.row(i) = w.row(perm[static_cast<size_t>(i)]);
  REQUIRE(detail::merge_close_rows(permuted, 1e-10, out_permuted));
  for (Index i = 0; i < 6; ++i)
    CHECK((out_permuted.row(i) - out.row(perm[static_cast<size_t>(i)])).norm() < 1e-15);
  w.row(4) = w.row(0);
  w.row(5) = w.row(0);
  CHECK_FALSE(detail::merge_close_rows(w, 1e-10, out));
  CHECK_FALSE(detail::has_close_rows(w, 1e-10));
}

TEST_CASE("merged rows end up farther apart than the band, centroids included") {
  // a and b are 0.9 r apart, c is 1.03 r from both but 0.93 r from their centroid: one pass
  // leaves (a + b) / 2 and c within the band; the merge goes on until they are one point.
  const double r = 1e-10;
  Wrenches w = Wrenches::Zero(4, 6);
  w.col(5).setConstant(1.0);
  w(1, 0) = 0.9 * r;
  w(2, 0) = 0.45 * r;
  w(2, 1) = 0.93 * r;
  w(3, 2) = 1.0;  // far from the others: untouched
  Wrenches out;
  REQUIRE(detail::merge_close_rows(w, r, out));
  const Eigen::RowVectorXd centroid = w.topRows(3).colwise().mean();
  for (Index i = 0; i < 3; ++i) CHECK((out.row(i) - centroid).norm() < 1e-15);
  CHECK(out.row(3) == w.row(3));
  CHECK_FALSE(detail::has_close_rows(out, r));
}

namespace {
// Seven contacts whose cones (l = 9) nearly collapse at small mu: two facets of conv W next to
// one contact share a ridge and lie within 1e-11 of each other's points, yet their offsets differ
// by 1.2e-6. Q^ by the exact hull (CGAL, the rows read exactly), printed with %.17g.
Grasp collapsed_cones_case() {
  Grasp g;
  g.contacts.resize(7, 3);
  g.normals.resize(7, 3);
  g.tangents = Points3(7, 3);
  g.contacts << -0.65771747068091801, 0.27534025037003601, -0.39349972280246648,
      0.82348181539098386, -1.5620530620561937, -0.78355294750480109, 1.2509901946595658,
      -0.020286332556696644, 1.2488070270213834, -0.89583575986211283, -0.47321952910644816,
      -0.10280176857511705, 0.24281865024612187, -1.6384855289781062, -0.48716140884657505,
      -0.65138671148262706, 0.32373726147893572, -0.82108939959148219, -0.66753662800499158,
      -1.7393773485259394, -0.11464663404075051;
  g.normals << 0.93899203565405498, -0.090860846024702346, -0.33172015862459947,
      -0.91036456526891485, 0.20690544988621642, 0.35836642296694321, -0.97201943682077396,
      -0.1357680796094545, -0.19169048750990811, -0.6041080405293584, 0.57910131785359065,
      0.54744418804843809, 0.55373301262352304, 0.31547213222374082, -0.77062123285118733,
      -0.19234337217937392, -0.64517199913444767, 0.73943026629394004, -0.89180490599907503,
      0.34450081268291338, -0.29326302135931348;
  *g.tangents << -0.0969747050397987, 0.85540216960346782, -0.5088054980246618,
      -0.14011056546843398, -0.96899172286541768, 0.20352904083305959, -0.20979329022167253,
      0.86884177408334173, 0.44844257936292881, 0.016985197482111396, -0.67745223899201934,
      0.73537063236927935, -0.18593977604793627, 0.94893237287704935, 0.2548602585519677,
      0.3552568904954877, -0.74817029419534631, -0.56038714531931055, -0.0056139339808641631,
      -0.65658595438140821, -0.75423031512550187;
  return g;
}

// Beside nearly collapsed cones the planes of thin simplices carry rounding beyond the
// certificates' slack; the fast path stays within the band of the exact Q^
// (docs/algorithms/fast-quality.md, "Degenerate input and fallbacks"), relative to max(1, max|w|).
constexpr double kThinFacetRel = kQualityRelTol;
}  // namespace

TEST_CASE("nearly collapsed cones beside a thin facet: the fast Q^ is the exact hull's") {
  const Grasp g = collapsed_cones_case();
  const ContactLayout layout{g.contacts.data(), 7, 9};
  const struct {
    double mu, exact;
  } cases[] = {{1e-7, -0.10587683168513737}, {1e-6, -0.10587619280159882},
               {3e-6, -0.10587477306374804}, {1e-5, -0.10586980401761614},
               {3e-5, -0.10585560704093977}, {1e-4, -0.10580592103605765}};
  for (const auto& c : cases) {
    const Wrenches w = wrench_points(g, c.mu, WrenchOptions{9, 1.0});
    const double slack = kThinFacetRel * std::max(1.0, w.rowwise().norm().maxCoeff());
    INFO("mu " << c.mu);
    // The case the fast path got wrong (by 1.2e-6, the neighbouring facet's offset): its exact
    // value is recomputed here, the others are the oracle's recorded values.
    if (c.mu == 1e-6)
      CHECK(test::exact_oracle(w).signed_quality == Approx(c.exact).epsilon(0).margin(1e-15));
    for (Method method : {Method::Auto, Method::Fast, Method::Qhull})
      for (const ContactLayout& l : {ContactLayout{}, layout})
        CHECK(evaluate(w, method, Want::Signed, l).signed_quality ==
              Approx(c.exact).epsilon(0).margin(slack));
  }
}

TEST_CASE("nearly collapsed cones of random grasps: fast Q^ within its slack of the exact hull") {
  // Seven contacts, l = 9, mu log-uniform in [1e-7, 1e-4]: rows from about the thin threshold
  // apart up to well-resolved cones. Where fast and qhull differ by more than the slack, CGAL's
  // exact hull referees, and the fast path must match it.
  std::mt19937_64 rng(47);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> unit;
  int refereed = 0;
  for (int k = 0; k < 400; ++k) {
    Grasp g = test::random_grasp(rng, 7);
    g.tangents = Points3(7, 3);
    for (int i = 0; i < 7; ++i) g.tangents->row(i) << gauss(rng), gauss(rng), gauss(rng);
    const double mu = std::pow(10.0, -7.0 + 3.0 * unit(rng));
    const Wrenches w = wrench_points(g, mu, WrenchOptions{9, 1.0});
    const ContactLayout layout{g.contacts.data(), 7, 9};
    const double slack = kThinFacetRel * std::max(1.0, w.rowwise().norm().maxCoeff());
    const double ref = evaluate(w, Method::Qhull, Want::Signed).signed_quality;
    INFO("case " << k << ", mu " << mu);
    for (Method method : {Method::Auto, Method::Fast}) {
      const double q = evaluate(w, method, Want::Signed, layout).signed_quality;
      if (std::abs(q - ref) <= slack) continue;
      ++refereed;
      CHECK(q == Approx(test::exact_oracle(w).signed_quality).epsilon(0).margin(slack));
    }
  }
  CHECK(refereed <= 2);  // a referee costs seconds; qhull is as close as this nearly always
}

namespace {
// Six contacts at three points, two of them the same contact with different tangents, at
// mu = 1e-9: a full-dimensional set whose thin directions are ~1e-9 wide. Rotated by R and moved
// by s, its raw hull defeated every qhull option set (Q^ fell back to the thinnest-direction
// guess, -0.0029 against the exact hull's -0.2864), and the first-row merge of the two
// interleaved cones depended on the rows' order.
Grasp repeated_contacts_case() {
  Grasp g;
  g.contacts.resize(6, 3);
  g.normals.resize(6, 3);
  g.tangents = Points3(6, 3);
  const double p[3] = {1.0190018981163276, -0.8317536476853743, 1.2538802351266158};
  const double n0[3] = {-0.7920398823718979, 0.33627256856664356, -0.509503272179779};
  const double n1[3] = {0.19791795347278887, 0.821082679615253, -0.535398652341392};
  const double n2[3] = {0.9096082967630765, 0.1430889817552856, 0.39004908634684743};
  g.contacts << 0.25849922707680106, 0.5927785748319908, -0.28267398613305106, 1.8666464753199645,
      0.34225344468516355, 0.03525852372435293, p[0], p[1], p[2], p[0], p[1], p[2], p[0], p[1],
      p[2], p[0], p[1], p[2];
  g.normals << n0[0], n0[1], n0[2], n1[0], n1[1], n1[2], n2[0], n2[1], n2[2], n2[0], n2[1], n2[2],
      n1[0], n1[1], n1[2], n0[0], n0[1], n0[2];
  *g.tangents << 0.21958210749859838, -0.6218183801007537, -0.7517483623097215, 0.7172761920027144,
      -0.4935912473054879, -0.49181555990990955, -0.267272206520433, 0.9203011494247675,
      0.28567702390838323, -0.07410382040338945, 0.9796432890083769, -0.18656808436190767,
      -0.4422100258796158, -0.41267059107162296, -0.7963374135855649, -0.4583319091254999,
      -0.8788571907912257, 0.13244583523814388;
  return g;
}
}  // namespace

TEST_CASE("repeated contacts at tiny mu: Q^ is invariant under rigid motions and permutations") {
  const Grasp g = repeated_contacts_case();
  Eigen::Matrix3d r;
  r << 0.3240912733417903, 0.8141287861071285, 0.48182898021541903, 0.6430360734772562,
      0.1839905969647399, -0.743405722627632, -0.6938800002526735, 0.5507647227812364,
      -0.4638844310699141;
  const Eigen::RowVector3d s(-0.8295904637359715, 0.3943074491735725, 1.3669192090869875);
  Grasp moved = g;
  moved.contacts = (g.contacts * r.transpose()).rowwise() + s;
  moved.normals = g.normals * r.transpose();
  *moved.tangents = *g.tangents * r.transpose();
  moved.center = s.transpose();
  const std::vector<Index> perm = {5, 2, 0, 4, 1, 3};
  Grasp permuted = g;
  for (Index i = 0; i < 6; ++i) {
    const Index j = perm[static_cast<size_t>(i)];
    permuted.contacts.row(i) = g.contacts.row(j);
    permuted.normals.row(i) = g.normals.row(j);
    permuted.tangents->row(i) = g.tangents->row(j);
  }
  const double mu = 1e-9;
  const WrenchOptions options{12, 1.0};
  const Wrenches w = wrench_points(g, mu, options);
  const double expected = quality_qhull(w).signed_quality;
  // The exact hull of the rows themselves, test::exact_oracle(w) printed with %.17g (recorded:
  // CGAL's recursive visibility search overflows the stack under ASan on 72 rows). The
  // interleaved cones' edges lie 1e-10 apart; their centroids move Q^ by less than the ~1e-7
  // relative conditioning of 1e-9-thin facets; the first-row merge moved it by 2.3e-4.
  CHECK(expected == Approx(-0.28637310671711674).epsilon(1e-6));
  for (const Grasp* other : {&moved, &permuted}) {
    const Wrenches wo = wrench_points(*other, mu, options);
    const QualityResult q = quality_qhull(wo);
    CHECK(q.status != HullStatus::Failed);
    CHECK(q.signed_quality == Approx(expected).epsilon(1e-6));
    for (Method method : {Method::Auto, Method::Fast})
      CHECK(evaluate(wo, method, Want::Signed).signed_quality == Approx(expected).epsilon(1e-6));
  }
}

TEST_CASE("a grasp whose merges cycle in qhull ends within the merge budget with the hull's Q^") {
  // Seven contacts, four at one point, 10 edges, mu = 1e-9 (the soak's batch 103, moved): qhull's
  // merged defaults cycle forever in qh_flippedmerges on these 70 points ("Q12" did not finish in
  // 10 s either); "C-0" builds the hull. The grasp before the rigid motion gives the same
  // -0.225463050 through "qhull".
  Grasp g;
  g.contacts.resize(7, 3);
  g.normals.resize(7, 3);
  Points3 t(7, 3);
  g.contacts << -0.7167254152512439, -1.334692965192278, 2.73534152324809,  //
      -0.7167254152512439, -1.334692965192278, 2.73534152324809,            //
      -0.7167254152512439, -1.334692965192278, 2.73534152324809,            //
      -0.7167254152512439, -1.334692965192278, 2.73534152324809,            //
      0.15687021224832942, -1.258216264352718, 0.16739295472665505,         //
      0.5612721357633768, -0.4177979629913713, 1.791543050445132,           //
      -1.0174007380799637, -2.149079453601656, 0.9268801006402285;
  g.normals << 0.8069938597047006, -0.3849588385773698, -0.4478477453332466,  //
      0.12497849733159251, -0.47424011035243974, -0.8714795998402044,         //
      0.6440512805731161, 0.6353579966856748, -0.42604948543531357,           //
      0.17460587118175583, 0.7251056097592964, 0.6661341039493919,            //
      0.34297319208482674, 0.9209137033090018, -0.18516841136879794,          //
      0.6379292267548619, -0.6481092408110556, 0.41593354472470884,           //
      -0.08499428470591873, -0.9899647962822387, 0.11289673905474396;
  t << 0.4063826602873211, -0.1882581826012616, 0.8940984230505442,  //
      -0.6975186188776817, -0.666656396432688, 0.2627489779511117,   //
      0.414537771716575, 0.178211458076696, 0.8924119631820469,      //
      0.059352920346310505, 0.6675455799270549, -0.742199521399884,  //
      -0.7759471727228896, 0.3888530164105521, 0.4966883497443531,   //
      0.7523258876393859, 0.4091363336344879, -0.516346026698898,    //
      0.26765705261156175, 0.08645710641045683, 0.9596274646645032;
  g.tangents = t;
  g.center << -0.8892542697929601, -1.0592517173879057, 1.069855012326436;
  const Wrenches w = wrench_points(g, 1e-9, WrenchOptions{10, 1.0});
  const ContactLayout layout{g.contacts.data(), 7, 10};
  const QualityResult ref = evaluate(w, Method::Qhull, Want::Signed);
  CHECK(ref.status == HullStatus::Retried);
  CHECK(ref.signed_quality == Approx(-0.225463050).margin(1e-8));
  for (Method method : {Method::Auto, Method::Fast})
    CHECK(evaluate(w, method, Want::Signed, layout).signed_quality ==
          Approx(ref.signed_quality).margin(1e-9));
}

TEST_CASE("affine weights on a hyperplane: the reduced QR gives the decomposition's least norm") {
  // Points on <u, x> = lambda spanning it (6, 7, 11 and 16 of them: simplex facets and facets
  // holding whole cones), or only a 4-D part of it (the fallback), at offsets of both signs and
  // near 0. The reference: the complete orthogonal decomposition of the full 7 x k system.
  std::mt19937_64 rng(29);
  std::normal_distribution<double> normal;
  int compared = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Index k = std::vector<Index>{6, 7, 11, 16}[static_cast<size_t>(trial % 4)];
    const double lambda =
        std::vector<double>{1.3, -0.4, 1e-4, -2e-3}[static_cast<size_t>(trial / 4 % 4)];
    const bool spanning = trial % 5 != 0;
    Vec6 u;
    for (int c = 0; c < 6; ++c) u(c) = normal(rng);
    u.normalize();
    // An orthonormal basis of u's complement (the first `span` directions are used).
    Eigen::Matrix<double, 6, 6> frame = Eigen::Matrix<double, 6, 6>::Identity();
    frame.col(0) = u;
    const Eigen::HouseholderQR<Eigen::Matrix<double, 6, 6>> qr(frame);
    const Eigen::Matrix<double, 6, 6> q = qr.householderQ();
    const int span = spanning ? 5 : 4;
    Wrenches w(k + 2, 6);
    for (Index r = 0; r < w.rows(); ++r) {
      Vec6 x = lambda * u;
      for (int d = 1; d <= span; ++d) x += normal(rng) * q.col(d);
      w.row(r) = x.transpose();
    }
    std::vector<Index> on;
    for (Index r = 1; r <= k; ++r) on.push_back(r);  // not all rows: the indices matter
    const Vec6 target = lambda * u;
    const Eigen::VectorXd beta = detail::affine_weights(w, on, target);
    Eigen::MatrixXd a(7, k);
    for (Index c = 0; c < k; ++c) {
      a.col(c).head<6>() = w.row(on[static_cast<size_t>(c)]).transpose();
      a(6, c) = 1.0;
    }
    Eigen::Matrix<double, 7, 1> b;
    b << target, 1.0;
    const Eigen::VectorXd reference = a.completeOrthogonalDecomposition().solve(b);
    REQUIRE(beta.size() == k);
    CHECK((beta - reference).norm() <= 1e-9 * (1.0 + reference.norm()));
    if (spanning) {
      CHECK((a * beta - b).norm() <= 1e-9 * (1.0 + b.norm()));
      ++compared;
    }
  }
  CHECK(compared == 320);
}
