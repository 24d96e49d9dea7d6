#include <catch2/catch.hpp>
#include <random>

#include "fgrasp/batch.hpp"
#include "fgrasp/sampling.hpp"
#include "fgrasp/tolerance.hpp"
#include "helpers.hpp"

using namespace fgrasp;

namespace {
struct Batch {
  std::vector<double> contacts, normals;
  GraspBatchView view(Index m) const {
    GraspBatchView v;
    v.contacts = contacts.data();
    v.normals = normals.data();
    v.count = static_cast<Index>(contacts.size()) / (3 * m);
    v.contacts_per_grasp = m;
    return v;
  }
};

Batch random_batch(int n, int m, unsigned seed) {
  std::mt19937_64 rng(seed);
  Batch b;
  for (int g = 0; g < n; ++g) {
    const Grasp grasp = test::random_grasp(rng, m);
    b.contacts.insert(b.contacts.end(), grasp.contacts.data(), grasp.contacts.data() + 3 * m);
    b.normals.insert(b.normals.end(), grasp.normals.data(), grasp.normals.data() + 3 * m);
  }
  return b;
}
}  // namespace

TEST_CASE("batch results are bit-identical for 1 and 2 threads and match single evaluation") {
  const Batch b = random_batch(300, 3, 31);
  const std::vector<double> mus = {0.3, 0.6, 1.0};
  MatrixRM one, two;
  BatchOptions o;
  o.threads = 1;
  o.chunk = 37;
  REQUIRE(quality_batch(b.view(3), mus, o, Want::Signed, one));
  o.threads = 2;
  REQUIRE(quality_batch(b.view(3), mus, o, Want::Signed, two));
  REQUIRE(one == two);
  for (Index g = 0; g < 300; g += 29)
    for (size_t j = 0; j < mus.size(); ++j)
      REQUIRE(one(g, j) ==  // the default method (Auto) agrees with qhull to 1e-9
              Approx(quality_qhull(wrench_points(b.view(3), g, mus[j], {})).signed_quality)
                  .margin(1e-9));
}

TEST_CASE("per-grasp friction values and force-closure output match the K-value form") {
  const Batch b = random_batch(200, 3, 34);
  std::vector<double> per_grasp(200);
  for (int g = 0; g < 200; ++g) per_grasp[g] = 0.2 + 0.01 * g;
  BatchOptions o;
  o.mu_per_grasp = true;
  MatrixRM q, fc;
  REQUIRE(quality_batch(b.view(3), per_grasp, o, Want::Quality, q));
  REQUIRE(quality_batch(b.view(3), per_grasp, o, Want::ForceClosure, fc));
  REQUIRE(q.cols() == 1);
  for (Index g = 0; g < 200; ++g) {
    const QualityResult r = quality_qhull(wrench_points(b.view(3), g, per_grasp[g], {}));
    REQUIRE(q(g, 0) == Approx(r.quality).margin(1e-9));
    REQUIRE(fc(g, 0) == (r.force_closed ? 1.0 : 0.0));
  }
  REQUIRE_THROWS_AS(quality_batch(b.view(3), {0.5}, o, Want::Quality, q), std::invalid_argument);
}

TEST_CASE("the interrupt poll stops a batch between chunks") {
  const Batch b = random_batch(100, 3, 32);
  MatrixRM out;
  BatchOptions o;
  o.chunk = 10;
  Index polled_at = -1;
  const bool finished = quality_batch(b.view(3), {0.5}, o, Want::Quality, out, [&](Index done) {
    polled_at = done;
    return done >= 30;
  });
  REQUIRE_FALSE(finished);
  REQUIRE(polled_at == 30);
}

TEST_CASE("an empty batch gives an empty result; a bad grasp names itself") {
  MatrixRM out;
  GraspBatchView empty;
  REQUIRE(quality_batch(empty, {0.5}, {}, Want::Quality, out));
  REQUIRE(out.rows() == 0);
  Batch b = random_batch(5, 3, 33);
  for (int k = 0; k < 3; ++k) b.normals[3 * (3 * 4 + 1) + k] = 0;
  try {
    quality_batch(b.view(3), {0.5}, {}, Want::Quality, out);
    FAIL("no exception");
  } catch (const std::invalid_argument& e) {
    REQUIRE_THAT(e.what(), Catch::Contains("normals: grasp 4, contact 1"));
  }
}

TEST_CASE("a batch and a sample are bounded in edges, contacts per grasp and count") {
  const auto message = [](auto&& f) { return test::invalid_argument_of(f); };
  const Batch b = random_batch(2, kMaxContacts + 1, 35);
  REQUIRE_NOTHROW(validate(b.view(kMaxContacts), {0.5}, WrenchOptions{3, 1.0}));
  REQUIRE(message([&] { validate(b.view(kMaxContacts + 1), {0.5}, {}); }) ==
          "contacts: expected at most 256 contacts per grasp, got 257");
  MatrixRM out;
  REQUIRE(message([&] {
            BatchOptions o;
            o.wrench.edges = 1025;
            quality_batch(b.view(kMaxContacts + 1), {0.5}, o, Want::Quality, out);
          }) == "edges: expected an integer in [3, 1024], got 1025");
  MatrixRM c, n;
  REQUIRE(message([&] {
            sample_generic(Index{1} << 62, 3, 2.0, NormalLaw::Uniform, 1, 1, c, n);
          }) == "count: expected an integer in [0, 2147483647], got 4611686018427387904");
  REQUIRE(message([&] { sample_generic(-1, 3, 2.0, NormalLaw::Uniform, 1, 1, c, n); }) ==
          "count: expected an integer in [0, 2147483647], got -1");
  REQUIRE(message([&] {
            sample_generic(1, kMaxContacts + 1, 2.0, NormalLaw::Uniform, 1, 1, c, n);
          }) == "contacts: expected an integer in [1, 256], got 257");
  REQUIRE(message([&] { sample_generic(1, 0, 2.0, NormalLaw::Uniform, 1, 1, c, n); }) ==
          "contacts: expected an integer in [1, 256], got 0");
  sample_generic(2, kMaxContacts, 2.0, NormalLaw::Uniform, 1, 1, c, n);
  REQUIRE(c.cols() == 3 * kMaxContacts);
}

TEST_CASE("the stacked wrench points of a batch are its grasps' own, grasp-major") {
  const Batch b = random_batch(7, 3, 36);
  const WrenchOptions o{5, 0.7};
  const Wrenches all = wrench_points(b.view(3), 0.4, o);
  REQUIRE(all.rows() == 7 * 3 * 5);
  for (Index g = 0; g < 7; ++g)
    REQUIRE(all.middleRows(g * 15, 15) == wrench_points(b.view(3), g, 0.4, o));
  REQUIRE_THROWS_AS(wrench_points(b.view(3), -1.0, o), std::invalid_argument);
}

TEST_CASE("a minimum-friction search by prediction steps is proved by qhull at every bracket end") {
  const Index count = 150;
  const Batch b = random_batch(static_cast<int>(count), 3, 41);
  const GraspBatchView view = b.view(3);
  const double tol = 1e-6;
  std::vector<double> lo(count, 0.0), hi(count, 3.0);
  BatchOptions o;
  o.threads = 1;
  MatrixRM closed_at_max;
  o.mu_per_grasp = true;
  REQUIRE(quality_batch(view, hi, o, Want::ForceClosure, closed_at_max));
  const auto closed_by_qhull = [&](Index g, double mu) {
    return quality_qhull(wrench_points(view, g, mu, {})).force_closed;
  };
  int rounds = 0, proven = 0;
  std::vector<Index> active;
  for (Index g = 0; g < count; ++g)
    if (closed_at_max(g, 0) > 0) active.push_back(g);
  REQUIRE(active.size() > 20);
  while (!active.empty() && rounds < 60) {
    ++rounds;
    // One grasp per row: the active grasps' own rows, tested at their brackets' midpoints.
    Batch sub;
    std::vector<double> mid, upper;
    for (Index g : active) {
      sub.contacts.insert(sub.contacts.end(), b.contacts.begin() + 9 * g,
                          b.contacts.begin() + 9 * (g + 1));
      sub.normals.insert(sub.normals.end(), b.normals.begin() + 9 * g,
                         b.normals.begin() + 9 * (g + 1));
      mid.push_back(0.5 * (lo[g] + hi[g]));
      upper.push_back(hi[g]);
    }
    MatrixRM one, two;
    o.threads = 1;
    REQUIRE(min_friction_step_batch(sub.view(3), mid, upper, 0.4 * tol, o, one));
    o.threads = 2;
    REQUIRE(min_friction_step_batch(sub.view(3), mid, upper, 0.4 * tol, o, two));
    REQUIRE(one.rows() == static_cast<Index>(active.size()));
    std::vector<Index> next;
    for (size_t k = 0; k < active.size(); ++k) {
      const Index g = active[k];
      REQUIRE(((std::isnan(one(k, 0)) && std::isnan(two(k, 0))) || one(k, 0) == two(k, 0)));
      REQUIRE(((std::isnan(one(k, 1)) && std::isnan(two(k, 1))) || one(k, 1) == two(k, 1)));
      // Exactly one of open / closed at the midpoint itself; a prediction adds the other.
      REQUIRE((one(k, 0) >= mid[k] || one(k, 1) == mid[k]));
      if (!std::isnan(one(k, 0))) {
        REQUIRE_FALSE(closed_by_qhull(g, one(k, 0)));
        lo[g] = std::max(lo[g], one(k, 0));
      }
      if (!std::isnan(one(k, 1))) {
        REQUIRE(closed_by_qhull(g, one(k, 1)));
        hi[g] = std::min(hi[g], one(k, 1));
      }
      REQUIRE(lo[g] < hi[g]);
      if (!std::isnan(one(k, 0)) && !std::isnan(one(k, 1))) ++proven;
      if (hi[g] - lo[g] > tol) next.push_back(g);
    }
    active = next;
  }
  REQUIRE(active.empty());
  REQUIRE(rounds <= 22);  // never more than bisection: 22 halvings take [0, 3] below 1e-6
  REQUIRE(proven > 20);

  // The whole search in one call takes the same steps: the same brackets, to the bit.
  std::vector<double> lower(count, 0.0), upper(count, 3.0), width(count, tol);
  for (Index g = 0; g < count; ++g)
    if (!(closed_at_max(g, 0) > 0)) upper[g] = lower[g] = 0.0;  // nothing to search
  for (int threads : {1, 2}) {
    std::vector<double> l = lower, u = upper;
    o.threads = threads;
    REQUIRE(min_friction_search_batch(view, l, u, width, 0.4 * tol, o));
    for (Index g = 0; g < count; ++g) {
      if (!(closed_at_max(g, 0) > 0)) continue;
      REQUIRE(l[g] == lo[g]);
      REQUIRE(u[g] == hi[g]);
    }
  }
  std::vector<double> bad = lower;
  bad[5] = upper[5] + 1.0;
  REQUIRE(test::invalid_argument_of([&] {
            min_friction_search_batch(view, bad, upper, width, 1e-7, o);
          }).find("lower") != std::string::npos);
  std::vector<double> no_width = width;
  no_width[2] = NAN;
  REQUIRE(test::invalid_argument_of([&] {
            min_friction_search_batch(view, lower, upper, no_width, 1e-7, o);
          }).find("width") != std::string::npos);
}

TEST_CASE("the minimum-friction step predicts nothing with qhull and names bad arguments") {
  const Batch b = random_batch(40, 3, 43);
  const std::vector<double> mus(40, 0.6), upper(40, 3.0);
  BatchOptions o;
  o.method = Method::Qhull;
  MatrixRM out, fc;
  REQUIRE(min_friction_step_batch(b.view(3), mus, upper, 1e-7, o, out));
  o.mu_per_grasp = true;
  REQUIRE(quality_batch(b.view(3), mus, o, Want::ForceClosure, fc));
  for (Index g = 0; g < 40; ++g) {
    if (fc(g, 0) > 0) REQUIRE((std::isnan(out(g, 0)) && out(g, 1) == 0.6));
    else REQUIRE((out(g, 0) == 0.6 && std::isnan(out(g, 1))));
  }
  std::vector<double> bad = upper;
  bad[3] = NAN;
  REQUIRE(test::invalid_argument_of([&] {
            min_friction_step_batch(b.view(3), mus, bad, 1e-7, o, out);
          }).find("closed_at") != std::string::npos);
  REQUIRE(test::invalid_argument_of([&] {
            min_friction_step_batch(b.view(3), std::vector<double>(39, 0.6), upper, 1e-7, o, out);
          }).find("per grasp") != std::string::npos);
}
