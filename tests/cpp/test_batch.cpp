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
