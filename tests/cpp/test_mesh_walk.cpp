// Straightest-geodesic walks against analytic geodesics: straight lines on a flat grid and on
// the development of a prism (a polyhedral cylinder, where the walk is exact), great circles on
// a tessellated sphere (where it converges), the equal-angle rule at a cube corner, borders.
#include <catch2/catch.hpp>
#include <cmath>

#include "test_mesh_shapes.hpp"

using namespace fgrasp;
using test::mesh_of;

namespace {
struct Walk {
  Vec3 end, direction;
  double walked;
  bool stopped;
};

// One walk from the surface point nearest `start`.
Walk walk(const Mesh& m, const Vec3& start, const Vec3& direction, double length) {
  const ClosestPoints at = m.closest(start.transpose(), 1);
  REQUIRE(at.distances[0] < 1e-12);
  Points3 d = direction.transpose();
  const WalkEnds w = m.walk(at.faces, at.barycentric, d, Eigen::VectorXd::Constant(1, length), 1);
  const Vec3 n = m.face_normals().row(w.faces[0]).transpose();
  REQUIRE(w.directions.row(0).norm() == Approx(1));
  REQUIRE(std::abs(w.directions.row(0).dot(n)) < 1e-12);
  return {w.points.row(0).transpose(), w.directions.row(0).transpose(), w.walked[0], w.stopped[0]};
}
}  // namespace

TEST_CASE("a walk on a flat grid is a straight line, through vertices and along edges too") {
  const Mesh m = mesh_of(test::grid(8));
  // Through the vertices (1, 1), (3, 2) and (5, 3): flat vertices leave it straight.
  const Vec3 d = Vec3(2, 1, 0).normalized();
  Walk w = walk(m, {0.5, 0.75, 0}, d, 3 * std::sqrt(5.0));
  REQUIRE((w.end - Vec3(6.5, 3.75, 0)).norm() < 1e-12);
  REQUIRE((w.direction - d).norm() < 1e-12);
  REQUIRE(w.walked == 3 * std::sqrt(5.0));
  REQUIRE_FALSE(w.stopped);
  // Starting at a vertex, and along the diagonal edges (then within the margin the rule keeps).
  w = walk(m, {4, 4, 0}, {1, 0.3, 0}, 2);
  REQUIRE((w.end - (Vec3(4, 4, 0) + 2 * Vec3(1, 0.3, 0).normalized())).norm() < 1e-12);
  w = walk(m, {0.3, 0.3, 0}, {1, 1, 0}, 5);
  REQUIRE((w.end - Vec3(0.3 + 5 / std::sqrt(2.0), 0.3 + 5 / std::sqrt(2.0), 0)).norm() < 1e-7);
  // A direction with a normal component walks along its tangent part.
  w = walk(m, {2.2, 3.1, 0}, {0, 3, 4}, 1.5);
  REQUIRE((w.end - Vec3(2.2, 4.6, 0)).norm() < 1e-12);
  w = walk(m, {2.2, 3.1, 0}, {0, 3, 4}, 0);
  REQUIRE((w.end - Vec3(2.2, 3.1, 0)).norm() < 1e-15);
  REQUIRE((w.direction - Vec3(0, 1, 0)).norm() < 1e-15);
}

TEST_CASE("a walk stops at the border of an open mesh") {
  const Mesh m = mesh_of(test::grid(8));
  Walk w = walk(m, {4, 4.2, 0}, {-1, 0, 0}, 10);
  REQUIRE(w.stopped);
  REQUIRE(w.walked == Approx(4));
  REQUIRE((w.end - Vec3(0, 4.2, 0)).norm() < 1e-12);
  REQUIRE((w.direction - Vec3(-1, 0, 0)).norm() < 1e-12);
  // At a border vertex the border stops it too, also where the walk starts there.
  w = walk(m, {4.5, 4.5, 0}, {-1, -1, 0}, 10);
  REQUIRE(w.stopped);
  REQUIRE((w.end - Vec3(0, 0, 0)).norm() < 1e-7);  // along edges: within the margin
  w = walk(m, {0, 4, 0}, {-1, 0.2, 0}, 1);
  REQUIRE(w.stopped);
  REQUIRE(w.walked == 0);
  // Along the border it is free to go.
  w = walk(m, {0, 4, 0}, {0, 1, 0}, 2);
  REQUIRE_FALSE(w.stopped);
  REQUIRE((w.end - Vec3(0, 6, 0)).norm() < 1e-7);
}

TEST_CASE("a walk on a prism is the straight line of its development, and stops at its rim") {
  const int sides = 24;
  const double radius = 1.5, height = 4;
  const Mesh m = mesh_of(test::tube(sides, 9, radius, height));
  const double side = 2 * radius * std::sin(M_PI / sides);
  auto vertex = [&](int i) {
    const double a = 2 * M_PI * i / sides;
    return Vec3(radius * std::cos(a), radius * std::sin(a), 0);
  };
  // The point at perimeter coordinate u and height z, and the unit tangent along u there.
  auto unrolled = [&](double u, double z) {
    const double k = std::floor(u / side), lambda = u / side - k;
    const int i = static_cast<int>(k) % sides;
    return Vec3((1 - lambda) * vertex(i) + lambda * vertex(i + 1) + Vec3(0, 0, z));
  };
  auto along = [&](double u) {
    const int i = static_cast<int>(std::floor(u / side)) % sides;
    return Vec3((vertex(i + 1) - vertex(i)).normalized());
  };
  for (double alpha : {0.0, 0.3, -0.2, 1.2, M_PI - 0.4}) {
    const double u0 = 0.37 * side, z0 = 1.9, length = 7.5;
    const Vec3 d = std::cos(alpha) * along(u0) + std::sin(alpha) * Vec3::UnitZ();
    const double z = z0 + length * std::sin(alpha);
    const Walk w = walk(m, unrolled(u0, z0), d, length);
    if (z >= 0 && z <= height) {
      // Around the prism more than once for alpha = 0 (its perimeter is 9.4).
      double u = std::fmod(u0 + length * std::cos(alpha), sides * side);
      if (u < 0) u += sides * side;
      REQUIRE_FALSE(w.stopped);
      REQUIRE((w.end - unrolled(u, z)).norm() < 1e-9);
      REQUIRE(
          (w.direction - (std::cos(alpha) * along(u) + std::sin(alpha) * Vec3::UnitZ())).norm() <
          1e-9);
    } else {
      const double rim = z > height ? height : 0;
      REQUIRE(w.stopped);
      REQUIRE(w.walked == Approx((rim - z0) / std::sin(alpha)).epsilon(1e-12));
      REQUIRE(w.end.z() == Approx(rim).margin(1e-12));
    }
  }
}

TEST_CASE("a walk on a tessellated sphere follows the great circle, closer on finer meshes") {
  double previous = 1;
  for (int level : {3, 5}) {
    const Mesh m = mesh_of(test::icosphere(level));
    double worst = 0;
    for (int k = 0; k < 12; ++k) {
      const double theta = 0.4 + 0.2 * k, phi = 1.3 * k;
      const Vec3 radial(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                        std::cos(theta));
      const ClosestPoints at = m.closest(radial.transpose(), 1);
      const Vec3 p = at.points.row(0).transpose().normalized();
      const Vec3 t = p.cross(Vec3(0.3, -0.5, 0.8)).normalized();
      const double length = 0.5 + 0.3 * k;
      const WalkEnds w =
          m.walk(at.faces, at.barycentric, t.transpose(), Eigen::VectorXd::Constant(1, length), 1);
      const Vec3 expected = std::cos(length) * p + std::sin(length) * t;
      worst = std::max(worst, std::acos(std::min(1.0, w.points.row(0).normalized().dot(expected))));
    }
    // Arc error in radians after up to 3.8 radians of walking.
    REQUIRE(worst < (level == 3 ? 4e-2 : 4e-3));
    REQUIRE(worst < previous / 4);
    previous = worst;
  }
}

TEST_CASE("a walk through a cube corner leaves it with equal angles on both sides") {
  const Mesh m = mesh_of(test::box({2, 2, 2}, 1, Vec3(-1, -1, -1)));
  // Towards the corner (1, 1, 1) over the top, at atan(1/2) from the corner's -x edge. The corner
  // has 3 pi / 2 around it, so the walk leaves 3 pi / 4 from where it came on either side: into
  // the x = 1 side at atan(3) from its -y edge, direction (0, -1, -3) / sqrt(10).
  const Vec3 start(0.2, 0.6, 1);
  const double to_corner = (Vec3(1, 1, 1) - start).norm();
  const Walk w = walk(m, start, Vec3(1, 1, 1) - start, to_corner + 0.5);
  const Vec3 out = Vec3(0, -1, -3) / std::sqrt(10.0);
  REQUIRE((w.end - (Vec3(1, 1, 1) + 0.5 * out)).norm() < 1e-12);
  REQUIRE((w.direction - out).norm() < 1e-12);
}

TEST_CASE("a walk wraps around a thin plate's edge instead of jumping through it") {
  // A step off the top of a 1 cm plate, projected back, could land on either sheet; the walk
  // goes over the edge, down its side and back along the bottom.
  const Mesh m = mesh_of(test::box({4, 4, 0.01}, 4));
  const Walk w = walk(m, {1, 2.3, 0.01}, {1, 0, 0}, 3 + 0.01 + 1);
  REQUIRE((w.end - Vec3(3, 2.3, 0)).norm() < 1e-12);
  REQUIRE((w.direction - Vec3(-1, 0, 0)).norm() < 1e-12);
}
