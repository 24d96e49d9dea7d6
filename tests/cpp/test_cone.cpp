#include <catch2/catch.hpp>
#include <random>

#include "fgrasp/cone.hpp"
#include "fgrasp/grasp.hpp"
#include "fgrasp/quality.hpp"
#include "fgrasp/tolerance.hpp"
#include "helpers.hpp"

using namespace fgrasp;

TEST_CASE("default tangent is a unit vector orthogonal to the normal, a function of it alone") {
  std::mt19937_64 rng(1);
  for (int k = 0; k < 200; ++k) {
    const Vec3 n = test::random_grasp(rng, 1).normals.row(0).transpose();
    const Vec3 t = default_tangent(n);
    REQUIRE(t.norm() == Approx(1.0).epsilon(1e-14));
    REQUIRE(std::abs(t.dot(n)) < 1e-14);
    REQUIRE(default_tangent(n) == t);
  }
  // Axis normals: the first axis with the smallest component is chosen.
  REQUIRE(default_tangent(Vec3::UnitZ()).isApprox(Vec3::UnitX()));
  REQUIRE(default_tangent(Vec3::UnitX()).isApprox(Vec3::UnitY()));
}

TEST_CASE("cone edges lie on the plane <f, n> = 1, on the circle of radius mu, evenly spaced") {
  const Vec3 n = Vec3(1, 2, 3).normalized();
  const Vec3 t1 = default_tangent(n);
  const double mu = 0.7;
  for (int l : {3, 4, 8, 16}) {
    const Points3 f = cone_edges(n, t1, mu, l);
    REQUIRE(f.rows() == l);
    for (int j = 0; j < l; ++j) {
      const Vec3 e = f.row(j).transpose();
      REQUIRE(e.dot(n) == Approx(1.0).epsilon(1e-14));
      REQUIRE((e - n).norm() == Approx(mu).epsilon(1e-14));
      const Vec3 next = f.row((j + 1) % l).transpose();
      REQUIRE((next - e).norm() == Approx(2 * mu * std::sin(M_PI / l)).epsilon(1e-12));
    }
    // The first edge starts from the given tangent.
    REQUIRE(((f.row(0).transpose() - n) / mu).isApprox(t1, 1e-14));
  }
}

TEST_CASE("wrench points are (f, s (c - z) x f), contact-major") {
  std::mt19937_64 rng(2);
  Grasp g = test::random_grasp(rng, 3);
  g.center = Vec3(0.1, -0.2, 0.3);
  WrenchOptions o;
  o.torque_scale = 0.5;
  const Wrenches w = wrench_points(g, 0.4, o);
  REQUIRE(w.rows() == 24);
  for (int i = 0; i < 3; ++i) {
    const Vec3 n = g.normals.row(i).transpose();
    const Points3 f = cone_edges(n, default_tangent(n), 0.4, 8);
    for (int j = 0; j < 8; ++j) {
      const Vec3 fj = f.row(j).transpose();
      const Vec3 r = g.contacts.row(i).transpose() - g.center;
      REQUIRE(w.row(i * 8 + j).head<3>().transpose().isApprox(fj, 1e-14));
      REQUIRE(w.row(i * 8 + j).tail<3>().transpose().isApprox(0.5 * r.cross(fj), 1e-14));
    }
  }
}

TEST_CASE("bad grasps and options throw invalid_argument naming the argument") {
  std::mt19937_64 rng(3);
  const Grasp good = test::random_grasp(rng, 3);
  const auto message = [](auto&& f) { return test::invalid_argument_of(f); };
  Grasp g = good;
  g.normals.row(1).setZero();
  REQUIRE_THAT(message([&] { wrench_points(g, 0.5); }), Catch::StartsWith("normals"));
  g = good;
  g.contacts(0, 0) = std::nan("");
  REQUIRE_THAT(message([&] { wrench_points(g, 0.5); }), Catch::StartsWith("contacts"));
  g = good;
  g.tangents = g.normals;
  REQUIRE_THAT(message([&] { wrench_points(g, 0.5); }), Catch::StartsWith("tangents"));
  REQUIRE_THAT(message([&] { wrench_points(good, -0.1); }), Catch::StartsWith("mu"));
  REQUIRE_THAT(message([&] { wrench_points(good, 0.5, WrenchOptions{2, 1.0}); }),
               Catch::StartsWith("edges"));
  REQUIRE_THAT(message([&] { wrench_points(good, 0.5, WrenchOptions{8, 0.0}); }),
               Catch::StartsWith("torque_scale"));
  g = good;
  g.center(2) = INFINITY;
  REQUIRE_THAT(message([&] { wrench_points(g, 0.5); }), Catch::StartsWith("center"));
}

TEST_CASE("edges and contacts per grasp are bounded, with messages naming the argument") {
  std::mt19937_64 rng(4);
  const Grasp one = test::random_grasp(rng, 1);
  const auto message = [](auto&& f) { return test::invalid_argument_of(f); };
  REQUIRE(wrench_points(one, 0.5, WrenchOptions{kMaxEdges, 1.0}).rows() == kMaxEdges);
  REQUIRE(message([&] { wrench_points(one, 0.5, WrenchOptions{100000, 1.0}); }) ==
          "edges: expected an integer in [3, 1024], got 100000");
  REQUIRE(message([&] { wrench_points(one, 0.5, WrenchOptions{2147483647, 1.0}); }) ==
          "edges: expected an integer in [3, 1024], got 2147483647");
  REQUIRE(message([&] { wrench_points(one, 0.5, WrenchOptions{2, 1.0}); }) ==
          "edges: expected an integer in [3, 1024], got 2");
  const Grasp most = test::random_grasp(rng, kMaxContacts);
  REQUIRE(wrench_points(most, 0.5, WrenchOptions{3, 1.0}).rows() == 3 * kMaxContacts);
  const Grasp many = test::random_grasp(rng, kMaxContacts + 1);
  REQUIRE(message([&] { wrench_points(many, 0.5); }) ==
          "contacts: expected at most 256 contacts per grasp, got 257");
}

TEST_CASE("soft contacts: rows per contact, torsion points and the bad models") {
  Grasp g;
  g.contacts.resize(2, 3);
  g.normals.resize(2, 3);
  g.contacts << 0.1, 0, 0, -0.1, 0, 0;
  g.normals << -1, 0, 0, 1, 0, 0;
  WrenchOptions o;
  o.edges = 8;
  o.contact.type = ContactType::Soft;
  o.contact.torsion = 0.25;
  const Wrenches point = wrench_points(g, 0.5);
  const Wrenches decoupled = wrench_points(g, 0.5, o);
  REQUIRE(decoupled.rows() == 2 * 16);
  for (Index i = 0; i < 2; ++i)
    for (Index j = 0; j < 8; ++j)
      for (int sign : {0, 1}) {
        const auto w = decoupled.row(i * 16 + sign * 8 + j);
        // The point contact's wrench plus the torsion +-gamma n_i.
        REQUIRE((w.head<3>() - point.row(i * 8 + j).head<3>()).norm() < 1e-15);
        const Vec3 spin = (sign ? -0.25 : 0.25) * g.normals.row(i).transpose();
        REQUIRE(
            (w.tail<3>().transpose() - point.row(i * 8 + j).tail<3>().transpose() - spin).norm() <
            1e-15);
      }
  o.contact.soft_model = SoftModel::Elliptic;
  REQUIRE(wrench_points(g, 0.5, o).rows() == 2 * (8 * 3 + 2));
  REQUIRE(rows_per_contact(o.contact, 3) == 5);
  REQUIRE(rows_per_contact(o.contact, 16) == 114);
  // Two antipodal soft contacts are force-closed, two point contacts never.
  REQUIRE(evaluate(wrench_points(g, 0.5, o), Method::Qhull, Want::Signed).force_closed);
  REQUIRE(evaluate(wrench_points(g, 0.5, o), Method::Fast, Want::Quality).force_closed);
  REQUIRE(!evaluate(point, Method::Qhull, Want::Signed).force_closed);

  using test::invalid_argument_of;
  WrenchOptions bad = o;
  bad.contact.torsion = 0.0;
  REQUIRE_THAT(invalid_argument_of([&] { wrench_points(g, 0.5, bad); }),
               Catch::StartsWith("torsion:"));
  bad.contact.torsion_per_mu = true;
  bad.contact.torsion = NAN;
  REQUIRE_THAT(invalid_argument_of([&] { wrench_points(g, 0.5, bad); }),
               Catch::StartsWith("torsion_per_mu:"));
  bad = WrenchOptions{};
  bad.contact.torsion = 0.1;
  REQUIRE_THAT(invalid_argument_of([&] { wrench_points(g, 0.5, bad); }),
               Catch::StartsWith("torsion:"));
  bad = o;
  bad.edges = kMaxEdges;
  REQUIRE_THAT(invalid_argument_of([&] { wrench_points(g, 0.5, bad); }),
               Catch::StartsWith("edges:"));
}
