// The fast exact path against the qhull oracle (Method::Qhull) on seeded grasps of every kind:
// random D(2), force-closed only, exactly and nearly degenerate; 2 to 6 contacts, l = 4..16,
// with and without centre and torque scale.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <vector>

#include "exact_hull.hpp"
#include "fast_quality.hpp"
#include "fgrasp/batch.hpp"
#include "fgrasp/tolerance.hpp"
#include "helpers.hpp"
#include "min_norm_point.hpp"

using namespace fgrasp;

namespace {

// The exact referee for the rare cases where fast and qhull differ by more than 1e-9. Returns Q^
// (nullopt if conv W is flat, where the qhull policy is the reference by definition).
std::optional<double> exact_signed_quality(const Wrenches& w) {
  const test::Oracle o = test::exact_oracle(w);
  if (o.dimension < 6) return std::nullopt;
  return o.signed_quality;
}

struct Case {
  Grasp grasp;
  double mu = 0.5;
  WrenchOptions options;
};

struct Tally {
  int cases = 0, force_closed = 0, band_disagreements = 0;
  int qhull_off = 0;  // qhull itself was off by > 1e-9 from the exact hull; fast was right
  double worst_signed = 0.0, worst_quality = 0.0;
  std::map<Solver, int> solvers;  // who answered Want::Signed
  std::vector<std::string> failures;
};

// Compares every fast method and want with the qhull oracle on one case.
void compare(const Case& c, Tally& t) {
  const Wrenches w = wrench_points(c.grasp, c.mu, c.options);
  // Soft contacts get no layout: the pair test and the two-contact shortcut are point-only.
  const ContactLayout layout =
      c.options.contact.type == ContactType::Point
          ? ContactLayout{c.grasp.contacts.data(), c.grasp.contacts.rows(), c.options.edges}
          : ContactLayout{};
  const QualityResult ref = evaluate(w, Method::Qhull, Want::Signed, layout);
  const double band = quality_tolerance(w);
  ++t.cases;
  if (ref.force_closed) ++t.force_closed;
  const auto snap = [&](double q) { return std::abs(q) <= band ? 0.0 : q; };
  std::optional<double> exact;
  bool refereed = false;
  // Auto runs the same code as Fast for these sizes, so its Q^ is only spot-checked.
  for (Method method : {Method::Auto, Method::Fast}) {
    const bool full = method == Method::Fast || t.cases % 8 == 0;
    const QualityResult s = evaluate(w, method, full ? Want::Signed : Want::Quality, layout);
    const QualityResult q = evaluate(w, method, Want::Quality, layout);
    const QualityResult f = evaluate(w, method, Want::ForceClosure, layout);
    // Without the layout (no pair test), on every fourth case.
    const QualityResult plain = t.cases % 4 == 0 ? evaluate(w, method, Want::Signed) : s;
    if (method == Method::Fast) ++t.solvers[s.solver];
    double ds = full ? std::abs(s.signed_quality - ref.signed_quality) : 0.0;
    double dp = full ? std::abs(plain.signed_quality - ref.signed_quality) : 0.0;
    double dq = std::abs(q.quality - ref.quality);
    bool fc_agree = s.force_closed == ref.force_closed && q.force_closed == ref.force_closed &&
                    f.force_closed == ref.force_closed && (f.quality == 1.0) == f.force_closed &&
                    (q.quality > 0.0) == q.force_closed;
    // Outside the band (and a rounding margin above it) force closure must agree exactly.
    const bool near_band = std::abs(ref.signed_quality - band) <= 1e-12 * band / kQualityRelTol;
    if (ds > 1e-9 || dq > 1e-9 || dp > 1e-9 || !fc_agree) {
      // Referee with the exact hull: the fast path must then match the exact value instead.
      if (!refereed) {
        exact = exact_signed_quality(w);
        refereed = true;
      }
      if (exact) {
        const double e = snap(*exact);
        const bool fc = e > band;
        const bool fast_right =
            (!full || (std::abs(s.signed_quality - e) <= 1e-9 && s.force_closed == fc)) &&
            std::abs(plain.signed_quality - e) <= 1e-9 &&
            std::abs(q.quality - (fc ? e : 0.0)) <= 1e-9 && q.force_closed == fc &&
            f.force_closed == fc;
        const bool qhull_right = std::abs(ref.signed_quality - e) <= 1e-9 && ref.force_closed == fc;
        if (fast_right && !qhull_right) {
          ++t.qhull_off;
          ds = dq = dp = 0.0;
          fc_agree = true;
        }
      }
    }
    t.worst_signed = std::max({t.worst_signed, ds, dp});
    t.worst_quality = std::max(t.worst_quality, dq);
    if (!fc_agree && near_band) ++t.band_disagreements;
    if (ds > 1e-9 || dq > 1e-9 || dp > 1e-9 || (!fc_agree && !near_band)) {
      std::ostringstream m;
      m.precision(17);
      m << "m=" << c.grasp.contacts.rows() << " l=" << c.options.edges << " mu=" << c.mu
        << " scale=" << c.options.torque_scale << " qhull Q^=" << ref.signed_quality
        << " exact Q^=" << (exact ? *exact : NAN) << " fast Q^=" << s.signed_quality << " ("
        << to_string(s.solver) << ") Q=" << q.quality << " (" << to_string(q.solver)
        << ") fc=" << f.force_closed << " (" << to_string(f.solver)
        << ") plain=" << plain.signed_quality;
      t.failures.push_back(m.str());
    }
  }
}

void report(const Tally& t, const char* name) {
  std::ostringstream m;
  m << name << ": " << t.cases << " cases, " << t.force_closed << " force-closed, worst |dQ^| "
    << t.worst_signed << ", worst |dQ| " << t.worst_quality << ", in-band fc differences "
    << t.band_disagreements << ", qhull off by > 1e-9 from the exact hull (fast exact) "
    << t.qhull_off << "; Want::Signed answered by";
  for (const auto& [s, count] : t.solvers) m << " " << to_string(s) << " " << count;
  INFO(m.str());
  for (size_t i = 0; i < std::min<size_t>(t.failures.size(), 5); ++i) UNSCOPED_INFO(t.failures[i]);
  CHECK(t.failures.empty());
  WARN(m.str());
}

Case random_case(std::mt19937_64& rng, int m, int l, double mu) {
  Case c;
  c.grasp = test::random_grasp(rng, m);
  c.mu = mu;
  c.options.edges = l;
  std::uniform_int_distribution<int> pick(0, 3);
  const int variant = pick(rng);  // plain; centre; torque scale; both
  if (variant & 1) {
    std::normal_distribution<double> g(0.0, 0.3);
    c.grasp.center = Vec3(g(rng), g(rng), g(rng));
  }
  if (variant & 2) c.options.torque_scale = std::uniform_real_distribution<double>(0.2, 3.0)(rng);
  return c;
}

// Exact wrench-set coordinates (integer contacts, axis normals): degenerate as in real data.
Case exact_case(std::mt19937_64& rng, int m) {
  std::uniform_int_distribution<int> coord(-2, 2), axis(0, 5);
  const double mus[4] = {0.25, 0.5, 1.0, 2.0};
  Case c;
  c.grasp.contacts.resize(m, 3);
  c.grasp.normals.resize(m, 3);
  c.grasp.tangents = Points3(m, 3);
  for (int i = 0; i < m; ++i) {
    c.grasp.contacts.row(i) << coord(rng), coord(rng), coord(rng);
    const int a = axis(rng);
    c.grasp.normals.row(i) = ((a < 3 ? 1.0 : -1.0) * Vec3::Unit(a % 3)).transpose();
    c.grasp.tangents->row(i) = Vec3::Unit((a + 1) % 3).transpose();
  }
  c.mu = mus[std::uniform_int_distribution<int>(0, 3)(rng)];
  c.options.edges = 4;
  return c;
}

}  // namespace

// (contacts, edges) pairs: every m in 2..6 and l in 4..16, weighted away from the costly hulls.
const int kShapes[][2] = {{2, 8},  {2, 16}, {3, 4}, {3, 6}, {3, 8}, {3, 8},
                          {3, 12}, {3, 16}, {4, 4}, {4, 6}, {4, 8}, {4, 12},
                          {5, 4},  {5, 6},  {5, 8}, {6, 4}, {6, 6}, {6, 8}};

TEST_CASE("fast path = qhull on random D(2) grasps, 2-6 contacts, l = 4..16") {
  std::mt19937_64 rng(301);
  const double mus[] = {0.0, 0.1, 0.3, 0.6, 1.0, 1.5};
  Tally t;
  for (int k = 0; k < 8000; ++k) {
    const auto& shape = kShapes[k % 18];
    compare(random_case(rng, shape[0], shape[1], mus[(k / 18) % 6]), t);
  }
  report(t, "random");
}

TEST_CASE("fast path = qhull on soft contacts, decoupled and elliptic, 2-4 contacts") {
  std::mt19937_64 rng(311);
  const double mus[] = {0.0, 0.2, 0.6, 1.2};
  const double torsions[] = {0.05, 0.3, 1.0};
  const int shapes[][2] = {{2, 4}, {2, 8}, {3, 4}, {3, 6}, {3, 8}, {4, 4}};
  Tally t;
  for (int k = 0; k < 1500; ++k) {
    const auto& shape = shapes[k % 6];
    Case c = random_case(rng, shape[0], shape[1], mus[(k / 6) % 4]);
    c.options.contact.type = ContactType::Soft;
    c.options.contact.soft_model = k % 2 ? SoftModel::Elliptic : SoftModel::Decoupled;
    c.options.contact.torsion = torsions[(k / 24) % 3];
    c.options.contact.torsion_per_mu = (k / 72) % 2 == 1;
    compare(c, t);
  }
  CHECK(t.force_closed > 100);
  report(t, "soft");
}

TEST_CASE("fast path = qhull on force-closed grasps") {
  std::mt19937_64 rng(302);
  const int shapes[][2] = {{3, 4}, {3, 8}, {3, 16}, {4, 4}, {4, 8}, {5, 4}, {6, 4}};
  Tally t;
  int tried = 0;
  while (t.cases < 3000 && tried < 100000) {
    const auto& shape = shapes[tried % 7];
    const Case c = random_case(rng, shape[0], shape[1], 0.6 + 0.3 * (tried / 7 % 5));
    ++tried;
    if (!quality_qhull(wrench_points(c.grasp, c.mu, c.options)).force_closed) continue;
    compare(c, t);
  }
  REQUIRE(t.cases == 3000);
  REQUIRE(t.force_closed == t.cases);
  report(t, "force-closed");
}

TEST_CASE("fast path = qhull on exactly degenerate wrench sets (facets through the origin)") {
  std::mt19937_64 rng(303);
  Tally t;
  for (int k = 0; k < 3000; ++k) compare(exact_case(rng, 3 + k % 3), t);
  report(t, "exact");
  CHECK(t.force_closed > 0);
}

TEST_CASE("fast path = qhull on near-degenerate grasps") {
  std::mt19937_64 rng(304);
  std::normal_distribution<double> gauss;
  const double eps[] = {1e-12, 1e-9, 1e-6, 1e-3};
  Tally t;
  for (int k = 0; k < 1200; ++k) {
    const double e = eps[k % 4];
    // (a) an antipodal pinch plus a third contact: a facet through the origin, perturbed.
    Case a;
    a.grasp.contacts.resize(3, 3);
    a.grasp.normals.resize(3, 3);
    a.grasp.contacts << 1, 0, 0, -1, 0, 0, gauss(rng), gauss(rng), gauss(rng);
    a.grasp.normals << -1, 0, 0, 1, 0, 0, gauss(rng), gauss(rng), gauss(rng);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) a.grasp.contacts(i, j) += e * gauss(rng);
    a.mu = 0.3 + 0.1 * (k % 6);
    a.options.edges = 4 + 4 * (k % 3);
    compare(a, t);
    // (b) contacts and normals nearly in one plane, (c) contacts nearly on one line.
    for (int kind = 0; kind < 2; ++kind) {
      Case b = random_case(rng, 3 + k % 3, 4 + 4 * (k / 4 % 2), 0.4 + 0.2 * (k % 4));
      for (Index i = 0; i < b.grasp.contacts.rows(); ++i) {
        if (kind == 0) {
          b.grasp.contacts(i, 2) = e * gauss(rng);
          b.grasp.normals(i, 2) = e * gauss(rng);
        } else {
          b.grasp.contacts(i, 1) = e * gauss(rng);
          b.grasp.contacts(i, 2) = e * gauss(rng);
        }
      }
      compare(b, t);
    }
  }
  report(t, "near-degenerate");
}

TEST_CASE("the early rejects fire on the grasps they should, and only with Q = 0") {
  std::mt19937_64 rng(305);
  int pair = 0, separated = 0;
  for (int k = 0; k < 2000; ++k) {
    const Grasp g = test::random_grasp(rng, 3);
    const Wrenches w = wrench_points(g, 0.6);
    const QualityResult ref = quality_qhull(w);
    const ContactLayout layout{g.contacts.data(), 3, 8};
    if (detail::pair_test_rejects(w, layout)) {
      ++pair;
      REQUIRE_FALSE(ref.force_closed);
    }
    const auto mn = detail::min_norm_point(w, 0.01 * quality_tolerance(w));
    if (mn.kind == detail::MinNormPoint::Kind::Separated) {
      ++separated;
      REQUIRE_FALSE(ref.force_closed);
    }
    if (mn.kind == detail::MinNormPoint::Kind::Inside) REQUIRE(ref.signed_quality >= 0.0);
  }
  // performance.md: the pair test rejects ~86 % of random grasps at mu = 0.6.
  CHECK(pair > 1600);
  CHECK(separated > 1800);
}

TEST_CASE("the local hull gives Q^ outside force closure as qhull does, -|x| at its shortcut") {
  // Want::Signed with the origin outside: a gift-wrapped facet, alone (facets == 1) or with the
  // hull of the points that may lie on a lower facet (Solver::LocalHull), else the full hull.
  // Every answer must match qhull and respect Q^ >= -dist(0, conv W) >= -|x|; where the facet
  // passes through the nearest point x, Q^ = -|x|.
  std::mt19937_64 rng(308);
  int at_nearest = 0, alone = 0, local = 0, full = 0;
  const double mus[3] = {0.2, 0.6, 1.0};
  for (int k = 0; k < 3000; ++k) {
    const Grasp g = test::random_grasp(rng, 3);
    const Wrenches w = wrench_points(g, mus[k % 3]);
    const ContactLayout layout{g.contacts.data(), 3, 8};
    const auto r = fast_quality(w, Want::Signed, layout);
    REQUIRE(r);
    if (r->solver != Solver::Hull && r->solver != Solver::LocalHull) continue;
    const QualityResult ref = quality_qhull(w);
    const double scale = std::max(1.0, w.rowwise().norm().maxCoeff());
    REQUIRE(std::abs(r->signed_quality - ref.signed_quality) <= 1e-11 * scale);
    REQUIRE(r->signed_quality < 0.0);
    const auto mn = detail::min_norm_point(w, -HUGE_VAL);
    REQUIRE(r->signed_quality >= -mn.x.norm() - 1e-11 * scale);
    if (r->solver == Solver::Hull) {
      ++full;
    } else if (r->facets > 1) {
      ++local;
    } else if (std::abs(r->signed_quality + mn.x.norm()) <= 1e-11 * scale) {
      ++at_nearest;
    } else {
      ++alone;  // no other point can be on a lower facet
    }
  }
  INFO("facet at the nearest point " << at_nearest << ", facet alone " << alone << ", local hull "
                                     << local << ", full hull " << full);
  CHECK(at_nearest > 100);
  CHECK(alone > 100);
  CHECK(local > 100);
  WARN("facet at the nearest point " << at_nearest << ", facet alone " << alone << ", local hull "
                                     << local << ", full hull " << full);
}

namespace {
// A finite-difference neighbour of g: one contact (and its normal) moved by about h.
Grasp neighbour(const Grasp& g, std::mt19937_64& rng, double h) {
  std::normal_distribution<double> gauss;
  Grasp n = g;
  const Index i = std::uniform_int_distribution<Index>(0, g.contacts.rows() - 1)(rng);
  for (int c = 0; c < 3; ++c) {
    n.contacts(i, c) += h * gauss(rng);
    n.normals(i, c) += h * gauss(rng);
  }
  return n;
}
}  // namespace

TEST_CASE("warm starts give the cold answers on finite-difference neighbours") {
  // Each neighbour is solved cold and warm-started from its base grasp's certificates: the
  // answers must agree to the bit (the final hyperplane is eliminated from its vertices in index
  // order either way) unless two facets tie, and always within the certificate slack.
  std::mt19937_64 rng(321);
  std::map<WarmStart::Kind, int> hinted;
  int compared = 0, bitwise = 0;
  const double mus[3] = {0.3, 1.0, 2.0};
  for (int k = 0; k < 600; ++k) {
    const Grasp base = test::random_grasp(rng, 3);
    const double mu = mus[k % 3];
    const Wrenches w0 = wrench_points(base, mu);
    const ContactLayout layout0{base.contacts.data(), 3, 8};
    for (Want want : {Want::Signed, Want::Quality, Want::ForceClosure}) {
      WarmStart rec;
      const auto r0 = fast_quality(w0, want, layout0, 4095, nullptr, &rec);
      const auto plain = fast_quality(w0, want, layout0);
      REQUIRE(r0.has_value() == plain.has_value());
      if (r0) REQUIRE(r0->signed_quality == plain->signed_quality);  // recording changes nothing
      ++hinted[rec.kind];
      for (int j = 0; j < 6; ++j) {
        const Grasp g = neighbour(base, rng, 1e-4);
        const Wrenches w = wrench_points(g, mu);
        const ContactLayout layout{g.contacts.data(), 3, 8};
        const auto cold = fast_quality(w, want, layout);
        const auto warm = fast_quality(w, want, layout, 4095, &rec, nullptr);
        const QualityResult ref = cold ? *cold : quality_qhull(w);
        const QualityResult got = warm ? *warm : quality_qhull(w);
        const double scale = std::max(1.0, w.rowwise().norm().maxCoeff());
        ++compared;
        bitwise += got.signed_quality == ref.signed_quality && got.quality == ref.quality;
        REQUIRE(got.force_closed == ref.force_closed);
        REQUIRE(std::abs(got.signed_quality - ref.signed_quality) <= 1e-11 * scale);
        REQUIRE(std::abs(got.quality - ref.quality) <= 1e-11 * scale);
      }
    }
  }
  INFO("hints: none " << hinted[WarmStart::Kind::None] << ", inside "
                      << hinted[WarmStart::Kind::Inside] << ", outside "
                      << hinted[WarmStart::Kind::Outside] << "; bit-identical " << bitwise << " of "
                      << compared);
  CHECK(hinted[WarmStart::Kind::Inside] > 150);
  CHECK(hinted[WarmStart::Kind::Outside] > 200);
  CHECK(bitwise >= compared - compared / 1000);
}

TEST_CASE("a hint's answer facet starts the EPA: friction runs get the cold answers") {
  // The nodes of a quadrature: one grasp at rising friction, each value warm-started from the
  // first one's certificates. With the recorded polytope dropped from the hint only its answer
  // facet remains, so the EPA starts from that facet and the row deepest behind it; the answers
  // must be the cold ones, on smaller polytopes where that facet is still the answer.
  std::mt19937_64 rng(324);
  int compared = 0, bitwise = 0, smaller = 0, larger = 0;
  for (int k = 0; k < 300; ++k) {
    const Grasp g = test::random_grasp(rng, 3 + k % 2);
    const ContactLayout layout{g.contacts.data(), g.contacts.rows(), 8};
    if (!evaluate(wrench_points(g, 1.0), Method::Fast, Want::ForceClosure, layout).force_closed)
      continue;
    WarmStart rec;
    const auto first =
        fast_quality(wrench_points(g, 1.0), Want::Quality, layout, 4095, nullptr, &rec);
    REQUIRE(first.has_value());
    REQUIRE(rec.kind == WarmStart::Kind::Inside);
    REQUIRE(rec.answer_size == 6);
    WarmStart facet_only = rec;
    facet_only.inner.clear();
    for (double mu : {1.01, 1.1, 1.3, 1.7, 2.5}) {
      const Wrenches w = wrench_points(g, mu);
      const auto cold = fast_quality(w, Want::Quality, layout);
      const QualityResult ref = cold ? *cold : quality_qhull(w);
      const double scale = std::max(1.0, w.rowwise().norm().maxCoeff());
      for (const WarmStart* hint : {&rec, &facet_only}) {
        const auto warm = fast_quality(w, Want::Quality, layout, 4095, hint, nullptr);
        const QualityResult got = warm ? *warm : quality_qhull(w);
        ++compared;
        bitwise += got.quality == ref.quality;
        REQUIRE(got.force_closed == ref.force_closed);
        REQUIRE(std::abs(got.quality - ref.quality) <= 1e-11 * scale);
        if (hint == &facet_only && warm && cold && warm->solver == Solver::Epa &&
            cold->solver == Solver::Epa) {
          smaller += warm->facets < cold->facets;
          larger += warm->facets > cold->facets;
        }
      }
    }
  }
  INFO("compared " << compared << ", bit-identical " << bitwise << "; facet-only polytopes "
                   << smaller << " smaller, " << larger << " larger than cold");
  CHECK(compared > 500);
  CHECK(bitwise >= compared - compared / 1000);
  CHECK(smaller > larger);
}

TEST_CASE("a hint that does not fit changes nothing") {
  // Hints from unrelated grasps, and corrupted ones (indices out of range, negative or NaN
  // weights, a wrong row count), only cost time: the answers are those of the cold search.
  std::mt19937_64 rng(322);
  WarmStart other;
  for (int k = 0; k < 400; ++k) {
    const Grasp g = test::random_grasp(rng, 3);
    const Wrenches w = wrench_points(g, 0.7);
    const ContactLayout layout{g.contacts.data(), 3, 8};
    WarmStart bad = other;
    switch (k % 4) {
      case 1:
        for (int& v : bad.inner) v = (v * 7 + 3) % 40 - 8;  // some out of range
        bad.facet[k % 6] = 24 + k % 3;
        break;
      case 2:
        bad.near_weights.fill(std::nan(""));
        bad.simplex.fill(-1);
        for (auto& c : bad.cones)
          if (c.size > 0) c.lam[0] = -1.0;
        break;
      case 3: bad.rows = 23; break;
      default: break;
    }
    const auto cold = fast_quality(w, Want::Signed, layout);
    const auto warm = fast_quality(w, Want::Signed, layout, 4095, &bad, &other);
    const double ref = cold ? cold->signed_quality : quality_qhull(w).signed_quality;
    const double got = warm ? warm->signed_quality : quality_qhull(w).signed_quality;
    REQUIRE(std::abs(got - ref) <= 1e-11 * std::max(1.0, w.rowwise().norm().maxCoeff()));
  }
}

TEST_CASE(
    "batches of near-identical runs (group) give the ungrouped values, for any thread count") {
  std::mt19937_64 rng(323);
  std::vector<double> contacts, normals;
  const int bases = 60, group = 7, m = 3;
  for (int b = 0; b < bases; ++b) {
    const Grasp base = test::random_grasp(rng, m);
    for (int j = 0; j < group; ++j) {
      const Grasp g = j == 0 ? base : neighbour(base, rng, 1e-4);
      contacts.insert(contacts.end(), g.contacts.data(), g.contacts.data() + 3 * m);
      normals.insert(normals.end(), g.normals.data(), g.normals.data() + 3 * m);
    }
  }
  GraspBatchView v;
  v.contacts = contacts.data();
  v.normals = normals.data();
  v.count = bases * group;
  v.contacts_per_grasp = m;
  for (Want want : {Want::Signed, Want::Quality, Want::ForceClosure}) {
    BatchOptions o;
    o.chunk = 50;  // not a multiple of the group: runs must still stay whole
    MatrixRM plain, one, two;
    REQUIRE(quality_batch(v, {0.4, 1.0}, o, want, plain));
    o.group = group;
    o.threads = 1;
    REQUIRE(quality_batch(v, {0.4, 1.0}, o, want, one));
    o.threads = 2;
    REQUIRE(quality_batch(v, {0.4, 1.0}, o, want, two));
    REQUIRE(one == two);
    REQUIRE((one - plain).cwiseAbs().maxCoeff() <= 1e-11 * 10.0);
    CHECK((one.array() == plain.array()).count() >= plain.size() - plain.size() / 200);
  }
}

TEST_CASE("fast batches are bit-identical for 1 and 2 threads") {
  std::mt19937_64 rng(306);
  std::vector<double> contacts, normals;
  const int n = 300, m = 3;
  for (int g = 0; g < n; ++g) {
    const Grasp grasp = test::random_grasp(rng, m);
    contacts.insert(contacts.end(), grasp.contacts.data(), grasp.contacts.data() + 3 * m);
    normals.insert(normals.end(), grasp.normals.data(), grasp.normals.data() + 3 * m);
  }
  GraspBatchView v;
  v.contacts = contacts.data();
  v.normals = normals.data();
  v.count = n;
  v.contacts_per_grasp = m;
  for (Want want : {Want::Signed, Want::Quality, Want::ForceClosure}) {
    BatchOptions o;
    o.method = Method::Fast;
    o.chunk = 53;
    MatrixRM one, two, ref;
    o.threads = 1;
    REQUIRE(quality_batch(v, {0.4, 1.0}, o, want, one));
    o.threads = 2;
    REQUIRE(quality_batch(v, {0.4, 1.0}, o, want, two));
    REQUIRE(one == two);
    o.method = Method::Qhull;
    REQUIRE(quality_batch(v, {0.4, 1.0}, o, want, ref));
    REQUIRE((one - ref).cwiseAbs().maxCoeff() <= 1e-9);
  }
}

TEST_CASE("the fast path leaves flat sets to the qhull policy and never fails on tiny input") {
  std::mt19937_64 rng(307);
  for (int m : {1, 2}) {
    const Grasp g = test::random_grasp(rng, m);
    const Wrenches w = wrench_points(g, 0.5);
    const ContactLayout layout{g.contacts.data(), m, 8};
    const QualityResult ref = quality_qhull(w);
    const QualityResult s = evaluate(w, Method::Fast, Want::Signed, layout);
    REQUIRE(s.status == HullStatus::Flat);
    REQUIRE(s.signed_quality == ref.signed_quality);
    const QualityResult q = evaluate(w, Method::Fast, Want::Quality, layout);
    REQUIRE(q.quality == 0.0);
    REQUIRE_FALSE(q.force_closed);
  }
  // Repeated contacts: flat with three contacts.
  Grasp g = test::random_grasp(rng, 3);
  g.contacts.row(2) = g.contacts.row(1);
  g.normals.row(2) = g.normals.row(1);
  const Wrenches w = wrench_points(g, 0.6);
  const QualityResult s = evaluate(w, Method::Fast, Want::Signed);
  REQUIRE(s.status == HullStatus::Flat);
  REQUIRE(s.signed_quality == quality_qhull(w).signed_quality);
  REQUIRE(evaluate(Wrenches(0, 6), Method::Fast, Want::Quality).quality == 0.0);
}
