#include <unistd.h>
#include <catch2/catch.hpp>
#include <cstdio>
#include <random>

#include <Eigen/Geometry>

#include "fgrasp/quality.hpp"
#include "fgrasp/tolerance.hpp"
#include "helpers.hpp"

using namespace fgrasp;

namespace {
// Runs f with fds 1 and 2 redirected to a temporary file; returns how many bytes were written.
template <class F>
long bytes_written_to_stdio(F&& f) {
  std::fflush(stdout);
  std::fflush(stderr);
  FILE* sink = std::tmpfile();
  const int saved_out = dup(1), saved_err = dup(2);
  dup2(fileno(sink), 1);
  dup2(fileno(sink), 2);
  f();
  std::fflush(stdout);
  std::fflush(stderr);
  dup2(saved_out, 1);
  dup2(saved_err, 2);
  close(saved_out);
  close(saved_err);
  std::fseek(sink, 0, SEEK_END);
  const long size = std::ftell(sink);
  std::fclose(sink);
  return size;
}

Grasp antipodal_pinch_plus(const Vec3& c3, const Vec3& n3) {
  Grasp g;
  g.contacts.resize(3, 3);
  g.normals.resize(3, 3);
  g.contacts << 1, 0, 0, -1, 0, 0, c3.transpose();
  g.normals << -1, 0, 0, 1, 0, 0, n3.transpose();
  return g;
}
}  // namespace

TEST_CASE("a symmetric force-closed grasp has a positive quality, growing with mu") {
  // Three contacts on a circle in the xy-plane, normals pointing to the centre.
  Grasp g;
  g.contacts.resize(3, 3);
  g.normals.resize(3, 3);
  for (int i = 0; i < 3; ++i) {
    const double a = 2 * M_PI * i / 3;
    g.contacts.row(i) << std::cos(a), std::sin(a), 0;
    g.normals.row(i) << -std::cos(a), -std::sin(a), 0;
  }
  double previous = 0.0;
  for (double mu : {0.3, 0.6, 1.0, 2.0}) {
    const QualityResult r = quality(g, mu);
    REQUIRE(r.force_closed);
    REQUIRE(r.status == HullStatus::Full);
    REQUIRE(r.quality == r.signed_quality);
    REQUIRE(r.quality > previous);
    previous = r.quality;
  }
  // Frictionless contacts in a plane cannot resist a torque about the in-plane axes.
  const QualityResult r0 = quality(g, 0.0);
  REQUIRE_FALSE(r0.force_closed);
  REQUIRE(r0.quality == 0.0);
}

TEST_CASE("Q is non-decreasing in mu (nested cones) on random grasps") {
  std::mt19937_64 rng(11);
  int violations = 0;
  for (int k = 0; k < 60; ++k) {
    const Grasp g = test::random_grasp(rng, 3 + k % 3);
    double previous = -1.0;
    for (double mu = 0.0; mu <= 2.0; mu += 0.25) {
      const double q = quality(g, mu).quality;
      if (q < previous - 1e-12) ++violations;
      previous = q;
    }
  }
  REQUIRE(violations == 0);
}

TEST_CASE("Q is invariant under a rigid motion of the whole grasp, tangents moved along") {
  std::mt19937_64 rng(12);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Vec3(1, -2, 0.5).normalized()).toRotationMatrix();
  const Vec3 shift(0.3, -1.1, 2.0);
  for (int k = 0; k < 40; ++k) {
    Grasp g = test::random_grasp(rng, 4);
    g.tangents = Points3(4, 3);
    for (int i = 0; i < 4; ++i) g.tangents->row(i) = Vec3(1, 0.3, -0.2).transpose();
    g.center = Vec3(0.1, 0.2, -0.3);
    Grasp h = g;
    h.contacts = (g.contacts * R.transpose()).rowwise() + shift.transpose();
    h.normals = g.normals * R.transpose();
    *h.tangents = *g.tangents * R.transpose();
    h.center = R * g.center + shift;
    const QualityResult a = quality(g, 0.8), b = quality(h, 0.8);
    REQUIRE(a.force_closed == b.force_closed);
    REQUIRE(std::abs(a.signed_quality - b.signed_quality) < 1e-12);
  }
}

TEST_CASE("a facet through the origin gives Q = 0 and Q^ = 0 exactly, silently") {
  // Antipodal pinch along x plus a third contact whose cone lies on one side of the plane of the
  // three contacts: the pair's 5-D wrench hyperplane through the origin is a facet.
  const Grasp g = antipodal_pinch_plus(Vec3(0, 1, 0), Vec3(0, 0, 1));
  for (double mu : {0.2, 0.5, 0.9}) {
    QualityResult r;
    REQUIRE(bytes_written_to_stdio([&] { r = quality(g, mu); }) == 0);
    REQUIRE(r.signed_quality == 0.0);
    REQUIRE(r.quality == 0.0);
    REQUIRE_FALSE(r.force_closed);
  }
}

TEST_CASE("one and two contacts span less than R^6: Flat, Q = 0, Q^ = -dist(0, aff W)") {
  std::mt19937_64 rng(13);
  for (int m : {1, 2}) {
    for (int k = 0; k < 20; ++k) {
      const Grasp g = test::random_grasp(rng, m);
      QualityResult r;
      REQUIRE(bytes_written_to_stdio([&] { r = quality(g, 0.5); }) == 0);
      REQUIRE(r.status == HullStatus::Flat);
      REQUIRE(r.quality == 0.0);
      REQUIRE_FALSE(r.force_closed);
      REQUIRE(std::isfinite(r.signed_quality));
      REQUIRE(r.signed_quality <= 0.0);
    }
  }
  // One contact: its wrenches span a 3-D linear space and lie in a 2-D affine plane that misses
  // the origin (<f, n> = 1), so Q^ is strictly negative.
  Grasp one;
  one.contacts = Points3::Zero(1, 3);
  one.normals = Points3(1, 3);
  one.normals << 0, 0, 1;
  const QualityResult r = quality(one, 0.5);
  REQUIRE(r.status == HullStatus::Flat);
  REQUIRE(r.signed_quality == Approx(-1.0).epsilon(1e-12));  // the plane f_z = 1 at distance 1
}

TEST_CASE("repeated and coplanar contacts give a defined result, never an error or output") {
  std::mt19937_64 rng(14);
  for (int k = 0; k < 20; ++k) {
    Grasp g = test::random_grasp(rng, 3);
    g.contacts.row(2) = g.contacts.row(1);  // a repeated contact with the same normal
    g.normals.row(2) = g.normals.row(1);
    QualityResult r;
    REQUIRE(bytes_written_to_stdio([&] { r = quality(g, 0.6); }) == 0);
    REQUIRE(r.status == HullStatus::Flat);
    REQUIRE(r.quality == 0.0);
    REQUIRE(std::isfinite(r.signed_quality));
  }
  // Contacts and normals all in the plane z = 0: the forces have no z-component at mu = 0, so
  // conv W is flat; with friction it is full-dimensional but the result must still be defined.
  for (double mu : {0.0, 0.3}) {
    Grasp g;
    g.contacts.resize(4, 3);
    g.normals.resize(4, 3);
    for (int i = 0; i < 4; ++i) {
      const double a = M_PI * i / 2;
      g.contacts.row(i) << std::cos(a), std::sin(a), 0;
      g.normals.row(i) << -std::cos(a), -std::sin(a), 0;
    }
    QualityResult r;
    REQUIRE(bytes_written_to_stdio([&] { r = quality(g, mu); }) == 0);
    REQUIRE(std::isfinite(r.signed_quality));
    if (mu == 0.0) {
      REQUIRE(r.status == HullStatus::Flat);
      REQUIRE(r.quality == 0.0);
    }
  }
}

TEST_CASE("the tolerance band is relative to the largest wrench") {
  Wrenches w = Wrenches::Zero(2, 6);
  w(0, 0) = 1000.0;
  REQUIRE(quality_tolerance(w) == Approx(kQualityRelTol * 1000.0));
  w(0, 0) = 1e-3;
  REQUIRE(quality_tolerance(w) == Approx(kQualityRelTol));
}
